// Robustness of the agent (issue 7, item 7): bad assignments refused with reasons, stale
// epochs ignored, revoke and commands, link loss with buffered progress re-sent.

#include "mission_harness.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <limits>
#include <mutex>
#include <thread>

namespace {

using adit::agent::LinkLossPolicy;
using adit::core::CommandKind;
using adit::core::ErrorCode;
using adit::core::ResultStatus;
using adit::core::TaskPhase;
using adit::test::HarnessOptions;
using adit::test::MissionHarness;
using adit::test::scenario_data;

constexpr auto kWait = std::chrono::seconds(10);

void run_for(MissionHarness& h, double sim_s) {
  const double end = h.now() + sim_s;
  while (h.now() < end) h.step();
}

// Steps the agent with the clock held until `probe()` holds (bounded: 200 steps) and returns
// its last value. One step after wait_for_input is not enough: a record arrives on the bus's
// delivery thread, and one already queued (the assignment refresh of the last harness step)
// satisfies wait_for_input before it lands, so that step can run without it.
template <class Probe>
auto step_until(MissionHarness& h, const Probe& probe) -> decltype(probe()) {
  for (int i = 0; i < 200; ++i) {
    if (auto done = probe()) return done;
    (void)h.robot(0).agent->wait_for_input(std::chrono::milliseconds(20));
    h.robot(0).agent->step();
  }
  return probe();
}

// Sends a command on the assignment and steps the agent until its ack is back.
std::optional<adit::core::CommandAck> send(MissionHarness& h, const std::string& id,
                                           CommandKind kind) {
  const auto cid = h.dispatcher().command(id, kind);
  return step_until(
      h, [&] { return h.dispatcher().wait_for_ack(id, cid, std::chrono::milliseconds(5)); });
}

class Refusal : public ::testing::TestWithParam<int> {};

TEST_P(Refusal, BadAssignmentIsRefusedWithReason) {
  MissionHarness h(scenario_data("nominal"), {});
  h.dispatcher().publish_map(h.data().historical);
  adit::core::Assignment a = h.assignment(0);
  ErrorCode expected = ErrorCode::kInvalidArgument;
  std::string fragment;
  switch (GetParam()) {
    case 0:
      a.view_plan.clear();
      fragment = "view_plan is empty";
      break;
    case 1:
      a.view_plan[2].position.y() = std::numeric_limits<double>::quiet_NaN();
      fragment = "view_plan[2]";
      break;
    case 2:
      a.map_version = 99;
      expected = ErrorCode::kUnknownMap;
      fragment = "version 99";
      break;
    default: {  // maps robots observed go to the server only (Bus::subscribe_observed_map)
      adit::core::MapBlob observed = h.data().historical;
      observed.map_id = adit::core::observed_map_id({observed.map_id, "other-robot", "a-1"});
      h.dispatcher().publish_map(observed);
      a.map_id = observed.map_id;
      expected = ErrorCode::kUnknownMap;
      fragment = "observed/other-robot";
      break;
    }
  }
  h.dispatcher().assign(a);
  // An unknown map version is refused after the agent waited map_wait_s (link clock).
  for (int i = 0;
       i < 200 && !h.dispatcher().wait_for_result(a.assignment_id, std::chrono::milliseconds(1));
       ++i) {
    (void)h.robot(0).agent->wait_for_input(std::chrono::milliseconds(20));
    h.step();
  }
  ASSERT_TRUE(h.dispatcher().wait_for_result(a.assignment_id, kWait));
  const auto r = h.dispatcher().record(a.assignment_id);
  EXPECT_EQ(r.result->status, ResultStatus::kRefused);
  EXPECT_NE(r.result->reason.find(fragment), std::string::npos) << r.result->reason;
  ASSERT_FALSE(r.acks.empty());
  EXPECT_EQ(r.acks.front().code, expected);
  EXPECT_FALSE(h.robot(0).agent->executor().busy());
}

constexpr const char* kRefusalNames[] = {"EmptyPlan", "NanPose", "UnknownMap", "AnObservedMap"};

INSTANTIATE_TEST_SUITE_P(Agent, Refusal, ::testing::Values(0, 1, 2, 3),
                         [](const auto& info) { return std::string(kRefusalNames[info.param]); });

// A large map on a slow link: its chunks trickle in (one retry round after another) for far
// longer than map_wait_s of link-clock time, and the assignment waits for it instead of being
// refused, because chunks keep arriving.
TEST(Agent, AnAssignmentWaitsForAMapWhileItsChunksKeepArriving) {
  HarnessOptions options;
  options.map_wait_s = 0.25;
  options.bus.map_chunk_bytes = 1024;
  options.bus.map_retry_interval = std::chrono::milliseconds(20);
  options.bus.map_faults.drop_probability = 0.7;
  options.bus.map_faults.seed = 5;
  MissionHarness h(scenario_data("nominal"), options);
  const auto& a = h.assignment(0);
  h.dispatcher().assign(a);
  h.dispatcher().publish_map(h.data().historical);
  // One simulated step (0.1 s of link clock) after each batch of chunks the agent's bus got.
  const auto chunks = [&] { return h.robot(0).bus->stats().map_chunks_received; };
  double waited_s = 0.0;
  std::uint64_t seen = 0;
  const auto waiting = [&] {
    return !h.robot(0).agent->executor().assignment() &&
           !h.dispatcher().wait_for_result(a.assignment_id, std::chrono::milliseconds(0));
  };
  for (int i = 0; i < 300 && waiting(); ++i) {
    for (int k = 0; k < 200 && chunks() == seen; ++k) {
      (void)h.robot(0).agent->wait_for_input(std::chrono::milliseconds(5));
    }
    seen = chunks();
    h.step();
    waited_s += 0.1;
  }
  ASSERT_TRUE(h.robot(0).agent->executor().assignment()) << "never taken";
  EXPECT_TRUE(h.robot(0).agent->executor().busy()) << "refused";
  EXPECT_GT(waited_s, 2 * options.map_wait_s) << "the map came too fast to test the wait";
  EXPECT_GT(h.robot(0).bus->stats().map_requests_sent, 0U);
  std::printf("map of %zu bytes in %llu chunks received over %.1f s of link clock\n",
              h.data().historical.bytes.size(), static_cast<unsigned long long>(chunks()),
              waited_s);
}

TEST(Agent, RevokeStopsTheTaskAndAnOlderEpochIsIgnored) {
  MissionHarness h(scenario_data("nominal"), {});
  ASSERT_TRUE(h.start());
  run_for(h, 5.0);
  const std::string id = h.assignment(0).assignment_id;
  h.dispatcher().revoke(id);
  ASSERT_TRUE(step_until(
      h, [&] { return h.dispatcher().wait_for_result(id, std::chrono::milliseconds(5)); }));
  const auto r = h.dispatcher().record(id);
  EXPECT_EQ(r.result->status, ResultStatus::kAborted);
  EXPECT_NE(r.result->reason.find("revoked"), std::string::npos);
  EXPECT_FALSE(h.robot(0).agent->executor().busy());

  // The same task re-sent with the old epoch (a stale server) is ignored.
  adit::core::Assignment stale = h.assignment(0);
  stale.assignment_id = "stale";
  stale.epoch = 1;
  h.server_bus().publish(stale);
  // A command after it is the fence: one delivery thread per bus keeps the order, so once its
  // ack is back the stale assignment has been handled (and must have been ignored: the ack
  // still names the revoked assignment, and nothing is running).
  const auto ack = send(h, id, CommandKind::kPause);
  ASSERT_TRUE(ack);
  EXPECT_EQ(ack->code, ErrorCode::kInvalidArgument) << ack->message;
  EXPECT_FALSE(h.robot(0).agent->executor().busy());
  EXPECT_EQ(h.robot(0).agent->executor().assignment()->assignment_id, id);
}

// An assignment (or a revoke) whose epoch jumps implausibly far past the highest accepted is
// refused and raises nothing: the task keeps running, and the real re-issue one epoch up that
// follows is taken.
TEST(Agent, AnEpochFarAheadOfTheHighestAcceptedIsRefusedAndFencesNothing) {
  MissionHarness h(scenario_data("nominal"), {});
  ASSERT_TRUE(h.start());
  run_for(h, 2.0);
  const adit::core::Assignment a = h.assignment(0);
  ASSERT_GT(a.epoch, 0U);
  adit::core::Assignment far = a;
  far.assignment_id = "far";
  far.epoch = a.epoch + adit::core::kMaxEpochJump + 1;
  h.dispatcher().assign(far);
  ASSERT_TRUE(step_until(
      h, [&] { return h.dispatcher().wait_for_result("far", std::chrono::milliseconds(5)); }));
  const auto refused = h.dispatcher().record("far");
  EXPECT_EQ(refused.result->status, ResultStatus::kRefused);
  EXPECT_NE(refused.result->reason.find("jumps more than"), std::string::npos)
      << refused.result->reason;
  ASSERT_FALSE(refused.acks.empty());
  EXPECT_EQ(refused.acks.front().code, ErrorCode::kStaleEpoch);
  ASSERT_TRUE(h.robot(0).agent->executor().assignment());
  EXPECT_EQ(h.robot(0).agent->executor().assignment()->assignment_id, a.assignment_id);
  EXPECT_TRUE(h.robot(0).agent->executor().busy());

  adit::core::Assignment next = a;
  next.assignment_id = "next";
  next.epoch = a.epoch + 1;
  h.dispatcher().assign(next);
  ASSERT_TRUE(step_until(h, [&] {
    const auto current = h.robot(0).agent->executor().assignment();
    return current && current->assignment_id == "next";
  }));
  EXPECT_TRUE(h.robot(0).agent->executor().busy());
}

TEST(Agent, PauseResumeAbortAreAcknowledged) {
  MissionHarness h(scenario_data("nominal"), {});
  ASSERT_TRUE(h.start());
  run_for(h, 3.0);
  const std::string id = h.assignment(0).assignment_id;
  auto& robot = *h.robot(0).robot;
  const auto paused = send(h, id, CommandKind::kPause);
  ASSERT_TRUE(paused);
  EXPECT_EQ(paused->code, ErrorCode::kOk);
  run_for(h, 1.0);  // brakes to a stop
  const auto held = robot.odometry().position;
  run_for(h, 3.0);
  EXPECT_LT((robot.odometry().position - held).norm(), 0.01);
  EXPECT_EQ(h.robot(0).agent->executor().phase(), TaskPhase::kPaused);
  const auto resumed = send(h, id, CommandKind::kResume);
  ASSERT_TRUE(resumed);
  EXPECT_EQ(resumed->code, ErrorCode::kOk);
  run_for(h, 2.0);
  EXPECT_GT((robot.odometry().position - held).norm(), 0.3);
  const auto again = send(h, id, CommandKind::kResume);  // not paused
  ASSERT_TRUE(again);
  EXPECT_EQ(again->code, ErrorCode::kInvalidArgument);
  const auto aborted = send(h, id, CommandKind::kAbort);
  ASSERT_TRUE(aborted);
  EXPECT_EQ(aborted->code, ErrorCode::kOk);
  ASSERT_TRUE(h.dispatcher().wait_for_result(id, kWait));
  EXPECT_EQ(h.dispatcher().record(id).result->status, ResultStatus::kAborted);
}

class LinkLoss : public ::testing::TestWithParam<LinkLossPolicy> {};

TEST_P(LinkLoss, ProgressIsBufferedAndResentOnReconnect) {
  HarnessOptions options;
  options.on_link_loss = GetParam();
  MissionHarness h(scenario_data("nominal"), options);
  ASSERT_TRUE(h.start());
  run_for(h, 5.0);
  auto& agent = *h.robot(0).agent;
  h.set_refreshing(false);  // the server goes quiet
  run_for(h, 4.0);
  ASSERT_FALSE(agent.link_up());
  const auto lost_at = h.robot(0).robot->odometry().position;
  run_for(h, 6.0);
  EXPECT_GT(agent.buffered(), 50U);
  const double moved = (h.robot(0).robot->odometry().position - lost_at).norm();
  if (GetParam() == LinkLossPolicy::kHold) {
    EXPECT_LT(moved, 0.05);
    EXPECT_EQ(agent.executor().phase(), TaskPhase::kPaused);
  } else {
    EXPECT_GT(moved, 2.0);
  }
  h.set_refreshing(true);
  h.run(400.0);
  EXPECT_TRUE(agent.link_up());
  ASSERT_TRUE(h.wait_for_reports());
  const auto check = h.dispatcher().check(h.assignment(0).assignment_id);
  EXPECT_TRUE(check.complete()) << check.missing << " missing";
  EXPECT_GT(check.duplicates, 0U);  // re-sent samples that had arrived before the loss
  EXPECT_EQ(h.dispatcher().record(h.assignment(0).assignment_id).result->status,
            ResultStatus::kCompleted);
}

INSTANTIATE_TEST_SUITE_P(Agent, LinkLoss,
                         ::testing::Values(LinkLossPolicy::kFinish, LinkLossPolicy::kHold),
                         [](const auto& info) {
                           return std::string(adit::agent::to_string(info.param));
                         });

}  // namespace

// ---- the heartbeat while a period takes long on the host --------------------------------

// A robot whose clock stands still while `hold()` is on: wait_until blocks until `release()`,
// as a period that takes long on the host (a long planning tick, a loaded machine) looks to
// the agent's loop. Idle otherwise: no sensors, no motion.
class HeldRobot final : public adit::agent::RobotBackend {
 public:
  [[nodiscard]] const adit::core::PlatformLimits& limits() const override { return limits_; }
  [[nodiscard]] double now() const override {
    const std::lock_guard lock(mutex_);
    return now_;
  }
  void wait_until(double t_s) override {
    std::unique_lock lock(mutex_);
    held_since_ = std::chrono::steady_clock::now();
    waiting_ = true;
    cv_.notify_all();
    cv_.wait(lock, [&] { return !held_; });
    waiting_ = false;
    now_ = std::max(now_, t_s);
  }
  [[nodiscard]] adit::agent::Odometry odometry() const override {
    adit::agent::Odometry o;
    o.stamp_s = now();
    return o;
  }
  [[nodiscard]] std::shared_ptr<const adit::agent::PointCloud> latest_scan() const override {
    return nullptr;
  }
  [[nodiscard]] std::shared_ptr<const adit::agent::DepthImage> latest_depth() const override {
    return nullptr;
  }
  [[nodiscard]] double battery() const override { return 1.0; }
  void command_velocity(const adit::agent::VelocityCommand&) override {}
  void command_pose(const adit::core::ViewPose&) override {}
  void stop() override {}

  /// Blocks until the agent's loop waits in wait_until (held); returns when that began.
  std::chrono::steady_clock::time_point wait_until_held() {
    std::unique_lock lock(mutex_);
    cv_.wait(lock, [&] { return waiting_; });
    return held_since_;
  }
  void release() {
    {
      const std::lock_guard lock(mutex_);
      held_ = false;
    }
    cv_.notify_all();
  }

 private:
  adit::core::PlatformLimits limits_{adit::core::PlatformLimits::quadruped()};
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  double now_{0.0};
  bool held_{true};
  bool waiting_{false};
  std::chrono::steady_clock::time_point held_since_{};
};

// Host times at which the server's bus received a state of robot `id`.
class StateLog {
 public:
  StateLog(adit::wire::Bus& bus, std::string id)
      : id_(std::move(id)), sub_(bus.subscribe_robot_state([this](const auto& s) {
          if (s.robot_id != id_) return;
          {
            const std::lock_guard lock(mutex_);
            times_.push_back(std::chrono::steady_clock::now());
          }
          cv_.notify_all();
        })) {}
  /// Waits (at most 20 s) until `n` states arrived after `since`; true when they did.
  bool wait_for(std::size_t n, std::chrono::steady_clock::time_point since) {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, std::chrono::seconds(20), [&] { return after(since) >= n; });
  }
  std::size_t count_after(std::chrono::steady_clock::time_point since) {
    const std::lock_guard lock(mutex_);
    return after(since);
  }

 private:
  std::size_t after(std::chrono::steady_clock::time_point since) const {
    return static_cast<std::size_t>(
        std::count_if(times_.begin(), times_.end(), [&](auto t) { return t > since; }));
  }
  std::string id_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<std::chrono::steady_clock::time_point> times_;
  adit::wire::Subscription sub_;
};

// The loop stuck in one period: the last state keeps going out at state_hz of the host clock
// (the server does not judge a busy robot lost), until heartbeat_stall_s without the loop
// moving on; then the robot falls silent (the server takes its task back at its lease).
TEST(Agent, TheHeartbeatGoesOnWhileAPeriodTakesLongAndStopsWhenTheLoopIsStuck) {
  adit::wire::InMemoryNetwork network;
  adit::wire::InMemoryBus server_bus(network);
  adit::wire::InMemoryBus agent_bus(network);
  StateLog states(server_bus, "held");
  HeldRobot robot;
  adit::agent::AgentConfig config;
  config.robot_id = "held";
  config.state_hz = 20.0;
  config.heartbeat_stall_s = 1.0;
  adit::agent::Agent agent(agent_bus, robot, config);
  std::atomic<bool> stop{false};
  std::thread loop([&] { agent.run([&] { return stop.load(); }); });
  const auto held = robot.wait_until_held();  // after the first step: one state sent
  EXPECT_TRUE(states.wait_for(3, held)) << "no heartbeat while the period took long";
  // Silent once the loop has not moved on for heartbeat_stall_s (1 s); the beat's last
  // decision and the delivery of its state may lag that under load: a margin of 2 s. The
  // condition waited for is the host time itself.
  const auto silent_from = held + std::chrono::seconds(3);
  std::this_thread::sleep_until(silent_from + std::chrono::seconds(1));
  EXPECT_EQ(states.count_after(silent_from), 0U) << "a stuck loop kept the heartbeat going";
  const auto released = std::chrono::steady_clock::now();
  robot.release();
  EXPECT_TRUE(states.wait_for(1, released)) << "no state once the loop moved on";
  stop = true;
  loop.join();
}
