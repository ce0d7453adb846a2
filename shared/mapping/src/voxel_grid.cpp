#include "voxel_grid.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace adit::mapping::internal {

VoxelGrid::VoxelGrid(const octomap::OcTree& tree, bool unknown_is_free, int pad,
                     const std::optional<Box>& region)
    : res_(tree.getResolution()), unknown_is_free_(unknown_is_free) {
  Vec3 lo;
  Vec3 hi;
  if (region) {
    lo = region->min;
    hi = region->max;
  } else {
    if (tree.size() == 0) throw std::invalid_argument("map: the map is empty (no known voxel)");
    tree.getMetricMin(lo.x(), lo.y(), lo.z());
    tree.getMetricMax(hi.x(), hi.y(), hi.z());
  }
  // Voxel k spans [k res, (k + 1) res) in OctoMap's key frame.
  Index3 klo{};
  for (int a = 0; a < 3; ++a) {
    klo[a] = static_cast<int>(std::floor(lo[a] / res_ + 1e-9)) - pad;
    const int khi = static_cast<int>(std::ceil(hi[a] / res_ - 1e-9)) + pad;
    size_[a] = std::max(1, khi - klo[a]);
  }
  key_origin_ = klo;
  const std::int64_t cells = static_cast<std::int64_t>(size_[0]) * size_[1] * size_[2];
  if (cells > kMaxCells) {
    throw std::invalid_argument("map: the box spans " + std::to_string(cells) +
                                " voxels, more than the accepted " + std::to_string(kMaxCells) +
                                "; use a coarser resolution or a smaller region");
  }
  bits_.assign(static_cast<std::size_t>((cells + 63) / 64),
               unknown_is_free ? 0U : ~std::uint64_t{0});
  const auto add = [&](const auto& it) {
    const bool occupied = tree.isNodeOccupied(*it);
    if (!occupied && unknown_is_free) return;  // already clear
    const double half = it.getSize() / 2.0;
    const octomap::point3d c = it.getCoordinate();
    const Index3 first =
        index_of(Vec3(c.x() - half + res_ / 2, c.y() - half + res_ / 2, c.z() - half + res_ / 2));
    const int n = static_cast<int>(std::lround(it.getSize() / res_));
    fill(first, n, occupied);
  };
  if (region) {  // only the leaves that overlap the grid (voxel centres of its corners)
    const Box b = box();
    const auto point = [&](const Vec3& p) {
      return octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()),
                              static_cast<float>(p.z()));
    };
    const Vec3 half = Vec3::Constant(res_ / 2);
    for (auto it = tree.begin_leafs_bbx(point(b.min + half), point(b.max - half)),
              end = tree.end_leafs_bbx();
         it != end; ++it) {
      add(it);
    }
  } else {
    for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) add(it);
  }
}

void VoxelGrid::fill(const Index3& lo, int cells, bool value) {
  const int x0 = std::max(0, lo[0]);
  const int x1 = std::min(size_[0], lo[0] + cells);
  for (int z = std::max(0, lo[2]); z < std::min(size_[2], lo[2] + cells); ++z) {
    for (int y = std::max(0, lo[1]); y < std::min(size_[1], lo[1] + cells); ++y) {
      for (int x = x0; x < x1; ++x) {
        const std::uint64_t n = linear({x, y, z});
        if (value) {
          bits_[n >> 6] |= std::uint64_t{1} << (n & 63);
        } else {
          bits_[n >> 6] &= ~(std::uint64_t{1} << (n & 63));
        }
      }
    }
  }
}

Box VoxelGrid::box() const { return Box{corner({0, 0, 0}), corner(size_)}; }

Index3 VoxelGrid::index_of(const Vec3& p) const {
  Index3 i{};
  for (int a = 0; a < 3; ++a) {
    const double v = std::floor(p[a] / res_) - key_origin_[a];
    i[a] = static_cast<int>(std::clamp(v, -1.0e9, 1.0e9));
  }
  return i;
}

Vec3 VoxelGrid::corner(const Index3& i) const {
  Vec3 c;
  for (int a = 0; a < 3; ++a) c[a] = res_ * (static_cast<double>(key_origin_[a]) + i[a]);
  return c;
}

Vec3 VoxelGrid::centre(const Index3& i) const { return corner(i) + Vec3::Constant(res_ / 2); }

}  // namespace adit::mapping::internal
