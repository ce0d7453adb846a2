// The Bus contract, run over every implementation (TEST_P): InMemoryBus on one network and
// DdsBus participants on one per-test DDS domain (localhost-only profile).

#include "adit/wire/bus.hpp"
#include "adit/wire/dds_bus.hpp"
#include "adit/wire/in_memory_bus.hpp"
#include "test_support.hpp"
#include "wire_test_util.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>

namespace adit::wire {
namespace {

using test::Inbox;

// Makes buses that see each other (one network / one domain).
class BusWorld {
 public:
  virtual ~BusWorld() = default;
  virtual std::unique_ptr<Bus> make(BusOptions options) = 0;
  /// Waits until `writer`'s writer of `topic` reaches `n` readers (discovery), so that a
  /// volatile sample published next is not lost; true when it did within 10 s.
  virtual bool wait_for_readers(Bus& writer, std::string_view topic, int n) = 0;
};

class InMemoryWorld final : public BusWorld {
 public:
  std::unique_ptr<Bus> make(BusOptions options) override {
    return std::make_unique<InMemoryBus>(network_, std::move(options));
  }
  bool wait_for_readers(Bus&, std::string_view, int) override { return true; }

 private:
  InMemoryNetwork network_;
};

class DdsWorld final : public BusWorld {
 public:
  std::unique_ptr<Bus> make(BusOptions options) override {
    ParticipantConfig config;
    config.domain_id = domain_.id();
    config.name = options.name;
    return std::make_unique<DdsBus>(config, std::move(options));
  }
  bool wait_for_readers(Bus& writer, std::string_view topic, int n) override {
    auto& bus = dynamic_cast<DdsBus&>(writer);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (bus.matched_readers(topic) < n) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));  // polling a status
    }
    return true;
  }

 private:
  adit::test::DdsDomain domain_;
};

using WorldFactory = std::unique_ptr<BusWorld> (*)();

struct Implementation {
  const char* name;
  WorldFactory factory;
};

std::unique_ptr<BusWorld> in_memory_world() { return std::make_unique<InMemoryWorld>(); }
std::unique_ptr<BusWorld> dds_world() { return std::make_unique<DdsWorld>(); }

class BusContract : public ::testing::TestWithParam<Implementation> {
 protected:
  void SetUp() override { world_ = GetParam().factory(); }
  std::unique_ptr<Bus> make(const std::string& name, BusOptions options = {}) {
    options.name = name;
    return world_->make(std::move(options));
  }
  void wait_for_readers(Bus& writer, std::string_view topic, int n = 1) {
    ASSERT_TRUE(world_->wait_for_readers(writer, topic, n)) << "no reader of " << topic;
  }
  std::unique_ptr<BusWorld> world_;
};

TEST_P(BusContract, EveryRecordTypeArrivesIntact) {
  auto server = make("server");
  auto agent = make("agent");
  Inbox<core::RobotInfo> infos;
  Inbox<core::RobotState> states;
  Inbox<core::Assignment> assignments;
  Inbox<core::ProgressSample> progress;
  Inbox<core::TaskResult> results;
  Inbox<core::Command> commands;
  Inbox<core::CommandAck> acks;
  auto s1 = server->subscribe_robot_info(infos.handler());
  auto s2 = server->subscribe_robot_state(states.handler());
  auto s3 = agent->subscribe_assignment(assignments.handler());
  auto s4 = server->subscribe_progress(progress.handler());
  auto s5 = server->subscribe_task_result(results.handler());
  auto s6 = agent->subscribe_command(commands.handler());
  auto s7 = server->subscribe_command_ack(acks.handler());

  wait_for_readers(*server, "adit/robot/command");
  wait_for_readers(*agent, "adit/task/progress");
  wait_for_readers(*agent, "adit/robot/command_ack");
  agent->publish(test::sample_info("r1"));
  server->publish(test::sample_assignment("r1", 3));
  server->publish(test::sample_command("r1"));
  agent->publish(test::sample_result("r1"));
  agent->publish(test::sample_ack("r1"));
  // Volatile, best-effort state: repeat until it is seen (discovery may still be going on).
  ASSERT_TRUE(states.wait_repeating([](const auto& v) { return !v.empty(); },
                                    [&] { agent->publish(test::sample_state("r1", 1.0)); }));
  for (std::uint64_t i = 0; i < 5; ++i) agent->publish(test::sample_progress("r1", i));

  ASSERT_TRUE(infos.wait_count(1));
  const auto info = infos.items().front();
  EXPECT_EQ(info.robot_id, "r1");
  EXPECT_EQ(info.limits.kind, core::PlatformKind::kAerial);
  EXPECT_DOUBLE_EQ(info.limits.max_speed, 1.75);
  EXPECT_EQ(info.sensors, "lidar:32x512 depth:80x50");
  EXPECT_EQ(info.software_version, "0.1.0");

  const auto st = states.items().front();
  EXPECT_EQ(st.robot_id, "r1");
  EXPECT_DOUBLE_EQ(st.pose.position.y(), -2.25);
  EXPECT_DOUBLE_EQ(st.pose.yaw, 0.5);
  EXPECT_EQ(st.phase, core::TaskPhase::kInspecting);
  EXPECT_EQ(st.mode, core::TrackingMode::kAdaptive);
  EXPECT_DOUBLE_EQ(st.battery, 0.625);
  EXPECT_EQ(st.epoch, 3u);

  ASSERT_TRUE(assignments.wait_count(1));
  const auto a = assignments.items().front();
  const auto want = test::sample_assignment("r1", 3);
  EXPECT_EQ(a.assignment_id, want.assignment_id);
  EXPECT_EQ(a.epoch, 3u);
  EXPECT_EQ(a.task_id, 42);
  EXPECT_EQ(a.task_name, want.task_name);
  EXPECT_EQ(a.map_id, "mine");
  EXPECT_EQ(a.map_version, 5u);
  ASSERT_EQ(a.roi.size(), 4u);
  EXPECT_EQ(a.roi[2], want.roi[2]);
  EXPECT_DOUBLE_EQ(a.camera.alpha_deg(), 60.0);
  EXPECT_DOUBLE_EQ(a.camera.d_view(), 2.5);
  EXPECT_DOUBLE_EQ(a.camera.gamma_v(), 0.4);
  ASSERT_EQ(a.view_plan.size(), 50u);
  EXPECT_EQ(a.view_plan[49].position, want.view_plan[49].position);
  EXPECT_DOUBLE_EQ(a.view_plan[49].yaw, -1.5);
  EXPECT_DOUBLE_EQ(a.deviation_threshold, 0.35);
  EXPECT_EQ(a.horizon, 6);
  EXPECT_FALSE(a.revoked);

  ASSERT_TRUE(progress.wait_count(5));
  const auto ps = progress.items();
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(ps[i].seq, i) << "reliable and in order";
  EXPECT_DOUBLE_EQ(ps[0].gamma_s, 0.125);
  EXPECT_DOUBLE_EQ(ps[0].viewing_distance_error, 0.5);
  EXPECT_DOUBLE_EQ(ps[0].utility, 0.71);
  EXPECT_DOUBLE_EQ(ps[0].rmse_before, 0.3);
  EXPECT_DOUBLE_EQ(ps[0].rmse_after, 0.1);
  EXPECT_EQ(ps[0].views_visited, 7u);
  EXPECT_EQ(ps[0].views_planned, 50u);
  EXPECT_DOUBLE_EQ(ps[0].path_length, 12.5);
  EXPECT_EQ(ps[0].views_dropped, 2u);

  ASSERT_TRUE(results.wait_count(1));
  const auto r = results.items().front();
  EXPECT_EQ(r.status, core::ResultStatus::kUnreachable);
  EXPECT_EQ(r.reason, "rockfall blocks the drift");
  EXPECT_DOUBLE_EQ(r.adaptive_share, 0.4);
  EXPECT_DOUBLE_EQ(r.min_utility, 0.2);
  const auto sent = test::sample_result("r1");
  EXPECT_EQ(r.views_dropped, 4u);
  ASSERT_EQ(r.dropped.size(), sent.dropped.size());
  for (std::size_t i = 0; i < r.dropped.size(); ++i) {
    EXPECT_EQ(r.dropped[i].plan_index, sent.dropped[i].plan_index) << i;
    EXPECT_EQ(r.dropped[i].reason, sent.dropped[i].reason) << i;
    EXPECT_EQ(r.dropped[i].detail, sent.dropped[i].detail) << i;
  }

  ASSERT_TRUE(commands.wait_count(1));
  EXPECT_EQ(commands.items().front().kind, core::CommandKind::kReturnHome);
  EXPECT_EQ(commands.items().front().command_id, 9u);
  ASSERT_TRUE(acks.wait_count(1));
  EXPECT_EQ(acks.items().front().code, core::ErrorCode::kStaleEpoch);
  EXPECT_EQ(acks.items().front().message, "epoch 2 < 3");
}

TEST_P(BusContract, LateJoinerGetsTheNewestAssignmentInfoAndMap) {
  auto server = make("server");
  auto agent = make("agent");
  server->publish(test::sample_assignment("r1", 1));
  server->publish(test::sample_assignment("r1", 2));  // replaces epoch 1 (same robot)
  server->publish(test::sample_assignment("r2", 7));
  agent->publish(test::sample_info("r1"));
  server->publish(test::make_map("mine", 1, 3000));
  server->publish(test::make_map("mine", 2, 2500));

  auto late = make("late");
  Inbox<core::Assignment> assignments;
  Inbox<core::RobotInfo> infos;
  Inbox<core::MapBlob> maps;
  auto s1 = late->subscribe_assignment(assignments.handler());
  auto s2 = late->subscribe_robot_info(infos.handler());
  auto s3 = late->subscribe_map(maps.handler());
  ASSERT_TRUE(assignments.wait_count(2));
  ASSERT_TRUE(infos.wait_count(1));
  ASSERT_TRUE(maps.wait_count(1));
  std::map<std::string, std::uint64_t> epochs;
  for (const auto& a : assignments.items())
    epochs[a.robot_id] = std::max(epochs[a.robot_id], a.epoch);
  EXPECT_EQ(epochs["r1"], 2u);
  EXPECT_EQ(epochs["r2"], 7u);
  for (const auto& a : assignments.items()) {
    if (a.robot_id == "r1") {
      EXPECT_EQ(a.epoch, 2u) << "epoch 1 was replaced";
    }
  }
  const auto want = test::make_map("mine", 2, 2500);
  EXPECT_EQ(maps.items().front().version, 2u);
  EXPECT_EQ(maps.items().front().bytes, want.bytes);
  EXPECT_EQ(maps.items().front().checksum, want.checksum);
  EXPECT_EQ(infos.items().front().robot_id, "r1");
}

TEST_P(BusContract, MapSurvivesInjectedLossDuplicationAndReordering) {
  BusOptions faulty;
  faulty.map_chunk_bytes = 4096;
  faulty.map_retry_interval = std::chrono::milliseconds(150);
  faulty.map_faults.drop_probability = 0.3;
  faulty.map_faults.duplicate_probability = 0.3;
  faulty.map_faults.reverse_order = true;
  faulty.map_faults.seed = 11;
  auto agent = make("agent", faulty);
  BusOptions receiver_options;
  receiver_options.map_retry_interval = std::chrono::milliseconds(150);
  auto server = make("server", receiver_options);
  Inbox<core::MapBlob> maps;
  auto sub = server->subscribe_observed_map(maps.handler());
  const auto map = test::make_map(core::observed_map_id({"mine", "r1", "a-1"}), 4,
                                  200 * 1024 + 17);  // 51 chunks
  agent->publish(map);
  ASSERT_TRUE(maps.wait_count(1, std::chrono::seconds(20)));
  EXPECT_EQ(maps.items().front().bytes, map.bytes);
  EXPECT_EQ(maps.items().front().format, "bt");
  const auto rs = server->stats();
  EXPECT_GT(rs.map_requests_sent, 0u) << "lost chunks were asked for again";
  EXPECT_GT(rs.map_chunks_duplicate, 0u);
  EXPECT_EQ(rs.maps_delivered, 1u);
  EXPECT_GT(agent->stats().map_requests_served, 0u);
}

// Maps robots observed go to the server's observed-map subscription only, every other map
// to map subscriptions only: robots never receive each other's (over DDS not even a chunk).
TEST_P(BusContract, ObservedMapsReachOnlyObservedMapSubscriptions) {
  auto server = make("server");
  auto agent = make("agent");
  auto other = make("other-agent");
  Inbox<core::MapBlob> server_maps;
  Inbox<core::MapBlob> server_observed;
  Inbox<core::MapBlob> other_maps;
  auto s1 = server->subscribe_map(server_maps.handler());
  auto s2 = server->subscribe_observed_map(server_observed.handler());
  auto s3 = other->subscribe_map(other_maps.handler());
  const auto observed = test::make_map(core::observed_map_id({"mine", "r1", "a-1"}), 1, 9000);
  agent->publish(observed);
  server->publish(test::make_map("mine", 5, 3000));
  ASSERT_TRUE(server_observed.wait_count(1));
  ASSERT_TRUE(other_maps.wait_count(1));
  EXPECT_EQ(server_observed.items().front().map_id, observed.map_id);
  EXPECT_EQ(server_observed.items().front().bytes, observed.bytes);
  EXPECT_EQ(other_maps.items().front().map_id, "mine");
  // Published first, the observed map reached the other agent ahead of the server's map in
  // memory (one queue) and not at all over DDS (its chunks travel on a topic agents do not
  // read).
  EXPECT_EQ(other->stats().map_chunks_received, 1u) << "no chunk of the observed map";
  EXPECT_EQ(other_maps.items().size(), 1u);
  EXPECT_TRUE(server_maps.items().empty()) << "neither its own map nor the observed one";
}

TEST_P(BusContract, MapVersionsOnlyMoveForward) {
  auto server = make("server");
  auto agent = make("agent");
  Inbox<core::MapBlob> maps;
  auto sub = agent->subscribe_map(maps.handler());
  server->publish(test::make_map("mine", 3, 5000));
  ASSERT_TRUE(maps.wait_count(1));
  server->publish(test::make_map("mine", 2, 5000));  // older: never delivered
  server->publish(test::make_map("mine", 3, 5000));  // same again: never delivered twice
  server->publish(test::make_map("mine", 4, 100));
  ASSERT_TRUE(maps.wait([](const auto& v) { return v.back().version == 4; }));
  const auto got = maps.items();
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].version, 3u);
  EXPECT_EQ(got[1].bytes, test::make_map("mine", 4, 100).bytes);
}

TEST_P(BusContract, AHandlerThatThrowsIsCountedAndDeliveryGoesOn) {
  auto server = make("server");
  auto agent = make("agent");
  Inbox<core::Command> after;
  int calls = 0;
  auto bad = agent->subscribe_command([&](const core::Command& c) {
    ++calls;
    if (c.command_id == 1) throw std::runtime_error("handler bug");
    after.push(c);
  });
  wait_for_readers(*server, "adit/robot/command");
  auto c = test::sample_command("r1");
  c.command_id = 1;
  server->publish(c);
  c.command_id = 2;
  server->publish(c);
  ASSERT_TRUE(after.wait_count(1));
  EXPECT_EQ(after.items().front().command_id, 2u);
  EXPECT_EQ(agent->stats().handler_errors, 1u);
}

TEST_P(BusContract, RecordsThatDoNotFitTheWireAreRefusedNamingTheField) {
  auto bus = make("server");
  auto info = test::sample_info(std::string(65, 'x'));
  try {
    bus->publish(info);
    FAIL() << "65-byte robot id accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("RobotInfo.robot_id"), std::string::npos) << e.what();
  }
  auto a = test::sample_assignment("r1", 1);
  a.view_plan.resize(4097);
  EXPECT_THROW(bus->publish(a), std::invalid_argument);
  auto map = test::make_map("m", 1, 100);
  map.checksum ^= 1;
  EXPECT_THROW(bus->publish(map), std::invalid_argument);

  // Dropped views: at most 4096 (as many as view poses), details of at most 256 bytes, a
  // count that matches the list and plan indices inside the plan.
  const auto refused = [&](const core::TaskResult& r, const std::string& field) {
    try {
      bus->publish(r);
      ADD_FAILURE() << "accepted a result with a bad " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  auto many = test::sample_result("r1");
  many.views_planned = 5000;
  many.dropped.assign(4097, {1, core::DropReason::kUnreachable, "held"});
  many.views_dropped = 4097;
  refused(many, "TaskResult.dropped has 4097 entries; at most 4096");
  auto long_detail = test::sample_result("r1");
  long_detail.dropped[1].detail.assign(257, 'x');
  refused(long_detail, "TaskResult.dropped.detail");
  auto miscounted = test::sample_result("r1");
  miscounted.views_dropped = 3;
  refused(miscounted, "TaskResult.views_dropped");
  auto outside = test::sample_result("r1");
  outside.dropped[2].plan_index = 50;
  refused(outside, "TaskResult.dropped.plan_index 50");
  auto most = test::sample_result("r1");
  most.views_planned = 4096;
  most.dropped.assign(4096, {4095, core::DropReason::kNoProgress, std::string(256, 'y')});
  most.views_dropped = 4096;
  EXPECT_NO_THROW(bus->publish(most));
}

TEST_P(BusContract, NoHandlerCallAfterTheSubscriptionEnds) {
  auto server = make("server");
  auto agent = make("agent");
  Inbox<core::Command> first;
  std::atomic<int> calls{0};
  auto sub = agent->subscribe_command([&](const core::Command& c) {
    ++calls;
    first.push(c);
  });
  wait_for_readers(*server, "adit/robot/command");
  server->publish(test::sample_command("r1"));
  ASSERT_TRUE(first.wait_count(1));
  sub.reset();
  const int seen = calls.load();
  // A second subscription proves the later command was delivered to this bus at all.
  Inbox<core::Command> witness;
  auto sub2 = agent->subscribe_command(witness.handler());
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (witness.items().empty() && std::chrono::steady_clock::now() < deadline) {
    server->publish(test::sample_command("r1"));
    witness.wait_count(1, std::chrono::milliseconds(200));
  }
  ASSERT_FALSE(witness.items().empty());
  EXPECT_EQ(calls.load(), seen);
}

TEST_P(BusContract, LivelinessLostWhenTheStatePublisherGoesAway) {
  auto server = make("server");
  Inbox<LivelinessEvent> events;
  auto sub = server->subscribe_liveliness(events.handler());
  const auto has = [](bool alive) {
    return [alive](const std::vector<LivelinessEvent>& v) {
      for (const auto& e : v) {
        if (e.robot_id == "r9" && e.alive == alive) return true;
      }
      return false;
    };
  };
  {
    auto agent = make("agent");
    // Best effort: publish until the first state is seen (which is the "alive" evidence).
    ASSERT_TRUE(
        events.wait_repeating(has(true), [&] { agent->publish(test::sample_state("r9", 1.0)); }));
    EXPECT_FALSE(has(false)(events.items()));
  }
  ASSERT_TRUE(events.wait(has(false)));
}

INSTANTIATE_TEST_SUITE_P(Implementations, BusContract,
                         ::testing::Values(Implementation{"InMemoryBus", &in_memory_world},
                                           Implementation{"DdsBus", &dds_world}),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace adit::wire
