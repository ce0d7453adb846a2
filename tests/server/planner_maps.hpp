#pragma once

// Synthetic sites for the mission planner's tests and benchmarks: free boxes carved into an
// OccupancyMap directly (a one-voxel occupied floor under them, unknown - blocked - elsewhere),
// and the checkers and pathway graphs of both platforms over it.

#include "adit/mapping/collision_checker.hpp"
#include "adit/mapping/occupancy_map.hpp"
#include "adit/mapping/pathway_graph.hpp"
#include "adit/server/travel_cost.hpp"

#include <algorithm>
#include <vector>

namespace adit::server::test {

using mapping::Box;
using mapping::OccupancyMap;

/// Free space as a union of boxes, metres.
using Openings = std::vector<Box>;

/// A map whose free voxels are those with centres in `openings`, on a one-voxel occupied floor
/// (the layer under each box); all else unknown.
inline OccupancyMap openings_map(const Openings& openings, double resolution_m) {
  OccupancyMap map(resolution_m);
  for (const Box& b : openings) {
    map.set_box(Box{core::Vec3(b.min.x(), b.min.y(), b.min.z() - resolution_m),
                    core::Vec3(b.max.x(), b.max.y(), b.min.z())},
                mapping::Occupancy::kOccupied);
  }
  for (const Box& b : openings) map.set_box(b, mapping::Occupancy::kFree);
  return map;
}

/// A ladder of drifts `width` x `height`: `rails` parallel drifts along x, `gap` apart, joined
/// by cross-cuts every `gap` metres, the drifts' length chosen so that the whole network is
/// about `total_m` of drift.
inline Openings ladder_network(double total_m, double width, double height, double gap, int rails) {
  // rails L + (rails - 1) (L / gap + 1) gap = total  =>  L = (total - (rails - 1) gap) / (2 rails -
  // 1)
  const double length = std::max(gap, (total_m - (rails - 1) * gap) / (2.0 * rails - 1.0));
  Openings o;
  for (int k = 0; k < rails; ++k) {
    const double y = k * (gap + width);
    o.push_back(Box{core::Vec3(0, y, 0), core::Vec3(length, y + width, height)});
    if (k + 1 == rails) break;
    for (double x = 0.0; x + width <= length; x += gap) {
      o.push_back(Box{core::Vec3(x, y + width, 0), core::Vec3(x + width, y + width + gap, height)});
    }
  }
  return o;
}

/// Both platforms' checkers and graphs over one map (default graph options). Not movable: the
/// graphs refer to the checkers.
class SiteGraphs {
 public:
  explicit SiteGraphs(const OccupancyMap& map)
      : ground_checker_(map, core::PlatformLimits::quadruped()),
        aerial_checker_(map, core::PlatformLimits::aerial()),
        ground_(mapping::PathwayGraph::build(ground_checker_)),
        aerial_(mapping::PathwayGraph::build(aerial_checker_)) {}
  SiteGraphs(const SiteGraphs&) = delete;
  SiteGraphs& operator=(const SiteGraphs&) = delete;

  [[nodiscard]] const mapping::PathwayGraph& graph(core::PlatformKind kind) const {
    return kind == core::PlatformKind::kAerial ? aerial_ : ground_;
  }
  [[nodiscard]] const mapping::CollisionChecker& checker(core::PlatformKind kind) const {
    return kind == core::PlatformKind::kAerial ? aerial_checker_ : ground_checker_;
  }
  [[nodiscard]] GraphFor graph_for() const {
    return [this](core::PlatformKind kind) { return &graph(kind); };
  }

 private:
  mapping::CollisionChecker ground_checker_;
  mapping::CollisionChecker aerial_checker_;
  mapping::PathwayGraph ground_;
  mapping::PathwayGraph aerial_;
};

}  // namespace adit::server::test
