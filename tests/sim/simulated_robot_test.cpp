#include "adit/sim/mesh.hpp"
#include "adit/sim/simulated_robot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <atomic>
#include <numbers>
#include <thread>

namespace adit::sim {
namespace {

std::shared_ptr<const World> room() {
  static const auto world = std::make_shared<const World>(
      make_box(Eigen::AlignedBox3d(core::Vec3(0, 0, 0), core::Vec3(20, 8, 4))));
  return world;
}

SimulationConfig fast_config() {
  SimulationConfig c;
  c.lidar.beams = 8;
  c.lidar.columns = 64;
  c.camera.width = 16;
  c.camera.height = 10;
  return c;
}

TEST(Kinematics, SpeedAccelerationAndYawRateStayWithinLimits) {
  const auto limits = core::PlatformLimits::quadruped();
  SimulatedRobot robot(room(), limits, {core::Vec3(2, 4, 0.8), 0.0}, fast_config());
  auto previous = robot.odometry();
  double max_speed = 0.0;
  for (int i = 0; i < 300; ++i) {
    robot.command_velocity({core::Vec3(5.0, 0.5, 0.0), 3.0, agent::CommandFrame::kWorld});
    robot.step(0.01);
    const auto odom = robot.odometry();
    const double dt = odom.stamp_s - previous.stamp_s;
    ASSERT_NEAR(dt, 0.01, 1e-9);
    max_speed = std::max(max_speed, odom.velocity.norm());
    EXPECT_LE(odom.velocity.norm(), limits.max_speed + 1e-9);
    EXPECT_LE((odom.velocity - previous.velocity).norm() / dt, limits.max_accel + 1e-6);
    EXPECT_LE(std::abs(odom.yaw_rate), limits.max_yaw_rate + 1e-9);
    EXPECT_LE(std::abs(core::wrap_angle(odom.yaw - previous.yaw)) / dt, limits.max_yaw_rate + 1e-6);
    previous = odom;
  }
  EXPECT_NEAR(max_speed, limits.max_speed, 1e-9);  // it does reach the limit
  EXPECT_EQ(robot.contacts(), 0U);
}

TEST(Kinematics, GroundCameraHeightIsClampedAboveTheFloor) {
  const auto limits = core::PlatformLimits::quadruped();
  SimulatedRobot robot(room(), limits, {core::Vec3(2, 4, 3.0), 0.0}, fast_config());
  EXPECT_NEAR(robot.odometry().position.z(), limits.camera_z_max, 1e-6);  // start clamped
  for (int i = 0; i < 300; ++i) {
    robot.command_velocity({core::Vec3(0, 0, -1.0), 0.0, agent::CommandFrame::kWorld});
    robot.step(0.01);
    EXPECT_GE(robot.odometry().position.z(), limits.camera_z_min - 1e-9);
  }
  EXPECT_NEAR(robot.odometry().position.z(), limits.camera_z_min, 1e-6);
  robot.command_pose({core::Vec3(2, 4, 5.0), 0.0});
  robot.step(5.0);
  EXPECT_NEAR(robot.odometry().position.z(), limits.camera_z_max, 1e-3);
}

TEST(Kinematics, AerialMovesIn3D) {
  const auto limits = core::PlatformLimits::aerial();
  SimulatedRobot robot(room(), limits, {core::Vec3(2, 4, 1.0), 0.0}, fast_config());
  robot.command_pose({core::Vec3(6, 2, 3.0), 1.0});
  robot.step(10.0);
  const auto odom = robot.odometry();
  EXPECT_LT((odom.position - core::Vec3(6, 2, 3.0)).norm(), 0.02);
  EXPECT_NEAR(odom.yaw, 1.0, 1e-6);
  EXPECT_EQ(robot.contacts(), 0U);
}

TEST(SimulatedRobot, BodyFrameVelocityFollowsTheHeading) {
  SimulatedRobot robot(room(), core::PlatformLimits::quadruped(),
                       {core::Vec3(10, 2, 0.8), std::numbers::pi / 2}, fast_config());
  for (int i = 0; i < 20; ++i) {
    robot.command_velocity({core::Vec3(0.5, 0, 0), 0.0, agent::CommandFrame::kBody});
    robot.step(0.1);
  }
  const auto odom = robot.odometry();
  EXPECT_NEAR(odom.position.x(), 10.0, 1e-6);
  EXPECT_GT(odom.position.y(), 2.8);  // heading +y
}

TEST(SimulatedRobot, VelocityCommandTimesOutAndBrakes) {
  SimulatedRobot robot(room(), core::PlatformLimits::quadruped(), {core::Vec3(2, 4, 0.8), 0.0},
                       fast_config());
  robot.command_velocity({core::Vec3(0.5, 0, 0), 0.0, agent::CommandFrame::kWorld});
  robot.step(0.4);
  EXPECT_GT(robot.odometry().velocity.x(), 0.3);
  robot.step(1.5);  // 0.5 s timeout, then 0.5 s of braking at 1 m/s^2
  EXPECT_NEAR(robot.odometry().velocity.norm(), 0.0, 1e-9);
}

TEST(SimulatedRobot, StopsAtWallsInsteadOfPenetrating) {
  const auto limits = core::PlatformLimits::quadruped();
  SimulatedRobot robot(room(), limits, {core::Vec3(17, 4, 0.8), 0.0}, fast_config());
  for (int i = 0; i < 60; ++i) {
    robot.command_velocity({core::Vec3(1.0, 0, 0), 0.0, agent::CommandFrame::kWorld});
    robot.step(0.1);
    EXPECT_FALSE(robot.world().in_collision(robot.odometry().position, limits));
  }
  EXPECT_GT(robot.contacts(), 0U);
  EXPECT_NEAR(robot.odometry().position.x(), 20.0 - limits.radius, 0.02);
  EXPECT_TRUE(robot.world().in_collision(core::Vec3(19.8, 4, 0.8), limits));
  EXPECT_NEAR(robot.world().clearance(core::Vec3(19, 4, 2.0)), 1.0, 1e-4);
}

TEST(SimulatedRobot, SensorsFireAtTheirRates) {
  SimulatedRobot robot(room(), core::PlatformLimits::quadruped(), {core::Vec3(2, 4, 0.8), 0.0},
                       fast_config());
  ASSERT_NE(robot.latest_scan(), nullptr);  // first samples at t = 0
  ASSERT_NE(robot.latest_depth(), nullptr);
  robot.wait_until(1.0);
  EXPECT_NEAR(robot.now(), 1.0, 1e-9);
  EXPECT_EQ(robot.latest_scan()->sequence, 11U);  // t = 0, 0.1, ..., 1.0 at 10 Hz
  EXPECT_NEAR(robot.latest_scan()->stamp_s, 1.0, 1e-9);
  EXPECT_EQ(robot.latest_depth()->sequence, 6U);  // t = 0, 0.2, ..., 1.0 at 5 Hz
  EXPECT_EQ(robot.rays_cast(), 11U * 8 * 64 + 6U * 16 * 10);
  EXPECT_EQ(robot.latest_scan()->points.size(), 8U * 64U);  // a closed room: every beam returns
  robot.wait_until(0.5);                                    // the past: returns at once
  EXPECT_NEAR(robot.now(), 1.0, 1e-9);
}

TEST(SimulatedRobot, PacedClockReachesTheRequestedTime) {
  SimulationConfig config = fast_config();
  config.speed = 50.0;
  SimulatedRobot robot(room(), core::PlatformLimits::quadruped(), {core::Vec3(2, 4, 0.8), 0.0},
                       config);
  robot.wait_until(0.2);
  EXPECT_NEAR(robot.now(), 0.2, 1e-9);
}

TEST(SimulatedRobot, SameSeedSameSamplesOtherSeedOtherNoise) {
  const auto run = [](std::uint64_t seed) {
    SimulationConfig config = fast_config();
    config.seed = seed;
    auto robot =
        std::make_unique<SimulatedRobot>(room(), core::PlatformLimits::quadruped(),
                                         core::ViewPose{core::Vec3(2, 4, 0.8), 0.0}, config);
    for (int i = 0; i < 10; ++i) {
      robot->command_velocity({core::Vec3(0.6, 0.1 * i, 0), 0.2, agent::CommandFrame::kBody});
      robot->wait_until(0.1 * (i + 1));
    }
    return robot;
  };
  const auto a = run(42);
  const auto b = run(42);
  const auto c = run(43);
  EXPECT_EQ(a->latest_scan()->points, b->latest_scan()->points);
  EXPECT_EQ(a->latest_depth()->depth, b->latest_depth()->depth);
  EXPECT_EQ(a->odometry().position, b->odometry().position);
  EXPECT_NE(a->latest_scan()->points, c->latest_scan()->points);
  EXPECT_NE(a->latest_depth()->depth, c->latest_depth()->depth);
}

TEST(SimulatedRobot, BatteryDrainsWithTimeAndDistance) {
  SimulationConfig config = fast_config();
  config.battery_drain_per_s = 0.01;
  config.battery_drain_per_m = 0.02;
  SimulatedRobot robot(room(), core::PlatformLimits::quadruped(), {core::Vec3(2, 4, 0.8), 0.0},
                       config);
  for (int i = 0; i < 100; ++i) {
    robot.command_velocity({core::Vec3(0.5, 0, 0), 0.0, agent::CommandFrame::kWorld});
    robot.step(0.1);
  }
  EXPECT_NEAR(robot.battery(), 1.0 - 0.01 * 10.0 - 0.02 * robot.distance_travelled(), 1e-9);
  EXPECT_GT(robot.distance_travelled(), 4.0);
}

TEST(SimulatedRobot, RejectsBadInput) {
  const auto limits = core::PlatformLimits::quadruped();
  EXPECT_THROW(SimulatedRobot(nullptr, limits, {}), std::invalid_argument);
  SimulationConfig config;
  config.step_s = 0.0;
  EXPECT_THROW(SimulatedRobot(room(), limits, {core::Vec3(2, 4, 0.8), 0.0}, config),
               std::invalid_argument);
  SimulatedRobot robot(room(), limits, {core::Vec3(2, 4, 0.8), 0.0}, fast_config());
  EXPECT_THROW(robot.command_velocity({core::Vec3(std::nan(""), 0, 0), 0.0}),
               std::invalid_argument);
  EXPECT_THROW(robot.wait_until(std::numeric_limits<double>::infinity()), std::invalid_argument);
  EXPECT_THROW(robot.step(-1.0), std::invalid_argument);
}

}  // namespace
}  // namespace adit::sim

namespace adit::sim {
namespace {

TEST(SimulatedRobot, ReadersOnAnotherThreadSeeConsistentMonotonicSamples) {
  SimulatedRobot robot(room(), core::PlatformLimits::quadruped(), {core::Vec3(2, 4, 0.8), 0.0},
                       fast_config());
  std::atomic<bool> done{false};
  std::atomic<int> regressions{0};
  std::atomic<int> reads{0};
  std::thread reader([&] {
    double last_stamp = -1.0;
    std::uint64_t last_sequence = 0;
    while (!done.load()) {
      const auto odom = robot.odometry();
      const auto scan = robot.latest_scan();
      if (odom.stamp_s < last_stamp || scan->sequence < last_sequence) ++regressions;
      if (scan->points.size() != 8U * 64U) ++regressions;
      last_stamp = odom.stamp_s;
      last_sequence = scan->sequence;
      ++reads;
    }
  });
  for (int i = 0; i < 50; ++i) {
    robot.command_velocity({core::Vec3(0.3, 0, 0), 0.1, agent::CommandFrame::kBody});
    robot.wait_until(0.1 * (i + 1));
  }
  while (reads.load() == 0) std::this_thread::yield();  // the reader ran at least once
  done = true;
  reader.join();
  EXPECT_EQ(regressions.load(), 0);
  EXPECT_NEAR(robot.now(), 5.0, 1e-9);
}

}  // namespace
}  // namespace adit::sim
