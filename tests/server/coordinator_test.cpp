// The Coordinator over an InMemoryBus with scripted fake agents (issue 12): allocation by
// traversable distance, next-task hand-out, re-allocation, leases and fencing, reconciliation,
// platforms, battery. Time is the test's: `step(t)` with t chosen here; waiting is only for
// the bus's delivery thread, on conditions.

#include "adit/mapping/map_import.hpp"
#include "adit/server/coordinator.hpp"
#include "adit/server/energy.hpp"
#include "adit/server/event_log.hpp"
#include "adit/server/site.hpp"
#include "adit/storage/sqlite_store.hpp"
#include "adit/wire/in_memory_bus.hpp"
#include "synthetic_maps.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace adit::server {
namespace {

using core::PlatformKind;
using core::Vec3;
using mapping::Box;

// Two parallel drifts 6 m apart (rock between) joined only at their far end (x 26..30): the
// south wall of drift 2 is 8 m from the start of drift 1 in a straight line and ~60 m away on
// foot.
mapping::test::Openings u_drifts() {
  return {Box{Vec3(0, 0, 0), Vec3(30, 4, 3)}, Box{Vec3(0, 10, 0), Vec3(30, 14, 3)},
          Box{Vec3(26, 4, 0), Vec3(30, 10, 3)}};
}

// A 1.5 x 1.5 m ROI on a wall y = const, facing +y (`north` false) or -y.
std::vector<Vec3> wall_roi(double x, double y, bool faces_north) {
  const double z0 = 0.6;
  const double z1 = 2.0;
  if (faces_north) {
    return {Vec3(x, y, z0), Vec3(x + 1.5, y, z0), Vec3(x + 1.5, y, z1), Vec3(x, y, z1)};
  }
  return {Vec3(x + 1.5, y, z0), Vec3(x, y, z0), Vec3(x, y, z1), Vec3(x + 1.5, y, z1)};
}

wire::BusOptions named(const std::string& name) {
  wire::BusOptions o;
  o.name = name;
  return o;
}

SiteOptions site_options() {
  SiteOptions o;
  o.import_resolution_m = 0.25;
  return o;
}

// One robot's agent, scripted by the test: announces itself, sends states, and records what
// the server sends it.
class FakeAgent {
 public:
  FakeAgent(wire::InMemoryNetwork& net, std::string id, core::PlatformLimits limits, Vec3 at)
      : bus_(net, named(id)), id_(std::move(id)), limits_(limits) {
    pose_.position = at;
    subs_.push_back(bus_.subscribe_assignment([this](const core::Assignment& a) {
      if (a.robot_id != id_) return;
      const std::lock_guard lock(mutex_);
      // Fenced by robot as adit-agent does: below the highest epoch accepted is ignored.
      if (a.epoch < highest_epoch_) return;
      highest_epoch_ = a.epoch;
      assignments_.push_back(a);
    }));
    subs_.push_back(bus_.subscribe_command([this](const core::Command& c) {
      if (c.robot_id != id_) return;
      const std::lock_guard lock(mutex_);
      commands_.push_back(c);
    }));
    bus_.publish(core::RobotInfo{id_, limits_, "fake", "test"});
  }

  void state(double battery = 1.0) {
    core::RobotState s;
    s.robot_id = id_;
    s.pose = pose_;
    s.battery = battery;
    s.stamp_s = ++stamp_;
    const auto current = insisted_ ? insisted_ : current_assignment();
    if (current) {
      s.assignment_id = current->assignment_id;
      s.epoch = current->epoch;
      s.phase = core::TaskPhase::kInspecting;
    }
    bus_.publish(s);
  }
  void progress(const core::Assignment& a, std::uint64_t seq, bool last = false) {
    core::ProgressSample p;
    p.robot_id = id_;
    p.assignment_id = a.assignment_id;
    p.epoch = a.epoch;
    p.seq = seq;
    p.stamp_s = double(seq);
    p.phase = last ? core::TaskPhase::kDone : core::TaskPhase::kInspecting;
    p.pose = pose_;
    p.views_planned = static_cast<std::uint32_t>(a.view_plan.size());
    bus_.publish(p);
  }
  void result(const core::Assignment& a, core::ResultStatus status, std::string reason = {}) {
    core::TaskResult r;
    r.robot_id = id_;
    r.assignment_id = a.assignment_id;
    r.epoch = a.epoch;
    r.task_id = a.task_id;
    r.status = status;
    r.reason = std::move(reason);
    r.views_planned = static_cast<std::uint32_t>(a.view_plan.size());
    r.views_visited = status == core::ResultStatus::kCompleted ? r.views_planned : 0;
    if (!a.view_plan.empty()) pose_.position = a.view_plan.back().position;
    bus_.publish(r);
    const std::lock_guard lock(mutex_);
    done_.insert(a.assignment_id);
  }
  /// Completes `a`: one progress sample, the final one, the result.
  void complete(const core::Assignment& a) {
    progress(a, 0);
    progress(a, 1, true);
    result(a, core::ResultStatus::kCompleted);
  }

  /// The newest assignment not revoked and not finished here, if any.
  std::optional<core::Assignment> current_assignment() const {
    const std::lock_guard lock(mutex_);
    std::optional<core::Assignment> out;
    for (const core::Assignment& a : assignments_) {
      if (done_.count(a.assignment_id)) continue;
      if (a.revoked) {
        if (out && out->assignment_id == a.assignment_id) out.reset();
        continue;
      }
      out = a;
    }
    return out;
  }
  std::vector<core::Assignment> assignments() const {
    const std::lock_guard lock(mutex_);
    return assignments_;
  }
  std::vector<core::Command> commands() const {
    const std::lock_guard lock(mutex_);
    return commands_;
  }
  /// Distinct assignment ids received (refreshes and revokes not counted twice).
  std::set<std::string> assignment_ids() const {
    std::set<std::string> ids;
    for (const auto& a : assignments()) ids.insert(a.assignment_id);
    return ids;
  }
  bool revoked(const std::string& assignment_id) const {
    for (const auto& a : assignments()) {
      if (a.assignment_id == assignment_id && a.revoked) return true;
    }
    return false;
  }
  /// From now on its states say it works on `a`, whatever the server sends (an agent that
  /// missed the revoke).
  void insist_on(std::optional<core::Assignment> a) { insisted_ = std::move(a); }
  const std::string& id() const { return id_; }
  void move_to(const Vec3& p) { pose_.position = p; }
  wire::InMemoryBus& bus() { return bus_; }

 private:
  wire::InMemoryBus bus_;
  std::string id_;
  core::PlatformLimits limits_;
  core::ViewPose pose_;
  double stamp_{0.0};
  std::optional<core::Assignment> insisted_;
  std::uint64_t highest_epoch_{0};
  mutable std::mutex mutex_;
  std::vector<core::Assignment> assignments_;
  std::vector<core::Command> commands_;
  std::set<std::string> done_;
  std::vector<wire::Subscription> subs_;
};

// A site on the U-shaped drifts, its database, a coordinator and a clock.
class CoordinatorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    store_ = std::make_unique<storage::SqliteStore>(dir_.path() / "site.db");
    const auto cloud = mapping::test::surface_cloud(u_drifts(), 0.1);
    const auto pcd = mapping::write_pcd(cloud, mapping::PcdEncoding::kBinary);
    const auto file = dir_.path() / "u.pcd";
    std::ofstream(file, std::ios::binary)
        .write(reinterpret_cast<const char*>(pcd.data()), std::streamsize(pcd.size()));
    site_ = std::make_unique<Site>(*store_, site_options());
    const auto imported = site_->import_map(file, "u", "test");
    ASSERT_TRUE(imported.ok()) << imported.reason;
    log_ = std::make_unique<EventLog>(*store_);
    server_bus_ = std::make_unique<wire::InMemoryBus>(net_, named("server"));
  }

  void start_coordinator(CoordinatorOptions options = {}) {
    coordinator_ =
        std::make_unique<Coordinator>(*store_, *server_bus_, *site_, *log_, std::move(options));
  }

  std::int64_t add_task(const std::string& name, std::vector<Vec3> roi,
                        std::optional<PlatformKind> platform = std::nullopt) {
    TaskDefinition t;
    t.map_id = "u";
    t.name = name;
    t.roi = std::move(roi);
    t.camera = core::CameraModel(60, 45, 1.2, 0.2, 0.2);
    t.platform = platform;
    const auto added = site_->add_task(t, "test");
    EXPECT_TRUE(added.ok()) << added.reason;
    return added.value;
  }

  FakeAgent& agent(const std::string& id, core::PlatformLimits limits, Vec3 at) {
    battery_[id] = 1.0;
    agents_.push_back(std::make_unique<FakeAgent>(net_, id, limits, at));
    return *agents_.back();
  }

  /// Every agent sends a state, then the coordinator steps at t_ (advanced by dt) until
  /// `done` holds (bounded by host time: the bus delivers on its own thread).
  bool run_until(const std::function<bool()>& done, double dt = 0.5,
                 const std::vector<FakeAgent*>& silent = {}) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (std::chrono::steady_clock::now() < deadline) {
      for (auto& a : agents_) {
        if (std::find(silent.begin(), silent.end(), a.get()) == silent.end())
          a->state(battery_[a->id()]);
      }
      t_ += dt;
      coordinator_->step(t_);
      if (done()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));  // lets the bus deliver
    }
    return false;
  }

  storage::AssignmentRecord stored(const std::string& assignment_id) const {
    const auto a = store_->assignment(assignment_id);
    EXPECT_TRUE(a) << assignment_id;
    return a.value_or(storage::AssignmentRecord{});
  }

  test::TempDir dir_;
  wire::InMemoryNetwork net_;
  std::unique_ptr<storage::SqliteStore> store_;
  std::unique_ptr<Site> site_;
  std::unique_ptr<EventLog> log_;
  std::unique_ptr<wire::InMemoryBus> server_bus_;
  std::unique_ptr<Coordinator> coordinator_;
  std::vector<std::unique_ptr<FakeAgent>> agents_;
  std::map<std::string, double> battery_;  // each agent's, 1 unless a test sets it
  double t_{1000.0};
};

core::PlatformLimits quadruped() { return core::PlatformLimits::quadruped(); }
core::PlatformLimits drone() { return core::PlatformLimits::aerial(); }

TEST_F(CoordinatorTest, TheClosestTaskByTraversableDistanceGoesFirstNotTheClosestInAStraightLine) {
  // A: on drift 2's south wall, 8 m across the rock from the robot, ~60 m on foot.
  // B: on drift 1's north wall 18 m ahead.
  const std::int64_t a = add_task("across-the-rock", wall_roi(2.0, 10.0, true));
  const std::int64_t b = add_task("down-the-drift", wall_roi(18.0, 4.0, false));
  start_coordinator();
  FakeAgent& spot = agent("spot", quadruped(), Vec3(2.0, 2.0, 0.9));
  const auto m = coordinator_->start_mission({"two", "u", {}, "test"});
  ASSERT_TRUE(m.ok()) << m.reason;
  ASSERT_TRUE(run_until([&] { return spot.current_assignment().has_value(); }));
  const core::Assignment first = *spot.current_assignment();
  EXPECT_EQ(first.task_id, b);
  const double straight_a = (Vec3(2.75, 10.0, 1.3) - Vec3(2.0, 2.0, 0.9)).norm();
  EXPECT_LT(stored(first.assignment_id).assignment.traversable_distance, 25.0);
  spot.complete(first);
  ASSERT_TRUE(run_until([&] {
    const auto c = spot.current_assignment();
    return c && c->task_id == a;
  }));
  // The distance stored for A is the way round, far more than the straight line.
  const core::Assignment second = *spot.current_assignment();
  EXPECT_GT(stored(second.assignment_id).assignment.traversable_distance, 3 * straight_a);
  spot.complete(second);
  ASSERT_TRUE(run_until([&] { return coordinator_->missions().empty(); }));
  EXPECT_EQ(store_->mission(m.value)->status, storage::MissionStatus::kCompleted);
}

TEST_F(CoordinatorTest, ATaskNeverGoesToAPlatformThatCannotDoItNorToTwoRobots) {
  const std::int64_t ground_only =
      add_task("ground", wall_roi(10.0, 4.0, false), PlatformKind::kGround);
  const std::int64_t aerial_only =
      add_task("aerial", wall_roi(20.0, 4.0, false), PlatformKind::kAerial);
  const std::int64_t any = add_task("any", wall_roi(22.0, 0.0, true));
  start_coordinator();
  FakeAgent& spot = agent("spot", quadruped(), Vec3(2.0, 2.0, 0.9));
  FakeAgent& fly = agent("fly", drone(), Vec3(3.0, 2.0, 1.5));
  ASSERT_TRUE(coordinator_->start_mission({"mixed", "u", {}, "test"}).ok());
  std::map<std::int64_t, std::set<std::string>> holders;
  ASSERT_TRUE(run_until([&] {
    for (FakeAgent* a : {&spot, &fly}) {
      if (const auto c = a->current_assignment()) {
        holders[c->task_id].insert(a->id());
        a->complete(*c);  // completions of both robots arrive together
      }
    }
    return coordinator_->missions().empty();
  }));
  EXPECT_EQ(holders[ground_only], std::set<std::string>{"spot"});
  EXPECT_EQ(holders[aerial_only], std::set<std::string>{"fly"});
  EXPECT_EQ(holders[any].size(), 1u);
  // Each task was dispatched once: one assignment per task in the database.
  std::map<std::int64_t, int> per_task;
  const auto list = store_->mission_assignments(1, {});
  for (const auto& r : list.items) ++per_task[r.assignment.task_id];
  for (const auto& [task, n] : per_task) EXPECT_EQ(n, 1) << "task " << task;
}

TEST_F(CoordinatorTest, AnUnreachableTaskIsOfferedToTheNextRobotNotToTheOneThatFailed) {
  const std::int64_t t = add_task("wall", wall_roi(20.0, 4.0, false), PlatformKind::kGround);
  start_coordinator();
  FakeAgent& one = agent("one", quadruped(), Vec3(2.0, 2.0, 0.9));
  ASSERT_TRUE(coordinator_->start_mission({"m", "u", {t}, "test"}).ok());
  ASSERT_TRUE(run_until([&] { return one.current_assignment().has_value(); }));
  const core::Assignment failed = *one.current_assignment();
  FakeAgent& two = agent("two", quadruped(), Vec3(24.0, 2.0, 0.9));
  one.result(failed, core::ResultStatus::kUnreachable, "rockfall at x 12");
  ASSERT_TRUE(run_until([&] { return two.current_assignment().has_value(); }));
  EXPECT_EQ(two.current_assignment()->task_id, t);
  EXPECT_EQ(one.assignment_ids().size(), 1u);  // never offered to `one` again
  EXPECT_EQ(stored(failed.assignment_id).status, storage::AssignmentStatus::kUnreachable);
}

TEST_F(CoordinatorTest, ASilentRobotLosesItsTaskAfterTheLeaseAndItsStaleReportsAreRefused) {
  const std::int64_t t = add_task("wall", wall_roi(20.0, 4.0, false), PlatformKind::kGround);
  CoordinatorOptions options;
  options.lease_s = 3.0;
  start_coordinator(options);
  FakeAgent& one = agent("one", quadruped(), Vec3(2.0, 2.0, 0.9));
  FakeAgent& two = agent("two", quadruped(), Vec3(24.0, 2.0, 0.9));
  ASSERT_TRUE(coordinator_->start_mission({"m", "u", {t}, "test"}).ok());
  ASSERT_TRUE(run_until([&] {
    return one.current_assignment().has_value() || two.current_assignment().has_value();
  }));
  FakeAgent& holder = one.current_assignment() ? one : two;
  FakeAgent& other = &holder == &one ? two : one;
  const core::Assignment held = *holder.current_assignment();
  holder.progress(held, 0);
  // The holder falls silent; the other robot gets the task after the lease.
  ASSERT_TRUE(run_until([&] { return other.current_assignment().has_value(); }, 0.5, {&holder}));
  const auto revoked = stored(held.assignment_id);
  EXPECT_EQ(revoked.status, storage::AssignmentStatus::kRevoked);
  EXPECT_EQ(revoked.assignment.epoch, held.epoch + 1);
  EXPECT_TRUE(holder.revoked(held.assignment_id));
  EXPECT_EQ(other.current_assignment()->task_id, t);
  // It comes back and reports under the old epoch: refused, recorded, nothing stored.
  holder.progress(held, 1);
  holder.result(held, core::ResultStatus::kCompleted);
  ASSERT_TRUE(run_until([&] {
    const auto events = store_->events(0, 1e12, {0, 10000});
    return std::any_of(events.items.begin(), events.items.end(), [&](const storage::Event& e) {
      return e.action == "report.refused" && e.subject == "assignment:" + held.assignment_id;
    });
  }));
  EXPECT_EQ(stored(held.assignment_id).status, storage::AssignmentStatus::kRevoked);
  EXPECT_EQ(store_->assignment_progress(held.assignment_id, {}).items.size(), 1u);
}

TEST_F(CoordinatorTest, ARobotThatReturnsStillOnARevokedAssignmentIsToldAgain) {
  const std::int64_t t = add_task("wall", wall_roi(20.0, 4.0, false), PlatformKind::kGround);
  start_coordinator();
  FakeAgent& one = agent("one", quadruped(), Vec3(2.0, 2.0, 0.9));
  ASSERT_TRUE(coordinator_->start_mission({"m", "u", {t}, "test"}).ok());
  ASSERT_TRUE(run_until([&] { return one.current_assignment().has_value(); }));
  const core::Assignment held = *one.current_assignment();
  one.insist_on(held);
  ASSERT_TRUE(run_until([&] { return one.revoked(held.assignment_id); }, 0.5, {&one}));
  const std::size_t revokes_before = [&] {
    std::size_t n = 0;
    for (const auto& a : one.assignments()) n += a.revoked ? 1 : 0;
    return n;
  }();
  // Back, still saying it works on `held` under its old epoch (as an agent that missed the
  // revoke would): the revoke is sent again, and the task comes back to it as a new assignment.
  ASSERT_TRUE(run_until([&] {
    std::size_t n = 0;
    for (const auto& a : one.assignments()) n += a.revoked ? 1 : 0;
    return n > revokes_before;
  }));
  // The task is offered to it again under a new assignment whose epoch is above the revoke's
  // (an agent ignores anything below the highest epoch it accepted), and completes.
  one.insist_on({});
  ASSERT_TRUE(run_until([&] {
    const auto c = one.current_assignment();
    return c && c->assignment_id != held.assignment_id;
  }));
  const core::Assignment again = *one.current_assignment();
  EXPECT_EQ(again.task_id, t);
  EXPECT_GT(again.epoch, held.epoch + 1);
  one.complete(again);
  ASSERT_TRUE(run_until([&] { return coordinator_->missions().empty(); }));
  EXPECT_EQ(store_->mission(1)->status, storage::MissionStatus::kCompleted);
}

TEST_F(CoordinatorTest, ADroneWithTooLittleBatteryForAFarTaskIsNotGivenIt) {
  const std::int64_t near = add_task("near", wall_roi(5.0, 4.0, false), PlatformKind::kAerial);
  const std::int64_t far = add_task("far", wall_roi(5.0, 10.0, true), PlatformKind::kAerial);
  start_coordinator();
  FakeAgent& fly = agent("fly", drone(), Vec3(2.0, 2.0, 1.5));
  // Enough for the near wall and back, not for the ~60 m round to drift 2 and back.
  const EnergyModel e = EnergyModel::aerial();
  const double speed = drone().max_speed;
  const double near_cost = e.reserve + 30.0 * (e.per_metre + e.per_second_moving / speed);
  battery_["fly"] = near_cost;
  ASSERT_TRUE(coordinator_->start_mission({"m", "u", {near, far}, "test"}).ok());
  ASSERT_TRUE(run_until([&] { return fly.current_assignment().has_value(); }));
  EXPECT_EQ(fly.current_assignment()->task_id, near);
  fly.complete(*fly.current_assignment());
  ASSERT_TRUE(run_until([&] { return coordinator_->missions().empty(); }));
  for (const auto& a : fly.assignments()) EXPECT_NE(a.task_id, far);
  EXPECT_EQ(store_->mission(1)->status, storage::MissionStatus::kFailed);
}

TEST_F(CoordinatorTest, ARobotWhoseBatteryCrossesTheReserveGoesHomeAndItsTaskIsReoffered) {
  const std::int64_t t = add_task("wall", wall_roi(20.0, 4.0, false), PlatformKind::kGround);
  start_coordinator();
  FakeAgent& one = agent("one", quadruped(), Vec3(2.0, 2.0, 0.9));
  ASSERT_TRUE(coordinator_->start_mission({"m", "u", {t}, "test"}).ok());
  ASSERT_TRUE(run_until([&] { return one.current_assignment().has_value(); }));
  const core::Assignment held = *one.current_assignment();
  FakeAgent& two = agent("two", quadruped(), Vec3(24.0, 2.0, 0.9));
  battery_["one"] = EnergyModel::quadruped().reserve * 0.5;
  ASSERT_TRUE(run_until([&] { return two.current_assignment().has_value(); }));
  EXPECT_EQ(two.current_assignment()->task_id, t);
  EXPECT_TRUE(one.revoked(held.assignment_id));
  const auto commands = one.commands();
  ASSERT_FALSE(commands.empty());
  EXPECT_EQ(commands.back().kind, core::CommandKind::kReturnHome);
  EXPECT_GT(commands.back().epoch, held.epoch);  // not refused as stale by the agent
}

TEST_F(CoordinatorTest, ACancelledMissionRevokesItsAssignmentsAndIsStoredAborted) {
  const std::int64_t a = add_task("near", wall_roi(6.0, 4.0, false), PlatformKind::kGround);
  const std::int64_t b = add_task("far", wall_roi(20.0, 4.0, false), PlatformKind::kGround);
  start_coordinator();
  FakeAgent& one = agent("one", quadruped(), Vec3(2.0, 2.0, 0.9));
  const auto started = coordinator_->start_mission({"m", "u", {a, b}, "test"});
  ASSERT_TRUE(started.ok());
  ASSERT_TRUE(run_until([&] { return one.current_assignment().has_value(); }));
  const core::Assignment held = *one.current_assignment();

  ASSERT_TRUE(coordinator_->cancel_mission(started.value, "alice").ok());
  ASSERT_TRUE(run_until([&] { return one.revoked(held.assignment_id); }));
  EXPECT_EQ(store_->mission(started.value)->status, storage::MissionStatus::kAborted);
  EXPECT_EQ(stored(held.assignment_id).status, storage::AssignmentStatus::kRevoked);
  EXPECT_TRUE(coordinator_->missions().empty());
  // Nothing more is handed out for it, and a second cancel finds nothing running.
  ASSERT_TRUE(run_until([] { return true; }));
  EXPECT_EQ(one.assignment_ids().size(), 1u);
  EXPECT_EQ(coordinator_->cancel_mission(started.value, "alice").outcome,
            storage::Outcome::kNotFound);
  EXPECT_EQ(coordinator_->cancel_mission(999, "alice").outcome, storage::Outcome::kNotFound);
}

TEST_F(CoordinatorTest, OperatorCommandsReachTheRobotAndHomeHoldsItUntilResumed) {
  const std::int64_t t = add_task("wall", wall_roi(20.0, 4.0, false), PlatformKind::kGround);
  start_coordinator();
  EXPECT_EQ(coordinator_->command_robot("ghost", core::CommandKind::kPause, "alice").outcome,
            storage::Outcome::kNotFound);
  FakeAgent& one = agent("one", quadruped(), Vec3(2.0, 2.0, 0.9));
  ASSERT_TRUE(coordinator_->start_mission({"m", "u", {t}, "test"}).ok());
  ASSERT_TRUE(run_until([&] { return one.current_assignment().has_value(); }));
  const core::Assignment first = *one.current_assignment();

  const auto paused = coordinator_->command_robot("one", core::CommandKind::kPause, "alice");
  ASSERT_TRUE(paused.ok()) << paused.reason;
  ASSERT_TRUE(run_until([&] { return !one.commands().empty(); }));
  EXPECT_EQ(one.commands().back().kind, core::CommandKind::kPause);
  EXPECT_EQ(one.commands().back().command_id, paused.value);
  EXPECT_FALSE(one.revoked(first.assignment_id));  // paused, still its task

  ASSERT_TRUE(coordinator_->command_robot("one", core::CommandKind::kReturnHome, "alice").ok());
  ASSERT_TRUE(run_until([&] { return one.revoked(first.assignment_id); }));
  ASSERT_TRUE(run_until([] { return true; }));
  EXPECT_EQ(one.assignment_ids().size(), 1u);  // held: not offered the task again
  const auto fleet = coordinator_->fleet_snapshot();
  ASSERT_EQ(fleet.size(), 1u);
  EXPECT_EQ(fleet[0].availability, RobotAvailability::kHeld);

  ASSERT_TRUE(coordinator_->command_robot("one", core::CommandKind::kResume, "alice").ok());
  ASSERT_TRUE(run_until([&] { return one.assignment_ids().size() == 2; }));
  EXPECT_EQ(one.current_assignment()->task_id, t);
  EXPECT_GT(one.current_assignment()->epoch, first.epoch);

  // Abort gives the task to another robot, never back to this one in the mission.
  FakeAgent& two = agent("two", quadruped(), Vec3(24.0, 2.0, 0.9));
  ASSERT_TRUE(coordinator_->command_robot("one", core::CommandKind::kAbort, "alice").ok());
  ASSERT_TRUE(run_until([&] { return two.current_assignment().has_value(); }));
  EXPECT_EQ(two.current_assignment()->task_id, t);
  EXPECT_EQ(one.assignment_ids().size(), 2u);

  // A robot that is gone is told nothing.
  const auto lost = [&] {
    for (const FleetRobot& r : coordinator_->fleet_snapshot()) {
      if (r.robot_id == "one") return !r.present;
    }
    return false;
  };
  ASSERT_TRUE(run_until(lost, 1.0, {&one}));
  EXPECT_EQ(coordinator_->command_robot("one", core::CommandKind::kPause, "alice").outcome,
            storage::Outcome::kConflict);
}

TEST_F(CoordinatorTest, ALargeMissionDispatchesEachRobotsNearestTaskBeforeItsPlan) {
  const std::int64_t near_one =
      add_task("near-one", wall_roi(4.0, 4.0, false), PlatformKind::kGround);
  const std::int64_t near_two =
      add_task("near-two", wall_roi(20.0, 0.0, true), PlatformKind::kGround);
  const std::int64_t middle = add_task("middle", wall_roi(12.0, 4.0, false), PlatformKind::kGround);
  CoordinatorOptions options;
  options.quick_start_pairs = 0;  // every mission counts as large
  start_coordinator(options);
  FakeAgent& one = agent("one", quadruped(), Vec3(2.0, 2.0, 0.9));
  FakeAgent& two = agent("two", quadruped(), Vec3(22.0, 2.0, 0.9));
  ASSERT_TRUE(coordinator_->start_mission({"m", "u", {near_one, near_two, middle}, "test"}).ok());
  ASSERT_TRUE(run_until([&] {
    return one.current_assignment().has_value() && two.current_assignment().has_value();
  }));
  EXPECT_EQ(one.current_assignment()->task_id, near_one);
  EXPECT_EQ(two.current_assignment()->task_id, near_two);
  std::set<std::int64_t> done;
  ASSERT_TRUE(run_until([&] {
    for (FakeAgent* a : {&one, &two}) {
      if (const auto c = a->current_assignment()) {
        EXPECT_TRUE(done.insert(c->task_id).second) << "task " << c->task_id << " twice";
        a->complete(*c);
      }
    }
    return coordinator_->missions().empty();
  }));
  EXPECT_EQ(done, (std::set<std::int64_t>{near_one, near_two, middle}));
}

TEST_F(CoordinatorTest, ADueScheduleStartsItsMissionOnceAndMovesItsDueTime) {
  const std::int64_t t = add_task("wall", wall_roi(20.0, 4.0, false), PlatformKind::kGround);
  storage::NewSchedule n;
  n.name = "every 8 h";
  n.spec = "every 8 h";
  n.map_id = "u";
  n.task_ids = {t};
  n.created_by = "test";
  n.next_due_s = t_ + 10.0;
  const auto added = store_->add_schedule(n, "test");
  ASSERT_TRUE(added.ok()) << added.reason;
  start_coordinator();
  FakeAgent& one = agent("one", quadruped(), Vec3(2.0, 2.0, 0.9));
  // Not before it is due.
  ASSERT_TRUE(run_until([&] { return t_ > n.next_due_s - 1.0; }));
  EXPECT_FALSE(store_->mission(1).has_value());
  ASSERT_TRUE(run_until([&] { return one.current_assignment().has_value(); }));
  const auto mission = store_->mission(1);
  ASSERT_TRUE(mission);
  EXPECT_EQ(mission->mission.requested_by, "schedule:" + std::to_string(added.value));
  const auto s = store_->schedule(added.value);
  EXPECT_EQ(s->last_mission, std::optional<std::int64_t>(1));
  EXPECT_DOUBLE_EQ(s->schedule.next_due_s, n.next_due_s + 8 * 3600.0);
  one.complete(*one.current_assignment());
  ASSERT_TRUE(run_until([&] { return coordinator_->missions().empty(); }));
  ASSERT_TRUE(run_until([&] { return t_ > n.next_due_s + 60.0; }, 5.0));
  EXPECT_FALSE(store_->mission(2).has_value());  // once per due time
}

TEST_F(CoordinatorTest, AnUnknownRobotGetsNoTaskAndItsReportsAreRefusedWithNothingStored) {
  const std::int64_t t = add_task("wall", wall_roi(20.0, 4.0, false), PlatformKind::kGround);
  start_coordinator();
  ASSERT_TRUE(coordinator_->start_mission({"m", "u", {t}, "test"}).ok());
  // States but no announcement: its platform is unknown, so it is offered nothing.
  wire::InMemoryBus ghost_bus(net_, named("ghost"));
  std::vector<wire::Subscription> subs;
  std::atomic<int> assigned{0};
  subs.push_back(ghost_bus.subscribe_assignment([&](const core::Assignment& a) {
    if (a.robot_id == "ghost") ++assigned;
  }));
  core::ProgressSample p;
  p.robot_id = "ghost";
  p.assignment_id = "m1-t1-ghost-1";
  p.epoch = 1;
  const std::size_t progress_before = store_->events(0, 1e12, {0, 10000}).items.size();
  ASSERT_TRUE(run_until([&] {
    core::RobotState s;
    s.robot_id = "ghost";
    s.stamp_s = t_;
    ghost_bus.publish(s);
    ghost_bus.publish(p);
    const auto events = store_->events(0, 1e12, {0, 10000});
    return std::any_of(events.items.begin(), events.items.end(), [](const storage::Event& e) {
      return e.action == "report.refused" && e.subject == "assignment:m1-t1-ghost-1";
    });
  }));
  EXPECT_GT(store_->events(0, 1e12, {0, 10000}).items.size(), progress_before);
  EXPECT_EQ(assigned.load(), 0);
  EXPECT_FALSE(store_->robot("ghost").has_value());
  EXPECT_FALSE(store_->assignment("m1-t1-ghost-1").has_value());
  const auto fleet = coordinator_->fleet_snapshot();
  ASSERT_EQ(fleet.size(), 1u);
  EXPECT_EQ(fleet.front().availability, RobotAvailability::kUnknown);
}

TEST_F(CoordinatorTest, BadMissionRequestsAreRefusedAndStoreNothing) {
  add_task("wall", wall_roi(20.0, 4.0, false));
  start_coordinator();
  const auto unknown_map = coordinator_->start_mission({"m", "nowhere", {}, "test"});
  EXPECT_EQ(unknown_map.outcome, storage::Outcome::kNotFound);
  EXPECT_NE(unknown_map.reason.find("nowhere"), std::string::npos);
  const auto unknown_task = coordinator_->start_mission({"m", "u", {99}, "test"});
  EXPECT_EQ(unknown_task.outcome, storage::Outcome::kNotFound);
  EXPECT_NE(unknown_task.reason.find("99"), std::string::npos);
  EXPECT_TRUE(store_->missions({0, 1e12, std::nullopt}, {}).items.empty());
}

TEST_F(CoordinatorTest, ARestartedCoordinatorRepublishesOpenAssignmentsWithTheirEpochs) {
  const std::int64_t t = add_task("wall", wall_roi(20.0, 4.0, false), PlatformKind::kGround);
  start_coordinator();
  FakeAgent& one = agent("one", quadruped(), Vec3(2.0, 2.0, 0.9));
  ASSERT_TRUE(coordinator_->start_mission({"m", "u", {t}, "test"}).ok());
  ASSERT_TRUE(run_until([&] { return one.current_assignment().has_value(); }));
  const core::Assignment held = *one.current_assignment();
  one.progress(held, 0);
  ASSERT_TRUE(run_until(
      [&] { return store_->assignment_progress(held.assignment_id, {}).items.size() == 1; }));
  // The server goes away with everything in memory; a new one opens the same database.
  coordinator_.reset();
  site_ = std::make_unique<Site>(*store_, site_options());
  const std::size_t before = one.assignments().size();
  start_coordinator();
  ASSERT_TRUE(run_until([&] { return one.assignments().size() > before; }));
  const core::Assignment again = one.assignments().back();
  EXPECT_EQ(again.assignment_id, held.assignment_id);
  EXPECT_EQ(again.epoch, held.epoch);
  EXPECT_FALSE(again.revoked);
  one.complete(held);
  ASSERT_TRUE(run_until([&] { return coordinator_->missions().empty(); }));
  EXPECT_EQ(store_->mission(1)->status, storage::MissionStatus::kCompleted);
}

}  // namespace
}  // namespace adit::server
