#pragma once

#include "adit/mapping/occupancy_map.hpp"

#include <cstddef>
#include <vector>

namespace adit::mapping {

/// Direction of a change.
enum class ChangeKind { kBecameOccupied, kBecameFree };

/// One connected group of changed voxels (26-neighbourhood, bridging gaps of `merge_gap`).
struct ChangedRegion {
  ChangeKind kind{ChangeKind::kBecameOccupied};
  Box box;                ///< box around the voxels, metres
  std::size_t voxels{0};  ///< number of changed voxels
  double volume_m3{0.0};
};

/// What changed between two versions of a map of one place.
struct MapChange {
  std::size_t became_occupied{0};      ///< voxels free before and occupied after
  std::size_t became_free{0};          ///< voxels occupied before and free after
  std::vector<ChangedRegion> regions;  ///< largest first
};

/// Compares `before` and `after` voxel by voxel at full resolution. Only known-to-known
/// changes count (a voxel unknown in either version was not observed both times). Regions
/// smaller than `min_region_voxels` are left out of `regions` (still counted). Throws
/// std::invalid_argument when the resolutions differ or `merge_gap_voxels` < 0. Thread-safe.
[[nodiscard]] MapChange compare_maps(const OccupancyMap& before, const OccupancyMap& after,
                                     int merge_gap_voxels = 1, std::size_t min_region_voxels = 1);

}  // namespace adit::mapping
