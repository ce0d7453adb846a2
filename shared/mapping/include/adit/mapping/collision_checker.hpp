#pragma once

#include "adit/core/platform.hpp"
#include "adit/mapping/occupancy_map.hpp"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

namespace adit::mapping {

namespace internal {
class VoxelGrid;
}

/// Collision checks of one platform's body against a snapshot of a map.
///
/// Blocked voxels are occupied ones and, unless `unknown_is_free`, unknown ones (and everything
/// outside the map). A voxel touches the body when its centre is closer than radius + res/2
/// (the body grown by the voxel's inscribed sphere). Bodies:
/// - aerial: a sphere of `radius` around the position;
/// - ground: the position is the point on the floor under the body's axis; valid when the
///   voxel under the axis is floor, the feet voxel is free, and the voxel layers above it up to
///   `height` touch no blocked voxel (the feet layer is a one-voxel step allowance). Floor is a
///   blocked voxel, or a bridged hole of a scanned floor: a non-blocked voxel under a free one
///   such that along x, y or a diagonal the nearest floor tops (blocked voxels with a
///   non-blocked one above) on both sides leave a hole of at most kMaxFloorGap voxels between
///   them, both within one voxel of its level and one of them on it (a floor may slope), with
///   no wall between. Positions snap to the floor within one voxel up or down, and
///   along a segment the floor may step by at most one voxel per sample.
/// Segments are sampled at most `step()` = resolution / 2 apart, symmetrically (a->b and b->a
/// test the same points), each sample with the body grown by half the sample spacing, so that
/// every point of a free segment is free (a segment from a position closer than that to an
/// obstacle is not free even though the position is). The map is copied at construction: rebuild
/// the checker after the map changes. Immutable; thread-safe.
class CollisionChecker {
 public:
  /// Widest hole of a scanned floor, in voxels, that a ground body is carried across.
  static constexpr int kMaxFloorGap = 3;

  /// Throws std::invalid_argument when `platform` fails validate() or the map is empty.
  CollisionChecker(const OccupancyMap& map, const core::PlatformLimits& platform,
                   bool unknown_is_free = false);
  /// A checker over `region` of the map only, metres (outside it counts as unknown): cheaper to
  /// build than the whole map's, and its answers equal the whole map checker's wherever
  /// exact_at() holds. Any finite region is accepted: its grid covers only the region's part
  /// over the map (clipped to OctoMap's addressable range, and to the map's known voxels when
  /// still over VoxelGrid's size limit; outside them all is unknown), which bounds() returns.
  /// map_checksum() is 0. Throws std::invalid_argument when `platform` fails validate() or
  /// `region` is not finite or empty.
  CollisionChecker(const OccupancyMap& map, const core::PlatformLimits& platform, const Box& region,
                   bool unknown_is_free = false);
  ~CollisionChecker();
  CollisionChecker(CollisionChecker&&) noexcept;
  CollisionChecker& operator=(CollisionChecker&&) noexcept;

  /// Voxel edge of the map, metres.
  [[nodiscard]] double resolution() const;
  /// Distance between samples along a segment, metres.
  [[nodiscard]] double step() const;
  /// The platform whose body is checked.
  [[nodiscard]] const core::PlatformLimits& platform() const { return platform_; }
  /// OccupancyMap::checksum() of the map this checker was built from.
  [[nodiscard]] std::uint64_t map_checksum() const { return map_checksum_; }
  /// Box of the map snapshot (of a region checker: the region's part its grid covers), metres.
  [[nodiscard]] Box bounds() const;
  /// True when every query at `p` (is_free, a segment sample, valid_position or snap of `p`)
  /// answers as over the whole map: always for a whole-map checker; for a region checker when
  /// `p` lies inside the region by the body's reach, its height and the floor-bridging span.
  [[nodiscard]] bool exact_at(const Vec3& p) const;

  /// True when the body at `p` touches no blocked voxel (and, ground, stands on a floor).
  [[nodiscard]] bool is_free(const Vec3& p) const;
  /// True when every sample from `a` to `b` is free (ground: with continuous floor).
  [[nodiscard]] bool segment_free(const Vec3& a, const Vec3& b) const;
  /// Index i of the first segment path[i] -> path[i+1] that is not free (a single-point path
  /// checks that point as segment 0); nullopt when the whole path is free.
  [[nodiscard]] std::optional<std::size_t> first_blocked_segment(const core::Path& path) const;
  /// The valid position for `p`: aerial `p` itself when free; ground the floor point of the
  /// column under `p` within `max_drop_m` below it (e.g. a camera height). nullopt if none.
  [[nodiscard]] std::optional<Vec3> valid_position(const Vec3& p, double max_drop_m) const;
  /// valid_position with the platform's own drop: ground max(camera_z_max, height) + one voxel
  /// (so body-centre and camera positions find their floor), aerial none.
  [[nodiscard]] std::optional<Vec3> snap(const Vec3& p) const;
  /// Every valid voxel position (aerial: free voxel centres; ground: floor points of standing
  /// voxels), in a fixed order; the fine grid used by the pathway graph and path planner.
  [[nodiscard]] std::vector<Vec3> valid_positions() const;

  /// Internal grid (for the mapping library's own algorithms).
  [[nodiscard]] const internal::VoxelGrid& grid() const { return *grid_; }

 private:
  [[nodiscard]] int body_layers() const;
  [[nodiscard]] std::optional<int> stand_level(const Vec3& p, double radius) const;

  core::PlatformLimits platform_;
  std::optional<Box> region_;  ///< the region of a region checker
  std::uint64_t map_checksum_{0};
  std::unique_ptr<internal::VoxelGrid> grid_;
  std::vector<std::uint64_t> bridged_;  ///< ground: sorted grid indices of bridged floor holes
};

}  // namespace adit::mapping
