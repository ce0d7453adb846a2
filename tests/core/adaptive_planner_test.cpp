#include "adit/core/adaptive_planner.hpp"

#include "core_test_helpers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace adit::core {
namespace {

using test::expect_invalid;

constexpr double kPi = std::numbers::pi;
const CameraModel kCamera;

// Z*: ten poses 2 m in front of the historical wall y = 0, camera at 1 m.
PoseSequence wall_tour() { return test::wall_poses(0, 10, 1.0); }

// Ticks with ideal tracking (the robot reaches the first pose of the chosen path each tick)
// until the task completes; returns every tick's result.
std::vector<TickResult> run(AdaptivePlanner& planner, const NearestPointQuery& cloud,
                            int max_ticks) {
  std::vector<TickResult> ticks;
  ViewPose robot = planner.tour().front();
  for (int i = 0; i < max_ticks && !planner.complete(); ++i) {
    ticks.push_back(planner.tick(robot, 0.0, cloud));
    if (!ticks.back().path.empty()) robot = ticks.back().path.front();
  }
  return ticks;
}

TEST(AdaptivePlanner, NominalWallKeepsTheGlobalPlanAndVisitsEveryPose) {
  const KdTreeCloud cloud(test::wall_scene(0.0, -3.0, 14.0, 3.0, 0.05, 4.0));
  AdaptivePlanner planner(wall_tour(), kCamera, PlatformLimits::quadruped(), Vec3(0, 1, 0));
  const std::vector<TickResult> ticks = run(planner, cloud, 30);
  ASSERT_TRUE(planner.complete());
  EXPECT_EQ(ticks.back().views_visited, 10u);
  EXPECT_TRUE(
      std::all_of(planner.visited().begin(), planner.visited().end(), [](bool v) { return v; }));
  const TickResult& first = ticks.front();
  EXPECT_EQ(first.global_segment.size(), 8u);
  EXPECT_EQ(first.local_path.size(), 8u);
  EXPECT_EQ(first.segment_indices.front(), 1u);  // the robot stands on pose 0
  EXPECT_NEAR(*first.viewing_distance, 2.0, 1e-12);
  for (const TickResult& t : ticks) {
    EXPECT_EQ(t.mode, TrackingMode::kGlobal);
    EXPECT_LT(t.gamma_s, 0.5);
    EXPECT_LT(t.gamma_s, 0.05);
    if (!t.global_segment.empty()) {
      EXPECT_TRUE(t.path.front().position.isApprox(t.global_segment.front().position, 1e-12));
    }
  }
}

TEST(AdaptivePlanner, RecedingWallSwitchesToTheLocalPathAndAlignsTheGlobalSegment) {
  // The surface moved back 1.5 m since the historical map the tour was planned on.
  const KdTreeCloud cloud(test::wall_scene(1.5, -3.0, 14.0, 3.0, 0.05, 5.5));
  AdaptivePlanner planner(wall_tour(), kCamera, PlatformLimits::quadruped(), Vec3(0, 1, 0));
  const TickResult first = planner.tick(planner.tour().front(), 0.0, cloud);
  EXPECT_NEAR(*first.viewing_distance, 3.5, 1e-12);
  ASSERT_EQ(first.local_path.size(), 8u);
  EXPECT_GT(first.gamma_s, 0.5);
  EXPECT_EQ(first.mode, TrackingMode::kAdaptive);
  EXPECT_EQ(first.alignment_kind, AlignmentKind::kYawOnly);
  // The local path closes the 1.5 m offset at once; the first step also stretches sideways.
  EXPECT_NEAR(first.local_path.front().position.y(), -0.5, 1e-12);
  EXPECT_NEAR(first.local_path.front().position.x(), 1.75 * test::paper_spacing_u(), 1e-9);
  ASSERT_EQ(first.path.size(), first.local_path.size());
  EXPECT_TRUE(first.path.front().position.isApprox(first.local_path.front().position));
  // The aligned global segment lies on the local path.
  EXPECT_GT(first.rmse_before, 1.5);
  EXPECT_LT(first.rmse_after, 0.02);
  for (std::size_t i = 0; i < first.local_path.size(); ++i) {
    EXPECT_LT((first.aligned_segment[i].position - first.local_path[i].position).norm(), 0.05) << i;
    EXPECT_NEAR(first.aligned_segment[i].yaw, kPi / 2, 1e-3);
  }

  // Tracking the local path completes the task through the aligned poses.
  AdaptivePlanner tracked(wall_tour(), kCamera, PlatformLimits::quadruped(), Vec3(0, 1, 0));
  const std::vector<TickResult> ticks = run(tracked, cloud, 30);
  ASSERT_TRUE(tracked.complete());
  EXPECT_LE(ticks.size(), 12u);
  for (std::size_t i = 1; i < ticks.size(); ++i) {
    EXPECT_EQ(ticks[i].mode, TrackingMode::kAdaptive) << i;
    if (!ticks[i].prediction_too_short && !ticks[i].complete) {
      EXPECT_GT(ticks[i].gamma_s, 0.5) << i;
      ASSERT_TRUE(ticks[i].viewing_distance.has_value()) << i;
      EXPECT_NEAR(*ticks[i].viewing_distance, 2.0, 0.03) << i;  // offset closed (5 cm cloud)
    }
  }
}

TEST(AdaptivePlanner, AerialRecedingWallFallsBackToTranslationForACollinearSegment) {
  const KdTreeCloud cloud(test::wall_scene(1.5, -3.0, 14.0, 3.0, 0.05));
  AdaptivePlanner planner(wall_tour(), kCamera, PlatformLimits::aerial(), Vec3(0, 1, 0));
  const TickResult t = planner.tick(planner.tour().front(), 0.0, cloud);
  EXPECT_EQ(t.mode, TrackingMode::kAdaptive);
  EXPECT_EQ(t.alignment_kind, AlignmentKind::kTranslationOnly);
  EXPECT_LT(t.rmse_after, 0.02);
}

TEST(AdaptivePlanner, WithoutSurfaceInViewTheModeStaysAndTheGlobalSegmentIsTracked) {
  const KdTreeCloud empty({});
  AdaptivePlanner planner(wall_tour(), kCamera, PlatformLimits::quadruped(), Vec3(0, 1, 0));
  const TickResult t = planner.tick({Vec3(-1, -2, 1), kPi / 2}, 0.0, empty);
  EXPECT_TRUE(t.prediction_too_short);
  EXPECT_FALSE(t.viewing_distance.has_value());
  EXPECT_EQ(t.mode, TrackingMode::kGlobal);
  EXPECT_TRUE(t.local_path.empty());
  ASSERT_EQ(t.path.size(), 8u);
  EXPECT_TRUE(t.path.front().position.isApprox(wall_tour()[0].position));
  EXPECT_EQ(t.segment_indices.front(), 0u);
}

TEST(AdaptivePlanner, PosesPassedOutOfOrderCountAsVisitedAndLeaveTheSegment) {
  const KdTreeCloud empty({});
  AdaptivePlanner planner(wall_tour(), kCamera, PlatformLimits::quadruped(), Vec3(0, 1, 0));
  const TickResult t =
      planner.tick({wall_tour()[3].position + Vec3(0.1, 0, 0), kPi / 2}, 0.0, empty);
  EXPECT_EQ(t.newly_visited, std::vector<std::size_t>{3});
  EXPECT_EQ(t.views_visited, 1u);
  EXPECT_EQ(planner.progress(), 0u);
  EXPECT_EQ(t.segment_indices, (std::vector<std::size_t>{0, 1, 2, 4, 5, 6, 7, 8}));
  EXPECT_TRUE(planner.visited()[3]);
}

TEST(AdaptivePlanner, RejectsInvalidInputNamingTheField) {
  AdaptiveOptions o;
  o.horizon = 0;
  expect_invalid(
      [&] { AdaptivePlanner(wall_tour(), kCamera, PlatformLimits::aerial(), Vec3(0, 1, 0), o); },
      "horizon");
  o = {};
  o.deviation_threshold = 1.0;
  expect_invalid(
      [&] { AdaptivePlanner(wall_tour(), kCamera, PlatformLimits::aerial(), Vec3(0, 1, 0), o); },
      "deviation_threshold");
  o = {};
  o.visit_tolerance = 0.0;
  expect_invalid(
      [&] { AdaptivePlanner(wall_tour(), kCamera, PlatformLimits::aerial(), Vec3(0, 1, 0), o); },
      "visit_tolerance");
  o = {};
  o.collinear_tolerance = -0.1;
  expect_invalid(
      [&] { AdaptivePlanner(wall_tour(), kCamera, PlatformLimits::aerial(), Vec3(0, 1, 0), o); },
      "collinear_tolerance");
  expect_invalid([] { AdaptivePlanner({}, kCamera, PlatformLimits::aerial(), Vec3(0, 1, 0)); },
                 "tour");
  expect_invalid(
      [] {
        AdaptivePlanner({{Vec3(NAN, 0, 0), 0.0}}, kCamera, PlatformLimits::aerial(), Vec3(0, 1, 0));
      },
      "tour pose 0");
  AdaptivePlanner planner(wall_tour(), kCamera, PlatformLimits::aerial(), Vec3(0, 1, 0));
  const KdTreeCloud empty({});
  expect_invalid([&] { (void)planner.tick({Vec3(0, 0, NAN), 0.0}, 0.0, empty); }, "robot position");
}

}  // namespace
}  // namespace adit::core
