// Coverage at spec (METHOD.md §6) on analytic depth images of a plane, and the split of the
// viewing-distance error into transient and steady state.

#include "adit/core/inspection_quality.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

namespace {

using adit::core::CameraModel;
using adit::core::CoverageGrid;
using adit::core::CoverageSpec;
using adit::core::DepthImage;
using adit::core::DistanceErrorSample;
using adit::core::InspectionQuality;
using adit::core::Polygon;
using adit::core::split_distance_error;
using adit::core::SurfaceSample;
using adit::core::Vec3;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The paper's camera as the simulator renders it: 69.5 x 45 deg, 160 x 100 px.
DepthImage blank_image() {
  DepthImage im;
  im.width = 160;
  im.height = 100;
  im.fx = 80.0 / std::tan(69.5 / 2.0 * std::numbers::pi / 180.0);
  im.fy = 50.0 / std::tan(45.0 / 2.0 * std::numbers::pi / 180.0);
  im.cx = 79.5;
  im.cy = 49.5;
  im.depth.assign(160 * 100, 0.0F);
  return im;
}

// Optical frame at `at` looking along the horizontal unit `forward` (x right, y down).
Eigen::Isometry3d looking(const Vec3& at, const Vec3& forward) {
  const Vec3 right = forward.cross(Vec3::UnitZ()).normalized();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = right;
  pose.linear().col(1) = -Vec3::UnitZ();
  pose.linear().col(2) = forward;
  pose.translation() = at;
  return pose;
}

// Depth image of the plane through `p0` with normal `n` seen from `pose`, with Gaussian noise.
DepthImage render_plane(const Eigen::Isometry3d& pose, const Vec3& p0, const Vec3& n,
                        double noise_std = 0.0, unsigned seed = 1) {
  DepthImage im = blank_image();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_std > 0.0 ? noise_std : 1.0);
  for (int v = 0; v < im.height; ++v) {
    for (int u = 0; u < im.width; ++u) {
      const Vec3 d = pose.linear() * Vec3((u - im.cx) / im.fx, (v - im.cy) / im.fy, 1.0);
      const double den = n.dot(d);
      if (std::abs(den) < 1e-9) continue;
      double z = n.dot(p0 - pose.translation()) / den;
      if (z <= 0.0 || z > 10.0) continue;
      if (noise_std > 0.0) z += noise_std * noise(rng);
      im.depth[static_cast<std::size_t>(v * im.width + u)] = static_cast<float>(z);
    }
  }
  return im;
}

// A w x h rectangle in the plane x = `x`, centred on (x, 0, 1.5), facing +x.
Polygon wall_roi(double x, double w, double h) {
  return Polygon({{x, -w / 2, 1.5 - h / 2},
                  {x, w / 2, 1.5 - h / 2},
                  {x, w / 2, 1.5 + h / 2},
                  {x, -w / 2, 1.5 + h / 2}});
}

TEST(CoverageSpec, RejectsEachFieldOutOfRange) {
  const auto refused = [](auto change, const char* name) {
    CoverageSpec s;
    change(s);
    try {
      s.validate();
      ADD_FAILURE() << name << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  refused([](CoverageSpec& s) { s.distance_tolerance = 0.0; }, "distance_tolerance");
  refused([](CoverageSpec& s) { s.max_incidence_deg = 90.0; }, "max_incidence_deg");
  refused([](CoverageSpec& s) { s.max_gsd_factor = 0.9; }, "max_gsd_factor");
  refused([](CoverageSpec& s) { s.cell_size = kNaN; }, "cell_size");
  refused([](CoverageSpec& s) { s.depth_search = -1.0; }, "depth_search");
  EXPECT_NO_THROW(CoverageSpec{}.validate());
}

TEST(CoverageGrid, CellsTileThePolygonAndItsPrismOnly) {
  // A right triangle of legs 2 m: 2 m^2, 800 cells of 5 cm (within the cut diagonal's cells).
  const Polygon tri({{0, 0, 0}, {2, 0, 0}, {0, 2, 0}});
  const CoverageGrid g(tri, 0.05, 0.5);
  EXPECT_NEAR(double(g.size()), 800.0, 25.0);
  EXPECT_TRUE(g.cell_of({0.2, 0.2, 0.4}));
  EXPECT_FALSE(g.cell_of({0.2, 0.2, 0.6})) << "beyond the depth searched";
  EXPECT_FALSE(g.cell_of({1.5, 1.5, 0.0})) << "outside the triangle";
  EXPECT_FALSE(g.cell_of({-0.1, 0.5, 0.0}));
  EXPECT_NE(*g.cell_of({0.21, 0.2, 0.0}), *g.cell_of({0.31, 0.2, 0.0}));
  EXPECT_THROW(CoverageGrid(tri, 0.0, 0.5), std::invalid_argument);
  EXPECT_THROW(CoverageGrid(tri, 1e-4, 0.5), std::invalid_argument) << "too many cells";
}

TEST(GroundSamplingDistance, IsDepthOverFocalEverywhereOnAWallSeenHeadOn) {
  const double f = 100.0;
  // Off axis by phi on a wall head-on: the incidence is phi too.
  for (const double phi : {0.0, 0.3, 0.6}) {
    SurfaceSample s;
    s.depth = 2.0;
    s.cos_off_axis = std::cos(phi);
    s.cos_incidence = std::cos(phi);
    EXPECT_NEAR(adit::core::ground_sampling_distance(s, f), 0.02, 1e-12);
  }
  SurfaceSample tilted;
  tilted.depth = 2.0;
  tilted.cos_incidence = 0.5;  // 60 deg: the footprint twice as large, sqrt(2) per side
  EXPECT_NEAR(adit::core::ground_sampling_distance(tilted, f), 0.02 * std::sqrt(2.0), 1e-12);
  tilted.cos_incidence = 0.0;
  EXPECT_TRUE(std::isinf(adit::core::ground_sampling_distance(tilted, f)));
}

TEST(InspectionQuality, AWallHeadOnAtDViewIsCoveredAtTheFocalGsd) {
  // 2 x 1.2 m ROI inside the 2.77 x 1.66 m footprint at 2 m, 5 mm depth noise.
  const Polygon roi = wall_roi(0.0, 2.0, 1.2);
  InspectionQuality q(roi, CameraModel{});
  const auto pose = looking({2.0, 0.0, 1.5}, -Vec3::UnitX());
  const auto& v =
      q.add_image(render_plane(pose, Vec3::Zero(), Vec3::UnitX(), 0.005), pose, 8.0, 1.0);
  EXPECT_GE(v.coverage, 0.97);
  EXPECT_EQ(q.coverage(), v.coverage);
  EXPECT_GT(v.in_spec_pixels, 0.95 * double(v.roi_pixels));
  const double planned_mm = 1000.0 * 2.0 / std::sqrt(blank_image().fx * blank_image().fy);
  EXPECT_NEAR(v.gsd_mm, planned_mm, 0.03 * planned_mm);
  EXPECT_NEAR(q.mean_gsd_mm(), v.gsd_mm, 1e-12);
  EXPECT_NEAR(q.max_gsd_mm(), v.gsd_mm, 1e-12);
  EXPECT_NEAR(v.stamp_s, 1.0, 0.0);
}

TEST(InspectionQuality, TooFarGrazingOrAsideSeesNothingAtSpec) {
  const Polygon roi = wall_roi(0.0, 2.0, 1.2);
  InspectionQuality q(roi, CameraModel{});
  // 1.3 m too far: seen, but not within spec; its GSD is 1.65 x the planned one.
  const auto far = looking({3.3, 0.0, 1.5}, -Vec3::UnitX());
  const auto& v = q.add_image(render_plane(far, Vec3::Zero(), Vec3::UnitX()), far, 8.0, 0.0);
  EXPECT_GT(v.roi_pixels, 1000U);
  EXPECT_EQ(v.in_spec_pixels, 0U);
  EXPECT_EQ(q.coverage(), 0.0);
  const double planned_mm = 1000.0 * 2.0 / std::sqrt(blank_image().fx * blank_image().fy);
  EXPECT_NEAR(v.gsd_mm / planned_mm, 3.3 / 2.0, 0.02);
  // At 2 m but at 60 deg to the wall: incidence beyond 45 deg.
  const Vec3 dir = -Vec3(std::cos(1.047), std::sin(1.047), 0.0);
  const auto slant = looking(Vec3(0.0, 0.0, 1.5) - 2.0 * dir, dir);
  EXPECT_EQ(q.add_image(render_plane(slant, Vec3::Zero(), Vec3::UnitX()), slant, 8.0, 0.0).coverage,
            0.0);
  // A wall 4 m aside of the ROI's prism: none of its pixels is in the ROI.
  const auto aside = looking({2.0, 8.0, 1.5}, -Vec3::UnitX());
  EXPECT_EQ(
      q.add_image(render_plane(aside, Vec3::Zero(), Vec3::UnitX()), aside, 8.0, 0.0).roi_pixels,
      0U);
  EXPECT_TRUE(std::isnan(q.views().back().gsd_mm));
  EXPECT_EQ(q.views().size(), 3U);
  EXPECT_EQ(q.coverage(), 0.0);
}

TEST(InspectionQuality, AFaceThatMovedBackIsCountedOnItsCellsAlongTheNormal) {
  // The ROI polygon at x = 0, the true face 1.3 m behind it (`receding`).
  const Polygon roi = wall_roi(0.0, 2.0, 1.2);
  const Vec3 face(-1.3, 0.0, 0.0);
  InspectionQuality q(roi, CameraModel{});
  const auto planned = looking({2.0, 0.0, 1.5}, -Vec3::UnitX());  // 3.3 m from the face
  EXPECT_EQ(q.add_image(render_plane(planned, face, Vec3::UnitX()), planned, 8.0, 0.0).coverage,
            0.0);
  const auto adapted = looking({0.7, 0.0, 1.5}, -Vec3::UnitX());  // 2 m from the face
  EXPECT_GE(
      q.add_image(render_plane(adapted, face, Vec3::UnitX(), 0.005), adapted, 8.0, 1.0).coverage,
      0.97);
  // Two half views add up: the union, not the sum.
  InspectionQuality halves(roi, CameraModel{});
  for (const double y : {-0.7, 0.7}) {
    const auto pose = looking({2.0, y, 1.5}, -Vec3::UnitX());
    (void)halves.add_image(render_plane(pose, Vec3::Zero(), Vec3::UnitX()), pose, 8.0, 0.0);
  }
  EXPECT_GE(halves.coverage(), 0.99);
  EXPECT_LT(halves.views()[0].coverage, 0.9);
  EXPECT_LT(halves.coverage(), halves.views()[0].coverage + halves.views()[1].coverage);
}

TEST(InspectionQuality, RejectsBadInput) {
  const Polygon roi = wall_roi(0.0, 2.0, 1.2);
  CoverageSpec bad;
  bad.cell_size = 0.0;
  EXPECT_THROW(InspectionQuality(roi, CameraModel{}, bad), std::invalid_argument);
  InspectionQuality q(roi, CameraModel{});
  DepthImage im = blank_image();
  im.depth.pop_back();
  EXPECT_THROW((void)q.add_image(im, Eigen::Isometry3d::Identity(), 8.0, 0.0),
               std::invalid_argument);
  EXPECT_THROW((void)q.add_image(blank_image(), Eigen::Isometry3d::Identity(), 0.0, 0.0),
               std::invalid_argument);
  EXPECT_THROW((void)q.add_samples({}, 0.0, Eigen::Isometry3d::Identity(), 0.0),
               std::invalid_argument);
  EXPECT_TRUE(q.views().empty());
  EXPECT_TRUE(std::isnan(q.mean_gsd_mm()));
}

TEST(SplitDistanceError, SettlesAtTheFirstSampleOfTheFinalRunBelowTheBand) {
  const std::vector<DistanceErrorSample> s{{10.0, 1.3}, {10.5, 0.2},  {11.0, 0.3}, {11.5, kNaN},
                                           {12.0, 0.1}, {12.5, 0.05}, {13.0, 0.02}};
  const auto p = split_distance_error(s, 0.25);
  EXPECT_DOUBLE_EQ(p.settle_time_s, 2.0);
  EXPECT_EQ(p.steady_samples, 3U);
  EXPECT_NEAR(p.steady_rms, std::sqrt((0.01 + 0.0025 + 0.0004) / 3.0), 1e-12);
}

TEST(SplitDistanceError, AllBelowSettlesAtOnceNeverBelowNever) {
  const std::vector<DistanceErrorSample> good{{0.0, 0.1}, {1.0, 0.1}};
  EXPECT_EQ(split_distance_error(good).settle_time_s, 0.0);
  EXPECT_NEAR(split_distance_error(good).steady_rms, 0.1, 1e-12);
  const std::vector<DistanceErrorSample> off{{0.0, 0.1}, {1.0, 1.3}};
  EXPECT_TRUE(std::isnan(split_distance_error(off).settle_time_s)) << "off at the end";
  EXPECT_TRUE(std::isnan(split_distance_error(off).steady_rms));
  EXPECT_EQ(split_distance_error(off).steady_samples, 0U);
  EXPECT_TRUE(std::isnan(split_distance_error({}).settle_time_s));
  const std::vector<DistanceErrorSample> blind{{0.0, 0.1}, {1.0, kNaN}};
  EXPECT_TRUE(std::isnan(split_distance_error(blind).settle_time_s)) << "NaN is not below";
  EXPECT_THROW((void)split_distance_error(good, 0.0), std::invalid_argument);
}

}  // namespace
