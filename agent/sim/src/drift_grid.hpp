#pragma once

#include "adit/sim/mesh.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace adit::sim::internal {

/// Smooth horizontal wall roughness: a sum of seeded plane waves, at most `amplitude` (m).
class Roughness {
 public:
  Roughness(double amplitude, std::uint64_t seed);
  /// Horizontal displacement (m) of the surface point `p`; continuous in `p`, so shared
  /// vertices move together and the mesh stays closed.
  [[nodiscard]] core::Vec3 displacement(const core::Vec3& p) const;

 private:
  static constexpr int kWaves = 3;
  double amplitude_;
  std::array<core::Vec3, 2 * kWaves> frequencies_;  // rad/m
  std::array<double, 2 * kWaves> phases_;
};

/// A drift network seen from above: a square grid of rock and drift cells, extruded to a
/// constant height (floor at z = 0). Drifts are carved as rectangles, pillars filled back.
class DriftGrid {
 public:
  /// Covers [x_min, x_max] x [y_min, y_max] with `cell` (m) squares, all rock.
  DriftGrid(double x_min, double y_min, double x_max, double y_max, double cell);
  /// Marks the cells whose centre lies in the rectangle as drift.
  void carve(double x0, double y0, double x1, double y1);
  /// Marks the cells whose centre lies in the rectangle as rock.
  void fill(double x0, double y0, double x1, double y1);
  /// Floor, ceiling and walls (rows of at most `row_height` m) of the drift cells, faces
  /// toward the drift, every vertex moved by `roughness`.
  [[nodiscard]] TriangleMesh mesh(double height, double row_height,
                                  const Roughness& roughness) const;

 private:
  [[nodiscard]] bool is_drift(long i, long j) const;
  void mark(double x0, double y0, double x1, double y1, bool drift);

  double x_min_;
  double y_min_;
  double cell_;
  long nx_;
  long ny_;
  std::vector<bool> drift_;
};

}  // namespace adit::sim::internal
