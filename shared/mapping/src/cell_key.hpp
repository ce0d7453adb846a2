#pragma once

#include "adit/core/geometry.hpp"

#include <array>
#include <cmath>
#include <cstdint>

namespace adit::mapping::internal {

/// Integer coordinates of the cube of edge `size` containing a point.
using Block = std::array<std::int64_t, 3>;

/// The cube of edge `size` (m) containing `p`, counted from `origin`.
inline Block block_of(const core::Vec3& p, const core::Vec3& origin, double size) {
  Block b{};
  for (int a = 0; a < 3; ++a) {
    b[static_cast<std::size_t>(a)] =
        static_cast<std::int64_t>(std::floor((p[a] - origin[a]) / size));
  }
  return b;
}

/// A hashable key of a block (21 bits per axis, biased: +-2^20 blocks).
inline std::uint64_t block_key(const Block& b) {
  constexpr std::int64_t kBias = std::int64_t{1} << 20;
  return static_cast<std::uint64_t>(b[0] + kBias) |
         (static_cast<std::uint64_t>(b[1] + kBias) << 21) |
         (static_cast<std::uint64_t>(b[2] + kBias) << 42);
}

}  // namespace adit::mapping::internal
