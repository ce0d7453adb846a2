#include "adit/mapping/map_import.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace adit::mapping {
namespace {

// Dense bit set over a box of voxels.
class Bits {
 public:
  Bits(int nx, int ny, int nz)
      : nx_(nx),
        ny_(ny),
        nz_(nz),
        words_((static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny) *
                    static_cast<std::size_t>(nz) +
                63) /
                   64,
               0) {}
  [[nodiscard]] std::size_t at(int x, int y, int z) const {
    return (static_cast<std::size_t>(z) * static_cast<std::size_t>(ny_) +
            static_cast<std::size_t>(y)) *
               static_cast<std::size_t>(nx_) +
           static_cast<std::size_t>(x);
  }
  [[nodiscard]] bool get(int x, int y, int z) const {
    if (x < 0 || y < 0 || z < 0 || x >= nx_ || y >= ny_ || z >= nz_) return false;
    const std::size_t n = at(x, y, z);
    return ((words_[n >> 6] >> (n & 63)) & 1U) != 0;
  }
  void set(int x, int y, int z) {
    const std::size_t n = at(x, y, z);
    words_[n >> 6] |= std::uint64_t{1} << (n & 63);
  }
  /// `out` = these bits dilated along one axis (`stride`: 1, nx or nx * ny) by `reach` voxels
  /// each way (same box). Rows wrap into their neighbours: exact where the set bits lie at least
  /// `reach` voxels inside the box.
  void dilate(std::size_t stride, int reach, Bits& out) const {
    out.words_ = words_;
    for (int k = 1; k <= reach; ++k) {
      const auto s = static_cast<std::int64_t>(static_cast<std::size_t>(k) * stride);
      out.or_shifted(words_, s);
      out.or_shifted(words_, -s);
    }
  }

 private:
  // words_ |= `src` shifted so that bit n reads bit n + s (0 past either end).
  void or_shifted(const std::vector<std::uint64_t>& src, std::int64_t s) {
    const auto size = static_cast<std::int64_t>(src.size());
    const std::int64_t q = s >= 0 ? s / 64 : -((63 - s) / 64);  // floor(s / 64)
    const auto r = static_cast<int>(s - 64 * q);                // [0, 64)
    const auto at = [&](std::int64_t k) {
      return k >= 0 && k < size ? src[static_cast<std::size_t>(k)] : std::uint64_t{0};
    };
    for (std::int64_t k = 0; k < size; ++k) {
      const std::uint64_t lo = at(k + q);
      const std::uint64_t v = r == 0 ? lo : (lo >> r) | (at(k + q + 1) << (64 - r));
      words_[static_cast<std::size_t>(k)] |= v;
    }
  }

 public:
 private:
  int nx_;
  int ny_;
  int nz_;
  std::vector<std::uint64_t> words_;
};

constexpr int kMaxKey = kMaxVoxelsFromOrigin;  // OctoMap keys span +-32768 voxels around the origin

// Median distance from a point to its nearest other point, metres (over at most kSpacingQueries
// points spread evenly through the cloud); 0 for a single point or coincident points only.
double median_spacing(std::span<const Vec3> points) {
  constexpr std::size_t kSpacingQueries = 20'000;
  if (points.size() < 2) return 0.0;
  const std::size_t every = std::max<std::size_t>(1, points.size() / kSpacingQueries);
  // Cells of edge h: a nearest neighbour closer than h lies in the 27 cells around a point.
  // h grows until the median is found within it.
  Vec3 lo = points.front();
  Vec3 hi = points.front();
  for (const Vec3& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double extent = std::max(1e-6, (hi - lo).maxCoeff());
  for (double h = extent / 4096.0;; h *= 4.0) {
    const auto cell = [&](const Vec3& p, int a) {
      return static_cast<std::int64_t>(std::floor((p[a] - lo[a]) / h));
    };
    const auto key = [](std::int64_t x, std::int64_t y, std::int64_t z) {
      return (static_cast<std::uint64_t>(x) << 42) ^ (static_cast<std::uint64_t>(y) << 21) ^
             static_cast<std::uint64_t>(z);
    };
    std::vector<std::pair<std::uint64_t, std::uint32_t>> sorted(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      sorted[i] = {key(cell(points[i], 0), cell(points[i], 1), cell(points[i], 2)),
                   static_cast<std::uint32_t>(i)};
    }
    std::sort(sorted.begin(), sorted.end());
    std::vector<double> nearest;
    for (std::size_t i = 0; i < points.size(); i += every) {
      const Vec3& p = points[i];
      double best = h;  // h: none closer than h
      for (std::int64_t dz = -1; dz <= 1; ++dz) {
        for (std::int64_t dy = -1; dy <= 1; ++dy) {
          for (std::int64_t dx = -1; dx <= 1; ++dx) {
            const std::uint64_t k = key(cell(p, 0) + dx, cell(p, 1) + dy, cell(p, 2) + dz);
            auto it = std::lower_bound(sorted.begin(), sorted.end(),
                                       std::pair<std::uint64_t, std::uint32_t>{k, 0});
            for (; it != sorted.end() && it->first == k; ++it) {
              if (it->second != i) best = std::min(best, (points[it->second] - p).norm());
            }
          }
        }
      }
      nearest.push_back(best);
    }
    const auto mid = nearest.begin() + static_cast<std::ptrdiff_t>(nearest.size() / 2);
    std::nth_element(nearest.begin(), mid, nearest.end());
    if (*mid < h || h > 2.0 * extent) return *mid < h ? *mid : 0.0;
  }
}

}  // namespace

void FreeSpaceRule::validate() const {
  if (!std::isfinite(max_vertical_span_m) || max_vertical_span_m <= 0.0) {
    throw std::invalid_argument("FreeSpaceRule.max_vertical_span_m must be finite and > 0");
  }
  if (!std::isfinite(max_horizontal_span_m) || max_horizontal_span_m <= 0.0) {
    throw std::invalid_argument("FreeSpaceRule.max_horizontal_span_m must be finite and > 0");
  }
  if (min_horizontal_hits < 1 || min_horizontal_hits > 8) {
    throw std::invalid_argument("FreeSpaceRule.min_horizontal_hits must be in [1, 8]");
  }
  if (!std::isfinite(close_radius_m) || close_radius_m < 0.0 || close_radius_m > kMaxCloseRadiusM) {
    throw std::invalid_argument("FreeSpaceRule.close_radius_m must be in [0, " +
                                std::to_string(kMaxCloseRadiusM) + "] m (0: from the spacing)");
  }
}

int FreeSpaceRule::close_voxels(std::span<const Vec3> points, double resolution_m) const {
  const double radius = close_radius_m > 0.0
                            ? close_radius_m
                            : std::min(kMaxCloseRadiusM, kCloseSpacings * median_spacing(points));
  return std::max(1, static_cast<int>(std::lround(radius / resolution_m)));
}

OccupancyMap map_from_points(std::span<const Vec3> points, double resolution_m,
                             const FreeSpaceRule& rule) {
  OccupancyMap map(resolution_m);  // validates the resolution
  rule.validate();
  if (points.empty()) throw std::invalid_argument("map_from_points: the cloud is empty");
  const double res = resolution_m;
  std::array<int, 3> lo{kMaxKey, kMaxKey, kMaxKey};
  std::array<int, 3> hi{-kMaxKey, -kMaxKey, -kMaxKey};
  std::vector<std::array<int, 3>> keys(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      throw std::invalid_argument("map_from_points: point " + std::to_string(i) +
                                  " has a NaN or infinite coordinate");
    }
    for (int a = 0; a < 3; ++a) {
      const double k = std::floor(points[i][a] / res);
      if (std::abs(k) >= kMaxKey) {
        throw std::invalid_argument("map_from_points: point " + std::to_string(i) +
                                    " lies more than 32000 voxels from the origin at " +
                                    std::to_string(res) + " m; use a coarser resolution");
      }
      keys[i][static_cast<std::size_t>(a)] = static_cast<int>(k);
      lo[static_cast<std::size_t>(a)] =
          std::min(lo[static_cast<std::size_t>(a)], static_cast<int>(k));
      hi[static_cast<std::size_t>(a)] =
          std::max(hi[static_cast<std::size_t>(a)], static_cast<int>(k));
    }
  }
  // The closing's half-width, and that much margin for it.
  const int close = rule.close_voxels(points, res);
  for (int a = 0; a < 3; ++a) {
    lo[static_cast<std::size_t>(a)] -= close;
    hi[static_cast<std::size_t>(a)] += close;
  }
  const int nx = hi[0] - lo[0] + 1;
  const int ny = hi[1] - lo[1] + 1;
  const int nz = hi[2] - lo[2] + 1;
  if (static_cast<std::int64_t>(nx) * ny * nz > kMaxCloudCells) {
    throw std::invalid_argument("map_from_points: the cloud's box is " + std::to_string(nx) +
                                " x " + std::to_string(ny) + " x " + std::to_string(nz) +
                                " voxels, too many at " + std::to_string(res) +
                                " m; use a coarser resolution");
  }
  Bits occupied(nx, ny, nz);
  for (const auto& k : keys) occupied.set(k[0] - lo[0], k[1] - lo[1], k[2] - lo[2]);
  // The closed surface: occupied, dilated by a cube of half-width `close`: a ray passing
  // within `close` voxels of a scan point meets it, so holes of the scan up to 2 * close voxels
  // wide are closed (and rock within `close` voxels behind a wall is enclosed with the drift).
  Bits closed = occupied;
  {
    Bits scratch(nx, ny, nz);
    for (const std::size_t stride : {std::size_t{1}, static_cast<std::size_t>(nx),
                                     static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny)}) {
      closed.dilate(stride, close, scratch);
      std::swap(closed, scratch);
    }
  }

  octomap::OcTree& tree = map.tree();
  const auto key_of = [&](int x, int y, int z) {
    return octomap::OcTreeKey(static_cast<octomap::key_type>(x + lo[0] + 32768),
                              static_cast<octomap::key_type>(y + lo[1] + 32768),
                              static_cast<octomap::key_type>(z + lo[2] + 32768));
  };
  const int vspan = std::max(1, static_cast<int>(std::floor(rule.max_vertical_span_m / res)));
  constexpr std::array<std::array<int, 2>, 8> kDirs{
      {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}}};
  std::vector<int> up(static_cast<std::size_t>(nz));
  std::vector<int> down(static_cast<std::size_t>(nz));
  for (int y = 0; y < ny; ++y) {
    for (int x = 0; x < nx; ++x) {
      // Distance (voxels) to the nearest closed voxel strictly below / above, per z (INT_MAX:
      // none, whatever the box's height).
      int last = -1;
      bool any = false;
      for (int z = 0; z < nz; ++z) {
        down[static_cast<std::size_t>(z)] = last < 0 ? INT_MAX : z - last;
        if (closed.get(x, y, z)) {
          last = z;
          any = true;
        }
      }
      if (!any) continue;
      last = -1;
      for (int z = nz - 1; z >= 0; --z) {
        up[static_cast<std::size_t>(z)] = last < 0 ? INT_MAX : last - z;
        if (closed.get(x, y, z)) last = z;
      }
      for (int z = 0; z < nz; ++z) {
        if (occupied.get(x, y, z)) {
          tree.setNodeValue(key_of(x, y, z), tree.getClampingThresMaxLog(), true);
          continue;
        }
        if (up[static_cast<std::size_t>(z)] > vspan || down[static_cast<std::size_t>(z)] > vspan) {
          continue;
        }
        int hits = 0;
        for (std::size_t d = 0; d < kDirs.size(); ++d) {
          const auto& dir = kDirs[d];
          const double len = (dir[0] != 0 && dir[1] != 0) ? std::sqrt(2.0) : 1.0;
          const int reach = static_cast<int>(std::floor(rule.max_horizontal_span_m / (res * len)));
          for (int k = 1; k <= reach; ++k) {
            if (closed.get(x + k * dir[0], y + k * dir[1], z)) {
              ++hits;
              break;
            }
          }
          // Stop early once the verdict cannot change.
          if (hits >= rule.min_horizontal_hits) break;
          if (hits + static_cast<int>(kDirs.size() - d - 1) < rule.min_horizontal_hits) break;
        }
        if (hits >= rule.min_horizontal_hits) {
          tree.setNodeValue(key_of(x, y, z), tree.getClampingThresMinLog(), true);
        }
      }
    }
  }
  tree.updateInnerOccupancy();
  tree.prune();
  return map;
}

}  // namespace adit::mapping
