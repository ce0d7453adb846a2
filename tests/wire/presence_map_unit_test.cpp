// Single-process units: PresenceMonitor on an injected clock, MapAssembler/MapSender faults.

#include "adit/wire/map_transfer.hpp"
#include "adit/wire/presence_monitor.hpp"
#include "wire_test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>

namespace adit::wire {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

struct FakeClock {
  Clock::time_point t{Clock::time_point{} + 1h};
  PresenceMonitor::Now fn() {
    return [this] { return t; };
  }
};

TEST(PresenceMonitor, LostOnlyAfterTheTimeoutAndBackOnTheNextHeartbeat) {
  FakeClock clock;
  PresenceMonitor m({.timeout = 3000ms}, clock.fn());
  m.heartbeat("r1");
  auto changes = m.poll();
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_TRUE(changes[0].present);
  // Missed samples and a DDS "participant gone" event do not make it lost.
  clock.t += 2999ms;
  m.liveliness({"r1", false});
  EXPECT_TRUE(m.poll().empty());
  EXPECT_TRUE(m.status("r1")->present);
  EXPECT_FALSE(m.status("r1")->transport_alive);
  clock.t += 1ms;
  changes = m.poll();
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_FALSE(changes[0].present);
  EXPECT_EQ(changes[0].since - changes[0].last_heard, 3000ms);
  EXPECT_TRUE(m.poll().empty()) << "reported once";
  clock.t += 10s;
  m.heartbeat("r1");
  changes = m.poll();
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_TRUE(changes[0].present);
  EXPECT_EQ(changes[0].since, clock.t);
}

TEST(PresenceMonitor, HeartbeatsKeepARobotPresentIndefinitely) {
  FakeClock clock;
  PresenceMonitor m({.timeout = 1500ms}, clock.fn());
  m.heartbeat("r1");
  (void)m.poll();
  for (int i = 0; i < 100; ++i) {
    clock.t += 1400ms;
    m.heartbeat("r1");
    EXPECT_TRUE(m.poll().empty());
  }
  EXPECT_FALSE(m.status("unknown").has_value());
  EXPECT_THROW(PresenceMonitor({.timeout = 0ms}), std::invalid_argument);
}

// A sender and an assembler wired back to back through a list the test controls.
struct Loop {
  BusOptions options;
  std::vector<MapChunk> wire;
  std::vector<MapRequest> requests;
  std::vector<core::MapBlob> delivered;
  std::unique_ptr<MapSender> sender;
  std::unique_ptr<MapAssembler> assembler;
  explicit Loop(BusOptions o) : options(std::move(o)) {
    sender =
        std::make_unique<MapSender>("s", options, [this](const MapChunk& c) { wire.push_back(c); });
    assembler = std::make_unique<MapAssembler>(
        "r", options, [this](const core::MapBlob& m) { delivered.push_back(m); },
        [this](const MapRequest& r) { requests.push_back(r); });
  }
  void flush(Clock::time_point t) {
    auto batch = std::move(wire);
    wire.clear();
    for (const auto& c : batch) assembler->on_chunk(c, t);
  }
};

TEST(MapTransfer, OutOfOrderAndDuplicateChunksGiveOneVerifiedMap) {
  BusOptions o;
  o.map_chunk_bytes = 1000;
  Loop loop(o);
  const auto map = test::make_map("m", 1, 9500);
  loop.sender->publish(map);
  ASSERT_EQ(loop.wire.size(), 10u);
  std::reverse(loop.wire.begin(), loop.wire.end());
  loop.wire.push_back(loop.wire[3]);
  const auto t = Clock::now();
  // Everything but the first chunk: nothing delivered yet (never half a map).
  for (const auto& c : loop.wire) {
    if (c.index != 0) loop.assembler->on_chunk(c, t);
  }
  EXPECT_TRUE(loop.delivered.empty());
  for (const auto& c : loop.wire) {
    if (c.index == 0) loop.assembler->on_chunk(c, t);
  }
  ASSERT_EQ(loop.delivered.size(), 1u);
  EXPECT_EQ(loop.delivered[0].bytes, map.bytes);
  EXPECT_EQ(loop.assembler->stats().map_chunks_duplicate, 1u);
}

TEST(MapTransfer, StalledTransferAsksForTheMissingChunksThenGivesUp) {
  BusOptions o;
  o.map_chunk_bytes = 100;
  o.map_retry_interval = 500ms;
  o.map_max_retries = 2;
  Loop loop(o);
  loop.sender->publish(test::make_map("m", 1, 1000));
  loop.wire.erase(loop.wire.begin() + 3);  // chunk 3 lost
  const auto t0 = Clock::now();
  loop.flush(t0);
  loop.assembler->poll(t0 + 499ms);
  EXPECT_TRUE(loop.requests.empty()) << "not before the retry interval";
  loop.assembler->poll(t0 + 500ms);
  ASSERT_EQ(loop.requests.size(), 1u);
  EXPECT_EQ(loop.requests[0].missing, std::vector<std::uint32_t>{3});
  EXPECT_EQ(loop.requests[0].sender_id, "s");
  EXPECT_EQ(loop.sender->answer(loop.requests[0]), 1u);
  loop.flush(t0 + 600ms);
  ASSERT_EQ(loop.delivered.size(), 1u);

  // A version the sender no longer holds: requests go unanswered, then it is abandoned.
  auto stale = test::make_map("m", 2, 1000);
  loop.sender->publish(stale);
  loop.wire.erase(loop.wire.begin());
  loop.sender->publish(test::make_map("m", 3, 10));  // the sender moved on
  loop.wire.pop_back();                              // ...and version 3 never arrives
  loop.flush(t0 + 1s);
  loop.requests.clear();
  for (int i = 1; i <= 3; ++i) loop.assembler->poll(t0 + 1s + i * 500ms);
  EXPECT_EQ(loop.requests.size(), 2u);
  EXPECT_EQ(loop.sender->answer(loop.requests[0]), 0u);
  EXPECT_EQ(loop.assembler->stats().map_transfers_abandoned, 1u);
  EXPECT_EQ(loop.delivered.size(), 1u);
}

TEST(MapTransfer, CorruptBytesAreNeverDeliveredAndEveryChunkIsAskedAgain) {
  BusOptions o;
  o.map_chunk_bytes = 100;
  Loop loop(o);
  const auto map = test::make_map("m", 1, 1000);
  loop.sender->publish(map);
  loop.wire[4].bytes[7] ^= 0x40;
  loop.flush(Clock::now());
  EXPECT_TRUE(loop.delivered.empty());
  EXPECT_EQ(loop.assembler->stats().map_checksum_failures, 1u);
  ASSERT_EQ(loop.requests.size(), 1u);
  EXPECT_TRUE(loop.requests[0].missing.empty()) << "empty = every chunk";
  EXPECT_EQ(loop.sender->answer(loop.requests[0]), 10u);
  loop.flush(Clock::now());
  ASSERT_EQ(loop.delivered.size(), 1u);
  EXPECT_EQ(loop.delivered[0].bytes, map.bytes);
}

TEST(MapTransfer, ChunkSizeAboveOneMebibyteIsRefused) {
  BusOptions o;
  o.map_chunk_bytes = BusOptions::kMaxChunkBytes + 1;
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace adit::wire
