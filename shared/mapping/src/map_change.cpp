#include "adit/mapping/map_change.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <unordered_set>

namespace adit::mapping {
namespace {

std::uint64_t pack(const octomap::OcTreeKey& k) {
  return static_cast<std::uint64_t>(k[0]) | (static_cast<std::uint64_t>(k[1]) << 16) |
         (static_cast<std::uint64_t>(k[2]) << 32);
}

octomap::OcTreeKey unpack(std::uint64_t v) {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(v & 0xFFFF),
                            static_cast<octomap::key_type>((v >> 16) & 0xFFFF),
                            static_cast<octomap::key_type>((v >> 32) & 0xFFFF));
}

// Voxels of the occupied leaves of `from` whose state in `other` is known and free.
std::vector<std::uint64_t> occupied_now_free(const octomap::OcTree& from,
                                             const octomap::OcTree& other) {
  std::vector<std::uint64_t> out;
  const double res = from.getResolution();
  for (auto it = from.begin_leafs(), end = from.end_leafs(); it != end; ++it) {
    if (!from.isNodeOccupied(*it)) continue;
    const int n = static_cast<int>(std::lround(it.getSize() / res));
    const double half = it.getSize() / 2.0;
    const octomap::point3d c = it.getCoordinate();
    const octomap::OcTreeKey first =
        from.coordToKey(c.x() - half + res / 2, c.y() - half + res / 2, c.z() - half + res / 2);
    for (int dz = 0; dz < n; ++dz) {
      for (int dy = 0; dy < n; ++dy) {
        for (int dx = 0; dx < n; ++dx) {
          const octomap::OcTreeKey key(static_cast<octomap::key_type>(first[0] + dx),
                                       static_cast<octomap::key_type>(first[1] + dy),
                                       static_cast<octomap::key_type>(first[2] + dz));
          const octomap::OcTreeNode* node = other.search(key);
          if (node != nullptr && !other.isNodeOccupied(node)) out.push_back(pack(key));
        }
      }
    }
  }
  return out;
}

void cluster(const std::vector<std::uint64_t>& voxels, ChangeKind kind, int gap,
             std::size_t min_voxels, const octomap::OcTree& tree, std::vector<ChangedRegion>& out) {
  std::unordered_set<std::uint64_t> left(voxels.begin(), voxels.end());
  const double res = tree.getResolution();
  const int reach = 1 + gap;
  std::vector<std::uint64_t> stack;
  while (!left.empty()) {
    const std::uint64_t seed = *left.begin();
    left.erase(left.begin());
    stack.assign(1, seed);
    ChangedRegion region;
    region.kind = kind;
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
    Vec3 hi = -lo;
    while (!stack.empty()) {
      const octomap::OcTreeKey k = unpack(stack.back());
      stack.pop_back();
      ++region.voxels;
      const octomap::point3d c = tree.keyToCoord(k);
      const Vec3 centre(c.x(), c.y(), c.z());
      lo = lo.cwiseMin(centre);
      hi = hi.cwiseMax(centre);
      for (int dz = -reach; dz <= reach; ++dz) {
        for (int dy = -reach; dy <= reach; ++dy) {
          for (int dx = -reach; dx <= reach; ++dx) {
            const octomap::OcTreeKey n(static_cast<octomap::key_type>(k[0] + dx),
                                       static_cast<octomap::key_type>(k[1] + dy),
                                       static_cast<octomap::key_type>(k[2] + dz));
            const auto it = left.find(pack(n));
            if (it == left.end()) continue;
            stack.push_back(*it);
            left.erase(it);
          }
        }
      }
    }
    if (region.voxels < min_voxels) continue;
    region.box = Box{lo - Vec3::Constant(res / 2), hi + Vec3::Constant(res / 2)};
    region.volume_m3 = static_cast<double>(region.voxels) * res * res * res;
    out.push_back(region);
  }
}

}  // namespace

MapChange compare_maps(const OccupancyMap& before, const OccupancyMap& after, int merge_gap_voxels,
                       std::size_t min_region_voxels) {
  if (std::abs(before.resolution() - after.resolution()) > 1e-9) {
    throw std::invalid_argument("compare_maps: resolutions differ (" +
                                std::to_string(before.resolution()) + " m vs " +
                                std::to_string(after.resolution()) + " m)");
  }
  if (merge_gap_voxels < 0)
    throw std::invalid_argument("compare_maps: merge_gap_voxels must be >= 0");
  const std::vector<std::uint64_t> added = occupied_now_free(after.tree(), before.tree());
  const std::vector<std::uint64_t> removed = occupied_now_free(before.tree(), after.tree());
  MapChange change;
  change.became_occupied = added.size();
  change.became_free = removed.size();
  cluster(added, ChangeKind::kBecameOccupied, merge_gap_voxels, min_region_voxels, after.tree(),
          change.regions);
  cluster(removed, ChangeKind::kBecameFree, merge_gap_voxels, min_region_voxels, after.tree(),
          change.regions);
  std::stable_sort(
      change.regions.begin(), change.regions.end(),
      [](const ChangedRegion& a, const ChangedRegion& b) { return a.voxels > b.voxels; });
  return change;
}

}  // namespace adit::mapping
