#pragma once

#include "adit/mapping/occupancy_map.hpp"

#include <array>
#include <bit>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace octomap {
class OcTree;
}

namespace adit::mapping::internal {

/// Integer voxel index inside a VoxelGrid.
using Index3 = std::array<int, 3>;

/// A dense bit grid of "blocked" voxels aligned with an OctoMap's keys: occupied voxels, and
/// unknown ones unless `unknown_is_free`. Outside the grid counts as unknown. Immutable after
/// construction; thread-safe.
class VoxelGrid {
 public:
  /// Largest grid accepted, voxels.
  static constexpr std::int64_t kMaxCells = 2'000'000'000;

  /// Covers every known voxel of `tree` plus `pad` voxels on each side (or only `region` when
  /// given); throws std::invalid_argument for an empty tree or a grid over kMaxCells.
  VoxelGrid(const octomap::OcTree& tree, bool unknown_is_free, int pad,
            const std::optional<Box>& region = std::nullopt);

  [[nodiscard]] double resolution() const { return res_; }
  [[nodiscard]] const Index3& size() const { return size_; }
  [[nodiscard]] bool unknown_is_free() const { return unknown_is_free_; }
  /// World box of the grid, metres.
  [[nodiscard]] Box box() const;

  [[nodiscard]] bool inside(const Index3& i) const {
    return i[0] >= 0 && i[1] >= 0 && i[2] >= 0 && i[0] < size_[0] && i[1] < size_[1] &&
           i[2] < size_[2];
  }
  [[nodiscard]] bool blocked(const Index3& i) const {
    if (!inside(i)) return !unknown_is_free_;
    const std::uint64_t n = linear(i);
    return ((bits_[n >> 6] >> (n & 63)) & 1U) != 0;
  }
  /// Index of the voxel containing `p` (may be outside the grid).
  [[nodiscard]] Index3 index_of(const Vec3& p) const;
  /// Centre of voxel `i`, metres.
  [[nodiscard]] Vec3 centre(const Index3& i) const;
  /// Lower corner of voxel `i`, metres.
  [[nodiscard]] Vec3 corner(const Index3& i) const;
  /// Voxels in the grid.
  [[nodiscard]] std::uint64_t cells() const {
    return static_cast<std::uint64_t>(size_[0]) * static_cast<std::uint64_t>(size_[1]) *
           static_cast<std::uint64_t>(size_[2]);
  }
  /// The blocked bits: voxel n (linear order) is bit n % 64 of word n / 64; the bits past
  /// cells() are unspecified.
  [[nodiscard]] const std::vector<std::uint64_t>& words() const { return bits_; }
  /// Index of voxel `n` in linear order.
  [[nodiscard]] Index3 unlinear(std::uint64_t n) const {
    const auto nx = static_cast<std::uint64_t>(size_[0]);
    const auto ny = static_cast<std::uint64_t>(size_[1]);
    return Index3{static_cast<int>(n % nx), static_cast<int>((n / nx) % ny),
                  static_cast<int>(n / (nx * ny))};
  }
  /// Calls f(i) for every voxel i inside the grid whose bit is set in `mask` (laid out as
  /// words()), in linear order, skipping clear words.
  template <class F>
  void for_each_set(std::span<const std::uint64_t> mask, F&& f) const {
    const std::uint64_t n_cells = cells();
    for (std::size_t w = 0; w < mask.size(); ++w) {
      for (std::uint64_t set = mask[w]; set != 0; set &= set - 1) {
        const std::uint64_t n = 64 * w + static_cast<std::uint64_t>(std::countr_zero(set));
        if (n >= n_cells) return;
        f(unlinear(n));
      }
    }
  }
  [[nodiscard]] std::uint64_t linear(const Index3& i) const {
    return (static_cast<std::uint64_t>(i[2]) * static_cast<std::uint64_t>(size_[1]) +
            static_cast<std::uint64_t>(i[1])) *
               static_cast<std::uint64_t>(size_[0]) +
           static_cast<std::uint64_t>(i[0]);
  }

 private:
  void fill(const Index3& lo, int cells, bool value);

  double res_{0.0};
  // OctoMap key frame index (voxel k spans [k res, (k + 1) res)) of voxel {0, 0, 0}: positions
  // are computed from key indices, so that every grid over a map (whole or region) gives a
  // voxel the same corner and centre, bit for bit.
  Index3 key_origin_{0, 0, 0};
  Index3 size_{0, 0, 0};
  bool unknown_is_free_{false};
  std::vector<std::uint64_t> bits_;
};

}  // namespace adit::mapping::internal
