#include "drift_grid.hpp"

#include <cmath>
#include <numbers>
#include <random>
#include <unordered_map>

namespace adit::sim::internal {

Roughness::Roughness(double amplitude, std::uint64_t seed) : amplitude_(amplitude) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> wavelength(1.2, 4.0);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * std::numbers::pi);
  std::uniform_real_distribution<double> tilt(-0.6, 0.6);
  for (std::size_t i = 0; i < frequencies_.size(); ++i) {
    const double heading = angle(rng);
    const core::Vec3 dir = core::Vec3(std::cos(heading), std::sin(heading), tilt(rng)).normalized();
    frequencies_[i] = dir * (2.0 * std::numbers::pi / wavelength(rng));
    phases_[i] = angle(rng);
  }
}

core::Vec3 Roughness::displacement(const core::Vec3& p) const {
  if (amplitude_ == 0.0) return core::Vec3::Zero();
  core::Vec3 d = core::Vec3::Zero();
  for (int w = 0; w < kWaves; ++w) {
    d.x() += std::sin(frequencies_[w].dot(p) + phases_[w]);
    d.y() += std::sin(frequencies_[kWaves + w].dot(p) + phases_[kWaves + w]);
  }
  return d * (amplitude_ / kWaves);
}

DriftGrid::DriftGrid(double x_min, double y_min, double x_max, double y_max, double cell)
    : x_min_(x_min),
      y_min_(y_min),
      cell_(cell),
      nx_(static_cast<long>(std::ceil((x_max - x_min) / cell))),
      ny_(static_cast<long>(std::ceil((y_max - y_min) / cell))),
      drift_(static_cast<std::size_t>(nx_ * ny_), false) {}

void DriftGrid::carve(double x0, double y0, double x1, double y1) { mark(x0, y0, x1, y1, true); }

void DriftGrid::fill(double x0, double y0, double x1, double y1) { mark(x0, y0, x1, y1, false); }

void DriftGrid::mark(double x0, double y0, double x1, double y1, bool drift) {
  for (long i = 0; i < nx_; ++i) {
    const double x = x_min_ + (static_cast<double>(i) + 0.5) * cell_;
    if (x < x0 || x > x1) continue;
    for (long j = 0; j < ny_; ++j) {
      const double y = y_min_ + (static_cast<double>(j) + 0.5) * cell_;
      if (y >= y0 && y <= y1) drift_[static_cast<std::size_t>(i * ny_ + j)] = drift;
    }
  }
}

bool DriftGrid::is_drift(long i, long j) const {
  return i >= 0 && j >= 0 && i < nx_ && j < ny_ && drift_[static_cast<std::size_t>(i * ny_ + j)];
}

TriangleMesh DriftGrid::mesh(double height, double row_height, const Roughness& roughness) const {
  const long rows = std::max(1L, static_cast<long>(std::ceil(height / row_height)));
  TriangleMesh m;
  std::unordered_map<std::uint64_t, std::uint32_t> index;
  // Lattice vertex (i, j, k): shared by every face that touches it.
  const auto vertex = [&](long i, long j, long k) {
    const auto key = static_cast<std::uint64_t>((i * (ny_ + 1) + j) * (rows + 1) + k);
    const auto [it, inserted] =
        index.try_emplace(key, static_cast<std::uint32_t>(m.vertices.size()));
    if (inserted) {
      const core::Vec3 p(x_min_ + static_cast<double>(i) * cell_,
                         y_min_ + static_cast<double>(j) * cell_,
                         height * static_cast<double>(k) / static_cast<double>(rows));
      m.vertices.push_back(p + roughness.displacement(p));
    }
    return it->second;
  };
  // A quad a-b-c-d (in order around it) facing `normal`.
  const auto quad = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d,
                        const core::Vec3& normal) {
    const core::Vec3 n = (m.vertices[b] - m.vertices[a]).cross(m.vertices[c] - m.vertices[a]);
    if (n.dot(normal) >= 0.0) {
      m.triangles.push_back({a, b, c});
      m.triangles.push_back({a, c, d});
    } else {
      m.triangles.push_back({a, c, b});
      m.triangles.push_back({a, d, c});
    }
  };
  for (long i = 0; i < nx_; ++i) {
    for (long j = 0; j < ny_; ++j) {
      if (!is_drift(i, j)) continue;
      quad(vertex(i, j, 0), vertex(i + 1, j, 0), vertex(i + 1, j + 1, 0), vertex(i, j + 1, 0),
           core::Vec3::UnitZ());
      quad(vertex(i, j, rows), vertex(i + 1, j, rows), vertex(i + 1, j + 1, rows),
           vertex(i, j + 1, rows), -core::Vec3::UnitZ());
      // Walls toward rock neighbours: the edge's two lattice columns, facing into the cell.
      struct Side {
        long di, dj, ai, aj, bi, bj;
        core::Vec3 normal;
      };
      const Side sides[] = {{1, 0, 1, 0, 1, 1, -core::Vec3::UnitX()},
                            {-1, 0, 0, 0, 0, 1, core::Vec3::UnitX()},
                            {0, 1, 0, 1, 1, 1, -core::Vec3::UnitY()},
                            {0, -1, 0, 0, 1, 0, core::Vec3::UnitY()}};
      for (const Side& s : sides) {
        if (is_drift(i + s.di, j + s.dj)) continue;
        for (long k = 0; k < rows; ++k) {
          quad(vertex(i + s.ai, j + s.aj, k), vertex(i + s.bi, j + s.bj, k),
               vertex(i + s.bi, j + s.bj, k + 1), vertex(i + s.ai, j + s.aj, k + 1), s.normal);
        }
      }
    }
  }
  return m;
}

}  // namespace adit::sim::internal
