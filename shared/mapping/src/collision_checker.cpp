#include "adit/mapping/collision_checker.hpp"

#include "voxel_grid.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <span>
#include <unordered_map>
#include <stdexcept>

namespace adit::mapping {
namespace {

using internal::Index3;
using internal::VoxelGrid;

// A voxel collides with the body when its centre is closer than radius + res / 2 to the body's
// centre (sphere) or axis (ground cylinder): the body grown by the voxel's inscribed sphere.
bool sphere_free(const VoxelGrid& g, const Vec3& p, double r) {
  const double reach = r + g.resolution() / 2;
  const Index3 a = g.index_of(p - Vec3::Constant(reach));
  const Index3 b = g.index_of(p + Vec3::Constant(reach));
  for (int z = a[2]; z <= b[2]; ++z) {
    for (int y = a[1]; y <= b[1]; ++y) {
      for (int x = a[0]; x <= b[0]; ++x) {
        const Index3 i{x, y, z};
        if (g.blocked(i) && (g.centre(i) - p).squaredNorm() < reach * reach) return false;
      }
    }
  }
  return true;
}

using Words = std::span<std::uint64_t>;

// out |= `bits` shifted: bit n of out gets bit n + s of `bits` (0 past either end); s may be
// negative.
void or_shifted(std::span<const std::uint64_t> bits, std::int64_t s, Words out) {
  const auto size = static_cast<std::int64_t>(bits.size());
  const std::int64_t q = s >= 0 ? s / 64 : -((63 - s) / 64);  // floor(s / 64)
  const auto r = static_cast<int>(s - 64 * q);                // [0, 64)
  const auto at = [&](std::int64_t k) {
    return k >= 0 && k < size ? bits[static_cast<std::size_t>(k)] : std::uint64_t{0};
  };
  for (std::int64_t k = std::max<std::int64_t>(0, -q - 1); k < std::min(size, size - q); ++k) {
    const std::uint64_t lo = at(k + q);
    out[static_cast<std::size_t>(k)] |= r == 0 ? lo : (lo >> r) | (at(k + q + 1) << (64 - r));
  }
}

// out = `bits` OR-ed with itself shifted by -reach * step .. reach * step: a dilation along one
// axis (rows wrap into their neighbours, which only adds bits).
void dilate(std::span<const std::uint64_t> bits, std::int64_t step, int reach, Words out) {
  std::copy(bits.begin(), bits.end(), out.begin());
  for (int k = 1; k <= reach; ++k) {
    or_shifted(bits, k * step, out);
    or_shifted(bits, -k * step, out);
  }
}

// A floor top: a blocked voxel with a non-blocked one above it (the scanned floor surface).
bool floor_top(const VoxelGrid& g, const Index3& i) {
  return g.blocked(i) && !g.blocked({i[0], i[1], i[2] + 1});
}

// The envelope ground model (GroundRule::scan_support false): every blocked voxel is support,
// and so are the non-blocked voxels that bridge holes of a floor up to 3 voxels wide. A voxel is
// bridged when, along one of four horizontal lines through it (x, y, both diagonals), the floor
// tops nearest on both sides lie within the gap width and at heights that agree with it within one
// voxel (one of them on its level, the other on it or one voxel up or down: a sloped floor). Sorted
// linear indices. Only voxels with a floor top within the gap width and one level are tested (found
// a word of 64 voxels at a time): most free voxels of a drift are air far from any floor.
std::vector<std::uint64_t> envelope_support(const VoxelGrid& g) {
  constexpr int kGap = 3;
  constexpr std::array<std::array<int, 2>, 4> kLines{{{1, 0}, {0, 1}, {1, 1}, {1, -1}}};
  // Distance (voxels, 1..kGap; 0: none) to the nearest floor top along (dx, dy) within one level
  // of i's, and whether that top is on i's level itself.
  const auto reach = [&](const Index3& i, int dx, int dy) -> std::pair<int, bool> {
    for (int k = 1; k <= kGap; ++k) {
      const int x = i[0] + k * dx;
      const int y = i[1] + k * dy;
      const bool level = floor_top(g, {x, y, i[2]});
      if (level || floor_top(g, {x, y, i[2] - 1}) || floor_top(g, {x, y, i[2] + 1})) {
        return {k, level};
      }
      if (g.blocked({x, y, i[2] + 1})) break;  // a wall, not a hole
    }
    return {0, false};
  };
  // Candidates: clear, clear above (a hole under a free feet voxel), a floor top in reach.
  const std::uint64_t cells = g.cells();
  const auto layer = static_cast<std::int64_t>(g.size()[0]) * g.size()[1];
  const std::size_t size = g.words().size();
  std::vector<std::uint64_t> scratch(4 * size, 0);
  const Words blocked(scratch.data(), size);
  const Words above(scratch.data() + size, size);
  const Words tops(scratch.data() + 2 * size, size);
  const Words near(scratch.data() + 3 * size, size);
  std::copy(g.words().begin(), g.words().end(), blocked.begin());
  for (std::uint64_t n = cells; n < 64 * size; ++n)
    blocked[n / 64] &= ~(std::uint64_t{1} << (n % 64));
  or_shifted(blocked, layer, above);
  if (!g.unknown_is_free()) {  // above the top layer lies unknown space
    for (std::uint64_t n = cells - static_cast<std::uint64_t>(layer); n < cells; ++n) {
      above[n / 64] |= std::uint64_t{1} << (n % 64);
    }
  }
  for (std::size_t w = 0; w < size; ++w) tops[w] = blocked[w] & ~above[w];
  dilate(tops, layer, 1, near);           // a top on the voxel's level or one up or down,
  dilate(near, 1, kGap, tops);            // within the gap width along x,
  dilate(tops, g.size()[0], kGap, near);  // and along y
  for (std::size_t w = 0; w < size; ++w) near[w] &= ~blocked[w] & ~above[w];
  std::vector<std::uint64_t> out;
  g.for_each_set(near, [&](const Index3& i) {
    for (const auto& [dx, dy] : kLines) {
      const auto [a, level_a] = reach(i, dx, dy);
      if (a == 0) continue;
      const auto [b, level_b] = reach(i, -dx, -dy);
      if (b == 0 || a + b - 1 > kGap || !(level_a || level_b)) continue;
      out.push_back(g.linear(i));
      return;
    }
  });
  // As support bits: the blocked voxels and the bridged ones.
  for (std::size_t w = 0; w < size; ++w) near[w] = blocked[w];
  for (const std::uint64_t n : out) near[n / 64] |= std::uint64_t{1} << (n % 64);
  return {near.begin(), near.end()};
}

// Least drift air (metres) between a surface and one under it that makes the upper one clutter
// (closer surfaces are one rough or thick floor).
constexpr double kClutterAir = 0.8;

bool bit(std::span<const std::uint64_t> bits, std::uint64_t n) {
  return ((bits[n >> 6] >> (n & 63)) & 1U) != 0;
}

// The floor of a ground platform (GroundRule): the floor voxels and, OR-ed in, the bridged
// holes, as bits laid out like g.words(). `occupied` holds the occupied voxels only (same
// layout); `known_free(i)` tells free (not occupied, not unknown) voxels.
// A floor voxel: occupied, non-blocked above, and grounded: under at most `thick` occupied
// voxels, no other surface (an occupied voxel under `air` or more non-occupied ones) within
// `clutter` voxels, and not only free voxels there (some rock, unknown, or a rough floor).
// A bridged hole: a voxel holding no scan point with a non-blocked one above (a hole of a
// sparse floor scan, or the rock at the bottom of the drift space under one) such that along
// one of four horizontal lines through it (x, y, both diagonals) the floor voxels nearest on
// both sides, on its level or one up (a hole's bottom is never above the floor around it),
// leave at most `gap` voxels between them, with no wall between. Only voxels with a floor voxel
// in reach are tested (found a word of 64 voxels at a time): most voxels are far from a floor.
template <class KnownFree>
std::vector<std::uint64_t> floor_support(const VoxelGrid& g,
                                         std::span<const std::uint64_t> occupied,
                                         const KnownFree& known_free, int gap, int thick,
                                         int clutter, int air) {
  const std::uint64_t cells = g.cells();
  const auto layer = static_cast<std::int64_t>(g.size()[0]) * g.size()[1];
  const std::size_t size = g.words().size();
  std::vector<std::uint64_t> scratch(3 * size, 0);
  const Words above(scratch.data(), size);
  const Words tops(scratch.data() + size, size);
  const Words near(scratch.data() + 2 * size, size);
  std::vector<std::uint64_t> floor(size, 0);
  std::vector<std::uint64_t> blocked(g.words().begin(), g.words().end());
  for (std::uint64_t n = cells; n < 64 * size; ++n) {
    blocked[n / 64] &= ~(std::uint64_t{1} << (n % 64));
  }
  or_shifted(blocked, layer, above);
  if (!g.unknown_is_free()) {  // above the top layer lies unknown space
    for (std::uint64_t n = cells - static_cast<std::uint64_t>(layer); n < cells; ++n) {
      above[n / 64] |= std::uint64_t{1} << (n % 64);
    }
  }
  for (std::size_t w = 0; w < size; ++w) tops[w] = occupied[w] & ~above[w];
  const auto occ = [&](const Index3& i) { return g.inside(i) && bit(occupied, g.linear(i)); };
  // Down the column (x, y) from level `top`: after at most `thick` occupied voxels, -1 when
  // another surface lies under `air` or more voxels without a scan point within `clutter`
  // voxels (clutter, a ghost layer), 0 when only free drift space does (a ledge over a void),
  // 1 otherwise (rock, or a rough floor: its points a voxel or two apart).
  const auto under = [&](int x, int y, int top) {
    int z = top - 1;
    while (z > top - 1 - thick && occ({x, y, z})) --z;  // the surface's own thickness
    bool rock = false;
    for (int k = 0; k < clutter; ++k, --z) {
      if (occ({x, y, z})) return k >= air ? -1 : 1;
      rock = rock || !known_free({x, y, z});
    }
    return rock ? 1 : 0;
  };
  g.for_each_set(tops, [&](const Index3& i) {
    if (under(i[0], i[1], i[2]) != 1) return;
    // A thin surface with another under drift air beside it (a ghost layer offset by a voxel)
    // is clutter too; a solid one (a wall's top at a pit's edge, a thick floor) is not.
    bool solid = true;
    for (int k = 1; k <= thick && solid; ++k) solid = occ({i[0], i[1], i[2] - k});
    for (int dy = -1; dy <= 1 && !solid; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if ((dx != 0 || dy != 0) && under(i[0] + dx, i[1] + dy, i[2]) == -1) return;
      }
    }
    const std::uint64_t n = g.linear(i);
    floor[n / 64] |= std::uint64_t{1} << (n % 64);
  });
  if (gap <= 0) return floor;
  const auto is_floor = [&](const Index3& i) { return g.inside(i) && bit(floor, g.linear(i)); };
  constexpr std::array<std::array<int, 2>, 4> kLines{{{1, 0}, {0, 1}, {1, 1}, {1, -1}}};
  // Distance (voxels, 1..gap; 0: none) to the nearest floor voxel along (dx, dy) within one
  // level of i's, and whether it is on i's level itself.
  const auto reach = [&](const Index3& i, int dx, int dy) {
    for (int k = 1; k <= gap; ++k) {
      const int x = i[0] + k * dx;
      const int y = i[1] + k * dy;
      if (is_floor({x, y, i[2]}) || is_floor({x, y, i[2] + 1})) return k;
      if (g.blocked({x, y, i[2] + 1})) break;  // a wall, not a hole
    }
    return 0;
  };
  // Candidates: no scan point, non-blocked above (a hole of the floor or the rock under it, at
  // the bottom of the drift space), a floor voxel on its level or one up within the gap.
  std::copy(floor.begin(), floor.end(), tops.begin());
  or_shifted(floor, layer, tops);
  dilate(tops, 1, gap, near);            // within the gap along x,
  dilate(near, g.size()[0], gap, tops);  // and along y
  for (std::size_t w = 0; w < size; ++w) near[w] = tops[w] & ~occupied[w] & ~above[w];
  std::vector<std::uint64_t> bridged;
  g.for_each_set(near, [&](const Index3& i) {
    for (const auto& [dx, dy] : kLines) {
      const int a = reach(i, dx, dy);
      if (a == 0) continue;
      const int b = reach(i, -dx, -dy);
      if (b == 0 || a + b - 1 > gap) continue;
      bridged.push_back(g.linear(i));
      return;
    }
  });
  for (const std::uint64_t n : bridged) floor[n / 64] |= std::uint64_t{1} << (n % 64);
  return floor;
}

// Ground body with its feet on level `iz` and its axis at p.x, p.y: supported by a floor or
// bridged voxel under the axis (`support`), the voxel at the feet free, and the layers above it
// up to the body height clear of blocked voxels (the feet layer is the one-voxel step
// allowance).
bool stands(const VoxelGrid& g, std::span<const std::uint64_t> support, bool envelope,
            const Vec3& p, int iz, double r, int layers) {
  const Index3 c = g.index_of(p);
  if (g.blocked({c[0], c[1], iz})) return false;
  const Index3 under{c[0], c[1], iz - 1};
  if (g.inside(under) ? !bit(support, g.linear(under)) : !(envelope && g.blocked(under))) {
    return false;
  }
  const double reach = r + g.resolution() / 2;
  const Index3 a = g.index_of(p - Vec3(reach, reach, 0.0));
  const Index3 b = g.index_of(p + Vec3(reach, reach, 0.0));
  for (int z = iz + 1; z <= iz + layers; ++z) {
    for (int y = a[1]; y <= b[1]; ++y) {
      for (int x = a[0]; x <= b[0]; ++x) {
        const Index3 i{x, y, z};
        if (!g.blocked(i)) continue;
        const Vec3 d = g.centre(i) - p;
        if (d.x() * d.x() + d.y() * d.y() < reach * reach) return false;
      }
    }
  }
  return true;
}

// `region` clipped to `within` (both metres), keeping at least one voxel of `within` on each
// axis: a region beside `within` keeps the voxel layer nearest to it.
Box clip(const Box& region, const Box& within, double res) {
  Box out;
  for (int a = 0; a < 3; ++a) {
    out.min[a] = std::clamp(region.min[a], within.min[a], within.max[a] - res);
    out.max[a] = std::clamp(region.max[a], out.min[a] + res, within.max[a]);
  }
  return out;
}

// The part of `region` a region checker's grid must cover. Outside the voxels the map knows
// everything is unknown, so dropping it changes no answer: the region is clipped to OctoMap's
// addressable range (cheap; its keys never overflow), and, when it would still span more than
// VoxelGrid::kMaxCells voxels, to the box of the map's known voxels (one pass over the leaves).
Box grid_region(const OccupancyMap& map, const Box& region) {
  const double res = map.resolution();
  const double range = res * std::ldexp(1.0, static_cast<int>(map.tree().getTreeDepth()) - 1);
  Box out = clip(region, Box{Vec3::Constant(-range), Vec3::Constant(range)}, res);
  const Vec3 cells = (out.max - out.min) / res;
  if (cells.prod() > static_cast<double>(VoxelGrid::kMaxCells)) {
    if (const auto known = map.bounds()) out = clip(out, *known, res);
  }
  return out;
}

}  // namespace

void GroundRule::validate() const {
  if (!std::isfinite(max_gap_m) || max_gap_m < 0.0) {
    throw std::invalid_argument("GroundRule.max_gap_m must be finite and >= 0");
  }
  if (!std::isfinite(max_step_m) || max_step_m <= 0.0) {
    throw std::invalid_argument("GroundRule.max_step_m must be finite and > 0");
  }
  if (!std::isfinite(max_slope_deg) || max_slope_deg <= 0.0 || max_slope_deg >= 90.0) {
    throw std::invalid_argument("GroundRule.max_slope_deg must be in (0, 90)");
  }
  if (!std::isfinite(max_floor_thickness_m) || max_floor_thickness_m < 0.0) {
    throw std::invalid_argument("GroundRule.max_floor_thickness_m must be finite and >= 0");
  }
  if (!std::isfinite(max_clutter_height_m) || max_clutter_height_m <= 0.0) {
    throw std::invalid_argument("GroundRule.max_clutter_height_m must be finite and > 0");
  }
}

CollisionChecker::CollisionChecker(const OccupancyMap& map, const core::PlatformLimits& platform,
                                   bool unknown_is_free, const GroundRule& ground)
    : platform_(platform), ground_(ground) {
  platform_.validate();
  ground_.validate();
  const int pad = static_cast<int>(std::ceil(platform_.radius / map.resolution())) + 2;
  grid_ = std::make_unique<VoxelGrid>(map.tree(), unknown_is_free, pad);
  if (platform_.kind == core::PlatformKind::kGround) {
    if (ground_.scan_support)
      other_ = std::make_unique<VoxelGrid>(map.tree(), !unknown_is_free, pad);
    build_ground();
  }
  map_checksum_ = map.checksum();
}

CollisionChecker::CollisionChecker(const OccupancyMap& map, const core::PlatformLimits& platform,
                                   const Box& region, bool unknown_is_free,
                                   const GroundRule& ground)
    : platform_(platform), ground_(ground), region_(region) {
  platform_.validate();
  ground_.validate();
  if (!region.min.allFinite() || !region.max.allFinite() ||
      !(region.min.array() < region.max.array()).all()) {
    throw std::invalid_argument("collision checker region: must be finite with min < max");
  }
  const Box covered = grid_region(map, region);
  grid_ = std::make_unique<VoxelGrid>(map.tree(), unknown_is_free, 0, covered);
  if (platform_.kind == core::PlatformKind::kGround) {
    if (ground_.scan_support) {
      other_ = std::make_unique<VoxelGrid>(map.tree(), !unknown_is_free, 0, covered);
    }
    build_ground();
  }
}

void CollisionChecker::build_ground() {
  const VoxelGrid& g = *grid_;
  if (!ground_.scan_support) {
    support_ = envelope_support(g);
    return;
  }
  // One grid holds blocked = occupied (unknown free), the other blocked = not known free.
  const VoxelGrid& occupied = g.unknown_is_free() ? g : *other_;
  const VoxelGrid& unknown_blocked = g.unknown_is_free() ? *other_ : g;
  const int thick = std::max(
      1, static_cast<int>(std::ceil(ground_.max_floor_thickness_m / g.resolution() - 1e-9)));
  support_ = floor_support(
      g, occupied.words(), [&](const Index3& i) { return !unknown_blocked.blocked(i); }, max_gap(),
      thick,
      std::max(1, static_cast<int>(std::ceil(ground_.max_clutter_height_m / g.resolution()))),
      std::max(1, static_cast<int>(std::ceil(kClutterAir / g.resolution() - 1e-9))));
}

namespace {

// CollisionChecker::max_gap() for a rule and resolution.
int gap_voxels(const GroundRule& ground, double resolution) {
  if (!ground.scan_support) return 3;
  return static_cast<int>(std::floor(ground.max_gap_m / resolution + 1e-9));
}

}  // namespace

int CollisionChecker::max_gap() const { return gap_voxels(ground_, grid_->resolution()); }

int CollisionChecker::max_step() const {
  return std::max(1, static_cast<int>(std::floor(ground_.max_step_m / grid_->resolution() + 1e-9)));
}

CollisionChecker::~CollisionChecker() = default;
CollisionChecker::CollisionChecker(CollisionChecker&&) noexcept = default;
CollisionChecker& CollisionChecker::operator=(CollisionChecker&&) noexcept = default;

double CollisionChecker::resolution() const { return grid_->resolution(); }
double CollisionChecker::step() const { return grid_->resolution() / 2.0; }
Box CollisionChecker::bounds() const { return grid_->box(); }

CollisionChecker::Reach CollisionChecker::exact_reach(const core::PlatformLimits& platform,
                                                      double resolution, const GroundRule& ground) {
  // Horizontally: the body grown by a segment's half sample spacing (step()), then the voxels
  // read to bridge a floor hole (max_gap()). Vertically: aerial the same sphere; ground the
  // body above the floor and the drop to the floor below, each with the snap's voxel, and with
  // scan support the floor's thickness and the clutter test's height under it.
  const double res = resolution;
  const double side = platform.radius + res / 2.0 + res * (gap_voxels(ground, res) + 3);
  if (platform.kind != core::PlatformKind::kGround) return {side, side, side};
  const double floor_reach =
      ground.scan_support ? ground.max_floor_thickness_m + ground.max_clutter_height_m : 0.0;
  return {
      side, platform.radius + platform.height + 3 * res,
      std::max(platform.camera_z_max, platform.height) + platform.radius + floor_reach + 4 * res};
}

bool CollisionChecker::exact_at(const Vec3& p) const {
  if (!region_) return true;
  const Reach reach = exact_reach(platform_, grid_->resolution(), ground_);
  const Box& r = *region_;
  return p.allFinite() && p.x() - reach.side >= r.min.x() && p.x() + reach.side <= r.max.x() &&
         p.y() - reach.side >= r.min.y() && p.y() + reach.side <= r.max.y() &&
         p.z() - reach.down >= r.min.z() && p.z() + reach.up <= r.max.z();
}

int CollisionChecker::body_layers() const {
  // Layers above the feet voxel that the body reaches into.
  return std::max(1,
                  static_cast<int>(std::ceil(platform_.height / grid_->resolution() - 1e-9)) - 1);
}

std::optional<int> CollisionChecker::stand_level(const Vec3& p, double radius) const {
  // The level whose floor is nearest to p (in the key frame: the same for every grid).
  const int level = grid_->index_of(p + Vec3(0.0, 0.0, grid_->resolution() / 2))[2];
  for (const int iz : {level, level - 1, level + 1}) {
    if (stands(*grid_, support_, !ground_.scan_support, p, iz, radius, body_layers())) return iz;
  }
  return std::nullopt;
}

bool CollisionChecker::is_free(const Vec3& p) const {
  if (!p.allFinite()) return false;
  if (platform_.kind == core::PlatformKind::kAerial)
    return sphere_free(*grid_, p, platform_.radius);
  return stand_level(p, platform_.radius).has_value();
}

bool CollisionChecker::segment_free(const Vec3& a, const Vec3& b) const {
  if (!a.allFinite() || !b.allFinite()) return false;
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step())));
  // Every point of the segment lies within half a sample spacing of a sample, so samples are
  // checked with the body grown by that much: a free segment is free everywhere, not only at
  // its samples.
  const double grown = platform_.radius + (b - a).norm() / (2.0 * n);
  std::optional<int> previous;
  std::optional<int> first;
  const int step = max_step();
  for (int i = 0; i <= n; ++i) {
    const Vec3 p = a + (b - a) * (static_cast<double>(i) / n);
    if (platform_.kind == core::PlatformKind::kAerial) {
      if (!sphere_free(*grid_, p, grown)) return false;
      continue;
    }
    const std::optional<int> level = stand_level(p, grown);
    if (!level || (previous && std::abs(*level - *previous) > step)) return false;
    previous = level;
    if (!first) first = level;
  }
  if (platform_.kind == core::PlatformKind::kAerial) return true;
  // Slope end to end, with one voxel of quantisation (a sloped floor steps one voxel at a time).
  const double rise = std::abs(*previous - *first) * grid_->resolution();
  const double run = (b - a).head<2>().norm();
  constexpr double kDegree = 3.14159265358979323846 / 180.0;
  return rise <= grid_->resolution() + std::tan(ground_.max_slope_deg * kDegree) * run + 1e-9;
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
  // The position's own level first (as is_free snaps), then downwards within the drop.
  std::optional<int> level = stand_level(p, platform_.radius);
  const int bottom = grid_->index_of(p - Vec3(0.0, 0.0, std::max(0.0, max_drop_m)))[2];
  for (int iz = grid_->index_of(p)[2] - 1; !level && iz >= bottom; --iz) {
    if (stands(*grid_, support_, !ground_.scan_support, p, iz, platform_.radius, body_layers()))
      level = iz;
  }
  if (!level) return std::nullopt;
  const double floor = grid_->corner({0, 0, *level}).z();
  // A position already on the floor comes back bit-identical.
  return std::abs(floor - p.z()) < 1e-9 ? p : Vec3(p.x(), p.y(), floor);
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
        } else {
          const Vec3 floor(c.x(), c.y(), g.corner({x, y, z}).z());
          if (stands(g, support_, !ground_.scan_support, floor, z, platform_.radius, body_layers()))
            out.push_back(floor);
        }
      }
    }
  }
  return out;
}

std::vector<GhostLayer> CollisionChecker::ghost_floor_layers(double min_area_m2) const {
  std::vector<GhostLayer> out;
  if (platform_.kind != core::PlatformKind::kGround || !ground_.scan_support) return out;
  const VoxelGrid& g = *grid_;
  const VoxelGrid& occupied = g.unknown_is_free() ? g : *other_;
  const double res = g.resolution();
  const int lo = std::max(1, static_cast<int>(std::ceil(0.4 / res - 1e-9)));
  const int hi = static_cast<int>(std::floor(1.6 / res + 1e-9));
  // Columns with a floor voxel (not a bridged hole: it has scan points) and, lo..hi voxels
  // above it with no occupied voxel between, an occupied surface with a non-blocked voxel above.
  struct Column {
    Index3 floor;
    int upper;  // level of the upper surface
  };
  std::vector<Column> columns;
  g.for_each_set(support_, [&](const Index3& i) {
    if (!occupied.blocked(i)) return;  // a bridged hole
    for (int k = 1; k <= hi; ++k) {
      const Index3 j{i[0], i[1], i[2] + k};
      if (occupied.blocked(j)) {
        if (k >= lo && !g.blocked({j[0], j[1], j[2] + 1})) columns.push_back({i, j[2]});
        return;
      }
    }
  });
  // Regions: columns 8-connected horizontally with floors within one level (union-find).
  std::vector<std::size_t> parent(columns.size());
  for (std::size_t k = 0; k < parent.size(); ++k) parent[k] = k;
  const auto find = [&](std::size_t k) {
    while (parent[k] != k) k = parent[k] = parent[parent[k]];
    return k;
  };
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> by_column;
  const auto column_key = [](int x, int y) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(x)) << 32) |
           static_cast<std::uint32_t>(y);
  };
  for (std::size_t k = 0; k < columns.size(); ++k) {
    by_column[column_key(columns[k].floor[0], columns[k].floor[1])].push_back(k);
  }
  for (std::size_t k = 0; k < columns.size(); ++k) {
    const Index3& f = columns[k].floor;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const auto it = by_column.find(column_key(f[0] + dx, f[1] + dy));
        if (it == by_column.end()) continue;
        for (const std::size_t m : it->second) {
          if (std::abs(columns[m].floor[2] - f[2]) <= 1) parent[find(m)] = find(k);
        }
      }
    }
  }
  std::map<std::size_t, GhostLayer> regions;  // root -> region (ordered: deterministic)
  for (std::size_t k = 0; k < columns.size(); ++k) {
    const Column& c = columns[k];
    auto [it, inserted] = regions.try_emplace(find(k));
    GhostLayer& r = it->second;
    const Vec3 low = g.corner({c.floor[0], c.floor[1], c.floor[2] + 1});
    const Vec3 high = g.corner({c.floor[0] + 1, c.floor[1] + 1, c.upper + 1});
    if (inserted) r.region = Box{low, high};
    r.region.min = r.region.min.cwiseMin(low);
    r.region.max = r.region.max.cwiseMax(high);
    ++r.columns;
    r.separation_m += (c.upper - c.floor[2]) * res;
  }
  for (auto& [root, r] : regions) {
    r.area_m2 = static_cast<double>(r.columns) * res * res;
    r.separation_m /= static_cast<double>(r.columns);
    if (r.area_m2 >= min_area_m2) out.push_back(r);
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const GhostLayer& a, const GhostLayer& b) { return a.columns > b.columns; });
  return out;
}

}  // namespace adit::mapping
