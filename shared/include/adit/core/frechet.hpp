#pragma once

#include "adit/core/geometry.hpp"

namespace adit::core {

/// Discrete Frechet distance between two polylines (Eiter & Mannila 1994), Euclidean ground
/// metric, m. O(n m) time, O(min(n, m)) memory. Throws std::invalid_argument naming an empty or
/// non-finite path. Pure function; thread-safe.
[[nodiscard]] double discrete_frechet(const Path& p, const Path& q);

/// Deviation score `Gamma_s = F_D / (1 + F_D)` in [0, 1) (METHOD.md §5.4: grows with the
/// deviation). Throws std::invalid_argument when `frechet_distance` is negative or not finite.
[[nodiscard]] double deviation_score(double frechet_distance);

/// `path` resampled at equal arc-length `step` (m): the first point, then one point every
/// `step` along the polyline, then the last point (when not already within 1e-9 m). A path of
/// one point or of zero length gives its first point. Throws std::invalid_argument on an empty
/// or non-finite path or a non-positive step.
[[nodiscard]] Path resample_by_arc_length(const Path& path, double step);

/// Discrete Frechet distance after resampling both paths at the same arc-length `step`, so
/// that unequal sampling does not change the score. Throws as the two functions above.
[[nodiscard]] double resampled_frechet(const Path& p, const Path& q, double step);

}  // namespace adit::core
