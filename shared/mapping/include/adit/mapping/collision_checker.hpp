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

/// Ground model of a ground platform: what it may stand and walk on (metres, degrees).
///
/// A floor voxel is an occupied voxel (scan support; unknown rock is not support) with a
/// non-blocked voxel above it that is *grounded*: under its own surface (at most
/// `max_floor_thickness_m` of occupied voxels; a thicker run is solid ground), within
/// `max_clutter_height_m`, lies no other surface under 0.8 m or more of voxels without a scan
/// point (closer ones are one rough floor), and not only free drift space; unless it is solid
/// (occupied for the full thickness under it), no neighbouring column has such a surface under
/// drift air either (a ghost layer offset by a voxel). A surface over
/// another with drift air between (clutter, sparse returns 1-2.5 m up in a drift, the upper one
/// of two misregistered floor layers) or over a void is not floor. Holes of the floor scan (and
/// the rock under them at the bottom of the drift space) carry the body only within
/// `max_gap_m` of floor on both sides.
struct GroundRule {
  /// false (the default for now): the envelope model, every blocked voxel (occupied or unknown)
  /// under a free one is support and floor holes up to 3 voxels are bridged (no clutter rule,
  /// no ghost layers: ghost_floor_layers() is empty); true: the scan-support model above.
  bool scan_support{false};
  double max_gap_m{0.8};              ///< widest hole of a scanned floor carried across
  double max_step_m{0.3};             ///< highest step between two samples of a segment
  double max_slope_deg{35.0};         ///< steepest floor along a segment (over one voxel)
  double max_floor_thickness_m{0.5};  ///< occupied run under a floor voxel that is ground
  double max_clutter_height_m{3.0};   ///< drift space under a surface that makes it clutter

  /// Throws std::invalid_argument naming the first non-finite or out-of-range field (gap,
  /// thickness >= 0; step, clutter > 0; slope in (0, 90)).
  void validate() const;
  /// A quadruped on scan support: legs span a 0.8 m hole, 0.3 m steps, 35 deg.
  [[nodiscard]] static GroundRule legged() { return {true, 0.8, 0.3, 35.0, 0.5, 3.0}; }
  /// A wheeled robot on scan support: 0.3 m holes, 0.1 m steps, 15 deg.
  [[nodiscard]] static GroundRule wheeled() { return {true, 0.3, 0.1, 15.0, 0.5, 3.0}; }
};

/// A region of a ghost floor layer: two floor-like surfaces stacked in one column (the upper
/// one with free drift space under it), as misregistered scans of one floor leave.
struct GhostLayer {
  Box region;                ///< the columns' box, from the lower surface to the upper, metres
  std::size_t columns{0};    ///< voxel columns holding both layers
  double area_m2{0.0};       ///< columns times the voxel's area
  double separation_m{0.0};  ///< mean height of the upper surface over the lower one
};

/// Collision checks of one platform's body against a snapshot of a map.
///
/// Blocked voxels are occupied ones and, unless `unknown_is_free`, unknown ones (and everything
/// outside the map). A voxel touches the body when its centre is closer than radius + res/2
/// (the body grown by the voxel's inscribed sphere). Bodies:
/// - aerial: a sphere of `radius` around the position;
/// - ground: the position is the point on the floor under the body's axis; valid when the
///   voxel under the axis is floor (GroundRule) or a bridged hole, the feet voxel is free, and
///   the voxel layers above it up to `height` touch no blocked voxel (the feet layer is a
///   one-voxel step allowance). A bridged hole is a non-floor voxel under a free one such that
///   along x, y or a diagonal the nearest floor voxels on both sides leave a hole of at most
///   max_gap() voxels between them, both within one voxel of its level and one of them on it
///   (a floor may slope), with no wall between. Positions snap to the floor within one voxel up
///   or down; along a segment the floor may step by at most max_step() voxels per sample and
///   change by at most one voxel plus the slope limit over the segment's length.
/// Segments are sampled at most `step()` = resolution / 2 apart, symmetrically (a->b and b->a
/// test the same points), each sample with the body grown by half the sample spacing, so that
/// every point of a free segment is free (a segment from a position closer than that to an
/// obstacle is not free even though the position is). The map is copied at construction: rebuild
/// the checker after the map changes. Immutable; thread-safe.
class CollisionChecker {
 public:
  /// Throws std::invalid_argument when `platform` or `ground` fails validate() or the map is
  /// empty. `ground` applies to ground platforms only.
  CollisionChecker(const OccupancyMap& map, const core::PlatformLimits& platform,
                   bool unknown_is_free = false, const GroundRule& ground = {});
  /// A checker over `region` of the map only, metres (outside it counts as unknown): cheaper to
  /// build than the whole map's, and its answers equal the whole map checker's wherever
  /// exact_at() holds. Any finite region is accepted: its grid covers only the region's part
  /// over the map (clipped to OctoMap's addressable range, and to the map's known voxels when
  /// still over VoxelGrid's size limit; outside them all is unknown), which bounds() returns.
  /// map_checksum() is 0. Throws std::invalid_argument when `platform` or `ground` fails
  /// validate() or `region` is not finite or empty.
  CollisionChecker(const OccupancyMap& map, const core::PlatformLimits& platform, const Box& region,
                   bool unknown_is_free = false, const GroundRule& ground = {});
  ~CollisionChecker();
  CollisionChecker(CollisionChecker&&) noexcept;
  CollisionChecker& operator=(CollisionChecker&&) noexcept;

  /// Voxel edge of the map, metres.
  [[nodiscard]] double resolution() const;
  /// Distance between samples along a segment, metres.
  [[nodiscard]] double step() const;
  /// The platform whose body is checked.
  [[nodiscard]] const core::PlatformLimits& platform() const { return platform_; }
  /// The ground model (used by ground platforms).
  [[nodiscard]] const GroundRule& ground_rule() const { return ground_; }
  /// Widest bridged floor hole, voxels: floor(max_gap_m / resolution) (envelope model: 3).
  [[nodiscard]] int max_gap() const;
  /// Largest floor step between two segment samples, voxels: max(1, floor(max_step_m / res)).
  [[nodiscard]] int max_step() const;
  /// Ghost floor layers of the map (ground platforms; aerial: none): columns whose floor has a
  /// second floor-like surface 0.4 to 1.6 m above it with no scan point between, clustered into
  /// regions of at least `min_area_m2`. In a fixed order (largest first).
  [[nodiscard]] std::vector<GhostLayer> ghost_floor_layers(double min_area_m2 = 1.0) const;
  /// OccupancyMap::checksum() of the map this checker was built from.
  [[nodiscard]] std::uint64_t map_checksum() const { return map_checksum_; }
  /// Box of the map snapshot (of a region checker: the region's part its grid covers), metres.
  [[nodiscard]] Box bounds() const;
  /// True when every query at `p` (is_free, a segment sample, valid_position or snap of `p`)
  /// answers as over the whole map: always for a whole-map checker; for a region checker when
  /// `p` lies inside the region by exact_reach() (the body's reach, its height and the
  /// floor-bridging span).
  [[nodiscard]] bool exact_at(const Vec3& p) const;
  /// How far inside a region checker's region a point must lie for exact_at, metres:
  /// horizontally `side`, above `up`, below `down`. What a caller sizes a region by.
  struct Reach {
    double side{0.0};
    double up{0.0};
    double down{0.0};
  };
  [[nodiscard]] static Reach exact_reach(const core::PlatformLimits& platform, double resolution,
                                         const GroundRule& ground = {});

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
  void build_ground();
  [[nodiscard]] int body_layers() const;
  [[nodiscard]] std::optional<int> stand_level(const Vec3& p, double radius) const;

  core::PlatformLimits platform_;
  GroundRule ground_;
  std::optional<Box> region_;  ///< the region of a region checker
  std::uint64_t map_checksum_{0};
  std::unique_ptr<internal::VoxelGrid> grid_;
  /// Ground: floor voxels and bridged holes (bits laid out as the grid's words).
  std::vector<std::uint64_t> support_;
  /// Ground: the grid with the other unknown_is_free setting (occupied-only or known-free).
  std::unique_ptr<internal::VoxelGrid> other_;
};

}  // namespace adit::mapping
