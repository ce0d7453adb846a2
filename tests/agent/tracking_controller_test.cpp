// Receding-horizon tracker on a perfect integrator plant: reaches the reference, keeps every
// platform limit on every command, turns at the yaw-rate limit, keeps clear of obstacles.

#include "adit/agent/tracking_controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace {

using adit::agent::ObstacleQuery;
using adit::agent::Odometry;
using adit::agent::TrackingConfig;
using adit::agent::TrackingController;
using adit::agent::VelocityCommand;
using adit::core::PlatformLimits;
using adit::core::PoseSequence;
using adit::core::Vec3;
using adit::core::ViewPose;

struct PlantRun {
  Odometry final;
  double max_speed{0.0};
  double max_accel{0.0};
  double max_yaw_rate{0.0};
  double min_clearance{std::numeric_limits<double>::infinity()};
};

// Applies each command for one control period to an integrator; records the extremes.
PlantRun simulate(TrackingController& controller, Odometry state, const PoseSequence& reference,
                  double speed, const ObstacleQuery& obstacles,
                  const std::vector<Vec3>& obstacle_points, int steps) {
  const double dt = controller.config().step_s;
  PlantRun run;
  for (int i = 0; i < steps; ++i) {
    const VelocityCommand cmd = controller.solve(state, reference, speed, obstacles);
    run.max_speed = std::max(run.max_speed, cmd.linear.norm());
    run.max_accel = std::max(run.max_accel, (cmd.linear - state.velocity).norm() / dt);
    run.max_yaw_rate = std::max(run.max_yaw_rate, std::abs(cmd.yaw_rate));
    state.position += dt * cmd.linear;
    state.yaw = adit::core::wrap_angle(state.yaw + dt * cmd.yaw_rate);
    state.velocity = cmd.linear;
    state.yaw_rate = cmd.yaw_rate;
    for (const Vec3& q : obstacle_points) {
      run.min_clearance = std::min(run.min_clearance, (state.position - q).head<2>().norm());
    }
  }
  run.final = state;
  return run;
}

TEST(TrackingController, ReachesGoalWithinLimits) {
  const PlatformLimits limits = PlatformLimits::quadruped();
  TrackingController controller(limits, TrackingConfig{});
  const PoseSequence reference{ViewPose{Vec3(3.0, 0.0, 0.5), 0.0},
                               ViewPose{Vec3(6.0, 2.0, 0.5), 0.0}};
  const PlantRun run =
      simulate(controller, Odometry{}, reference, 5.0, nullptr, {}, 200);  // 5 m/s: over the limit
  EXPECT_LT((run.final.position - Vec3(6.0, 2.0, 0.5)).norm(), 0.05);
  EXPECT_LT(run.final.velocity.norm(), 0.05);
  EXPECT_LE(run.max_speed, limits.max_speed + 1e-9);
  EXPECT_GT(run.max_speed, 0.95 * limits.max_speed);  // it does use the speed it has
  EXPECT_LE(run.max_accel, limits.max_accel + 1e-6);
  EXPECT_LE(run.max_yaw_rate, limits.max_yaw_rate + 1e-9);
}

TEST(TrackingController, TurnsAtTheYawRateLimit) {
  PlatformLimits limits = PlatformLimits::quadruped();
  limits.max_yaw_rate = 0.5;
  TrackingController controller(limits, TrackingConfig{});
  // Target heading just past +pi from yaw 3.0: the short way round crosses the wrap.
  const PoseSequence reference{ViewPose{Vec3::Zero(), -3.0}};
  Odometry start;
  start.yaw = 3.0;
  const PlantRun run = simulate(controller, start, reference, 0.6, nullptr, {}, 60);
  EXPECT_NEAR(adit::core::wrap_angle(run.final.yaw + 3.0), 0.0, 0.02);
  EXPECT_LE(run.max_yaw_rate, 0.5 + 1e-9);
  EXPECT_LT((run.final.position).norm(), 1e-6);
}

TEST(TrackingController, KeepsClearanceFromAnObstacleNextToThePath) {
  const PlatformLimits limits = PlatformLimits::quadruped();
  TrackingConfig config;
  TrackingController controller(limits, config);
  // A pillar of points 0.3 m beside the straight reference: the body (radius 0.4) would hit it.
  std::vector<Vec3> pillar;
  for (int i = 0; i < 12; ++i) {
    const double a = 2.0 * std::numbers::pi * i / 12.0;
    pillar.emplace_back(3.0 + 0.1 * std::cos(a), 0.3 + 0.1 * std::sin(a), 0.5);
  }
  const ObstacleQuery nearest = [&](const Vec3& p) -> std::optional<Vec3> {
    std::optional<Vec3> best;
    for (const Vec3& q : pillar) {
      if ((p - q).norm() < 2.0 && (!best || (p - q).norm() < (p - *best).norm())) best = q;
    }
    return best;
  };
  const PoseSequence reference{ViewPose{Vec3(6.0, 0.0, 0.5), 0.0}};
  const PlantRun guarded =
      simulate(controller, Odometry{0.0, Vec3(0, 0, 0.5), 0.0, Vec3::Zero(), 0.0}, reference, 0.6,
               nearest, pillar, 200);
  EXPECT_GE(guarded.min_clearance, limits.radius + 0.1);
  EXPECT_LT((guarded.final.position - Vec3(6.0, 0.0, 0.5)).norm(), 0.1);

  TrackingController blind(limits, config);
  const PlantRun unguarded = simulate(blind, Odometry{0.0, Vec3(0, 0, 0.5), 0.0, Vec3::Zero(), 0.0},
                                      reference, 0.6, nullptr, pillar, 200);
  EXPECT_LT(unguarded.min_clearance, limits.radius);  // the test can fail without the term
}

TEST(TrackingController, RejectsBadInput) {
  TrackingConfig bad;
  bad.horizon = 0;
  EXPECT_THROW(TrackingController(PlatformLimits::quadruped(), bad), std::invalid_argument);
  bad = TrackingConfig{};
  bad.step_s = std::nan("");
  EXPECT_THROW(TrackingController(PlatformLimits::quadruped(), bad), std::invalid_argument);
  TrackingController controller(PlatformLimits::aerial(), TrackingConfig{});
  EXPECT_THROW((void)controller.solve(Odometry{}, {}, 0.5, nullptr), std::invalid_argument);
  const PoseSequence nan_pose{ViewPose{Vec3(std::nan(""), 0, 0), 0.0}};
  EXPECT_THROW((void)controller.solve(Odometry{}, nan_pose, 0.5, nullptr), std::invalid_argument);
}

}  // namespace
