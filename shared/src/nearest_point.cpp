#include "adit/core/nearest_point.hpp"

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace adit::core {
namespace {

// A validated filter with its cone cosine and squared range precomputed for the inner loops.
class PreparedFilter {
 public:
  PreparedFilter(const Vec3& query, const PointFilter& filter) : query_(query) {
    require_finite(query, "nearest-point query position");
    filter.validate();
    axis_ = filter.direction.normalized();
    all_directions_ = filter.cone_half_angle >= std::numbers::pi;
    cos_half_ = std::cos(filter.cone_half_angle);
    range_sq_ = filter.max_range * filter.max_range;
    min_z_ = filter.min_z;
  }

  [[nodiscard]] double range_sq() const { return range_sq_; }

  // `dist_sq` = |p - query|^2, known by the caller.
  [[nodiscard]] bool accepts(const Vec3& p, double dist_sq) const {
    if (dist_sq > range_sq_ || p.z() < min_z_) return false;
    if (all_directions_ || dist_sq == 0.0) return true;
    return (p - query_).dot(axis_) >= cos_half_ * std::sqrt(dist_sq);
  }

 private:
  Vec3 query_;
  Vec3 axis_;
  bool all_directions_{true};
  double cos_half_{-1.0};
  double range_sq_{0.0};
  double min_z_{0.0};
};

void require_finite_points(const std::vector<Vec3>& points) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    require_finite(points[i], "cloud point " + std::to_string(i));
  }
}

// nanoflann dataset adaptor over the owned points.
struct CloudAdaptor {
  const std::vector<Vec3>* points;
  [[nodiscard]] std::size_t kdtree_get_point_count() const { return points->size(); }
  [[nodiscard]] double kdtree_get_pt(std::size_t i, std::size_t dim) const {
    return (*points)[i][static_cast<Eigen::Index>(dim)];
  }
  template <class Box>
  bool kdtree_get_bbox(Box& /*box*/) const {
    return false;
  }
};

// Squared distances beyond this are never accepted; kPrunedDistance exceeds any of them.
constexpr double kMaxSearchDistanceSq = 1e300;
constexpr double kPrunedDistance = 1e306;

// Squared Euclidean metric whose per-axis subtree bound also prunes every subtree lying wholly
// below the ground cut `min_z` of the running query, so that a quadruped's query never walks the
// floor points under it. nanoflann calls accum_dist(query, cut, axis) for the other child of a
// split: a cut below the query on axis z bounds a child whose points all lie at or below it.
// The cut is per thread (each query sets its own), so concurrent queries stay independent.
struct GroundPrunedL2 : nanoflann::L2_Simple_Adaptor<double, CloudAdaptor> {
  using L2_Simple_Adaptor::L2_Simple_Adaptor;
  static thread_local double min_z;

  template <typename U, typename V>
  [[nodiscard]] double accum_dist(const U a, const V b, const std::size_t axis) const {
    if (axis == 2 && b < a && b < min_z) return kPrunedDistance;
    return (a - b) * (a - b);
  }
};
thread_local double GroundPrunedL2::min_z = -INFINITY;

using Tree = nanoflann::KDTreeSingleIndexAdaptor<GroundPrunedL2, CloudAdaptor, 3, std::uint32_t>;

// nanoflann result set keeping the nearest point that passes the filter; its worst distance
// shrinks to the best accepted one, so the tree prunes every farther subtree.
class FilteredNearest {
 public:
  FilteredNearest(const std::vector<Vec3>& points, const PreparedFilter& filter)
      : points_(points),
        filter_(filter),
        worst_sq_(std::min(std::nextafter(filter.range_sq(), INFINITY), kMaxSearchDistanceSq)) {}

  [[nodiscard]] double worstDist() const { return worst_sq_; }
  [[nodiscard]] bool full() const { return found_; }
  [[nodiscard]] std::size_t size() const { return found_ ? 1 : 0; }
  bool addPoint(double dist_sq, std::uint32_t index) {
    if (dist_sq < worst_sq_ && filter_.accepts(points_[index], dist_sq)) {
      worst_sq_ = dist_sq;
      best_ = index;
      found_ = true;
    }
    return true;
  }
  [[nodiscard]] std::optional<NearestPoint> result() const {
    if (!found_) return std::nullopt;
    return NearestPoint{points_[best_], std::sqrt(worst_sq_), best_};
  }

 private:
  const std::vector<Vec3>& points_;
  const PreparedFilter& filter_;
  double worst_sq_;
  std::size_t best_{0};
  bool found_{false};
};

}  // namespace

void PointFilter::validate() const {
  require_finite(direction, "point filter direction");
  if (direction.norm() <= 0.0) {
    throw std::invalid_argument("point filter direction must be a non-zero vector");
  }
  require_finite(cone_half_angle, "point filter cone_half_angle");
  if (cone_half_angle <= 0.0 || cone_half_angle > std::numbers::pi) {
    throw std::invalid_argument("point filter cone_half_angle must be in (0, pi] rad, got " +
                                std::to_string(cone_half_angle));
  }
  if (std::isnan(max_range) || max_range <= 0.0) {
    throw std::invalid_argument("point filter max_range must be > 0 m (infinity accepted), got " +
                                std::to_string(max_range));
  }
  if (std::isnan(min_z)) {
    throw std::invalid_argument("point filter min_z must be a number (-infinity accepted)");
  }
}

bool PointFilter::accepts(const Vec3& q, const Vec3& p) const {
  return PreparedFilter(q, *this).accepts(p, (p - q).squaredNorm());
}

struct KdTreeCloud::Impl {
  explicit Impl(std::vector<Vec3> pts)
      : points(std::move(pts)), adaptor{&points}, tree(3, adaptor, {16}) {}
  std::vector<Vec3> points;
  CloudAdaptor adaptor;
  Tree tree;
};

KdTreeCloud::KdTreeCloud(std::vector<Vec3> points) {
  require_finite_points(points);
  if (points.size() > UINT32_MAX) {
    throw std::invalid_argument("cloud must hold fewer than 2^32 points, got " +
                                std::to_string(points.size()));
  }
  impl_ = std::make_unique<Impl>(std::move(points));
}

KdTreeCloud::~KdTreeCloud() = default;

std::size_t KdTreeCloud::size() const { return impl_->points.size(); }

std::optional<NearestPoint> KdTreeCloud::nearest(const Vec3& query,
                                                 const PointFilter& filter) const {
  const PreparedFilter prepared(query, filter);
  if (impl_->points.empty()) return std::nullopt;
  FilteredNearest result(impl_->points, prepared);
  GroundPrunedL2::min_z = filter.min_z;
  impl_->tree.findNeighbors(result, query.data(), nanoflann::SearchParams());
  return result.result();
}

BruteForceCloud::BruteForceCloud(std::vector<Vec3> points) : points_(std::move(points)) {
  require_finite_points(points_);
}

std::optional<NearestPoint> BruteForceCloud::nearest(const Vec3& query,
                                                     const PointFilter& filter) const {
  const PreparedFilter prepared(query, filter);
  double best_sq = INFINITY;
  std::size_t best = points_.size();
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const double d2 = (points_[i] - query).squaredNorm();
    if (d2 < best_sq && prepared.accepts(points_[i], d2)) {
      best_sq = d2;
      best = i;
    }
  }
  if (best == points_.size()) return std::nullopt;
  return NearestPoint{points_[best], std::sqrt(best_sq), best};
}

}  // namespace adit::core
