#pragma once

#include "adit/core/geometry.hpp"
#include "adit/core/mission.hpp"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace octomap {
class OcTree;
}

namespace adit::mapping {

using core::Vec3;

/// An axis-aligned box in the world frame, metres (`min` <= `max` component-wise).
struct Box {
  Vec3 min{Vec3::Zero()};
  Vec3 max{Vec3::Zero()};

  /// True when `p` lies inside or on the box.
  [[nodiscard]] bool contains(const Vec3& p) const;
};

/// What the map knows about one place.
enum class Occupancy { kFree, kOccupied, kUnknown };

/// Serialised form of a map: OctoMap binary tree (`.bt`, occupancy only) or full tree (`.ot`).
enum class MapFormat { kBt, kOt };

/// Stable lower-case name of a format ("bt", "ot").
[[nodiscard]] std::string_view to_string(MapFormat format);
/// Parses "bt" / "ot"; throws std::invalid_argument naming the accepted values.
[[nodiscard]] MapFormat map_format_from_string(std::string_view name);

/// Counts and volumes of a map (leaves counted after expansion to full resolution).
struct MapStatistics {
  std::size_t tree_nodes{0};        ///< nodes of the octree, inner and leaves
  std::size_t occupied_voxels{0};   ///< occupied voxels at full resolution
  std::size_t free_voxels{0};       ///< free voxels at full resolution
  double occupied_volume_m3{0.0};   ///< occupied_voxels * resolution^3
  double free_volume_m3{0.0};       ///< free_voxels * resolution^3
  std::optional<Box> known_bounds;  ///< box of every known voxel; nullopt for an empty map
  std::size_t memory_bytes{0};      ///< octree memory as OctoMap reports it
};

/// How a scan updates a voxel (OctoMap's log-odds model): a return in the voxel adds
/// logit(`hit`), a ray through it adds logit(`miss`), and every voxel's probability stays in
/// [`clamp_min`, `clamp_max`], so a voxel at a clamp is overturned by a bounded number of scans
/// (from `clamp_max` to below 0.5: ceil(logit(clamp_max) / -logit(miss)) misses). The defaults
/// are OctoMap's.
struct SensorModel {
  double hit{0.7};           ///< P(occupied) of a return, (0.5, 1)
  double miss{0.4};          ///< P(occupied) of a pass, (0, 0.5)
  double clamp_min{0.1192};  ///< lowest probability kept, (0, 0.5)
  double clamp_max{0.971};   ///< highest probability kept, (0.5, 1)

  /// Throws std::invalid_argument naming the first field outside its range.
  void validate() const;
  /// Scans passing through a voxel at `clamp_max` that bring it below 0.5 (free).
  [[nodiscard]] int misses_to_clear() const;
};

/// An occupancy map (METHOD.md: M_H historical, M_C current) over an `octomap::OcTree`.
///
/// Values are copyable (deep copy of the tree). Const methods are safe to call from several
/// threads at once while no thread mutates the map; mutation needs exclusive access.
class OccupancyMap {
 public:
  /// Smallest and largest accepted voxel edge, metres.
  static constexpr double kMinResolution = 0.01;
  static constexpr double kMaxResolution = 10.0;

  /// An empty map; throws std::invalid_argument unless `resolution_m` is finite and within
  /// [kMinResolution, kMaxResolution].
  explicit OccupancyMap(double resolution_m);
  /// Takes ownership of a tree; throws std::invalid_argument when null or its resolution is
  /// outside the accepted range.
  explicit OccupancyMap(std::unique_ptr<octomap::OcTree> tree);
  ~OccupancyMap();
  OccupancyMap(const OccupancyMap& other);
  OccupancyMap& operator=(const OccupancyMap& other);
  OccupancyMap(OccupancyMap&& other) noexcept;
  OccupancyMap& operator=(OccupancyMap&& other) noexcept;

  /// Parses `.bt` or `.ot` bytes, the tree data walked and counted against the header before
  /// OctoMap reads it; throws std::invalid_argument (starting with `source` when given) on a
  /// wrong header, truncated or corrupt tree data, a tree type other than OcTree (`.ot`) or an
  /// absurd resolution.
  [[nodiscard]] static OccupancyMap from_bytes(std::span<const std::uint8_t> bytes,
                                               MapFormat format, std::string_view source = {});
  /// Parses a stored/transferred map; throws std::invalid_argument when the checksum does not
  /// match the bytes, the format is not "bt"/"ot", or the bytes are malformed.
  [[nodiscard]] static OccupancyMap from_blob(const core::MapBlob& blob);

  /// Serialises without changing the tree (`writeBinaryConst` for `.bt`).
  [[nodiscard]] std::vector<std::uint8_t> to_bytes(MapFormat format = MapFormat::kBt) const;
  /// A MapBlob of `to_bytes(format)` with its checksum; throws std::invalid_argument on an
  /// empty `map_id`.
  [[nodiscard]] core::MapBlob to_blob(const std::string& map_id, std::uint64_t version,
                                      MapFormat format = MapFormat::kBt) const;
  /// core::checksum64 of the `.bt` bytes: identifies a map version's content.
  [[nodiscard]] std::uint64_t checksum() const;

  /// Voxel edge, metres.
  [[nodiscard]] double resolution() const;
  /// Box of every known (free or occupied) voxel; nullopt for an empty map.
  [[nodiscard]] std::optional<Box> bounds() const;
  /// Occupancy of the voxel containing `p` (kUnknown outside the map or for non-finite `p`).
  [[nodiscard]] Occupancy occupancy(const Vec3& p) const;
  [[nodiscard]] bool is_occupied(const Vec3& p) const {
    return occupancy(p) == Occupancy::kOccupied;
  }
  [[nodiscard]] bool is_free(const Vec3& p) const { return occupancy(p) == Occupancy::kFree; }
  [[nodiscard]] bool is_unknown(const Vec3& p) const { return occupancy(p) == Occupancy::kUnknown; }
  /// Counts and volumes; walks the whole tree.
  [[nodiscard]] MapStatistics statistics() const;

  /// Marks the voxel containing `p` occupied or free (clamped log-odds); throws
  /// std::invalid_argument for a non-finite point or one outside the tree's key range.
  void set(const Vec3& p, Occupancy state);
  /// Marks every voxel whose centre lies in `box` (throws as `set`); kUnknown deletes them.
  void set_box(const Box& box, Occupancy state);
  /// Integrates one range scan from `origin` (free along each ray, occupied at its end, a
  /// voxel with a return in this scan never freed by it), rays capped at `max_range_m` (> 0):
  /// longer ones, and the beams along `no_returns` (directions that saw nothing; the caller
  /// caps `max_range_m` at the sensor's range), only free space up to it. Throws
  /// std::invalid_argument on non-finite input or a zero direction.
  void insert_scan(const Vec3& origin, std::span<const Vec3> points, double max_range_m,
                   std::span<const Vec3> no_returns = {});
  /// Sets the model `insert_scan` updates with (validated first) and clamps every voxel
  /// already in the map into [clamp_min, clamp_max], so that a prior read at OctoMap's clamps
  /// is overturned as `model.misses_to_clear()` says. Walks the whole tree.
  void set_sensor_model(const SensorModel& model);
  /// Copies every voxel `prior` knows into places this map does not know (M_H as prior of
  /// M_C); throws std::invalid_argument when the resolutions differ.
  void fill_unknown_from(const OccupancyMap& prior);

  /// The underlying tree (for OctoMap-level algorithms).
  [[nodiscard]] const octomap::OcTree& tree() const { return *tree_; }
  [[nodiscard]] octomap::OcTree& tree() { return *tree_; }

 private:
  std::unique_ptr<octomap::OcTree> tree_;
};

/// `map` at the coarser voxel edge `resolution_m` (m), e.g. for distances where metres suffice:
/// a coarse voxel is occupied when the centre of any occupied fine voxel lies in it, else free
/// when that of a free one does, else unknown, so a wall one fine voxel thick stays a wall (and
/// walls grow by less than a coarse voxel). The result is pruned; its checksum depends only on
/// `map` and `resolution_m`. A map at `resolution_m` or coarser comes back as a copy. Throws
/// std::invalid_argument when `resolution_m` is not finite or outside [kMinResolution,
/// kMaxResolution].
[[nodiscard]] OccupancyMap coarsened(const OccupancyMap& map, double resolution_m);

}  // namespace adit::mapping
