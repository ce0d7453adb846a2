#include "adit/core/frechet.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace adit::core {

double discrete_frechet(const Path& p, const Path& q) {
  require_valid_path(p, "frechet path P");
  require_valid_path(q, "frechet path Q");
  // Iterate over the longer path, keep one row over the shorter: O(min(n, m)) memory.
  const Path& outer = p.size() >= q.size() ? p : q;
  const Path& inner = p.size() >= q.size() ? q : p;
  // The programme runs on squared distances (max and min commute with the square root); each
  // row's distances are computed first so that the dependent min/max chain runs alone.
  std::vector<double> row(inner.size());
  std::vector<double> dist(inner.size());
  const auto distances_to = [&](const Vec3& x) {
    for (std::size_t j = 0; j < inner.size(); ++j) dist[j] = (x - inner[j]).squaredNorm();
  };
  distances_to(outer[0]);
  row[0] = dist[0];
  for (std::size_t j = 1; j < inner.size(); ++j) row[j] = std::max(row[j - 1], dist[j]);
  for (std::size_t i = 1; i < outer.size(); ++i) {
    distances_to(outer[i]);
    double diagonal = row[0];  // row[i-1][j-1] for the next j
    row[0] = std::max(row[0], dist[0]);
    for (std::size_t j = 1; j < inner.size(); ++j) {
      const double up = row[j];  // row[i-1][j]
      row[j] = std::max(std::min({diagonal, up, row[j - 1]}), dist[j]);
      diagonal = up;
    }
  }
  return std::sqrt(row.back());
}

double deviation_score(double frechet_distance) {
  require_finite(frechet_distance, "frechet distance");
  if (frechet_distance < 0.0) {
    throw std::invalid_argument("frechet distance must be >= 0 m, got " +
                                std::to_string(frechet_distance));
  }
  return frechet_distance / (1.0 + frechet_distance);
}

Path resample_by_arc_length(const Path& path, double step) {
  require_valid_path(path, "resampled path");
  require_finite(step, "resampling step");
  if (step <= 0.0) {
    throw std::invalid_argument("resampling step must be > 0 m, got " + std::to_string(step));
  }
  constexpr double kEndTolerance = 1e-9;
  Path out{path.front()};
  std::size_t k = 1;     // index of the next sample, at arc length k * step
  double covered = 0.0;  // arc length at the start of the current segment
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Vec3 seg = path[i] - path[i - 1];
    const double len = seg.norm();
    while (len > 0.0 && static_cast<double>(k) * step <= covered + len) {
      out.push_back(path[i - 1] + seg * ((static_cast<double>(k) * step - covered) / len));
      ++k;
    }
    covered += len;
  }
  if ((out.back() - path.back()).norm() > kEndTolerance) out.push_back(path.back());
  return out;
}

double resampled_frechet(const Path& p, const Path& q, double step) {
  return discrete_frechet(resample_by_arc_length(p, step), resample_by_arc_length(q, step));
}

}  // namespace adit::core
