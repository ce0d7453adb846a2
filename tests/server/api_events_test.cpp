// GET /api/v1/events over loopback HTTP: live events as Server-Sent Events from the hub, the
// type filter, Last-Event-ID replay, and the limit on open streams.

#include "adit/server/api_events.hpp"

#include "adit/server/event_hub.hpp"

#include <gtest/gtest.h>
#include <httplib.h>

#include <atomic>
#include <chrono>
#include <thread>

namespace adit::server {
namespace {

using nlohmann::json;

struct Frame {
  std::string id, type, data;
};

// The frames of an SSE text (comments and retry lines skipped).
std::vector<Frame> frames_of(const std::string& text) {
  std::vector<Frame> out;
  Frame f;
  std::size_t i = 0;
  while (i < text.size()) {
    const std::size_t j = std::min(text.find('\n', i), text.size());
    const std::string line = text.substr(i, j - i);
    i = j + 1;
    if (line.empty()) {
      if (!f.type.empty()) out.push_back(f);
      f = {};
    } else if (line.rfind("id: ", 0) == 0) {
      f.id = line.substr(4);
    } else if (line.rfind("event: ", 0) == 0) {
      f.type = line.substr(7);
    } else if (line.rfind("data: ", 0) == 0) {
      f.data = line.substr(6);
    }
  }
  return out;
}

class ApiEventsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    HttpOptions options;
    options.port = 0;
    api_ = std::make_unique<HttpApi>(options);
    add_event_routes(*api_, hub_, 2);
    port_ = api_->start();
  }

  // Reads the stream of `path` until `count` frames arrived (or the stream ended).
  std::vector<Frame> read(const std::string& path, std::size_t count,
                          httplib::Headers headers = {}) {
    httplib::Client client("127.0.0.1", port_);
    client.set_read_timeout(std::chrono::seconds(60));
    std::string text;
    std::vector<Frame> got;
    client.Get(path, headers, [&](const char* data, std::size_t n) {
      text.append(data, n);
      got = frames_of(text);
      return got.size() < count;
    });
    return got;
  }

  EventHub hub_;
  std::unique_ptr<HttpApi> api_;
  int port_{0};
};

TEST_F(ApiEventsTest, EventsArriveInOrderFilteredByType) {
  std::atomic<bool> done{false};
  std::thread publisher([&] {
    // Publishes until the reader has what it asked for: no assumption on when it subscribed.
    for (int i = 0; !done && i < 100000; ++i) {
      hub_.publish("decision", {{"n", i}}, 1.0);
      hub_.publish("progress", {{"n", i}}, 1.0);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  const auto frames = read("/api/v1/events?types=progress", 5);
  done = true;
  publisher.join();
  ASSERT_EQ(frames.size(), 5U);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    EXPECT_EQ(frames[k].type, "progress");
    if (k > 0) {
      EXPECT_LT(std::stoull(frames[k - 1].id), std::stoull(frames[k].id));
    }
    EXPECT_TRUE(json::parse(frames[k].data).contains("n"));
  }
}

TEST_F(ApiEventsTest, LastEventIdReplaysWhatFollowedIt) {
  for (int i = 1; i <= 6; ++i) hub_.publish("robot.lost", {{"n", i}}, 1.0);
  const auto frames = read("/api/v1/events", 3, {{"Last-Event-ID", "3"}});
  ASSERT_EQ(frames.size(), 3U);
  EXPECT_EQ(frames[0].id, "4");
  EXPECT_EQ(json::parse(frames[2].data)["n"], 6);
  const auto by_query = read("/api/v1/events?last_event_id=5", 1);
  ASSERT_EQ(by_query.size(), 1U);
  EXPECT_EQ(by_query[0].id, "6");
}

TEST_F(ApiEventsTest, BadParametersAre400AndTooManyStreams503) {
  httplib::Client client("127.0.0.1", port_);
  const auto type = client.Get("/api/v1/events?types=progress,nonsense");
  ASSERT_TRUE(type);
  EXPECT_EQ(type->status, 400);
  EXPECT_EQ(json::parse(type->body)["field"], "types");
  const auto id = client.Get("/api/v1/events", httplib::Headers{{"Last-Event-ID", "x"}});
  ASSERT_TRUE(id);
  EXPECT_EQ(id->status, 400);

  // Two streams held open (the limit), a third is refused.
  std::atomic<int> open{0};
  std::atomic<bool> release{false};
  std::vector<std::thread> holders;
  for (int k = 0; k < 2; ++k) {
    holders.emplace_back([&] {
      httplib::Client c("127.0.0.1", port_);
      c.set_read_timeout(std::chrono::seconds(60));
      bool counted = false;
      c.Get("/api/v1/events", [&](const char*, std::size_t) {
        if (!counted) ++open, counted = true;
        return !release.load();
      });
    });
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (open < 2 && std::chrono::steady_clock::now() < deadline) std::this_thread::yield();
  ASSERT_EQ(open, 2);
  const auto third = client.Get("/api/v1/events");
  ASSERT_TRUE(third);
  EXPECT_EQ(third->status, 503);
  EXPECT_EQ(json::parse(third->body)["code"], "unavailable");
  release = true;
  for (int k = 0; k < 2; ++k) hub_.publish("decision", json::object(), 1.0);  // wakes them
  for (auto& t : holders) t.join();
}

TEST_F(ApiEventsTest, ClosingTheHubEndsTheStreams) {
  std::thread closer([&] {
    while (hub_.subscribers() == 0) std::this_thread::yield();
    hub_.close();
  });
  const auto frames = read("/api/v1/events", 1000);  // returns when the stream ends
  closer.join();
  EXPECT_TRUE(frames.empty());
}

}  // namespace
}  // namespace adit::server
