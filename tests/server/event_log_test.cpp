// The server's log (spdlog, ISO timestamps, levels, optional file) and EventLog: every
// decision logged once and stored once as an event, whatever the log level.

#include "adit/server/event_hub.hpp"
#include "adit/server/event_log.hpp"
#include "adit/server/logging.hpp"
#include "adit/storage/sqlite_store.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>

#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

using adit::server::EventLog;
using adit::storage::Page;
using adit::storage::SqliteStore;

std::vector<adit::storage::Event> all_events(const SqliteStore& store) {
  return store.events(0.0, 1e18, Page{0, Page::kMaxLimit}).items;
}

std::shared_ptr<spdlog::logger> stream_logger(std::ostringstream& out,
                                              spdlog::level::level_enum l) {
  auto logger = std::make_shared<spdlog::logger>(
      "test", std::make_shared<spdlog::sinks::ostream_sink_mt>(out));
  logger->set_pattern("[%l] %v");
  logger->set_level(l);
  return logger;
}

TEST(EventLog, RecordStoresTheEventAndLogsOneLine) {
  adit::test::TempDir dir;
  SqliteStore store(dir / "adit.db");
  std::ostringstream out;
  EventLog log(store, stream_logger(out, spdlog::level::info));
  log.record(spdlog::level::info, "server", "task.allocate", "task:12",
             "to r1: 41.5 m traversable, the closest");
  const auto events = all_events(store);
  ASSERT_EQ(events.size(), 1U);
  EXPECT_EQ(events[0].actor, "server");
  EXPECT_EQ(events[0].action, "task.allocate");
  EXPECT_EQ(events[0].subject, "task:12");
  EXPECT_EQ(events[0].detail, "to r1: 41.5 m traversable, the closest");
  EXPECT_EQ(out.str(),
            "[info] server task.allocate task:12: to r1: 41.5 m traversable, the closest\n");
}

TEST(EventLog, AnEventBelowTheLogLevelIsStoredAllTheSame) {
  adit::test::TempDir dir;
  SqliteStore store(dir / "adit.db");
  std::ostringstream out;
  EventLog log(store, stream_logger(out, spdlog::level::warn));
  log.record(spdlog::level::debug, "server", "assignment.refresh", "a-1", "epoch 3");
  EXPECT_EQ(out.str(), "");
  log.record(spdlog::level::warn, "server", "report.refuse", "a-1", "stale epoch 2 < 3");
  EXPECT_EQ(out.str(), "[warning] server report.refuse a-1: stale epoch 2 < 3\n");
  const auto events = all_events(store);
  ASSERT_EQ(events.size(), 2U);
  EXPECT_EQ(events[0].action, "assignment.refresh");
  EXPECT_EQ(events[1].action, "report.refuse");
}

TEST(EventLog, AnEmptyActorOrActionIsRefusedAndNothingIsStoredOrLogged) {
  adit::test::TempDir dir;
  SqliteStore store(dir / "adit.db");
  std::ostringstream out;
  EventLog log(store, stream_logger(out, spdlog::level::trace));
  adit::test::expect_invalid([&] { log.record(spdlog::level::info, "", "x", "", ""); },
                             "actor and action must not be empty");
  adit::test::expect_invalid([&] { log.record(spdlog::level::info, "server", "", "", ""); },
                             "actor and action must not be empty");
  EXPECT_TRUE(all_events(store).empty());
  EXPECT_EQ(out.str(), "");
}

TEST(EventLog, TheLiveDecisionCarriesTheGivenFieldsButNeverOverItsOwnKeys) {
  adit::test::TempDir dir;
  SqliteStore store(dir / "adit.db");
  std::ostringstream out;
  adit::server::EventHub hub;
  EventLog log(store, stream_logger(out, spdlog::level::info), &hub);
  const auto live = hub.subscribe({"decision"}, std::nullopt);
  log.record(spdlog::level::info, "server", "assignment.dispatch", "task:12", "to r1",
             {{"mission_id", 3},
              {"robot_id", "r1"},
              {"traversable_distance", 41.5},
              {"detail", "not this"}});
  const auto e = live->next(std::chrono::seconds(5));
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->data.at("mission_id"), 3);
  EXPECT_EQ(e->data.at("robot_id"), "r1");
  EXPECT_DOUBLE_EQ(e->data.at("traversable_distance").get<double>(), 41.5);
  EXPECT_EQ(e->data.at("detail"), "to r1");
  EXPECT_EQ(e->data.at("action"), "assignment.dispatch");
  // Fields that are not an object are refused before anything is stored or logged.
  adit::test::expect_invalid(
      [&] { log.record(spdlog::level::info, "server", "x", "", "", nlohmann::json::array({1})); },
      "fields must be a JSON object or null");
  EXPECT_EQ(all_events(store).size(), 1U);
  EXPECT_FALSE(live->next(std::chrono::milliseconds(0)).has_value());
}

TEST(EventLog, RecordsFromManyThreadsAreStoredAndLoggedInTheSameOrder) {
  adit::test::TempDir dir;
  SqliteStore store(dir / "adit.db");
  std::ostringstream out;
  EventLog log(store, stream_logger(out, spdlog::level::info));
  constexpr int kThreads = 4;
  constexpr int kEach = 50;
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&log, t] {
      for (int i = 0; i < kEach; ++i) {
        log.record(spdlog::level::info, "robot-" + std::to_string(t), "progress",
                   "a-" + std::to_string(t), std::to_string(i));
      }
    });
  }
  for (auto& th : threads) th.join();
  const auto events = all_events(store);
  ASSERT_EQ(events.size(), static_cast<std::size_t>(kThreads * kEach));
  std::istringstream lines(out.str());
  std::string line;
  std::size_t n = 0;
  for (; std::getline(lines, line); ++n) {
    ASSERT_LT(n, events.size());
    const auto& e = events[n];
    EXPECT_EQ(line, "[info] " + e.actor + " " + e.action + " " + e.subject + ": " + e.detail);
  }
  EXPECT_EQ(n, events.size());
}

TEST(Logging, TheFileGetsIsoTimestampsAndLevelsAboveTheConfiguredOne) {
  adit::test::TempDir dir;
  adit::server::LogConfig config;
  config.level = adit::server::LogLevel::kInfo;
  config.file = dir / "server.log";
  const auto logger = adit::server::make_logger(config);
  logger->debug("not this one");
  logger->info("adit-server ready");
  logger->error("a problem");
  const std::string text = adit::test::slurp(config.file);
  EXPECT_EQ(text.find("not this one"), std::string::npos) << text;
  const std::regex line(
      R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}[+-]\d\d:\d\d \[info\] adit-server ready\n)"
      R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}[+-]\d\d:\d\d \[error\] a problem\n)");
  EXPECT_TRUE(std::regex_match(text, line)) << text;
}

TEST(Logging, AFileThatCannotBeOpenedIsNamed) {
  adit::test::TempDir dir;
  adit::server::LogConfig config;
  std::ofstream(dir / "plain") << "a file, not a folder";  // spdlog makes missing folders
  config.file = dir / "plain" / "server.log";
  adit::test::expect_invalid([&] { (void)adit::server::make_logger(config); },
                             "[log] file '" + config.file.string() + "' cannot be opened");
}

}  // namespace
