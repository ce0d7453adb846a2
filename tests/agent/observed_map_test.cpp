// The observed map M_C an agent returns tells the truth (issue 17): on `receding` the slab
// face that the historical map holds and the true world no longer has is cleared by the
// LiDAR's free-space rays, while the surfaces that are still there stay occupied. Measured
// against the simulator's true world, not against what the agent believes.

#include "adit/mapping/occupancy_map.hpp"
#include "mission_harness.hpp"

#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace {

using adit::agent::AgentMode;
using adit::core::Vec3;
using adit::mapping::Occupancy;
using adit::mapping::OccupancyMap;
using adit::test::HarnessOptions;
using adit::test::MissionHarness;
using adit::test::scenario_data;

// The centre of every occupied voxel of `map` at full resolution (pruned leaves expanded).
std::vector<Vec3> occupied_centres(const OccupancyMap& map) {
  const octomap::OcTree& tree = map.tree();
  const double res = map.resolution();
  std::vector<Vec3> out;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const int n = static_cast<int>(std::lround(it.getSize() / res));
    const octomap::point3d c = it.getCoordinate();
    const Vec3 first = Vec3(c.x(), c.y(), c.z()) - Vec3::Constant(0.5 * it.getSize() - 0.5 * res);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        for (int k = 0; k < n; ++k) out.push_back(first + res * Vec3(i, j, k));
      }
    }
  }
  return out;
}

struct Tally {
  std::size_t total{0};
  std::size_t free{0};
  std::size_t occupied{0};
  std::size_t unknown{0};
  void add(Occupancy o) {
    ++total;
    free += o == Occupancy::kFree ? 1 : 0;
    occupied += o == Occupancy::kOccupied ? 1 : 0;
    unknown += o == Occupancy::kUnknown ? 1 : 0;
  }
  [[nodiscard]] double share(std::size_t n) const {
    return total == 0 ? 0.0 : static_cast<double>(n) / static_cast<double>(total);
  }
};

TEST(ObservedMap, RecedingClearsTheRemovedFaceAndKeepsTheSurfacesStillThere) {
  const auto& data = scenario_data("receding");
  HarnessOptions options;
  options.mode = AgentMode::kAdaptive;
  MissionHarness h(data, options);
  ASSERT_TRUE(h.start());
  std::vector<Vec3> path;  // where the LiDAR was, every 0.1 m of its way
  h.run(400.0, [&] {
    if (const auto scan = h.robot(0).robot->latest_scan()) {
      if (path.empty() || (scan->origin - path.back()).norm() > 0.1) path.push_back(scan->origin);
    }
  });
  ASSERT_TRUE(h.wait_for_reports());
  const auto record = h.dispatcher().record(h.assignment(0).assignment_id);
  ASSERT_TRUE(record.result);
  ASSERT_TRUE(record.observed_map) << "no observed map came back";
  ASSERT_FALSE(path.empty());
  const OccupancyMap observed = OccupancyMap::from_blob(*record.observed_map);
  const OccupancyMap historical = OccupancyMap::from_blob(data.historical);
  const adit::sim::World& truth = h.world();
  const double res = historical.resolution();
  ASSERT_DOUBLE_EQ(observed.resolution(), res);

  // The removed face: occupied in M_H, while in the true world the voxel's centre is in the
  // open drift (seen from the survey line, which ran along the drift's axis at 1.5 m, with
  // nothing in between) and more than a voxel from any true surface.
  // The surfaces still there: occupied in M_H, within half a voxel of a true surface, and
  // within 6 m of where the LiDAR was (so the robot saw them), counted voxel by voxel and
  // within a voxel (the 3 cm rough walls of `receding` lie on voxel faces, y = +-2 m); and the
  // true wall behind the slab, which M_H never saw, sampled where the LiDAR looked at it
  // (x 17.5-24.5, z 0.2-2.8). Clearing everything fails the second and third checks, clearing
  // nothing the first (33% of the face stayed occupied with OctoMap's default sensor model).
  Tally removed;
  Tally kept;
  Tally kept_exact;
  const auto near_path = [&](const Vec3& c) {
    return std::any_of(path.begin(), path.end(),
                       [&](const Vec3& p) { return (p - c).norm() < 6.0; });
  };
  for (const Vec3& c : occupied_centres(historical)) {
    const double clearance = truth.clearance(c, 1.0);
    if (clearance > res) {
      const Vec3 survey(c.x(), 0.0, 1.5);
      const double d = (c - survey).norm();
      const auto hit = truth.caster().cast(survey, (c - survey) / d, d);
      if (!hit) removed.add(observed.occupancy(c));
    } else if (clearance < 0.5 * res && near_path(c)) {
      const Occupancy here = observed.occupancy(c);
      kept_exact.add(here);
      // A wall within 3 cm of a voxel face (its roughness) may lie in either voxel: the surface
      // is kept when this voxel or a face neighbour that the true surface also reaches is.
      bool near = here == Occupancy::kOccupied;
      for (int a = 0; a < 3 && !near; ++a) {
        for (const double s : {-res, res}) {
          const Vec3 n = c + s * Vec3::Unit(a);
          near = near || (truth.clearance(n, 1.0) < res && observed.is_occupied(n));
        }
      }
      kept.add(near ? Occupancy::kOccupied : here);
    }
  }
  Tally new_face;
  for (double x = 17.5; x <= 24.5; x += res) {
    for (double z = 0.2; z <= 2.8; z += res) {
      const Vec3 from(x, 0.0, z);
      const auto hit = truth.caster().cast(from, Vec3::UnitY(), 5.0);
      ASSERT_TRUE(hit) << "no true wall behind the slab at x " << x << ", z " << z;
      // The true wall's voxel, or its neighbour across when the wall (3 cm of roughness)
      // lies within 3 cm of a voxel face.
      const Vec3 p = from + *hit * Vec3::UnitY();
      const Occupancy a = observed.occupancy(p - 0.03 * Vec3::UnitY());
      const Occupancy b = observed.occupancy(p + 0.03 * Vec3::UnitY());
      new_face.add(a == Occupancy::kOccupied || b == Occupancy::kOccupied ? Occupancy::kOccupied
                   : a == Occupancy::kFree || b == Occupancy::kFree       ? Occupancy::kFree
                                                                          : Occupancy::kUnknown);
    }
  }
  std::printf(
      "receding M_C: removed face %zu voxels: %.1f%% free, %.1f%% occupied, %.1f%% unknown; "
      "surfaces kept %zu voxels: %.1f%% occupied (%.1f%% within a voxel); new face %zu samples: "
      "%.1f%% occupied\n",
      removed.total, 100 * removed.share(removed.free), 100 * removed.share(removed.occupied),
      100 * removed.share(removed.unknown), kept.total, 100 * kept_exact.share(kept_exact.occupied),
      100 * kept.share(kept.occupied), new_face.total, 100 * new_face.share(new_face.occupied));
  ASSERT_GT(removed.total, 1000U) << "the slab face should be in M_H";
  ASSERT_GT(kept.total, 1000U);
  EXPECT_GE(removed.share(removed.free), 0.95);
  EXPECT_GE(kept.share(kept.occupied), 0.95);
  EXPECT_GE(new_face.share(new_face.occupied), 0.95);
}

}  // namespace
