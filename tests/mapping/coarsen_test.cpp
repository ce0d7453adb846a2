// mapping::coarsened: the occupancy rule per coarse voxel (occupied over free over unknown), thin
// walls kept, drifts kept open, and distances over coarsened drifts against the fine ones'.

#include "adit/mapping/collision_checker.hpp"
#include "adit/mapping/occupancy_map.hpp"
#include "adit/mapping/pathway_graph.hpp"
#include "synthetic_maps.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <random>
#include <stdexcept>

namespace adit::mapping {
namespace {

constexpr double kFine = 0.1;
constexpr double kCoarse = 0.25;

// Free space 0..3 x 0..3 x 0..3 m at 0.1 m, cut at x = 1.55 by a wall one fine voxel thick.
OccupancyMap thin_wall() {
  OccupancyMap map(kFine);
  map.set_box(Box{Vec3(0.01, 0.01, 0.01), Vec3(2.99, 2.99, 2.99)}, Occupancy::kFree);
  map.set_box(Box{Vec3(1.51, 0.01, 0.01), Vec3(1.59, 2.99, 2.99)}, Occupancy::kOccupied);
  return map;
}

TEST(Coarsened, OccupiedWinsOverFreeAndUnknownStaysUnknown) {
  OccupancyMap map(kFine);
  map.set(Vec3(0.05, 0.05, 0.05), Occupancy::kFree);
  map.set(Vec3(0.15, 0.15, 0.15), Occupancy::kOccupied);   // same coarse voxel [0, 0.25)^3
  map.set(Vec3(0.35, 0.05, 0.05), Occupancy::kFree);       // coarse voxel [0.25, 0.5) x ...
  map.set(Vec3(-0.05, 0.05, 0.05), Occupancy::kOccupied);  // [-0.25, 0) x ...
  const OccupancyMap coarse = coarsened(map, kCoarse);
  EXPECT_DOUBLE_EQ(coarse.resolution(), kCoarse);
  EXPECT_EQ(coarse.occupancy(Vec3(0.2, 0.2, 0.2)), Occupancy::kOccupied);
  EXPECT_EQ(coarse.occupancy(Vec3(0.3, 0.1, 0.1)), Occupancy::kFree);
  EXPECT_EQ(coarse.occupancy(Vec3(-0.1, 0.1, 0.1)), Occupancy::kOccupied);
  EXPECT_EQ(coarse.occupancy(Vec3(0.6, 0.1, 0.1)), Occupancy::kUnknown);
  EXPECT_EQ(coarse.occupancy(Vec3(0.1, 0.3, 0.1)), Occupancy::kUnknown);
  EXPECT_EQ(coarse.statistics().occupied_voxels, 2U);
  EXPECT_EQ(coarse.statistics().free_voxels, 1U);
}

TEST(Coarsened, AThinWallSurvivesAndTheResultIsCanonical) {
  const OccupancyMap map = thin_wall();
  const OccupancyMap coarse = coarsened(map, kCoarse);
  // The wall's fine centres (x = 1.55) lie in the coarse voxels [1.5, 1.75): the whole plane
  // there is occupied, both sides free.
  for (double y = 0.125; y < 2.9; y += kCoarse) {
    for (double z = 0.125; z < 2.9; z += kCoarse) {
      ASSERT_EQ(coarse.occupancy(Vec3(1.625, y, z)), Occupancy::kOccupied) << y << " " << z;
      ASSERT_EQ(coarse.occupancy(Vec3(1.375, y, z)), Occupancy::kFree) << y << " " << z;
      ASSERT_EQ(coarse.occupancy(Vec3(1.875, y, z)), Occupancy::kFree) << y << " " << z;
    }
  }
  // An aerial body cannot cross it on the coarse map either.
  const CollisionChecker checker(coarse, core::PlatformLimits::aerial());
  EXPECT_TRUE(checker.is_free(Vec3(0.8, 1.5, 1.5)));
  EXPECT_TRUE(checker.is_free(Vec3(2.3, 1.5, 1.5)));
  EXPECT_FALSE(checker.segment_free(Vec3(0.8, 1.5, 1.5), Vec3(2.3, 1.5, 1.5)));

  // Large leaves (a pruned tree) coarsen as their voxels one by one would; the same map gives
  // the same checksum.
  OccupancyMap pruned = map;
  pruned.tree().prune();
  ASSERT_LT(pruned.tree().size(), map.tree().size());
  EXPECT_EQ(coarsened(pruned, kCoarse).checksum(), coarse.checksum());
  EXPECT_EQ(coarsened(map, kCoarse).checksum(), coarse.checksum());
}

TEST(Coarsened, AMapAsCoarseComesBackAsItIsAndBadResolutionsThrow) {
  const OccupancyMap map = thin_wall();
  EXPECT_EQ(coarsened(map, kFine).checksum(), map.checksum());
  EXPECT_EQ(coarsened(map, 0.05).checksum(), map.checksum());
  EXPECT_THROW(static_cast<void>(coarsened(map, 0.0)), std::invalid_argument);
  EXPECT_THROW(static_cast<void>(coarsened(map, 20.0)), std::invalid_argument);
  EXPECT_THROW(static_cast<void>(coarsened(map, std::nan(""))), std::invalid_argument);
}

// An L of drifts 4 m wide and 3 m high (x 0..20 m, then y up to 18 m at x 16..20), the first
// leg cut at x = 10 by a 0.4 m wall with a 2 m wide, 2.5 m high door.
test::Openings l_drift() {
  return {Box{Vec3(0.0, -2.0, 0.0), Vec3(9.8, 2.0, 3.0)},
          Box{Vec3(10.2, -2.0, 0.0), Vec3(20.0, 2.0, 3.0)},
          Box{Vec3(9.8, -1.0, 0.0), Vec3(10.2, 1.0, 2.5)},
          Box{Vec3(16.0, 2.0, 0.0), Vec3(20.0, 18.0, 3.0)}};
}

// Graph distances over the L scanned at `fine_m` and coarsened to `coarse_m` agree with those
// over the fine map within 3 % and one and a half coarse voxels, between positions near the
// centre line (through the door and round the corner).
void expect_distances_agree(const core::PlatformLimits& platform, double fine_m, double coarse_m) {
  const OccupancyMap fine = map_from_points(test::surface_cloud(l_drift(), fine_m / 2), fine_m);
  const CollisionChecker fine_checker(fine, platform);
  const CollisionChecker coarse_checker(coarsened(fine, coarse_m), platform);
  const PathwayGraph fine_graph = PathwayGraph::build(fine_checker);
  const PathwayGraph coarse_graph = PathwayGraph::build(coarse_checker);
  const bool aerial = platform.kind == core::PlatformKind::kAerial;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> along(1.0, 33.0);
  std::uniform_real_distribution<double> across(-1.0, 1.0);
  std::uniform_real_distribution<double> up(1.0, 2.0);
  // a from 1 to 33 m along the L: x = a up to x = 18, then y = a - 18; on the floor (ground)
  // or at mid-height (aerial).
  const auto draw = [&] {
    double a = along(rng);
    while (std::abs(a - 10.0) < 0.8) a = along(rng);  // not beside the wall
    const double z = aerial ? up(rng) : 0.4;
    return a <= 18.0 ? Vec3(a, across(rng), z) : Vec3(18.0 + across(rng), a - 18.0, z);
  };
  int through_door = 0;
  for (int s = 0; s < 8; ++s) {
    const Vec3 source = draw();
    std::vector<Vec3> targets;
    for (int t = 0; t < 8; ++t) targets.push_back(draw());
    const auto want = fine_graph.distances_from(source, targets);
    const auto got = coarse_graph.distances_from(source, targets);
    for (std::size_t t = 0; t < targets.size(); ++t) {
      ASSERT_TRUE(want[t]) << "fine graph: " << source.transpose() << " to "
                           << targets[t].transpose();
      ASSERT_TRUE(got[t]) << "coarse graph: " << source.transpose() << " to "
                          << targets[t].transpose();
      EXPECT_NEAR(*got[t], *want[t], 0.03 * *want[t] + 1.5 * coarse_m)
          << source.transpose() << " to " << targets[t].transpose();
      if ((source.x() - 10.0) * (targets[t].x() - 10.0) < 0.0) ++through_door;
    }
  }
  EXPECT_GT(through_door, 10) << "pairs on both sides of the wall";
}

// The L at 0.1 m coarsened to 0.25 m (the server's graphs): the drift stays open across its
// width, the wall and its door stay, and ground distances agree.
TEST(Coarsened, DriftsStayOpenAndKeepTheirGroundDistances) {
  const OccupancyMap fine = map_from_points(test::surface_cloud(l_drift(), kFine / 2), kFine);
  const OccupancyMap coarse = coarsened(fine, kCoarse);
  for (double y = -1.75; y <= 1.75; y += kCoarse) {
    EXPECT_EQ(coarse.occupancy(Vec3(5.0, y, 1.5)), Occupancy::kFree) << y;
  }
  EXPECT_EQ(coarse.occupancy(Vec3(10.0, -1.5, 1.0)), Occupancy::kOccupied) << "the wall";
  EXPECT_EQ(coarse.occupancy(Vec3(10.0, 0.0, 1.0)), Occupancy::kFree) << "the door";
  expect_distances_agree(core::PlatformLimits::quadruped(), kFine, kCoarse);
}

// Aerial at the same ratio from 0.2 m (a drone's fine graph at 0.1 m takes minutes to build).
TEST(Coarsened, DriftsKeepTheirAerialDistances) {
  expect_distances_agree(core::PlatformLimits::aerial(), 0.2, 0.5);
}

}  // namespace
}  // namespace adit::mapping
