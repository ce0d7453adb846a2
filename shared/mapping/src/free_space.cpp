#include "adit/mapping/map_import.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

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

 private:
  int nx_;
  int ny_;
  int nz_;
  std::vector<std::uint64_t> words_;
};

constexpr int kMaxKey = kMaxVoxelsFromOrigin;  // OctoMap keys span +-32768 voxels around the origin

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
  // One voxel of margin for the dilation.
  for (int a = 0; a < 3; ++a) {
    lo[static_cast<std::size_t>(a)] -= 1;
    hi[static_cast<std::size_t>(a)] += 1;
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
  Bits closed(nx, ny, nz);  // occupied, dilated by one voxel: closes holes of the cloud spacing
  for (const auto& k : keys) {
    const int x = k[0] - lo[0];
    const int y = k[1] - lo[1];
    const int z = k[2] - lo[2];
    occupied.set(x, y, z);
    for (int dz = -1; dz <= 1; ++dz) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) closed.set(x + dx, y + dy, z + dz);
      }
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
      // Distance (voxels) to the nearest closed voxel strictly below / above, per z.
      int last = -1;
      bool any = false;
      for (int z = 0; z < nz; ++z) {
        down[static_cast<std::size_t>(z)] = last < 0 ? nz : z - last;
        if (closed.get(x, y, z)) {
          last = z;
          any = true;
        }
      }
      if (!any) continue;
      last = -1;
      for (int z = nz - 1; z >= 0; --z) {
        up[static_cast<std::size_t>(z)] = last < 0 ? nz : last - z;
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
