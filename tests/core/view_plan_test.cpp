#include "adit/core/view_plan.hpp"

#include "core_test_helpers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace adit::core {
namespace {

using test::expect_invalid;

constexpr double kPi = std::numbers::pi;
const double kSpacingU = 2.0 * 2.0 * std::tan(69.5 / 2.0 * kPi / 180.0) * (1.0 - 0.6);
const double kSpacingW = 2.0 * 2.0 * std::tan(45.0 / 2.0 * kPi / 180.0) * (1.0 - 0.6);

// The 10 m x 4 m wall in the plane y = 0; counter-clockwise seen from -y.
const Polygon kWall({{0, 0, 0}, {10, 0, 0}, {10, 0, 4}, {0, 0, 4}});

TEST(GlobalViewPlan, VerticalWallGivesTheOverlapGridAtDviewFacingTheWall) {
  const GlobalViewPlan plan = plan_global_views(kWall, CameraModel(), PlatformLimits::aerial());
  EXPECT_NEAR(plan.spacing_u, kSpacingU, 1e-12);
  EXPECT_NEAR(plan.spacing_w, kSpacingW, 1e-12);
  // 10 / 1.1099 -> 9 whole spacings, 10 lines; 4 / 0.6627 -> 6 spacings, 7 lines.
  const int cols = static_cast<int>(std::floor(10.0 / kSpacingU)) + 1;
  const int rows = static_cast<int>(std::floor(4.0 / kSpacingW)) + 1;
  ASSERT_EQ(cols, 10);
  ASSERT_EQ(rows, 7);
  ASSERT_EQ(plan.views.size(), static_cast<std::size_t>(cols * rows));
  EXPECT_EQ(plan.normal_source, NormalSource::kVertexOrder);
  EXPECT_TRUE(plan.normal.isApprox(Vec3(0, -1, 0), 1e-12));
  EXPECT_TRUE(plan.axis_u.isApprox(Vec3(1, 0, 0), 1e-12));
  EXPECT_TRUE(plan.axis_w.isApprox(Vec3(0, 0, 1), 1e-12));
  EXPECT_EQ(plan.clamped_count, 0u);
  double min_x = INFINITY;
  double max_x = -INFINITY;
  double min_z = INFINITY;
  double max_z = -INFINITY;
  for (const auto& v : plan.views) {
    EXPECT_NEAR(v.pose.position.y(), -2.0, 1e-12);  // 2 m in front of the wall
    EXPECT_NEAR(v.target.y(), 0.0, 1e-12);
    EXPECT_NEAR(v.pose.yaw, kPi / 2.0, 1e-12);  // facing +y, the wall
    EXPECT_NEAR(v.pose.heading().dot(Vec3(0, 1, 0)), 1.0, 1e-12);
    EXPECT_FALSE(v.clamped);
    EXPECT_EQ(v.lost_coverage, 0.0);
    min_x = std::min(min_x, v.target.x());
    max_x = std::max(max_x, v.target.x());
    min_z = std::min(min_z, v.target.z());
    max_z = std::max(max_z, v.target.z());
  }
  // Centred grid: equal margins, whole spacings between the outer lines.
  EXPECT_NEAR(min_x, 10.0 - max_x, 1e-9);
  EXPECT_NEAR(min_z, 4.0 - max_z, 1e-9);
  EXPECT_NEAR(max_x - min_x, 9 * kSpacingU, 1e-9);
  EXPECT_NEAR(max_z - min_z, 6 * kSpacingW, 1e-9);
  // Serpentine rows: consecutive poses of a row are exactly one spacing apart.
  for (std::size_t i = 1; i < plan.views.size(); ++i) {
    const Vec3 step = plan.views[i].target - plan.views[i - 1].target;
    if (i % cols == 0) {
      EXPECT_NEAR(step.z(), kSpacingW, 1e-9);
      EXPECT_NEAR(step.x(), 0.0, 1e-9);
    } else {
      EXPECT_NEAR(std::abs(step.x()), kSpacingU, 1e-9);
      EXPECT_NEAR(step.z(), 0.0, 1e-9);
    }
  }
  EXPECT_EQ(plan.poses().size(), plan.views.size());
  EXPECT_TRUE(viewing_direction(kWall, plan.poses()).isApprox(Vec3(0, 1, 0), 1e-12));
}

TEST(GlobalViewPlan, FreeSpaceCallbackOrientsTheNormalAgainstTheVertexOrder) {
  ViewPlanOptions behind;
  behind.is_free = [](const Vec3& p) { return p.y() > 0.0; };  // the drift is at +y
  const GlobalViewPlan plan =
      plan_global_views(kWall, CameraModel(), PlatformLimits::aerial(), behind);
  EXPECT_EQ(plan.normal_source, NormalSource::kFreeSpace);
  EXPECT_TRUE(plan.normal.isApprox(Vec3(0, 1, 0), 1e-12));
  ASSERT_EQ(plan.views.size(), 70u);
  for (const auto& v : plan.views) {
    EXPECT_NEAR(v.pose.position.y(), 2.0, 1e-12);
    EXPECT_NEAR(v.pose.yaw, -kPi / 2.0, 1e-12);
  }
  EXPECT_TRUE(viewing_direction(kWall, plan.poses()).isApprox(Vec3(0, -1, 0), 1e-12));

  ViewPlanOptions front;
  front.is_free = [](const Vec3& p) { return p.y() < 0.0; };
  const GlobalViewPlan agree =
      plan_global_views(kWall, CameraModel(), PlatformLimits::aerial(), front);
  EXPECT_EQ(agree.normal_source, NormalSource::kFreeSpace);
  EXPECT_TRUE(agree.normal.isApprox(Vec3(0, -1, 0), 1e-12));
}

TEST(GlobalViewPlan, GroundRobotClampsCameraHeightMergesEqualPosesAndReportsLostCoverage) {
  ViewPlanOptions options;
  options.floor_z = 0.0;
  const PlatformLimits quad = PlatformLimits::quadruped();  // camera z in [0.3, 1.2]
  const GlobalViewPlan plan = plan_global_views(kWall, CameraModel(), quad, options);
  // 10 columns x 7 rows of grid points; clamped, the rows at z = 0.012 go to 0.3 m, and the
  // five at z >= 1.337 all to 1.2 m: 3 distinct heights per column, 30 distinct poses.
  ASSERT_EQ(plan.views.size(), 30u);
  EXPECT_EQ(plan.merged_count, 40u);
  const double footprint_h = 2.0 * 2.0 * std::tan(22.5 * kPi / 180.0);
  // Camera shifted along the wall by |dz|: that share of the footprint height is lost.
  const auto lost = [&](const Vec3& target, double z) {
    return std::min(1.0, std::abs(target.z() - z) / footprint_h);
  };
  std::size_t points = 0;
  std::size_t clamped = 0;
  double lost_sum = 0.0;
  for (const auto& v : plan.views) {
    const double z = v.pose.position.z();
    bool any_clamped = false;
    double view_lost = 0.0;
    std::vector<Vec3> targets{v.target};
    targets.insert(targets.end(), v.merged.begin(), v.merged.end());
    for (const Vec3& t : targets) {
      EXPECT_NEAR(z, std::clamp(t.z(), 0.3, 1.2), 1e-12);  // every point's clamped pose
      EXPECT_NEAR(v.pose.position.x(), t.x(), 1e-12);
      EXPECT_GE(t.z(), v.target.z());  // the lowest row keeps the view (grid order)
      const bool was_clamped = t.z() < 0.3 || t.z() > 1.2;
      any_clamped = any_clamped || was_clamped;
      clamped += was_clamped ? 1 : 0;
      view_lost += lost(t, z);
      lost_sum += lost(t, z);
    }
    points += targets.size();
    EXPECT_EQ(v.clamped, any_clamped);
    EXPECT_EQ(v.merged.size(), z == 1.2 ? 4u : 0u);
    EXPECT_NEAR(v.lost_coverage, view_lost / static_cast<double>(targets.size()), 1e-12);
  }
  EXPECT_EQ(points, 70u) << "every grid point has its view";
  EXPECT_EQ(plan.clamped_count, clamped);
  EXPECT_EQ(clamped, 60u);  // only the row at z = 0.674 m fits [0.3, 1.2]
  // The lost coverage is still that of all 70 grid points.
  EXPECT_NEAR(plan.lost_coverage, lost_sum / 70.0, 1e-12);
  EXPECT_GT(plan.lost_coverage, 0.3);
  for (std::size_t i = 0; i < plan.views.size(); ++i) {
    for (std::size_t j = i + 1; j < plan.views.size(); ++j) {
      EXPECT_GE((plan.views[i].pose.position - plan.views[j].pose.position).norm(), kSamePoseM)
          << "views " << i << " and " << j << " coincide";
    }
  }
}

TEST(GlobalViewPlan, LShapedFloorKeepsOnlyGridPointsInsideTheConcavePolygon) {
  // 6 x 6 m floor square without its [3, 6] x [3, 6] quarter, counter-clockwise from above.
  const Polygon floor_l({{0, 0, 0}, {6, 0, 0}, {6, 3, 0}, {3, 3, 0}, {3, 6, 0}, {0, 6, 0}});
  const GlobalViewPlan plan = plan_global_views(floor_l, CameraModel(), PlatformLimits::aerial());
  EXPECT_TRUE(plan.normal.isApprox(Vec3(0, 0, 1), 1e-12));
  EXPECT_TRUE(plan.axis_u.isApprox(Vec3(1, 0, 0), 1e-12));  // floor: u = world x
  EXPECT_TRUE(plan.axis_w.isApprox(Vec3(0, 1, 0), 1e-12));
  // 6 columns (x = 0.225 + k 1.110) x 10 rows (y = 0.018 + k 0.663) on the bounding box; the
  // notch removes the 3 columns x 5 rows with x > 3 and y > 3.
  EXPECT_EQ(plan.views.size(), 6u * 10u - 3u * 5u);
  for (const auto& v : plan.views) {
    EXPECT_FALSE(v.target.x() > 3.0 && v.target.y() > 3.0) << v.target.transpose();
    EXPECT_NEAR(v.pose.position.z(), 2.0, 1e-12);  // 2 m above the floor
    EXPECT_TRUE((v.pose.position - v.target).isApprox(Vec3(0, 0, 2), 1e-12));
    EXPECT_NEAR(v.pose.yaw, 0.0, 1e-12);
  }
  // Reversed vertex order with free space above: same normal, now from the map.
  ViewPlanOptions above;
  above.is_free = [](const Vec3& p) { return p.z() > 0.0; };
  const Polygon reversed({{0, 6, 0}, {3, 6, 0}, {3, 3, 0}, {6, 3, 0}, {6, 0, 0}, {0, 0, 0}});
  const GlobalViewPlan mapped =
      plan_global_views(reversed, CameraModel(), PlatformLimits::aerial(), above);
  EXPECT_EQ(mapped.normal_source, NormalSource::kFreeSpace);
  EXPECT_TRUE(mapped.normal.isApprox(Vec3(0, 0, 1), 1e-12));
  EXPECT_EQ(mapped.views.size(), 45u);
  // A quadruped can hold its camera 1.2 m above the floor, not 2 m: every pose is clamped and
  // its footprint shrinks to (1.2 / 2)^2 of the planned one.
  const GlobalViewPlan low = plan_global_views(floor_l, CameraModel(), PlatformLimits::quadruped());
  ASSERT_EQ(low.views.size(), 45u);
  EXPECT_EQ(low.clamped_count, 45u);
  for (const auto& v : low.views) {
    EXPECT_NEAR(v.pose.position.z(), 1.2, 1e-12);
    EXPECT_NEAR(v.lost_coverage, 1.0 - 0.6 * 0.6, 1e-12);
  }
}

TEST(GlobalViewPlan, TiltedWallPosesSitAtDviewAlongItsNormal) {
  const double tilt = 30.0 * kPi / 180.0;  // top leans back toward +y
  const Vec3 up(0, 4 * std::sin(tilt), 4 * std::cos(tilt));
  const Polygon tilted({{0, 0, 0}, {10, 0, 0}, Vec3(10, 0, 0) + up, up});
  const GlobalViewPlan plan = plan_global_views(tilted, CameraModel(), PlatformLimits::aerial());
  const Vec3 n(0, -std::cos(tilt), std::sin(tilt));
  EXPECT_TRUE(plan.normal.isApprox(n, 1e-12)) << plan.normal.transpose();
  EXPECT_TRUE(plan.axis_u.isApprox(Vec3(1, 0, 0), 1e-12));
  ASSERT_EQ(plan.views.size(), 70u);  // same in-plane extent as the vertical wall
  for (const auto& v : plan.views) {
    EXPECT_NEAR((v.target - tilted.centroid()).dot(n), 0.0, 1e-12);  // target on the plane
    EXPECT_TRUE((v.pose.position - v.target).isApprox(2.0 * n, 1e-12));
    EXPECT_NEAR(v.pose.yaw, kPi / 2.0, 1e-12);
  }
}

TEST(GlobalViewPlan, PolygonSmallerThanOneFootprintGetsOnePoseAtItsCentroid) {
  const Polygon tiny({{1, 0, 1}, {1.5, 0, 1}, {1.5, 0, 1.3}, {1, 0, 1.3}});
  const GlobalViewPlan plan = plan_global_views(tiny, CameraModel(), PlatformLimits::aerial());
  ASSERT_EQ(plan.views.size(), 1u);
  EXPECT_TRUE(plan.views[0].target.isApprox(Vec3(1.25, 0, 1.15), 1e-12));
  EXPECT_TRUE(plan.views[0].pose.position.isApprox(Vec3(1.25, -2, 1.15), 1e-12));
  // A thin L whose single grid point (its bounding-box centre) lies outside it also keeps one.
  const Polygon sliver(
      {{0, 0, 0}, {0.9, 0, 0}, {0.9, 0, 0.1}, {0.1, 0, 0.1}, {0.1, 0, 0.5}, {0, 0, 0.5}});
  const GlobalViewPlan one = plan_global_views(sliver, CameraModel(), PlatformLimits::aerial());
  ASSERT_EQ(one.views.size(), 1u);
  EXPECT_TRUE(one.views[0].target.isApprox(sliver.centroid(), 1e-12));
}

TEST(GlobalViewPlan, PoseInCollisionIsMovedAlongTheNormalOrDropped) {
  // An obstacle of radius 0.3 m around the first pose's position.
  const GlobalViewPlan free_plan =
      plan_global_views(kWall, CameraModel(), PlatformLimits::aerial());
  const Vec3 blocked = free_plan.views[0].pose.position;
  ViewPlanOptions options;
  options.is_free = [&](const Vec3& p) { return p.y() < 0.0 && (p - blocked).norm() > 0.3; };
  const GlobalViewPlan plan =
      plan_global_views(kWall, CameraModel(), PlatformLimits::aerial(), options);
  ASSERT_EQ(plan.views.size(), 70u);
  EXPECT_TRUE(plan.views[0].moved);
  // Steps of 0.1 d_view along +n: 0.2 m is still inside, 0.4 m is free.
  EXPECT_TRUE(plan.views[0].pose.position.isApprox(blocked + Vec3(0, -0.4, 0), 1e-12));
  EXPECT_EQ(plan.views[0].lost_coverage, 0.0);  // farther away: the footprint grows
  EXPECT_FALSE(plan.views[1].moved);
  EXPECT_TRUE(plan.dropped.empty());

  ViewPlanOptions walled;
  walled.is_free = [](const Vec3& p) { return p.y() < -3.0; };  // nothing within 1 m of poses
  const GlobalViewPlan none =
      plan_global_views(kWall, CameraModel(), PlatformLimits::aerial(), walled);
  EXPECT_TRUE(none.views.empty());
  EXPECT_EQ(none.dropped.size(), 70u);
}

TEST(GlobalViewPlan, RejectsInvalidInputNamingTheField) {
  ViewPlanOptions options;
  options.floor_z = std::numeric_limits<double>::quiet_NaN();
  expect_invalid(
      [&] { (void)plan_global_views(kWall, CameraModel(), PlatformLimits::aerial(), options); },
      "floor_z");
  PlatformLimits bad = PlatformLimits::quadruped();
  bad.max_speed = 0.0;
  expect_invalid([&] { (void)plan_global_views(kWall, CameraModel(), bad); }, "max_speed");
  // A grid far too fine for the ROI (before: an out-of-range float-to-int cast at 1e-300).
  for (const double d_view : {1e-5, 1e-300}) {
    expect_invalid(
        [&] {
          (void)plan_global_views(kWall, CameraModel(69.5, 45.0, d_view, 0.6, 0.6),
                                  PlatformLimits::aerial());
        },
        "exceeds the limit of 10000000");
  }
  expect_invalid(
      [] {
        (void)plan_global_views(kWall, CameraModel(69.5, 45.0, 2.0, 0.999999, 0.999999),
                                PlatformLimits::aerial());
      },
      "grid spacing");
  expect_invalid([] { (void)viewing_direction(kWall, {}); }, "non-empty view plan");
  expect_invalid(
      [] {
        (void)viewing_direction(kWall, {ViewPose{Vec3(NAN, 0, 0), 0.0}});
      },
      "view plan pose 0");
}

}  // namespace
}  // namespace adit::core
