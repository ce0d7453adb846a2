#include "adit/core/camera.hpp"
#include "adit/core/checksum.hpp"
#include "adit/core/geometry.hpp"
#include "adit/core/mission.hpp"
#include "adit/core/platform.hpp"
#include "adit/core/polygon.hpp"

#include "core_test_helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace adit::core {
namespace {

using test::expect_invalid;

const std::vector<Vec3> kWall{{0, 0, 0}, {10, 0, 0}, {10, 0, 4}, {0, 0, 4}};

TEST(Polygon, VerticalWallHasNewellNormalAreaAndCentroid) {
  const Polygon p(kWall);
  EXPECT_NEAR(p.area(), 40.0, 1e-12);
  EXPECT_TRUE(p.normal().isApprox(Vec3(0, -1, 0), 1e-12)) << p.normal().transpose();
  EXPECT_TRUE(p.centroid().isApprox(Vec3(5, 0, 2), 1e-12)) << p.centroid().transpose();
}

TEST(Polygon, LShapeCentroidIsAreaWeighted) {
  // L of a 2x1 and a 1x1 square in the floor plane.
  const Polygon p({{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}});
  EXPECT_NEAR(p.area(), 3.0, 1e-12);
  EXPECT_NEAR(p.centroid().x(), (2.0 * 1.0 + 1.0 * 0.5) / 3.0, 1e-12);
  EXPECT_NEAR(p.centroid().y(), (2.0 * 0.5 + 1.0 * 1.5) / 3.0, 1e-12);
}

TEST(Polygon, RejectsEachInvalidInputNamingIt) {
  expect_invalid([] { Polygon({{0, 0, 0}, {1, 0, 0}}); }, "at least 3 vertices");
  expect_invalid([] { Polygon({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}); }, "degenerate");
  expect_invalid(
      [] {
        Polygon({{0, 0, 0}, {1, 0, 0}, {1, std::numeric_limits<double>::quiet_NaN(), 1}});
      },
      "vertex 2");
  expect_invalid([] { Polygon({{0, 0, 0}, {4, 0, 0}, {4, 0, 4}, {0, 1, 4}}); }, "not planar");
  // Bow-tie.
  expect_invalid(
      [] {
        Polygon({{0, 0, 0}, {1, 0, 1}, {1, 0, 0}, {0, 0, 1}});
      },
      "self-intersecting");
}

TEST(CameraModel, PaperDefaultsAndFootprint) {
  const CameraModel c;
  EXPECT_NEAR(c.alpha_deg(), 69.5, 1e-12);
  EXPECT_NEAR(c.footprint_width(2.0), 4.0 * std::tan(69.5 / 2.0 * std::numbers::pi / 180.0), 1e-12);
  EXPECT_NEAR(c.footprint_height(2.0), 4.0 * std::tan(22.5 * std::numbers::pi / 180.0), 1e-12);
}

TEST(CameraModel, RejectsOutOfRangeFieldsNamingTheAcceptedRange) {
  expect_invalid([] { CameraModel(0.0, 45, 2, 0.6, 0.6); }, "(0, 180)");
  expect_invalid([] { CameraModel(69.5, 180, 2, 0.6, 0.6); }, "beta");
  expect_invalid([] { CameraModel(69.5, 45, 0, 0.6, 0.6); }, "d_view");
  expect_invalid([] { CameraModel(69.5, 45, 2, 1.0, 0.6); }, "[0, 1)");
  expect_invalid([] { CameraModel(69.5, 45, 2, 0.6, -0.1); }, "gamma_V");
}

TEST(PlatformLimits, ValidateNamesTheBadField) {
  auto p = PlatformLimits::quadruped();
  EXPECT_NO_THROW(p.validate());
  p.max_speed = -1;
  expect_invalid([&] { p.validate(); }, "max_speed");
  p = PlatformLimits::quadruped();
  p.camera_z_min = 2.0;
  expect_invalid([&] { p.validate(); }, "camera_z_min");
  // A drone's camera band is finite too (the collision checks' regions are built from it).
  p = PlatformLimits::aerial();
  EXPECT_NO_THROW(p.validate());
  EXPECT_LE(p.camera_z_max, PlatformLimits::kMaxCameraZ);
  p.camera_z_max = 1e9;
  expect_invalid([&] { p.validate(); }, "camera_z_max <= 100");
  p = PlatformLimits::aerial();
  p.camera_z_min = -1e9;
  expect_invalid([&] { p.validate(); }, "0 <= camera_z_min");
  EXPECT_EQ(platform_kind_from_string("aerial"), PlatformKind::kAerial);
  expect_invalid([] { (void)platform_kind_from_string("boat"); }, "ground, aerial");
}

TEST(Geometry, PathLengthWrapAngleAndValidation) {
  EXPECT_DOUBLE_EQ(path_length({{0, 0, 0}, {3, 4, 0}, {3, 4, 1}}), 6.0);
  EXPECT_NEAR(wrap_angle(3 * std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(wrap_angle(-std::numbers::pi / 2 - 4 * std::numbers::pi), -std::numbers::pi / 2,
              1e-12);
  expect_invalid([] { require_valid_path({}, "global path"); }, "global path");
  expect_invalid([] { require_valid_path({{0, 0, INFINITY}}, "local path"); }, "local path[0]");
}

TEST(DroppedViews, CountReasonAndPlanIndexAreChecked) {
  core::TaskResult r;
  r.views_planned = 10;
  r.dropped = {{3, core::DropReason::kInCollision, "in collision"},
               {9, core::DropReason::kNoProgress, ""}};
  r.views_dropped = 2;
  EXPECT_NO_THROW(core::check_dropped_views(r));
  r.views_dropped = 1;
  expect_invalid([&] { core::check_dropped_views(r); }, "views_dropped is 1");
  r.views_dropped = 2;
  r.dropped[1].plan_index = 10;
  expect_invalid([&] { core::check_dropped_views(r); }, "plan_index 10");
  r.dropped[1].plan_index = 9;
  r.dropped[0].reason = static_cast<core::DropReason>(9);
  expect_invalid([&] { core::check_dropped_views(r); }, "DropReason");
}

TEST(ObservedMapId, RoundTripsAndRejectsOtherIds) {
  const core::ObservedMapId parts{"mine/level-2", "spot-1", "mission-7/task-3"};
  const std::string id = core::observed_map_id(parts);
  EXPECT_EQ(id, "mine/level-2/observed/spot-1/mission-7/task-3");
  const auto back = core::parse_observed_map_id(id);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->map_id, parts.map_id);
  EXPECT_EQ(back->robot_id, parts.robot_id);
  EXPECT_EQ(back->assignment_id, parts.assignment_id);
  for (const char* other : {"mine", "mine/observed", "/observed/r/a", "mine/observed/r",
                            "mine/observed/r/", "mine/observed//a"}) {
    EXPECT_FALSE(core::parse_observed_map_id(other)) << other;
  }
}

TEST(Checksum, KnownFnv1aValuesAndSensitivityToOneBit) {
  EXPECT_EQ(checksum64({}), 0xcbf29ce484222325ULL);
  const std::vector<std::uint8_t> a{'a'};
  EXPECT_EQ(checksum64(a), 0xaf63dc4c8601ec8cULL);
  std::vector<std::uint8_t> blob(4096, 7);
  const auto before = checksum64(blob);
  blob[1000] ^= 1;
  EXPECT_NE(checksum64(blob), before);
}

}  // namespace
}  // namespace adit::core
