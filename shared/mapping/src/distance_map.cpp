#include "adit/mapping/distance_map.hpp"

#include "voxel_grid.hpp"

#include <dynamicEDT3D/dynamicEDT3D.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace adit::mapping {

struct DistanceMap::Impl {
  internal::VoxelGrid grid;
  DynamicEDT3D edt;

  Impl(const OccupancyMap& map, const Box& padded, int max_cells, bool unknown_is_occupied)
      : grid(map.tree(), !unknown_is_occupied, 0, padded), edt(max_cells * max_cells) {
    const auto& n = grid.size();
    edt.initializeEmpty(n[0], n[1], n[2], true);
    // Only blocked voxels next to a non-blocked one can be nearest to a free place.
    for (int z = 0; z < n[2]; ++z) {
      for (int y = 0; y < n[1]; ++y) {
        for (int x = 0; x < n[0]; ++x) {
          if (!grid.blocked({x, y, z})) continue;
          const bool surface = !grid.blocked({x + 1, y, z}) || !grid.blocked({x - 1, y, z}) ||
                               !grid.blocked({x, y + 1, z}) || !grid.blocked({x, y - 1, z}) ||
                               !grid.blocked({x, y, z + 1}) || !grid.blocked({x, y, z - 1});
          if (surface) edt.occupyCell(x, y, z);
        }
      }
    }
    edt.update(true);
  }
};

DistanceMap::DistanceMap(const OccupancyMap& map, const Box& box, double max_distance_m,
                         bool unknown_is_occupied)
    : box_(box), max_distance_(max_distance_m) {
  if (!box.min.allFinite() || !box.max.allFinite() || (box.max.array() <= box.min.array()).any()) {
    throw std::invalid_argument("DistanceMap: box must be finite with max > min on every axis");
  }
  if (!std::isfinite(max_distance_m) || max_distance_m <= 0.0) {
    throw std::invalid_argument("DistanceMap: max_distance_m must be finite and > 0");
  }
  const double res = map.resolution();
  const Box padded{box.min - Vec3::Constant(max_distance_m),
                   box.max + Vec3::Constant(max_distance_m)};
  const Vec3 extent = (padded.max - padded.min) / res;
  const double cells =
      std::ceil(extent.x() + 1) * std::ceil(extent.y() + 1) * std::ceil(extent.z() + 1);
  if (cells > static_cast<double>(kMaxCells)) {
    throw std::invalid_argument("DistanceMap: box of " + std::to_string(cells) +
                                " voxels (with max_distance margin) exceeds the accepted " +
                                std::to_string(kMaxCells));
  }
  const int max_cells = static_cast<int>(std::ceil(max_distance_m / res));
  impl_ = std::make_unique<Impl>(map, padded, max_cells, unknown_is_occupied);
}

DistanceMap::~DistanceMap() = default;
DistanceMap::DistanceMap(DistanceMap&&) noexcept = default;
DistanceMap& DistanceMap::operator=(DistanceMap&&) noexcept = default;

std::optional<double> DistanceMap::distance(const Vec3& p) const {
  if (!p.allFinite() || !box_.contains(p)) return std::nullopt;
  const internal::Index3 i = impl_->grid.index_of(p);
  if (impl_->grid.blocked(i)) return 0.0;
  const float cells = impl_->edt.getDistance(i[0], i[1], i[2]);
  return std::min(max_distance_, static_cast<double>(cells) * impl_->grid.resolution());
}

}  // namespace adit::mapping
