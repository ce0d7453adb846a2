#pragma once

#include "adit/mapping/occupancy_map.hpp"

#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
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
// CollisionChecker::kMaxFloorGap voxels in a scanned floor) and head-room for its body height;
// see CollisionChecker.

namespace adit::mapping {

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
/// missing x/y/z fields, a truncated or corrupt data section, a NaN/infinite point or an empty
/// cloud, naming the problem.
[[nodiscard]] std::vector<Vec3> parse_pcd(std::span<const std::uint8_t> bytes);
/// Writes x y z float32 points as a `.pcd` of the given encoding; throws
/// std::invalid_argument on an empty cloud or a non-finite point.
[[nodiscard]] std::vector<std::uint8_t> write_pcd(std::span<const Vec3> points,
                                                  PcdEncoding encoding);

/// Parses a `.ply` (ascii or binary_little_endian; vertex x y z of any numeric type, other
/// properties and elements skipped). Throws std::invalid_argument as parse_pcd.
[[nodiscard]] std::vector<Vec3> parse_ply(std::span<const std::uint8_t> bytes);
/// Writes x y z float32 vertices as a `.ply`; throws as write_pcd.
[[nodiscard]] std::vector<std::uint8_t> write_ply(std::span<const Vec3> points,
                                                  PlyEncoding encoding);

/// Parses a Wavefront `.obj` (v and f records; polygons fan-triangulated; negative indices
/// allowed; other records ignored). Throws std::invalid_argument on a bad record, an index
/// out of range, a non-finite vertex or a mesh without triangles.
[[nodiscard]] Mesh parse_obj(std::span<const std::uint8_t> bytes);
/// Points on the surface of `mesh`, no farther than `spacing_m` (> 0) from any surface point's
/// nearest sample; throws std::invalid_argument on a bad spacing.
[[nodiscard]] std::vector<Vec3> sample_surface(const Mesh& mesh, double spacing_m);

/// Parameters of the free-space derivation of a bare cloud (rules above).
struct FreeSpaceRule {
  double max_vertical_span_m{12.0};    ///< floor-to-roof distance still called an opening
  double max_horizontal_span_m{15.0};  ///< wall-to-wall reach looked for in each direction
  int min_horizontal_hits{4};          ///< of 8 horizontal directions, in [1, 8]

  /// Throws std::invalid_argument naming the first non-finite or out-of-range field.
  void validate() const;
};

/// Builds a map from a point cloud: occupied voxels at the points, free voxels by `rule`.
/// Throws std::invalid_argument on an empty cloud, a non-finite point, a bad resolution or a
/// cloud whose box exceeds 2^15 voxels along an axis at that resolution.
[[nodiscard]] OccupancyMap map_from_points(std::span<const Vec3> points, double resolution_m,
                                           const FreeSpaceRule& rule = {});

/// Reads a map file by its extension: `.bt`/`.ot` as they are (`resolution_m` ignored; use 0),
/// `.pcd`/`.ply` via map_from_points, `.obj` sampled at resolution / 2 then map_from_points.
/// Throws std::invalid_argument for an unreadable file, an unknown extension (accepted: bt,
/// ot, pcd, ply, obj) or any of the parse errors above.
[[nodiscard]] OccupancyMap import_map(const std::filesystem::path& file, double resolution_m,
                                      const FreeSpaceRule& rule = {});

/// Reads a whole file; throws std::invalid_argument when it cannot be opened or read.
[[nodiscard]] std::vector<std::uint8_t> read_file_bytes(const std::filesystem::path& file);

}  // namespace adit::mapping
