#pragma once

#include "adit/core/geometry.hpp"

#include <cstddef>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <vector>

namespace adit::core {

/// Which cloud points may be the inspected surface (METHOD.md §5.2).
///
/// A point `p` passes when `|p - q| <= max_range`, `p.z >= min_z` and the angle between
/// `p - q` and `direction` is at most `cone_half_angle` (q: the query position).
struct PointFilter {
  Vec3 direction{Vec3::UnitX()};             ///< view cone axis (need not be unit), world frame
  double cone_half_angle{std::numbers::pi};  ///< rad, in (0, pi]; pi accepts every direction
  double max_range{std::numeric_limits<double>::infinity()};  ///< m, > 0
  double min_z{-std::numeric_limits<double>::infinity()};     ///< m; lower points are ground

  /// Throws std::invalid_argument naming the bad field (non-finite or zero direction, cone
  /// half-angle outside (0, pi], non-positive range, NaN min_z).
  void validate() const;
  /// True when `p` passes the filter for a query at `q`; throws as `validate()`.
  [[nodiscard]] bool accepts(const Vec3& q, const Vec3& p) const;
};

/// A point found by a nearest-point query.
struct NearestPoint {
  Vec3 point{Vec3::Zero()};  ///< world frame, m
  double distance{0.0};      ///< from the query position, m
  std::size_t index{0};      ///< index in the cloud as given
};

/// Nearest point of a point cloud among the points passing a filter.
///
/// Implementations own their points and are immutable after construction: `nearest` may be
/// called concurrently from several threads.
class NearestPointQuery {
 public:
  virtual ~NearestPointQuery() = default;
  /// Nearest point to `query` passing `filter`, or nullopt when none does (ties: any of them).
  /// Throws std::invalid_argument on a non-finite query or an invalid filter.
  [[nodiscard]] virtual std::optional<NearestPoint> nearest(const Vec3& query,
                                                            const PointFilter& filter) const = 0;
  /// Number of points in the cloud.
  [[nodiscard]] virtual std::size_t size() const = 0;
};

/// Kd-tree (nanoflann) implementation: O(log n) typical query.
class KdTreeCloud final : public NearestPointQuery {
 public:
  /// Builds the tree over `points` (world frame, m). Throws std::invalid_argument naming the
  /// first non-finite point. An empty cloud is valid and finds nothing.
  explicit KdTreeCloud(std::vector<Vec3> points);
  ~KdTreeCloud() override;
  KdTreeCloud(const KdTreeCloud&) = delete;
  KdTreeCloud& operator=(const KdTreeCloud&) = delete;

  [[nodiscard]] std::optional<NearestPoint> nearest(const Vec3& query,
                                                    const PointFilter& filter) const override;
  [[nodiscard]] std::size_t size() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Linear-scan implementation: the reference for tests and the benchmark baseline.
class BruteForceCloud final : public NearestPointQuery {
 public:
  /// Keeps `points` (world frame, m). Throws std::invalid_argument naming the first non-finite
  /// point.
  explicit BruteForceCloud(std::vector<Vec3> points);

  [[nodiscard]] std::optional<NearestPoint> nearest(const Vec3& query,
                                                    const PointFilter& filter) const override;
  [[nodiscard]] std::size_t size() const override { return points_.size(); }

 private:
  std::vector<Vec3> points_;
};

}  // namespace adit::core
