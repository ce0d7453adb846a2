#include "adit/mapping/collision_checker.hpp"

#include "voxel_grid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace adit::mapping {
namespace {

using internal::Index3;
using internal::VoxelGrid;

// Squared distance from `p` to the box of voxel `i` (only the axes in `axes`).
double box_distance2(const VoxelGrid& g, const Index3& i, const Vec3& p, int axes) {
  const Vec3 lo = g.corner(i);
  double d2 = 0.0;
  for (int a = 0; a < axes; ++a) {
    const double d = std::max({lo[a] - p[a], 0.0, p[a] - (lo[a] + g.resolution())});
    d2 += d * d;
  }
  return d2;
}

bool sphere_free(const VoxelGrid& g, const Vec3& p, double r) {
  const Index3 a = g.index_of(p - Vec3::Constant(r));
  const Index3 b = g.index_of(p + Vec3::Constant(r));
  for (int z = a[2]; z <= b[2]; ++z) {
    for (int y = a[1]; y <= b[1]; ++y) {
      for (int x = a[0]; x <= b[0]; ++x) {
        const Index3 i{x, y, z};
        if (g.blocked(i) && box_distance2(g, i, p, 3) < r * r) return false;
      }
    }
  }
  return true;
}

// Ground body standing on the floor voxel below level `iz` with its centre at p.x, p.y.
bool stands(const VoxelGrid& g, const Vec3& p, int iz, double r, int layers) {
  const Index3 c = g.index_of(p);
  if (!g.blocked({c[0], c[1], iz - 1}) || g.blocked({c[0], c[1], iz})) return false;
  const Index3 a = g.index_of(p - Vec3(r, r, 0.0));
  const Index3 b = g.index_of(p + Vec3(r, r, 0.0));
  for (int z = iz + 1; z <= iz + layers; ++z) {
    for (int y = a[1]; y <= b[1]; ++y) {
      for (int x = a[0]; x <= b[0]; ++x) {
        const Index3 i{x, y, z};
        if (g.blocked(i) && box_distance2(g, i, p, 2) < r * r) return false;
      }
    }
  }
  return true;
}

}  // namespace

CollisionChecker::CollisionChecker(const OccupancyMap& map, const core::PlatformLimits& platform,
                                   bool unknown_is_free)
    : platform_(platform) {
  platform_.validate();
  const int pad = static_cast<int>(std::ceil(platform_.radius / map.resolution())) + 2;
  grid_ = std::make_unique<VoxelGrid>(map.tree(), unknown_is_free, pad);
  map_checksum_ = map.checksum();
}

CollisionChecker::~CollisionChecker() = default;
CollisionChecker::CollisionChecker(CollisionChecker&&) noexcept = default;
CollisionChecker& CollisionChecker::operator=(CollisionChecker&&) noexcept = default;

double CollisionChecker::resolution() const { return grid_->resolution(); }
double CollisionChecker::step() const { return grid_->resolution() / 2.0; }
Box CollisionChecker::bounds() const { return grid_->box(); }

int CollisionChecker::body_layers() const {
  return std::max(1, static_cast<int>(std::ceil(platform_.height / grid_->resolution() - 1e-9)));
}

std::optional<int> CollisionChecker::stand_level(const Vec3& p) const {
  const double zr = std::round((p.z() - grid_->corner({0, 0, 0}).z()) / grid_->resolution());
  const int level = static_cast<int>(std::clamp(zr, -1.0e9, 1.0e9));
  for (const int iz : {level, level - 1, level + 1}) {
    if (stands(*grid_, p, iz, platform_.radius, body_layers())) return iz;
  }
  return std::nullopt;
}

bool CollisionChecker::is_free(const Vec3& p) const {
  if (!p.allFinite()) return false;
  if (platform_.kind == core::PlatformKind::kAerial)
    return sphere_free(*grid_, p, platform_.radius);
  return stand_level(p).has_value();
}

bool CollisionChecker::segment_free(const Vec3& a, const Vec3& b) const {
  if (!a.allFinite() || !b.allFinite()) return false;
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step())));
  std::optional<int> previous;
  for (int i = 0; i <= n; ++i) {
    const Vec3 p = a + (b - a) * (static_cast<double>(i) / n);
    if (platform_.kind == core::PlatformKind::kAerial) {
      if (!sphere_free(*grid_, p, platform_.radius)) return false;
      continue;
    }
    const std::optional<int> level = stand_level(p);
    if (!level || (previous && std::abs(*level - *previous) > 1)) return false;
    previous = level;
  }
  return true;
}

std::optional<std::size_t> CollisionChecker::first_blocked_segment(const core::Path& path) const {
  if (path.size() == 1) return is_free(path[0]) ? std::nullopt : std::optional<std::size_t>(0);
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    if (!segment_free(path[i], path[i + 1])) return i;
  }
  return std::nullopt;
}

std::optional<Vec3> CollisionChecker::valid_position(const Vec3& p, double max_drop_m) const {
  if (!p.allFinite()) return std::nullopt;
  if (platform_.kind == core::PlatformKind::kAerial) {
    return is_free(p) ? std::optional<Vec3>(p) : std::nullopt;
  }
  const int top = grid_->index_of(p)[2] + 1;
  const int bottom = grid_->index_of(p - Vec3(0.0, 0.0, std::max(0.0, max_drop_m)))[2];
  for (int iz = top; iz >= bottom; --iz) {
    if (stands(*grid_, p, iz, platform_.radius, body_layers())) {
      return Vec3(p.x(), p.y(), grid_->corner({0, 0, iz}).z());
    }
  }
  return std::nullopt;
}

std::optional<Vec3> CollisionChecker::snap(const Vec3& p) const {
  const double drop = platform_.kind == core::PlatformKind::kGround
                          ? std::max(platform_.camera_z_max, platform_.height) + resolution()
                          : 0.0;
  return valid_position(p, drop);
}

std::vector<Vec3> CollisionChecker::valid_positions() const {
  std::vector<Vec3> out;
  const VoxelGrid& g = *grid_;
  const bool aerial = platform_.kind == core::PlatformKind::kAerial;
  for (int z = 0; z < g.size()[2]; ++z) {
    for (int y = 0; y < g.size()[1]; ++y) {
      for (int x = 0; x < g.size()[0]; ++x) {
        if (g.blocked({x, y, z})) continue;
        const Vec3 c = g.centre({x, y, z});
        if (aerial) {
          if (sphere_free(g, c, platform_.radius)) out.push_back(c);
        } else if (g.blocked({x, y, z - 1})) {
          const Vec3 floor(c.x(), c.y(), g.corner({x, y, z}).z());
          if (stands(g, floor, z, platform_.radius, body_layers())) out.push_back(floor);
        }
      }
    }
  }
  return out;
}

}  // namespace adit::mapping
