#pragma once

#include "adit/mapping/occupancy_map.hpp"

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

// Import of maps from files: OctoMap trees as they are, point clouds and meshes through the
// free-space derivation below.
//
// A bare point cloud (or mesh) of a mine has no sensor origins, so which side of a surface
// is air and which is rock is not in the file. The importer derives it (see
// shared/mapping/README.md, "Free space of a bare point cloud"):
//   1. occupied = every voxel that holds a point (meshes are sampled at resolution / 2);
//   2. a non-occupied voxel is FREE (inside an opening) only when it is ENCLOSED: going
//      straight up and straight down from it meets an occupied voxel within
//      `max_vertical_span_m`, and at least `min_horizontal_hits` of 8 horizontal directions
//      (every 45 deg) meet one within `max_horizontal_span_m`;
//   3. every other voxel stays UNKNOWN: rock, or outside the scanned openings.
// Planning treats unknown as blocked, so a path can only run through voxels that are free by
// rule 2 and at robot-radius clearance from occupied ones. Rock between two openings is not
// enclosed horizontally, and rock behind a hole in a wall is not enclosed vertically, so a
// path never leaves a drift through rock. A ground robot additionally needs a floor (the
// blocked voxel directly below where it stands, or a bridged hole of at most
// CollisionChecker::max_gap() voxels in a scanned floor, per GroundRule) and head-room for its
// body height; see CollisionChecker.

namespace adit::mapping {

// Limits of an import (shared/mapping/README.md, "Import limits"), checked before anything of
// that size is allocated; an error names the file's field or line and the limit.

/// Points of a point cloud, vertices of a mesh and records of any PLY element (1.2 GB of
/// points as doubles).
inline constexpr std::size_t kMaxImportPoints = 50'000'000;
/// Surface samples a mesh may need at resolution / 2 (they are merged into voxels as they are
/// made, so memory is bounded by the occupied voxels, not by this).
inline constexpr std::size_t kMaxMeshSamples = 500'000'000;
/// COUNT of one PCD field (values per point).
inline constexpr std::size_t kMaxPcdFieldCount = 4'096;
/// Voxels from the origin along an axis (OctoMap keys span +-32768 voxels).
inline constexpr int kMaxVoxelsFromOrigin = 32'000;
/// Voxels in the box of a cloud (the free-space derivation holds two bits per voxel).
inline constexpr std::int64_t kMaxCloudCells = 2'000'000'000;
/// A point (or mesh triangle) separated from the bulk of the cloud along x, y or z by an empty
/// slab wider than this, m, is detached: dropped and counted in the ImportReport.
inline constexpr double kDetachedGapM = 20.0;

/// Which axis of the file points up; the map's is z.
enum class UpAxis { kZ, kY };

/// How to read a file's coordinates, applied to every point before anything else.
struct ImportOptions {
  UpAxis up{UpAxis::kZ};  ///< kY: a file's (x, y, z) is the map's (x, -z, y)
  double scale{1.0};      ///< metres per file unit, in [1e-6, 1e6] (mm: 0.001, cm: 0.01)
  /// Point clouds: isolated points removed (remove_statistical_outliers, counted in the
  /// report) after the detached ones; false keeps every point. Meshes are not filtered.
  bool remove_outliers{true};

  /// Throws std::invalid_argument naming the field when scale is out of range.
  void validate() const;
};

/// "z" or "y" (case-insensitive); throws std::invalid_argument naming what is accepted.
[[nodiscard]] UpAxis parse_up_axis(std::string_view text);
/// "z" / "y".
[[nodiscard]] std::string_view to_string(UpAxis up);
/// Metres per file unit from "m", "cm", "mm" or a number in [1e-6, 1e6] ("0.001"); throws
/// std::invalid_argument naming what is accepted.
[[nodiscard]] double parse_scale(std::string_view text);

/// Points an import rule dropped.
struct DroppedPoints {
  std::string reason;  ///< what was dropped and by which rule
  std::size_t count{0};
};

/// What an import read and what it kept: counts read, dropped (and why), used. Rules that drop
/// points append to `dropped` in the order they run.
struct ImportReport {
  std::string format;             ///< the file's extension without the dot ("pcd")
  ImportOptions options;          ///< as applied
  std::size_t points_read{0};     ///< points of a cloud, vertices of a mesh (0 for .bt/.ot)
  std::size_t triangles_read{0};  ///< triangles of a mesh (0 otherwise)
  std::size_t points_used{0};     ///< points the map was built from (a mesh: one per voxel)
  std::vector<DroppedPoints> dropped;
  std::optional<Box> extent;  ///< box of the points used, metres, in the map's frame

  /// Sum of `dropped` counts.
  [[nodiscard]] std::size_t dropped_count() const;
  /// One line for logs and events: "41238 points read, 2 dropped (...), 41236 used".
  [[nodiscard]] std::string summary() const;
};

/// A map and how its file was read.
struct ImportedMap {
  OccupancyMap map;
  ImportReport report;
};

/// Encoding of the data section of a `.pcd` file.
enum class PcdEncoding { kAscii, kBinary, kBinaryCompressed };
/// Encoding of a `.ply` file.
enum class PlyEncoding { kAscii, kBinaryLittleEndian };

/// A triangle mesh: vertices (m) and triangles as vertex indices.
struct Mesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

/// Parses a `.pcd` (v0.7; ascii, binary, binary_compressed with LZF) and returns the x y z of
/// every point; other fields are skipped. Throws std::invalid_argument on a wrong header,
/// missing x/y/z fields, counts over the limits above or more than the data holds, a data
/// section shorter (truncated) or longer (inconsistent) than POINTS says, corrupt LZF data, a
/// NaN/infinite point or an empty cloud, naming the problem.
[[nodiscard]] std::vector<Vec3> parse_pcd(std::span<const std::uint8_t> bytes);
/// Writes x y z float32 points as a `.pcd` of the given encoding; throws
/// std::invalid_argument on an empty cloud or a non-finite point.
[[nodiscard]] std::vector<std::uint8_t> write_pcd(std::span<const Vec3> points,
                                                  PcdEncoding encoding);

/// Parses a `.ply` (ascii or binary_little_endian; vertex x y z of any numeric type, other
/// properties and elements skipped). Throws std::invalid_argument as parse_pcd (an element
/// count over kMaxImportPoints or over what the data can hold included).
[[nodiscard]] std::vector<Vec3> parse_ply(std::span<const std::uint8_t> bytes);
/// Writes x y z float32 vertices as a `.ply`; throws as write_pcd.
[[nodiscard]] std::vector<std::uint8_t> write_ply(std::span<const Vec3> points,
                                                  PlyEncoding encoding);

/// Parses a Wavefront `.obj` (v and f records; polygons fan-triangulated; negative indices
/// allowed; other records ignored). Throws std::invalid_argument on a bad record, an index
/// out of range, a non-finite vertex, more than kMaxImportPoints vertices or triangles, or a
/// mesh without triangles.
[[nodiscard]] Mesh parse_obj(std::span<const std::uint8_t> bytes);
/// Points on the surface of `mesh`, no farther than `spacing_m` (> 0) from any surface point's
/// nearest sample; throws std::invalid_argument on a bad spacing.
[[nodiscard]] std::vector<Vec3> sample_surface(const Mesh& mesh, double spacing_m);

/// Largest closing radius of a scan's surface, m (FreeSpaceRule::close_radius_m).
inline constexpr double kMaxCloseRadiusM = 2.0;
/// The automatic closing radius in median point spacings (FreeSpaceRule::close_radius_m).
inline constexpr double kCloseSpacings = 1.5;

/// Parameters of the free-space derivation of a bare cloud (shared/mapping/README.md, "Free
/// space of a bare point cloud").
struct FreeSpaceRule {
  double max_vertical_span_m{12.0};    ///< floor-to-roof distance still called an opening
  double max_horizontal_span_m{15.0};  ///< wall-to-wall reach looked for in each direction
  int min_horizontal_hits{4};          ///< of 8 horizontal directions, in [1, 8]
  /// Radius of the closing that fills the scan's holes for the enclosure test, m, in
  /// [0, kMaxCloseRadiusM]; 0 (default): kCloseSpacings times the cloud's median
  /// nearest-neighbour distance (capped at kMaxCloseRadiusM). Used as a cube of half-width
  /// max(1, round(radius / resolution)) voxels.
  double close_radius_m{0.0};

  /// Throws std::invalid_argument naming the first non-finite or out-of-range field.
  void validate() const;
  /// The closing's half-width for `points` at `resolution_m` (> 0), voxels (>= 1).
  [[nodiscard]] int close_voxels(std::span<const Vec3> points, double resolution_m) const;
};

/// Builds a map from a point cloud: occupied voxels at the points, free voxels by `rule`.
/// Throws std::invalid_argument on an empty cloud, a non-finite point, a bad resolution or a
/// cloud whose box exceeds 2^15 voxels along an axis at that resolution.
[[nodiscard]] OccupancyMap map_from_points(std::span<const Vec3> points, double resolution_m,
                                           const FreeSpaceRule& rule = {});

/// Reads a map file by its extension: `.bt`/`.ot` as they are (`resolution_m` and `options`
/// ignored; use 0), `.pcd`/`.ply` via map_from_points, `.obj` sampled at resolution / 2 into
/// voxels, then map_from_points. In order: parse (limits above), `options` (scale, up axis),
/// detached points (or triangles) dropped (kDetachedGapM), the extent checked
/// (kMaxVoxelsFromOrigin, kMaxCloudCells), then (a mesh) sampled. Throws std::invalid_argument
/// for an unreadable file, an unknown extension (accepted: bt, ot, pcd, ply, obj), bad options,
/// an extent over the limits (naming them) or any of the parse errors above.
[[nodiscard]] ImportedMap import_map(const std::filesystem::path& file, double resolution_m,
                                     const ImportOptions& options, const FreeSpaceRule& rule = {});
/// import_map with default options, the map only.
[[nodiscard]] OccupancyMap import_map(const std::filesystem::path& file, double resolution_m,
                                      const FreeSpaceRule& rule = {});

/// Reads a whole file; throws std::invalid_argument when it cannot be opened or read.
[[nodiscard]] std::vector<std::uint8_t> read_file_bytes(const std::filesystem::path& file);

}  // namespace adit::mapping
