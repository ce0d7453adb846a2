// The executor's phases one by one (agent/src/*_phase.*), in process: a quadruped on the
// simulator in a 14 x 6 x 3 m room whose historical map M_H comes from a survey of the room
// alone; the true world may add a rock M_H does not know. Each test drives one phase tick by
// tick on the simulated clock, as MissionExecutor::tick does (map update, phase step, robot
// step), and checks the status values the phase returns.

#include "adit/agent/tracking_controller.hpp"
#include "adit/core/camera.hpp"
#include "adit/mapping/occupancy_map.hpp"
#include "adit/sim/mesh.hpp"
#include "adit/sim/scenario.hpp"
#include "adit/sim/simulated_robot.hpp"
#include "adit/sim/world.hpp"
#include "detour_phase.hpp"
#include "inspection_phase.hpp"
#include "return_phase.hpp"
#include "route_phase.hpp"
#include "task_context.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace adit::agent::internal {
namespace {

constexpr double kTick = 0.1;  // s, the default 10 Hz
const Eigen::AlignedBox3d kRoom(core::Vec3(0, 0, 0), core::Vec3(14, 6, 3));
const core::ViewPose kStart{core::Vec3(1.5, 3.0, 0.8), 0.0};
const core::ViewPose kFar{core::Vec3(12.0, 3.0, 0.8), 0.0};

// A rock from the floor to the roof across the room, leaving a 2.2 m gap at y > 3.8 (or none).
Eigen::AlignedBox3d rock(bool gap = true) {
  return {core::Vec3(6.5, 0, 0), core::Vec3(7.5, gap ? 3.8 : 6.0, 3)};
}

// M_H: the room (with the rock when `with_rock`), surveyed around the room (cached; each test
// copies it).
const mapping::OccupancyMap& room_map(bool with_rock = false) {
  const auto build = [](bool r) {
    sim::TriangleMesh mesh = sim::make_box(kRoom);
    if (r) mesh.append(sim::make_box(rock()));
    // A lawnmower survey 1 m apart (around the rock, through its gap): every free voxel
    // near the floor is seen.
    core::Path survey;
    const auto lines = [&](double x0, double x1, std::initializer_list<double> ys) {
      bool forward = true;
      for (const double y : ys) {
        survey.push_back({forward ? x0 : x1, y, 1.2});
        survey.push_back({forward ? x1 : x0, y, 1.2});
        forward = !forward;
      }
    };
    if (r) {
      lines(0.8, 5.8, {1, 2, 3, 4, 5});
      lines(8.2, 13.2, {5, 4, 3, 2, 1});
    } else {
      lines(0.8, 13.2, {1, 2, 3, 4, 5});
    }
    return mapping::OccupancyMap(sim::build_historical_octree(mesh, survey, 0.1));
  };
  static const mapping::OccupancyMap plain = build(false);
  static const mapping::OccupancyMap rocky = build(true);
  return with_rock ? rocky : plain;
}

// The true world: the room and, when given, a rock from the floor to the roof.
std::shared_ptr<const sim::World> world_with(std::optional<Eigen::AlignedBox3d> rock) {
  sim::TriangleMesh mesh = sim::make_box(kRoom);
  if (rock) mesh.append(sim::make_box(*rock));
  return std::make_shared<const sim::World>(std::move(mesh));
}

// The scenarios' LiDAR at half its columns (M_C gets as many points: every second one is
// inserted) and no depth camera (the phases do not use it): cheaper ticks, same maps.
sim::SimulationConfig sensors() {
  sim::SimulationConfig c;
  c.lidar.columns = 256;
  c.camera_enabled = false;
  return c;
}

// One robot and the context its phases share, over a copy of M_H.
struct Bench {
  explicit Bench(std::shared_ptr<const sim::World> world, const core::ViewPose& start = kStart,
                 const std::function<void(AgentConfig&)>& configure = {}, bool rock_in_map = false)
      : robot(std::move(world), core::PlatformLimits::quadruped(), start, sensors()),
        config([&] {
          AgentConfig c;
          c.tracking.step_s = kTick;
          c.map_scan_stride = 2;
          if (configure) configure(c);
          c.validate();
          return c;
        }()),
        controller(robot.limits(), config.tracking),
        ctx(robot, config, controller, trace, room_map(rock_in_map)) {
    robot.step(kTick);  // a first sweep
  }

  // The executor's tick around `phase_step` (map update first), then the clock advances.
  template <typename F>
  auto tick(F phase_step) {
    const Odometry odom = robot.odometry();
    ctx.map.update(odom, robot);
    auto status = phase_step(odom);
    robot.step(kTick);
    return status;
  }
  // The camera height the executor gives NavigateToTask: the robot's above its floor.
  void set_route_height() {
    const Odometry odom = robot.odometry();
    const auto floor = ctx.map.body_point(odom.position);
    ASSERT_TRUE(floor);
    ctx.route.set_camera_height(odom.position.z() - floor->z());
  }

  sim::SimulatedRobot robot;
  AgentConfig config;
  TrackingController controller;
  TickTrace trace;
  TaskContext ctx;
};

// Runs the route phase until it is no longer driving or waiting (or `max_s` passed).
RouteStep drive(Bench& b, RoutePhase& phase, double max_s = 60.0) {
  RouteStep step{RouteStatus::kDriving, {}};
  for (double t = 0;
       t < max_s && (step.status == RouteStatus::kDriving || step.status == RouteStatus::kWaiting);
       t += kTick) {
    step = b.tick([&](const Odometry& odom) { return phase.step(b.ctx, odom); });
  }
  return step;
}

// A request whose budget runs out is tried again at the next map update (not at once), with
// the reason; after route_tries failed tries it is given up, saying it was not proven
// unreachable. A goal that is not valid in the map is no route at once.
TEST(Route, ARequestIsRetriedPerMapUpdateAndGivenUpAfterItsTries) {
  // The rock in M_H too: the way to kFar is not a straight line.
  Bench b(
      world_with(rock()), kStart,
      [](AgentConfig& c) {
        c.planner_iterations = 1;
        c.route_tries = 2;
      },
      true);
  const Odometry odom = b.robot.odometry();
  b.ctx.map.update(odom, b.robot);
  const RouteAttempt first = b.ctx.plan_route(odom.position, kFar);
  EXPECT_EQ(first.outcome, RouteOutcome::kRetry) << first.detail;
  EXPECT_NE(first.detail.find("budget_exhausted"), std::string::npos) << first.detail;
  EXPECT_TRUE(b.ctx.route.tried_at(b.ctx.map.last_update_s()));
  EXPECT_TRUE(b.ctx.route.empty());  // nothing to drive yet
  const RouteAttempt second = b.ctx.plan_route(odom.position, kFar);
  EXPECT_EQ(second.outcome, RouteOutcome::kNoRoute);
  EXPECT_NE(second.detail.find("no route found in 2 tries (not proven unreachable)"),
            std::string::npos)
      << second.detail;
  const RouteAttempt wall = b.ctx.plan_route(odom.position, {core::Vec3(16, 3, 0.8), 0.0});
  EXPECT_EQ(wall.outcome, RouteOutcome::kNoRoute);
  EXPECT_NE(wall.detail.find("is not valid in the map"), std::string::npos) << wall.detail;
}

// The way home: a route from where the task ended back to the start pose, driven to it; the
// robot stops there.
TEST(ReturnPhase, BringsTheRobotHomeAndStopsIt) {
  Bench b(world_with(std::nullopt), {core::Vec3(7.0, 3.0, 0.8), 0.0});
  b.set_route_height();
  ReturnPhase home(kStart);
  ReturnStep step = b.tick([&](const Odometry& odom) { return home.start(b.ctx, odom); });
  ASSERT_EQ(step.status, ReturnStatus::kDriving) << step.detail;
  for (double t = 0; t < 60.0 && step.status == ReturnStatus::kDriving; t += kTick) {
    step = b.tick([&](const Odometry& odom) { return home.step(b.ctx, odom); });
  }
  ASSERT_EQ(step.status, ReturnStatus::kHome) << step.detail;
  EXPECT_LT((b.robot.odometry().position - kStart.position).norm(), b.config.waypoint_tolerance);
  EXPECT_EQ(home.replans(), 0);
  EXPECT_TRUE(b.trace.reference);
  b.robot.step(2.0);  // no command since: braked to a stop
  EXPECT_LT(b.robot.odometry().velocity.norm(), 1e-6);
  EXPECT_EQ(b.robot.contacts(), 0U);
}

// A rock M_H does not know, with a gap beside it: the LiDAR puts it into M_C, the piece ahead
// is found blocked, and the route is re-planned around it.
TEST(RoutePhase, ARockOnTheRouteIsReplannedAround) {
  Bench b(world_with(rock()));
  b.set_route_height();
  RoutePhase phase;
  ASSERT_EQ(b.tick([&](const Odometry& odom) { return phase.start(b.ctx, odom, kFar); }).status,
            RouteStatus::kDriving);
  const RouteStep step = drive(b, phase);
  ASSERT_EQ(step.status, RouteStatus::kArrived) << step.detail;
  EXPECT_LT((b.robot.odometry().position - kFar.position).norm(), b.config.waypoint_tolerance);
  EXPECT_GE(phase.replans(), 1);
  EXPECT_TRUE(b.trace.reference);
  EXPECT_EQ(b.robot.contacts(), 0U);
}

// Without the gap there is no route once M_C knows the rock, proven by the planner, and the
// reason says where the route was blocked.
TEST(RoutePhase, ARockAcrossTheRoomIsNoRouteSayingWhereTheRouteWasBlocked) {
  Bench b(world_with(rock(false)));
  b.set_route_height();
  RoutePhase phase;
  ASSERT_EQ(b.tick([&](const Odometry& odom) { return phase.start(b.ctx, odom, kFar); }).status,
            RouteStatus::kDriving);
  const RouteStep step = drive(b, phase);
  ASSERT_EQ(step.status, RouteStatus::kNoRoute);
  EXPECT_EQ(step.detail.find("route blocked near ("), 0U) << step.detail;
  EXPECT_NE(step.detail.find("no route over the current map: unreachable"), std::string::npos)
      << step.detail;
  EXPECT_EQ(step.detail.find("not proven"), std::string::npos) << step.detail;
  EXPECT_GE(phase.replans(), 1);
  EXPECT_EQ(b.robot.contacts(), 0U);
}

// A detour follows a route around a rock to the pose behind it and reaches it, at inspection
// speed and checked against the sweep; a pose that is not valid has no route around.
TEST(DetourPhase, LeadsAroundARockToThePoseOrHasNoRouteToAnInvalidOne) {
  const core::ViewPose behind{core::Vec3(9.0, 2.0, 0.8), 0.0};  // behind the rock
  {
    Bench b(world_with(rock()), {core::Vec3(5.0, 2.0, 0.8), 0.0});
    // A few ticks in place: M_C and the sweep know the rock.
    for (int i = 0; i < 12; ++i) {
      b.tick([&](const Odometry&) { return b.ctx.sweep.refresh(b.robot); });
    }
    DetourPhase detour;
    EXPECT_TRUE(detour.due(b.ctx.map));
    DetourStep step = b.tick([&](const Odometry& odom) {
      EXPECT_TRUE(b.ctx.sweep.refresh(b.robot));
      return detour.begin(b.ctx, odom, behind, 7);
    });
    ASSERT_EQ(step.status, DetourStatus::kFollowing) << step.detail;
    EXPECT_EQ(detour.target(), std::optional<std::size_t>(7));
    EXPECT_FALSE(detour.due(b.ctx.map));  // planned at this map update
    double t = 0;
    for (; t < 60.0 &&
           (b.robot.odometry().position - behind.position).norm() > b.config.visit_tolerance;
         t += kTick) {
      step = b.tick([&](const Odometry& odom) {
        (void)b.ctx.sweep.refresh(b.robot);
        return detour.follow(b.ctx, odom);
      });
      ASSERT_NE(step.status, DetourStatus::kNoRoute) << step.detail;
    }
    EXPECT_LT(t, 60.0) << "the pose behind the rock was not reached";
    EXPECT_EQ(b.robot.contacts(), 0U);
    detour.end();
    EXPECT_FALSE(detour.target());
  }
  // A pose outside the room: no route around to it, and the detour does not start.
  Bench b(world_with(rock()), {core::Vec3(5.0, 2.0, 0.8), 0.0});
  ASSERT_TRUE(b.ctx.sweep.refresh(b.robot));
  DetourPhase detour;
  const DetourStep step = b.tick([&](const Odometry& odom) {
    return detour.begin(b.ctx, odom, {core::Vec3(16.0, 2.0, 0.8), 0.0}, 0);
  });
  EXPECT_EQ(step.status, DetourStatus::kNoRoute);
  EXPECT_NE(step.detail.find("is not valid in the map"), std::string::npos) << step.detail;
  EXPECT_FALSE(detour.target());
}

core::Assignment end_wall_task(const core::PoseSequence& plan) {
  core::Assignment a;
  a.robot_id = "robot";
  a.assignment_id = "a";
  a.view_plan = plan;
  a.camera = core::CameraModel();  // d_view 2 m
  return a;
}

// The adaptive loop over the tour visits every pose in front of the end wall and completes
// with no drop; a plan whose every pose is inside the wall keeps none (kNoneFree).
TEST(InspectionPhase, VisitsEveryPoseOfTheTourOrKeepsNoneInCollision) {
  {
    Bench b(world_with(std::nullopt), {core::Vec3(10.5, 3.0, 0.8), 0.0});
    const core::Assignment a = end_wall_task({{core::Vec3(12.0, 2.2, 1.0), 0.0},
                                              {core::Vec3(12.0, 3.0, 1.0), 0.0},
                                              {core::Vec3(12.0, 3.8, 1.0), 0.0}});
    InspectionPhase inspection(a, core::Vec3::UnitX());
    ASSERT_EQ(b.tick([&](const Odometry& odom) {
      b.ctx.map.update_now(odom, b.robot);
      return inspection.begin(b.ctx, odom);
    }),
              InspectionStatus::kHolding);
    ASSERT_EQ(inspection.tour().size(), 3U);
    InspectionStatus status = InspectionStatus::kHolding;
    bool tracked = false;
    for (double t = 0; t < 90.0 && (status == InspectionStatus::kHolding ||
                                    status == InspectionStatus::kTracking);
         t += kTick) {
      status = b.tick([&](const Odometry& odom) {
        if (!inspection.observe(b.ctx, odom)) return InspectionStatus::kHolding;
        return inspection.act(b.ctx, odom);
      });
      tracked = tracked || status == InspectionStatus::kTracking;
    }
    EXPECT_EQ(status, InspectionStatus::kComplete);
    EXPECT_TRUE(tracked);
    EXPECT_EQ(inspection.views_visited(), 3U);
    EXPECT_EQ(inspection.visited(), std::vector<bool>(3, true));
    EXPECT_EQ(inspection.drop_reason(), "");
    EXPECT_EQ(b.robot.contacts(), 0U);
  }
  Bench b(world_with(std::nullopt));
  const core::Assignment a =
      end_wall_task({{core::Vec3(14.5, 2.5, 1.0), 0.0}, {core::Vec3(14.5, 3.5, 1.0), 0.0}});
  InspectionPhase inspection(a, core::Vec3::UnitX());
  EXPECT_EQ(inspection.begin(b.ctx, b.robot.odometry()), InspectionStatus::kNoneFree);
  EXPECT_TRUE(inspection.tour().empty());
  ASSERT_EQ(inspection.repairs().size(), 2U);
  for (const auto& n : inspection.repairs()) EXPECT_TRUE(n.dropped) << n.reason;
}

// The facade over the phases: a task in front of the end wall is driven to (kRoute), inspected
// (kView) and completed; a return-home command then drives the robot home (kReturn); ticks
// with nothing to do are kIdle.
TEST(MissionExecutor, EachTickSaysWhichPhaseItWorkedOn) {
  const core::ViewPose start{core::Vec3(8.0, 3.0, 0.8), 0.0};
  sim::SimulatedRobot robot(world_with(std::nullopt), core::PlatformLimits::quadruped(), start,
                            sensors());
  AgentConfig config;
  config.map_scan_stride = 2;
  MissionExecutor executor(robot, config);
  executor.add_map(room_map().to_blob("room", 1));
  core::Assignment a =
      end_wall_task({{core::Vec3(12.0, 2.6, 1.0), 0.0}, {core::Vec3(12.0, 3.4, 1.0), 0.0}});
  a.epoch = 1;
  a.map_id = "room";
  a.map_version = 1;
  a.roi = {{14, 2, 0.5}, {14, 4, 0.5}, {14, 4, 1.5}, {14, 2, 1.5}};
  const ExecutorOutput accepted = executor.handle(a);
  ASSERT_EQ(accepted.acks.size(), 1U);
  ASSERT_EQ(accepted.acks.front().code, core::ErrorCode::kOk) << accepted.acks.front().message;
  std::vector<TickActivity> seen;  // each change of activity, in order
  const auto run = [&](const std::function<bool()>& done) {
    for (double t = 0; t < 120.0 && !done(); t += kTick) {
      const ExecutorOutput out = executor.tick();
      if (seen.empty() || seen.back() != executor.trace().activity) {
        seen.push_back(executor.trace().activity);
      }
      if (out.result) {
        EXPECT_EQ(out.result->status, core::ResultStatus::kCompleted) << out.result->reason;
        EXPECT_EQ(out.result->views_visited, 2U);
      }
      robot.step(kTick);
    }
  };
  run([&] { return !executor.busy(); });
  ASSERT_EQ(executor.phase(), core::TaskPhase::kDone);
  EXPECT_EQ(seen, (std::vector<TickActivity>{TickActivity::kRoute, TickActivity::kView}));

  const ExecutorOutput home =
      executor.handle(core::Command{config.robot_id, 1, core::CommandKind::kReturnHome, a.epoch});
  ASSERT_EQ(home.acks.size(), 1U);
  ASSERT_EQ(home.acks.front().code, core::ErrorCode::kOk) << home.acks.front().message;
  seen.clear();
  run([&] { return executor.phase() == core::TaskPhase::kDone; });
  (void)executor.tick();
  seen.push_back(executor.trace().activity);
  EXPECT_EQ(seen, (std::vector<TickActivity>{TickActivity::kReturn, TickActivity::kIdle}));
  EXPECT_LT((robot.odometry().position - start.position).norm(), config.waypoint_tolerance);
  EXPECT_EQ(robot.contacts(), 0U);
}

}  // namespace
}  // namespace adit::agent::internal
