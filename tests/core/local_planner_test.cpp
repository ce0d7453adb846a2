#include "adit/core/local_planner.hpp"

#include "core_test_helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace adit::core {
namespace {

using test::expect_invalid;

constexpr double kPi = std::numbers::pi;
const CameraModel kCamera;
const double kSpacingU = test::paper_spacing_u();

double d_hov(double r) { return kCamera.footprint_width(r) * (1.0 - kCamera.gamma_h()); }

TEST(LocalViewPlanner, FlatWallAtThreeMetresClosesToDviewAndMovesSidewaysByDhov) {
  const KdTreeCloud cloud(test::wall_scene(0.0, -2.0, 14.0, 3.0, 0.05, 4.0));
  const LocalViewPlanner planner(kCamera, PlatformLimits::quadruped(), Vec3(0, 1, 0));
  const ViewPose robot{Vec3(0, -3, 1.0), kPi / 2};
  const LocalPrediction pred = planner.predict(robot, test::wall_poses(1, 8, 1.0), 0.0, cloud);
  ASSERT_EQ(pred.steps.size(), 8u);
  const LocalStep& first = pred.steps[0];
  EXPECT_NEAR(first.range, 3.0, 1e-12);
  EXPECT_TRUE(first.surface_point.isApprox(Vec3(0, 0, 1.0), 1e-12));
  // d_insp = 3 - 2 closes the distance; the global step s_u seen from 3 m is d_hov(3 m).
  EXPECT_NEAR(first.pose.position.y(), -2.0, 1e-12);
  EXPECT_NEAR(first.pose.position.x(), d_hov(3.0), 1e-12);
  EXPECT_NEAR(d_hov(3.0), 1.5 * kSpacingU, 1e-12);
  EXPECT_NEAR(first.pose.position.z(), 1.0, 1e-12);
  EXPECT_NEAR(first.pose.yaw, kPi / 2, 1e-12);
  // From d_view on, each step is one grid step along the wall (up to the cloud's 5 cm grid).
  for (std::size_t i = 1; i < pred.steps.size(); ++i) {
    const Vec3& p = pred.steps[i].pose.position;
    EXPECT_NEAR(p.x() - first.pose.position.x(), static_cast<double>(i) * kSpacingU, 0.03) << i;
    EXPECT_NEAR(p.y(), -2.0, 0.02) << i;
    EXPECT_NEAR(pred.steps[i].range, 2.0, 0.03) << i;
    EXPECT_NEAR(p.z(), 1.0, 1e-12);  // a ground robot has no vertical step
  }
  EXPECT_EQ(pred.poses().size(), 8u);
}

TEST(LocalViewPlanner, GroundFilterKeepsAQuadrupedFromSteeringAtTheFloor) {
  const KdTreeCloud cloud(test::wall_scene(0.0, -2.0, 14.0, 3.0, 0.05, 4.0));
  const ViewPose robot{Vec3(0, -3, 1.0), kPi / 2};
  const Vec3 guide(kSpacingU, 1.0, 0.0);
  const auto ground = LocalViewPlanner(kCamera, PlatformLimits::quadruped(), Vec3(0, 1, 0))
                          .step(robot, guide, kPi / 2, 0.0, cloud);
  ASSERT_TRUE(ground.has_value());
  EXPECT_NEAR(ground->surface_point.y(), 0.0, 1e-12);  // the wall
  // Without the ground filter the floor 1.4 m ahead is inside the view cone and nearer.
  const auto unfiltered = LocalViewPlanner(kCamera, PlatformLimits::aerial(), Vec3(0, 1, 0))
                              .step(robot, guide, kPi / 2, 0.0, cloud);
  ASSERT_TRUE(unfiltered.has_value());
  EXPECT_NEAR(unfiltered->surface_point.z(), 0.0, 1e-12);
  EXPECT_LT(unfiltered->range, 2.0);
}

TEST(LocalViewPlanner, AerialStepFollowsTheGlobalVerticalStepBoundedByDvov) {
  const KdTreeCloud cloud(test::wall_scene(0.0, -2.0, 4.0, 6.0, 0.05));
  const LocalViewPlanner planner(kCamera, PlatformLimits::aerial(), Vec3(0, 1, 0));
  const ViewPose robot{Vec3(1, -2, 2), kPi / 2};
  const double s_w = kCamera.footprint_height(2.0) * (1.0 - kCamera.gamma_v());
  const auto up = planner.step(robot, Vec3(0, 0, s_w), kPi / 2, 0.0, cloud);
  ASSERT_TRUE(up.has_value());
  EXPECT_TRUE(up->pose.position.isApprox(Vec3(1, -2, 2 + s_w), 1e-12));
  const auto bounded = planner.step(robot, Vec3(0, 0, 5.0), kPi / 2, 0.0, cloud);
  EXPECT_TRUE(bounded->pose.position.isApprox(Vec3(1, -2, 2 + s_w), 1e-12));  // d_vov(2) = s_w
}

TEST(LocalViewPlanner, VerticalViewOverAFloorBuildsItsAxesFromTheGlobalHeading) {
  std::vector<Vec3> floor;
  for (int i = -40; i <= 40; ++i) {
    for (int j = -40; j <= 40; ++j) floor.emplace_back(0.1 * i, 0.1 * j, 0.0);
  }
  const KdTreeCloud cloud(std::move(floor));
  const LocalViewPlanner planner(kCamera, PlatformLimits::aerial(), Vec3(0, 0, -1));
  const ViewPose robot{Vec3(0, 0, 2.5), 0.0};
  const auto s = planner.step(robot, Vec3(0, 0.5, 0), 0.0, 0.0, cloud);  // guide: sideways
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(s->range, 2.5, 1e-12);
  // nu_x = -z, nu_y = heading x nu_x = +y; descends 0.5 m and moves 0.5 * 2.5 / 2 sideways.
  EXPECT_TRUE(s->pose.position.isApprox(Vec3(0, 0.625, 2.0), 1e-12))
      << s->pose.position.transpose();
  EXPECT_NEAR(s->pose.yaw, 0.0, 1e-12);
}

TEST(LocalViewPlanner, PredictionStopsWhereNoSurfaceIsInRange) {
  const KdTreeCloud empty({});
  const LocalViewPlanner planner(kCamera, PlatformLimits::quadruped(), Vec3(0, 1, 0));
  const ViewPose robot{Vec3(0, -3, 1.0), kPi / 2};
  EXPECT_TRUE(planner.predict(robot, test::wall_poses(1, 8, 1.0), 0.0, empty).steps.empty());
  // A wall that ends at x = 3 m: the prediction runs out of surface after a few steps.
  const KdTreeCloud short_wall(test::wall_scene(0.0, -2.0, 3.0, 3.0, 0.05));
  LocalPlannerOptions near;
  near.max_range = 2.5;
  const LocalViewPlanner limited(kCamera, PlatformLimits::quadruped(), Vec3(0, 1, 0), near);
  const auto pred =
      limited.predict({Vec3(0, -2, 1.0), kPi / 2}, test::wall_poses(1, 8, 1.0), 0.0, short_wall);
  EXPECT_GE(pred.steps.size(), 2u);
  EXPECT_LT(pred.steps.size(), 8u);
}

TEST(LocalViewPlanner, RejectsInvalidInputNamingTheField) {
  const KdTreeCloud cloud({{0, 0, 0}});
  LocalPlannerOptions o;
  o.max_range = 0.0;
  expect_invalid([&] { LocalViewPlanner(kCamera, PlatformLimits::aerial(), Vec3(0, 1, 0), o); },
                 "max_range");
  o = {};
  o.ground_margin = -1.0;
  expect_invalid([&] { LocalViewPlanner(kCamera, PlatformLimits::aerial(), Vec3(0, 1, 0), o); },
                 "ground_margin");
  o = {};
  o.vertical_tolerance = 2.0;
  expect_invalid([&] { LocalViewPlanner(kCamera, PlatformLimits::aerial(), Vec3(0, 1, 0), o); },
                 "vertical_tolerance");
  expect_invalid([] { LocalViewPlanner(kCamera, PlatformLimits::aerial(), Vec3::Zero()); },
                 "view_direction");
  const LocalViewPlanner planner(kCamera, PlatformLimits::quadruped(), Vec3(0, 1, 0));
  expect_invalid([&] { (void)planner.predict({}, {}, 0.0, cloud); }, "non-empty global segment");
  expect_invalid(
      [&] {
        (void)planner.step({Vec3(NAN, 0, 0), 0.0}, Vec3::Zero(), 0.0, 0.0, cloud);
      },
      "pose position");
  expect_invalid([&] { (void)planner.step({}, Vec3::Zero(), 0.0, NAN, cloud); }, "feet_z");
  expect_invalid(
      [&] {
        (void)planner.predict({}, {{Vec3(0, 0, INFINITY), 0.0}}, 0.0, cloud);
      },
      "global segment pose 0");
}

}  // namespace
}  // namespace adit::core
