// Registration between visits, change as moved surfaces, outlier removal (issue 15). The
// Jinchuan tests skip when ../shared/data is absent.

#include "adit/mapping/map_change.hpp"
#include "adit/mapping/map_import.hpp"
#include "adit/mapping/registration.hpp"
#include "synthetic_maps.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <random>

namespace adit::mapping {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

core::RigidTransform rotation_about(const Vec3& pivot, const Vec3& axis, double angle,
                                    const Vec3& shift) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  return core::RigidTransform{r, pivot - r * pivot + shift};
}

std::vector<Vec3> moved(const std::vector<Vec3>& points, const core::RigidTransform& t) {
  std::vector<Vec3> out;
  out.reserve(points.size());
  for (const Vec3& p : points) out.push_back(t.apply(p));
  return out;
}

double angle_deg(const Eigen::Matrix3d& r) { return Eigen::AngleAxisd(r).angle() / kDeg; }

Vec3 mean(const std::vector<Vec3>& points) {
  Vec3 s = Vec3::Zero();
  for (const Vec3& p : points) s += p;
  return s / static_cast<double>(points.size());
}

std::vector<Vec3> load(const std::filesystem::path& file) {
  return parse_pcd(read_file_bytes(file));
}

// ---- outlier removal ----------------------------------------------------------------------

TEST(Outliers, RemovesIsolatedPointsAndCountsThem) {
  std::vector<Vec3> cloud;
  for (int i = 0; i < 100; ++i) {
    for (int j = 0; j < 100; ++j) cloud.push_back(Vec3(0.1 * i, 0.1 * j, 0.0));
  }
  const std::vector<Vec3> strays{Vec3(2, 3, 4), Vec3(7, 1, -5), Vec3(20, 20, 0), Vec3(5, 5, 3)};
  cloud.insert(cloud.begin() + 500, strays.begin(), strays.end());
  const FilteredPoints f = remove_statistical_outliers(cloud);
  EXPECT_EQ(f.removed + f.points.size(), cloud.size());
  EXPECT_GE(f.removed, strays.size());
  EXPECT_LE(f.removed, strays.size() + 4U);  // at most the plane's four corners besides
  for (const Vec3& p : f.points) EXPECT_EQ(p.z(), 0.0);
  EXPECT_EQ(f.points[499], cloud[499]);  // input order kept
  EXPECT_EQ(f.points[500], cloud[504]);
  // A cloud of no more than `neighbours` points comes back whole; bad parameters throw.
  EXPECT_EQ(remove_statistical_outliers(strays).points.size(), strays.size());
  EXPECT_THROW(static_cast<void>(remove_statistical_outliers(cloud, OutlierFilter{0, 3.0})),
               std::invalid_argument);
  EXPECT_THROW(static_cast<void>(remove_statistical_outliers(cloud, OutlierFilter{8, -1.0})),
               std::invalid_argument);
}

// ---- registration -------------------------------------------------------------------------

TEST(Registration, RefusesWithAReason) {
  const std::vector<Vec3> tunnel = test::surface_cloud(test::tunnel_with_door(), 0.2);
  // Too few points.
  const std::vector<Vec3> few{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  const RegistrationResult r1 = register_points(few, tunnel);
  EXPECT_EQ(r1.status, RegistrationStatus::kTooFewPoints);
  EXPECT_NE(r1.reason.find("too few points"), std::string::npos) << r1.reason;
  // A cloud 200 m from the target: no correspondence at all.
  const std::vector<Vec3> far = moved(tunnel, {Eigen::Matrix3d::Identity(), Vec3(0, 200, 0)});
  const RegistrationResult r2 = register_points(far, tunnel);
  EXPECT_FALSE(r2.ok());
  EXPECT_FALSE(r2.reason.empty());
  // Half the source is not in the target: fitness below a strict bound.
  std::vector<Vec3> half = tunnel;
  const std::vector<Vec3> other = test::surface_cloud({Box{Vec3(0, 10, 0), Vec3(30, 14, 3)}}, 0.2);
  half.insert(half.end(), other.begin(), other.end());
  RegistrationOptions strict;
  strict.leaf_m = 0.2;
  strict.min_fitness = 0.9;
  const RegistrationResult r3 = register_points(half, tunnel, {}, strict);
  EXPECT_EQ(r3.status, RegistrationStatus::kLowFitness) << r3.reason;
  EXPECT_LT(r3.fitness, 0.9);
  EXPECT_GT(r3.fitness, 0.3);
  // Bad options and non-finite input throw.
  RegistrationOptions bad;
  bad.leaf_m = 0.0;
  EXPECT_THROW(static_cast<void>(register_points(tunnel, tunnel, {}, bad)), std::invalid_argument);
  std::vector<Vec3> nan = tunnel;
  nan[3].x() = std::nan("");
  EXPECT_THROW(static_cast<void>(register_points(nan, tunnel)), std::invalid_argument);
}

// The Jinchuan merge moved by a known 5 deg (about a tilted axis through its centroid) and 1 m
// is recovered within 0.5 deg and 0.05 m from the identity guess; the change between the map
// and the moved map, after registration, reports no region.
TEST(Jinchuan, KnownMotionIsRecoveredAndIsNoChange) {
  ADIT_REQUIRE_DATA(file, "maps/jinchuan_mine/21_all_25_all_downsampled.pcd");
  const std::vector<Vec3> merge = load(file);
  const Vec3 centre = mean(merge);
  const core::RigidTransform motion =
      rotation_about(centre, Vec3(0.2, -0.1, 1.0), 5.0 * kDeg, Vec3(0.6, -0.8, 0.0));
  ASSERT_NEAR((motion.apply(centre) - centre).norm(), 1.0, 1e-9);
  const std::vector<Vec3> visit = moved(merge, motion);
  const RegistrationResult r = register_points(visit, merge);
  ASSERT_TRUE(r.ok()) << r.reason;
  // r.transform should undo `motion`: the residual motion is the error.
  const Eigen::Matrix3d residual = r.transform.rotation * motion.rotation;
  EXPECT_LT(angle_deg(residual), 0.5);
  EXPECT_LT((r.transform.apply(motion.apply(centre)) - centre).norm(), 0.05);
  EXPECT_GT(r.fitness, 0.95);
  EXPECT_LT(r.rmse_m, 0.15);  // the two downsamplings differ: measured 0.11 m

  const OccupancyMap before = map_from_points(merge, 0.5);
  const OccupancyMap after = map_from_points(visit, 0.5);
  const MapChange change = compare_maps(before, after, r.transform);
  EXPECT_TRUE(change.regions.empty()) << change.regions[0].describe();
  // Without registration the whole map is "changed" (issue 15).
  const MapChange unregistered = compare_maps(before, after);
  EXPECT_GT(unregistered.became_free + unregistered.became_occupied, 1000U);
}

// The raw scan of a later visit (its own frame, 239,171 points) registers onto the merge from
// the identity guess: both surveys start at the decline's portal, so their frames differ by
// 3.7 deg (mostly roll/pitch: yaw -0.7 deg) and 1.0 m; a 12-yaw global search finds the same.
TEST(Jinchuan, RawScanOfALaterVisitRegistersOntoTheMerge) {
  ADIT_REQUIRE_DATA(merge_file, "maps/jinchuan_mine/21_all_25_all_downsampled.pcd");
  ADIT_REQUIRE_DATA(scan_file, "maps/jinchuan_mine/2025-05-13-10-25-38.pcd");
  const std::vector<Vec3> merge = load(merge_file);
  const std::vector<Vec3> scan = load(scan_file);
  const RegistrationResult r = register_points(scan, merge);
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_GT(r.fitness, 0.78);  // measured 0.805 of 37,904 scan points within 0.5 m
  EXPECT_LT(r.rmse_m, 0.34);   // measured 0.32 m
  EXPECT_NEAR(angle_deg(r.transform.rotation), 3.7, 0.3);

  const OccupancyMap before = map_from_points(merge, 0.5);
  const OccupancyMap after = map_from_points(scan, 0.5);
  const MapChange change = compare_maps(before, after, r.transform);
  // Measured: 15 regions, 72 m^2 in all, the largest 28 m^2 of surface 2.4 m out of the floor
  // near the portal (x 6.5-19, y 0-8.5: equipment or a muck pile), the others 1-10 m^2 of wall
  // and roof 1.5-2.5 m apart; 189 + 136 changed voxels of the scan's 38,422.
  double area = 0.0;
  for (const ChangedRegion& g : change.regions) {
    area += g.area_m2;
    EXPECT_LT((g.box.max - g.box.min).maxCoeff(), 15.0) << g.describe();
  }
  EXPECT_LE(change.regions.size(), 20U);
  EXPECT_LT(area, 100.0);
  const std::size_t scanned = after.statistics().occupied_voxels;
  EXPECT_LT(change.became_occupied + change.became_free, scanned / 40);
}

// ---- change -------------------------------------------------------------------------------

// A synthetic drift whose end face (4 x 3 m at x = 20) is advanced by 1 m.
TEST(MapChange, AFaceMovedOneMetreIsOneRegionWithItsDisplacement) {
  constexpr double kRes = 0.2;
  const test::Openings drift{Box{Vec3(0.0, -2.0, 0.0), Vec3(20.05, 2.0, 3.0)}};
  const test::Openings advanced{Box{Vec3(0.0, -2.0, 0.0), Vec3(21.05, 2.0, 3.0)}};
  const OccupancyMap before = map_from_points(test::surface_cloud(drift, kRes / 2), kRes);
  const OccupancyMap after = map_from_points(test::surface_cloud(advanced, kRes / 2), kRes);
  const MapChange change = compare_maps(before, after);
  ASSERT_EQ(change.regions.size(), 1U);
  const ChangedRegion& face = change.regions[0];
  EXPECT_EQ(face.kind, ChangeKind::kBecameFree);
  EXPECT_NEAR(face.displacement_m, 1.0, 0.1);
  EXPECT_GT(face.direction.x(), 0.95);  // back, into the rock, along +x
  EXPECT_NEAR(face.box.min.x(), 20.0, 0.25);
  EXPECT_NEAR(face.box.max.x(), 20.2, 0.25);
  // The face less a band the tolerance wide along the walls it meets.
  EXPECT_GT(face.area_m2, 4.0);
  EXPECT_LT(face.area_m2, 12.5);
  EXPECT_NEAR(face.volume_m3, face.area_m2 * face.displacement_m, 1e-9);
  EXPECT_NE(face.describe().find("back, into the rock (towards +x)"), std::string::npos)
      << face.describe();
}

TEST(MapChange, ShiftAndNoiseAreNoChange) {
  constexpr double kRes = 0.2;
  const std::vector<Vec3> cloud = test::surface_cloud(test::tunnel_with_door(), kRes / 2);
  const OccupancyMap before = map_from_points(cloud, kRes);
  // The same map shifted 0.1 m, not registered.
  const OccupancyMap shifted =
      map_from_points(moved(cloud, {Eigen::Matrix3d::Identity(), Vec3(0.1, 0.0, 0.0)}), kRes);
  const MapChange s = compare_maps(before, shifted);
  EXPECT_TRUE(s.regions.empty()) << s.regions[0].describe();
  // Re-scanned: other samples (every other point), 3 cm of noise on each axis.
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.03);
  std::vector<Vec3> rescan;
  for (std::size_t i = 0; i < cloud.size(); i += 2) {
    rescan.push_back(cloud[i] + Vec3(noise(rng), noise(rng), noise(rng)));
  }
  const MapChange n = compare_maps(before, map_from_points(rescan, kRes));
  EXPECT_TRUE(n.regions.empty()) << n.regions[0].describe();
  EXPECT_NEAR(n.tolerance_m, kRes * std::sqrt(3.0) + 0.15, 1e-12);
  // Resolutions must agree; options must be sane.
  EXPECT_THROW(static_cast<void>(compare_maps(before, OccupancyMap(0.1))), std::invalid_argument);
  ChangeOptions bad;
  bad.sensor_sigma_m = -1.0;
  EXPECT_THROW(static_cast<void>(compare_maps(before, before, {}, bad)), std::invalid_argument);
}

}  // namespace
}  // namespace adit::mapping
