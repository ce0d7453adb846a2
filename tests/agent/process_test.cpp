// adit-agent and adit-dispatch as real processes over Fast DDS on loopback (localhost-only
// profile, this test's own domain): assignment -> completion -> result, every progress
// sample accounted for. The agent is stopped by its pid.

#include "adit/mapping/occupancy_map.hpp"
#include "adit/sim/scenario.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

namespace {

using adit::test::slurp;
using adit::test::spawn;
using adit::test::wait_exit;
using adit::test::wait_for_text;

TEST(Process, AgentOverDdsCompletesTheTaskForTheDispatcher) {
  adit::test::TempDir dir;
  adit::test::DdsDomain domain;
  auto scenario = adit::sim::generate_scenario("nominal", 1);
  adit::sim::write_scenario(scenario, dir / "nominal");
  const std::string dom = std::to_string(domain.id());
  const pid_t agent = spawn(
      {ADIT_AGENT_EXE, "--scenario", (dir / "nominal").string(), "--domain", dom, "--speed", "25"},
      dir / "agent.log");
  ASSERT_GT(agent, 0);
  const pid_t dispatch =
      spawn({ADIT_DISPATCH_EXE, "run", "--scenario", (dir / "nominal").string(), "--domain", dom,
             "--out", (dir / "out").string(), "--label", "run", "--timeout", "100"},
            dir / "dispatch.log");
  ASSERT_GT(dispatch, 0);
  const int dispatch_status = wait_exit(dispatch, std::chrono::seconds(120));
  if (dispatch_status < 0)
    kill(dispatch, SIGKILL), (void)wait_exit(dispatch, std::chrono::seconds(5));
  ASSERT_EQ(kill(agent, SIGTERM), 0);
  const int agent_status = wait_exit(agent, std::chrono::seconds(20));
  if (agent_status < 0) kill(agent, SIGKILL), (void)wait_exit(agent, std::chrono::seconds(5));
  const std::string log = slurp(dir / "dispatch.log");
  EXPECT_EQ(dispatch_status, 0) << log << slurp(dir / "agent.log");
  EXPECT_EQ(agent_status, 0) << slurp(dir / "agent.log");
  EXPECT_NE(log.find("| completed"), std::string::npos) << log;
  EXPECT_NE(log.find("0 missing"), std::string::npos) << log;
  EXPECT_NE(log.find("final sample received"), std::string::npos) << log;
  // The map the agent observed came back over its own topic, whole (a readable OctoMap).
  EXPECT_NE(log.find("observed map: nominal/observed/"), std::string::npos) << log;
  const std::string observed = slurp(dir / "out" / "run-observed.bt");
  const std::vector<std::uint8_t> bytes(observed.begin(), observed.end());
  EXPECT_TRUE(adit::mapping::OccupancyMap::from_bytes(bytes, adit::mapping::MapFormat::kBt)
                  .bounds()
                  .has_value());
  // The per-tick CSV: a header plus one line per sample, seq 0.. without gaps.
  std::ifstream csv(dir / "out" / "run.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("seq,stamp_s,phase", 0), 0U);
  std::uint64_t expected = 0;
  while (std::getline(csv, line)) {
    EXPECT_EQ(std::stoull(line.substr(0, line.find(','))), expected);
    ++expected;
  }
  EXPECT_GT(expected, 100U);
}

// Ctrl-C of adit-dispatch mid-task: the wait ends, the report, CSV and JSON of what arrived
// until then are written, saying so, and the exit status is 130. Ctrl-C of adit-agent then
// stops it cleanly (status 0) with its closing line.
TEST(Process, InterruptedDispatcherWritesWhatArrivedAndExits130) {
  adit::test::TempDir dir;
  adit::test::DdsDomain domain;
  auto scenario = adit::sim::generate_scenario("nominal", 1);
  adit::sim::write_scenario(scenario, dir / "nominal");
  const std::string dom = std::to_string(domain.id());
  // Real time: the task takes minutes, far longer than the test needs to interrupt it.
  const pid_t agent = spawn(
      {ADIT_AGENT_EXE, "--scenario", (dir / "nominal").string(), "--domain", dom, "--speed", "1"},
      dir / "agent.log");
  ASSERT_GT(agent, 0);
  const pid_t dispatch =
      spawn({ADIT_DISPATCH_EXE, "run", "--scenario", (dir / "nominal").string(), "--domain", dom,
             "--out", (dir / "out").string(), "--label", "part", "--timeout", "600"},
            dir / "dispatch.log");
  ASSERT_GT(dispatch, 0);
  const bool progressing = wait_for_text(dir / "dispatch.log", "progress from quadruped-1 arriving",
                                         std::chrono::seconds(120));
  EXPECT_TRUE(progressing) << slurp(dir / "dispatch.log") << slurp(dir / "agent.log");
  ASSERT_EQ(kill(dispatch, SIGINT), 0);
  int dispatch_status = wait_exit(dispatch, std::chrono::seconds(60));
  if (dispatch_status < 0) {
    kill(dispatch, SIGKILL), (void)wait_exit(dispatch, std::chrono::seconds(5));
  }
  ASSERT_EQ(kill(agent, SIGINT), 0);
  const int agent_status = wait_exit(agent, std::chrono::seconds(20));
  if (agent_status < 0) kill(agent, SIGKILL), (void)wait_exit(agent, std::chrono::seconds(5));
  const std::string log = slurp(dir / "dispatch.log");
  EXPECT_EQ(dispatch_status, 130) << log;
  EXPECT_NE(log.find("interrupted by SIGINT; the report holds what arrived until then"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("| interrupted"), std::string::npos) << log;
  EXPECT_NE(log.find("final sample MISSING"), std::string::npos) << log;
  // The CSV holds the samples that arrived: a header and at least one line.
  std::ifstream csv(dir / "out" / "part.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("seq,stamp_s,phase", 0), 0U) << line;
  std::size_t samples = 0;
  while (std::getline(csv, line)) ++samples;
  EXPECT_GE(samples, 1U);
  const std::string json = slurp(dir / "out" / "part.json");
  EXPECT_NE(json.find("\"status\": \"interrupted\""), std::string::npos) << json;
  EXPECT_NE(json.find("interrupted by SIGINT before the result"), std::string::npos) << json;
  EXPECT_NE(json.find("\"samples\": " + std::to_string(samples)), std::string::npos) << json;
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "part-observed.bt"));
  EXPECT_EQ(agent_status, 0) << slurp(dir / "agent.log");
  EXPECT_NE(slurp(dir / "agent.log").find("quadruped-1: stopped at t = "), std::string::npos);
  EXPECT_NE(slurp(dir / "agent.log").find("(SIGINT)"), std::string::npos);
}

}  // namespace
