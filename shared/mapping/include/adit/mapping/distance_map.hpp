#pragma once

#include "adit/mapping/occupancy_map.hpp"

#include <memory>
#include <optional>

namespace adit::mapping {

/// Euclidean distance to the nearest obstacle (dynamicEDT3D over OctoMap) inside a box of a
/// map, for frequent clearance queries.
///
/// Obstacles are occupied voxels and, when `unknown_is_occupied`, unknown ones (obstacles up to
/// `max_distance_m` outside the box are seen too). Distances are between voxel centres, in
/// metres, 0 inside an obstacle, clamped at `max_distance_m`. The map is copied at
/// construction. Immutable; thread-safe for queries.
class DistanceMap {
 public:
  /// Largest box accepted, in voxels (dynamicEDT3D keeps ~24 bytes per voxel).
  static constexpr std::size_t kMaxCells = 16'000'000;

  /// Throws std::invalid_argument for a non-finite or empty box, one over kMaxCells voxels, or
  /// `max_distance_m` not finite and > 0.
  DistanceMap(const OccupancyMap& map, const Box& box, double max_distance_m,
              bool unknown_is_occupied = true);
  ~DistanceMap();
  DistanceMap(DistanceMap&&) noexcept;
  DistanceMap& operator=(DistanceMap&&) noexcept;

  /// Distance (m) from `p` to the nearest obstacle voxel, at most max_distance(); nullopt
  /// when `p` is outside the box.
  [[nodiscard]] std::optional<double> distance(const Vec3& p) const;
  /// The clamp given at construction, metres.
  [[nodiscard]] double max_distance() const { return max_distance_; }
  /// The box covered, metres.
  [[nodiscard]] const Box& box() const { return box_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Box box_;
  double max_distance_{0.0};
};

}  // namespace adit::mapping
