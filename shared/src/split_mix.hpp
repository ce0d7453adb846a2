#pragma once

#include <cstddef>
#include <cstdint>

namespace adit::core::internal {

/// SplitMix64 (Steele, Lea and Flood 2014): a small, fast generator whose output is fixed by
/// its seed on every platform. Not thread-safe: one per search.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  /// The next 64 random bits.
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30U)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27U)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31U);
  }
  /// Uniform in [0, k), k < 2^32 (Lemire's multiply-shift on the top 32 bits).
  std::size_t below(std::size_t k) {
    return static_cast<std::size_t>(((next() >> 32U) * k) >> 32U);
  }
  /// Uniform in [0, 1).
  double unit() { return static_cast<double>(next() >> 11U) * 0x1.0p-53; }

 private:
  std::uint64_t state_;
};

}  // namespace adit::core::internal
