#include "adit/core/camera.hpp"
#include "adit/core/checksum.hpp"
#include "adit/core/geometry.hpp"
#include "adit/core/mission.hpp"
#include "adit/core/platform.hpp"
#include "adit/core/polygon.hpp"

#include "core_test_helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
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

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Valid records of each kind: validate() accepts them as they are.
core::ProgressSample valid_progress() {
  core::ProgressSample s;
  s.robot_id = "r1";
  s.assignment_id = "a-1";
  s.epoch = 3;
  s.seq = 7;
  s.stamp_s = 12.5;
  s.gamma_s = 0.25;
  s.viewing_distance = 2.0;
  s.viewing_distance_error = 0.5;
  s.utility = 0.7;
  s.rmse_before = 0.3;
  s.rmse_after = 0.1;
  s.path_length = 4.0;
  return s;
}

core::TaskResult valid_result() {
  core::TaskResult r;
  r.robot_id = "r1";
  r.assignment_id = "a-1";
  r.epoch = 3;
  r.duration_s = 30.0;
  r.path_length = 40.0;
  r.views_planned = 10;
  r.mean_utility = 0.6;
  r.min_utility = 0.2;
  r.rms_distance_error = 0.1;
  r.adaptive_share = 0.5;
  return r;
}

TEST(RecordValidate, ProgressRejectsEachBadFieldNamingItAndTheAcceptedRange) {
  EXPECT_NO_THROW(valid_progress().validate());
  auto p = valid_progress();
  p.viewing_distance = kNan;  // no surface in view
  p.viewing_distance_error = kNan;
  p.utility = kNan;  // no valid pixel
  p.gamma_s = 0.0;
  EXPECT_NO_THROW(p.validate());

  const auto bad = [](const std::function<void(core::ProgressSample&)>& change,
                      const std::string& needle) {
    auto s = valid_progress();
    change(s);
    expect_invalid([&] { s.validate(); }, needle);
  };
  bad([](auto& s) { s.robot_id.clear(); }, "ProgressSample.robot_id must not be empty");
  bad([](auto& s) { s.assignment_id.clear(); }, "ProgressSample.assignment_id");
  bad([](auto& s) { s.seq = kMaxCounter + 1; }, "ProgressSample.seq is 9223372036854775808");
  bad([](auto& s) { s.epoch = std::uint64_t{1} << 63; }, "at most 9223372036854775807");
  bad([](auto& s) { s.stamp_s = kNan; }, "ProgressSample.stamp_s must be finite and >= 0");
  bad([](auto& s) { s.stamp_s = -1.0; }, "ProgressSample.stamp_s");
  bad([](auto& s) { s.pose.position.x() = kNan; }, "ProgressSample.pose.position");
  bad([](auto& s) { s.pose.yaw = kInf; }, "ProgressSample.pose.yaw must be finite");
  bad([](auto& s) { s.gamma_s = 1.0; }, "ProgressSample.gamma_s must be in [0, 1)");
  bad([](auto& s) { s.gamma_s = kNan; }, "ProgressSample.gamma_s");
  bad([](auto& s) { s.utility = 1.5; }, "ProgressSample.utility must be in [0, 1] or NaN");
  bad([](auto& s) { s.viewing_distance = -2.0; }, "ProgressSample.viewing_distance must be");
  bad([](auto& s) { s.viewing_distance_error = kInf; }, "viewing_distance_error");
  bad([](auto& s) { s.rmse_before = kNan; }, "ProgressSample.rmse_before must be finite");
  bad([](auto& s) { s.rmse_after = -0.1; }, "ProgressSample.rmse_after");
  bad([](auto& s) { s.path_length = kInf; }, "ProgressSample.path_length");
  bad([](auto& s) { s.coverage = 1.1; }, "ProgressSample.coverage must be in [0, 1] or NaN");
  bad([](auto& s) { s.gsd_mm = -1.0; }, "ProgressSample.gsd_mm must be finite and >= 0, or NaN");
}

TEST(RecordValidate, StateInfoAssignmentCommandAckRejectEachBadField) {
  core::RobotState st;
  st.robot_id = "r1";
  st.stamp_s = 1.0;
  st.battery = 0.5;
  EXPECT_NO_THROW(st.validate());
  st.battery = 1.5;
  expect_invalid([&] { st.validate(); }, "RobotState.battery must be in [0, 1]");
  st.battery = kNan;
  expect_invalid([&] { st.validate(); }, "RobotState.battery");
  st.battery = 1.0;
  st.pose.yaw = kNan;
  expect_invalid([&] { st.validate(); }, "RobotState.pose.yaw");
  st.pose.yaw = 0.0;
  st.stamp_s = -kInf;
  expect_invalid([&] { st.validate(); }, "RobotState.stamp_s");
  st.stamp_s = 0.0;
  st.epoch = kMaxCounter + 1;
  expect_invalid([&] { st.validate(); }, "RobotState.epoch");
  st.epoch = kMaxCounter;
  EXPECT_NO_THROW(st.validate());

  core::RobotInfo info;
  info.robot_id = "r1";
  EXPECT_NO_THROW(info.validate());
  info.limits.max_speed = kNan;
  expect_invalid([&] { info.validate(); }, "max_speed");
  info.limits.max_speed = 1.0;
  info.robot_id.clear();
  expect_invalid([&] { info.validate(); }, "RobotInfo.robot_id must not be empty");

  core::Assignment a;
  a.robot_id = "r1";
  a.assignment_id = "a-1";
  a.epoch = 1;
  EXPECT_NO_THROW(a.validate()) << "the plan is the agent's to refuse, not the record's";
  a.epoch = std::uint64_t{1} << 63;
  expect_invalid([&] { a.validate(); }, "Assignment.epoch is 9223372036854775808");
  a.epoch = 1;
  a.assignment_id.clear();
  expect_invalid([&] { a.validate(); }, "Assignment.assignment_id must not be empty");

  core::Command c;
  c.robot_id = "r1";
  EXPECT_NO_THROW(c.validate());
  c.epoch = kMaxCounter + 1;
  expect_invalid([&] { c.validate(); }, "Command.epoch");
  c.epoch = 0;
  c.command_id = kMaxCounter + 1;
  expect_invalid([&] { c.validate(); }, "Command.command_id");

  core::CommandAck ack;
  expect_invalid([&] { ack.validate(); }, "CommandAck.robot_id must not be empty");
  ack.robot_id = "r1";
  EXPECT_NO_THROW(ack.validate());
  ack.command_id = kMaxCounter + 1;
  expect_invalid([&] { ack.validate(); }, "CommandAck.command_id");
}

TEST(RecordValidate, ResultRejectsEachBadFieldAndChecksItsDroppedViews) {
  EXPECT_NO_THROW(valid_result().validate());
  auto nan = valid_result();
  nan.mean_utility = kNan;  // no inspection tick
  nan.min_utility = kNan;
  nan.rms_distance_error = kNan;
  nan.coverage_at_spec = kNan;  // no view taken
  nan.mean_gsd_mm = kNan;
  nan.max_gsd_mm = kNan;
  nan.settle_time_s = kNan;  // never settled
  nan.steady_rms_error = kNan;
  EXPECT_NO_THROW(nan.validate());

  const auto bad = [](const std::function<void(core::TaskResult&)>& change,
                      const std::string& needle) {
    auto r = valid_result();
    change(r);
    expect_invalid([&] { r.validate(); }, needle);
  };
  bad([](auto& r) { r.robot_id.clear(); }, "TaskResult.robot_id");
  bad([](auto& r) { r.assignment_id.clear(); }, "TaskResult.assignment_id");
  bad([](auto& r) { r.epoch = kMaxCounter + 1; }, "TaskResult.epoch");
  bad([](auto& r) { r.duration_s = kNan; }, "TaskResult.duration_s must be finite and >= 0");
  bad([](auto& r) { r.path_length = -1.0; }, "TaskResult.path_length");
  bad([](auto& r) { r.mean_utility = 2.0; }, "TaskResult.mean_utility must be in [0, 1] or NaN");
  bad([](auto& r) { r.min_utility = -0.5; }, "TaskResult.min_utility");
  bad([](auto& r) { r.rms_distance_error = kInf; }, "TaskResult.rms_distance_error");
  bad([](auto& r) { r.adaptive_share = kNan; }, "TaskResult.adaptive_share must be in [0, 1]");
  bad([](auto& r) { r.views_dropped = 1; }, "views_dropped is 1");
  bad([](auto& r) { r.coverage_at_spec = -0.1; }, "TaskResult.coverage_at_spec must be in [0, 1]");
  bad([](auto& r) { r.mean_gsd_mm = kInf; }, "TaskResult.mean_gsd_mm");
  bad([](auto& r) { r.max_gsd_mm = -2.0; }, "TaskResult.max_gsd_mm");
  bad([](auto& r) { r.settle_time_s = -1.0; }, "TaskResult.settle_time_s");
  bad([](auto& r) { r.steady_rms_error = kInf; }, "TaskResult.steady_rms_error");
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
