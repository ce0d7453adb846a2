#pragma once

#include "adit/core/geometry.hpp"
#include "adit/core/platform.hpp"
#include "adit/sim/mesh.hpp"
#include "adit/sim/ray_caster.hpp"

#include <optional>

namespace adit::sim {

/// The true world of a simulation: a triangle mesh and its ray caster. Several simulated
/// robots may share one (they do not see each other). Immutable; thread-safe.
class World {
 public:
  /// Builds the ray caster; throws std::invalid_argument for an invalid or empty mesh.
  explicit World(TriangleMesh mesh);

  /// The true world's mesh.
  [[nodiscard]] const TriangleMesh& mesh() const { return mesh_; }
  /// The ray caster over `mesh()`.
  [[nodiscard]] const RayCaster& caster() const { return caster_; }

  /// Distance (m) from `point` to the nearest surface, capped at `max_distance`.
  [[nodiscard]] double clearance(const core::Vec3& point, double max_distance = 10.0) const;

  /// Height (m) of the first surface straight below `point` within `max_drop`, or nullopt.
  [[nodiscard]] std::optional<double> floor_below(const core::Vec3& point,
                                                  double max_drop = 5.0) const;

  /// Whether a robot body with camera mount at `position` touches the world. Aerial: a
  /// sphere of `limits.radius`. Ground: a vertical capsule of `limits.radius` whose axis runs
  /// from `radius + kGroundMargin` above the floor below up to the camera or to
  /// `height - radius` above the floor, whichever is higher (the floor itself is not a
  /// collision). A ground pose with no floor below within 5 m counts as in collision.
  [[nodiscard]] bool in_collision(const core::Vec3& position,
                                  const core::PlatformLimits& limits) const;

  /// Gap kept between the floor and the bottom of a ground robot's body capsule, m.
  static constexpr double kGroundMargin = 0.05;

 private:
  TriangleMesh mesh_;
  RayCaster caster_;
};

}  // namespace adit::sim
