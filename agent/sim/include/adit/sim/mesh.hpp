#pragma once

#include "adit/core/geometry.hpp"

#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace adit::sim {

/// A triangle soup with shared vertices, world frame, metres. Plain value type.
///
/// Triangles index `vertices`; their winding (counter-clockwise seen from outside) gives the
/// outward normal of closed shapes, but ray casting and distance queries ignore it.
struct TriangleMesh {
  std::vector<core::Vec3> vertices;                     ///< m
  std::vector<std::array<std::uint32_t, 3>> triangles;  ///< indices into `vertices`

  /// Appends `other`'s triangles (indices shifted).
  void append(const TriangleMesh& other);
  /// Axis-aligned bounds of the vertices (empty box for an empty mesh).
  [[nodiscard]] Eigen::AlignedBox3d bounds() const;
  /// Sum of triangle areas, m^2.
  [[nodiscard]] double area() const;
  /// Throws std::invalid_argument naming `what` when a vertex is not finite, an index is out
  /// of range, or the mesh has no triangle.
  void validate(const std::string& what) const;
};

/// A closed axis-aligned box, normals outward.
[[nodiscard]] TriangleMesh make_box(const Eigen::AlignedBox3d& box);

/// A closed box of half-extents `half` (m) centred at `centre`, rotated by `yaw` about +z.
[[nodiscard]] TriangleMesh make_oriented_box(const core::Vec3& centre, const core::Vec3& half,
                                             double yaw);

/// Writes Wavefront OBJ (`v x y z` and 1-based `f a b c` lines); throws std::runtime_error
/// when the file cannot be written.
void write_obj(const TriangleMesh& mesh, const std::filesystem::path& path);

/// Reads the OBJ subset Adit writes and common exporters emit: `v` lines (extra components
/// ignored), `f` lines with 3 or more vertices (fan-triangulated; `a/b/c` forms and negative
/// indices accepted), other statements ignored. Throws std::invalid_argument naming the file
/// and line for malformed input, and std::runtime_error when the file cannot be read.
[[nodiscard]] TriangleMesh read_obj(const std::filesystem::path& path);

}  // namespace adit::sim
