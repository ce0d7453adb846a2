#pragma once

#include "adit/sim/mesh.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <memory>
#include <optional>
#include <span>

namespace adit::sim {

/// Ray casting and distance queries against a triangle mesh, with Embree 3 (a BVH).
///
/// Immutable after construction; the const queries are thread-safe. Move-only.
class RayCaster {
 public:
  /// Builds the acceleration structure; throws std::invalid_argument for an invalid or empty
  /// mesh (TriangleMesh::validate) and std::runtime_error when Embree fails.
  explicit RayCaster(const TriangleMesh& mesh);
  ~RayCaster();
  RayCaster(RayCaster&& other) noexcept;
  RayCaster& operator=(RayCaster&& other) noexcept;
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  /// Distance (m) along the unit `direction` from `origin` to the first surface within
  /// `max_range`, or nullopt when nothing is hit.
  [[nodiscard]] std::optional<double> cast(const core::Vec3& origin, const core::Vec3& direction,
                                           double max_range) const;

  /// A ray's first surface: distance (m) and the unit normal of the triangle hit, turned to
  /// face the ray's origin.
  struct Hit {
    double distance{0.0};
    core::Vec3 normal{core::Vec3::UnitZ()};
  };
  /// The first surface along the unit `direction` from `origin` within `max_range`, or
  /// nullopt when nothing is hit.
  [[nodiscard]] std::optional<Hit> hit(const core::Vec3& origin, const core::Vec3& direction,
                                       double max_range) const;

  /// Casts one ray per unit direction from `origin` (ray packets); `ranges[i]` gets the hit
  /// distance (m) or +infinity when nothing is hit within `max_range`. Throws
  /// std::invalid_argument when the spans differ in size.
  void cast_many(const core::Vec3& origin, std::span<const Eigen::Vector3f> directions,
                 double max_range, std::span<float> ranges) const;

  /// Distance (m) from `point` to the nearest surface point, or `max_distance` when none is
  /// nearer than that.
  [[nodiscard]] double distance(const core::Vec3& point, double max_distance) const;

  /// Number of triangles in the scene.
  [[nodiscard]] std::size_t triangle_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace adit::sim
