#include "adit/sim/world.hpp"

#include <algorithm>
#include <cmath>

namespace adit::sim {

World::World(TriangleMesh mesh) : mesh_(std::move(mesh)), caster_(mesh_) {}

double World::clearance(const core::Vec3& point, double max_distance) const {
  return caster_.distance(point, max_distance);
}

std::optional<double> World::floor_below(const core::Vec3& point, double max_drop) const {
  const auto hit = caster_.cast(point, -core::Vec3::UnitZ(), max_drop);
  if (!hit) return std::nullopt;
  return point.z() - *hit;
}

bool World::in_collision(const core::Vec3& position, const core::PlatformLimits& limits) const {
  const double r = limits.radius;
  if (limits.kind == core::PlatformKind::kAerial) return clearance(position, r) < r;
  const auto floor = floor_below(position);
  if (!floor) return true;
  const double bottom = *floor + r + kGroundMargin;
  const double top = std::max({bottom, position.z(), *floor + limits.height - r});
  // One query settles the common case: nothing within reach of any point of the axis.
  const double half = 0.5 * (top - bottom);
  const core::Vec3 middle(position.x(), position.y(), bottom + half);
  if (clearance(middle, r + half + 1e-3) >= r + half) return false;
  // Sample the capsule axis densely enough that the gap between samples is below 1 cm.
  const int samples = 1 + static_cast<int>(std::ceil((top - bottom) / 0.02));
  for (int i = 0; i <= samples; ++i) {
    const double z = bottom + (top - bottom) * i / samples;
    if (clearance({position.x(), position.y(), z}, r) < r) return true;
  }
  return false;
}

}  // namespace adit::sim
