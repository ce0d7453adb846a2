#include "adit/mapping/registration.hpp"

#include "point_cloud.hpp"

#include <octomap/OcTree.h>
#include <pcl/exceptions.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/registration/gicp.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace adit::mapping {
namespace {

using internal::Cloud;

// GICP's own stopping rule (relative change of the transform) at its default epsilons: the
// iteration cap of a level is the work bound, the epsilon the usual end.
constexpr double kTransformationEpsilon = 1e-6;
// Neighbours of each point's covariance (PCL's default; fewer is noisy on a sparse scan).
constexpr int kCovarianceNeighbours = 20;

Eigen::Matrix4f to_matrix(const core::RigidTransform& t) {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.topLeftCorner<3, 3>() = t.rotation.cast<float>();
  m.topRightCorner<3, 1>() = t.translation.cast<float>();
  return m;
}

core::RigidTransform from_matrix(const Eigen::Matrix4f& m) {
  core::RigidTransform t;
  // Re-orthonormalise the float rotation (a product of many small updates).
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>().cast<double>();
  t.rotation = Eigen::Quaterniond(r).normalized().toRotationMatrix();
  t.translation = m.topRightCorner<3, 1>().cast<double>();
  return t;
}

core::RigidTransform compose(const core::RigidTransform& a, const core::RigidTransform& b) {
  return core::RigidTransform{a.rotation * b.rotation, a.rotation * b.translation + a.translation};
}

bool finite(const core::RigidTransform& t) {
  return t.rotation.allFinite() && t.translation.allFinite();
}

struct Score {
  double fitness{0.0};
  double rmse{0.0};
};

// Fitness and RMSE of `source` moved by `t` against `target` (both centred).
Score score(const Cloud& source, const internal::NearestPoints& target,
            const core::RigidTransform& t, double inlier_m) {
  Score s;
  if (source.empty()) return s;
  std::size_t inliers = 0;
  double sum_sq = 0.0;
  for (const auto& p : source) {
    const Vec3 q = t.apply(Vec3(p.x, p.y, p.z));
    const double d2 = target.nearest_squared(q);
    if (d2 <= inlier_m * inlier_m) {
      ++inliers;
      sum_sq += d2;
    }
  }
  s.fitness = static_cast<double>(inliers) / static_cast<double>(source.size());
  s.rmse = inliers > 0 ? std::sqrt(sum_sq / static_cast<double>(inliers)) : 0.0;
  return s;
}

struct LevelResult {
  bool converged{false};
  std::string why;
  core::RigidTransform transform;
};

LevelResult gicp(const Cloud::ConstPtr& source, const Cloud::ConstPtr& target,
                 const core::RigidTransform& guess, double correspondence_m, int iterations) {
  pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> g;
  g.setInputSource(source);
  g.setInputTarget(target);
  g.setMaxCorrespondenceDistance(correspondence_m);
  g.setMaximumIterations(iterations);
  g.setTransformationEpsilon(kTransformationEpsilon);
  g.setCorrespondenceRandomness(kCovarianceNeighbours);
  LevelResult r;
  r.transform = guess;
  Cloud aligned;
  try {
    g.align(aligned, to_matrix(guess));
  } catch (const pcl::PCLException& e) {
    r.why = std::string("GICP failed: ") + e.what();
    return r;
  }
  if (!g.hasConverged()) {
    r.why = "GICP did not converge (no correspondences within " + std::to_string(correspondence_m) +
            " m?)";
    return r;
  }
  r.transform = from_matrix(g.getFinalTransformation());
  if (!finite(r.transform)) {
    r.why = "GICP returned a non-finite transform";
    r.transform = guess;
    return r;
  }
  r.converged = true;
  return r;
}

}  // namespace

void RegistrationOptions::validate() const {
  const auto bad = [](const std::string& what) {
    throw std::invalid_argument("RegistrationOptions: " + what);
  };
  if (!(std::isfinite(leaf_m) && leaf_m > 0.0)) bad("leaf_m must be finite and > 0");
  if (levels < 1 || levels > 6) bad("levels must be in [1, 6]");
  if (!(std::isfinite(correspondence_factor) && correspondence_factor >= 1.0)) {
    bad("correspondence_factor must be finite and >= 1");
  }
  if (max_iterations < 1) bad("max_iterations must be >= 1");
  if (yaw_candidates < 1 || yaw_candidates > 360) bad("yaw_candidates must be in [1, 360]");
  if (!(std::isfinite(inlier_distance_m) && inlier_distance_m >= 0.0)) {
    bad("inlier_distance_m must be finite and >= 0 (0: leaf_m)");
  }
  if (!(min_fitness >= 0.0 && min_fitness <= 1.0)) bad("min_fitness must be in [0, 1]");
  if (min_points < 3) bad("min_points must be >= 3");
}

std::string_view to_string(RegistrationStatus status) {
  switch (status) {
    case RegistrationStatus::kConverged: return "converged";
    case RegistrationStatus::kTooFewPoints: return "too_few_points";
    case RegistrationStatus::kNotConverged: return "not_converged";
    case RegistrationStatus::kLowFitness: return "low_fitness";
  }
  return "unknown";
}

RegistrationResult register_points(std::span<const Vec3> source, std::span<const Vec3> target,
                                   const core::RigidTransform& initial_guess,
                                   const RegistrationOptions& options) {
  options.validate();
  internal::require_finite(source, "register_points: source");
  internal::require_finite(target, "register_points: target");
  if (!finite(initial_guess)) {
    throw std::invalid_argument("register_points: the initial guess is not finite");
  }
  RegistrationResult result;
  result.transform = initial_guess;
  result.inlier_distance_m =
      options.inlier_distance_m > 0.0 ? options.inlier_distance_m : options.leaf_m;

  // Work in a frame centred on the target (PCL computes in float: 300 m coordinates would
  // lose a tenth of a millimetre per operation). guess_c = shift(-c) * guess * shift(c).
  const Vec3 centre = internal::centroid(target);
  const core::RigidTransform to_centre{Eigen::Matrix3d::Identity(), -centre};
  const core::RigidTransform from_centre{Eigen::Matrix3d::Identity(), centre};
  core::RigidTransform current = compose(compose(to_centre, initial_guess), from_centre);

  std::vector<Cloud::Ptr> src(static_cast<std::size_t>(options.levels));
  std::vector<Cloud::Ptr> dst(static_cast<std::size_t>(options.levels));
  for (int l = 0; l < options.levels; ++l) {
    const double leaf = options.leaf_m * std::ldexp(1.0, l);
    src[static_cast<std::size_t>(l)] = internal::downsample(source, leaf, centre);
    dst[static_cast<std::size_t>(l)] = internal::downsample(target, leaf, centre);
  }
  result.source_points = src[0]->size();
  result.target_points = dst[0]->size();
  const std::size_t coarsest = static_cast<std::size_t>(options.levels - 1);
  if (src[coarsest]->size() < options.min_points || dst[coarsest]->size() < options.min_points) {
    result.status = RegistrationStatus::kTooFewPoints;
    result.reason = "too few points: " + std::to_string(src[coarsest]->size()) + " source and " +
                    std::to_string(dst[coarsest]->size()) + " target points at a " +
                    std::to_string(options.leaf_m * std::ldexp(1.0, options.levels - 1)) +
                    " m leaf; at least " + std::to_string(options.min_points) + " each needed";
    return result;
  }

  // Coarse global step: candidate yaws about the moved source's centroid, each refined at the
  // coarsest level; the best fitness there wins (ties: the earliest, i.e. nearest the guess).
  if (options.yaw_candidates > 1) {
    const double coarse_leaf = options.leaf_m * std::ldexp(1.0, options.levels - 1);
    const internal::NearestPoints coarse_target(*dst[coarsest]);
    const Vec3 pivot = current.apply(internal::centroid(*src[coarsest]));
    core::RigidTransform best = current;
    double best_fitness = -1.0;
    for (int k = 0; k < options.yaw_candidates; ++k) {
      const double yaw = 2.0 * std::numbers::pi * k / options.yaw_candidates;
      const Eigen::Matrix3d rz = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
      const core::RigidTransform turn{rz, pivot - rz * pivot};
      const LevelResult r =
          gicp(src[coarsest], dst[coarsest], compose(turn, current),
               options.correspondence_factor * coarse_leaf, options.max_iterations);
      if (!r.converged) continue;
      const double f = score(*src[coarsest], coarse_target, r.transform, coarse_leaf).fitness;
      if (f > best_fitness) {
        best_fitness = f;
        best = r.transform;
      }
    }
    current = best;
  }

  for (int l = options.levels - 1; l >= 0; --l) {
    const auto i = static_cast<std::size_t>(l);
    const double leaf = options.leaf_m * std::ldexp(1.0, l);
    const LevelResult r =
        gicp(src[i], dst[i], current, options.correspondence_factor * leaf, options.max_iterations);
    if (!r.converged) {
      result.status = RegistrationStatus::kNotConverged;
      result.reason = r.why + " at the " + std::to_string(leaf) + " m level";
      result.transform = compose(compose(from_centre, current), to_centre);
      return result;
    }
    current = r.transform;
  }
  result.transform = compose(compose(from_centre, current), to_centre);
  const Score s =
      score(*src[0], internal::NearestPoints(*dst[0]), current, result.inlier_distance_m);
  result.fitness = s.fitness;
  result.rmse_m = s.rmse;
  if (s.fitness < options.min_fitness) {
    result.status = RegistrationStatus::kLowFitness;
    result.reason = "fitness " + std::to_string(s.fitness) + " below " +
                    std::to_string(options.min_fitness) + " (share of source points within " +
                    std::to_string(result.inlier_distance_m) + " m of the target)";
    return result;
  }
  result.status = RegistrationStatus::kConverged;
  return result;
}

std::vector<Vec3> occupied_centres(const OccupancyMap& map) {
  std::vector<Vec3> out;
  const octomap::OcTree& tree = map.tree();
  const double res = tree.getResolution();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const int n = static_cast<int>(std::lround(it.getSize() / res));
    const double half = it.getSize() / 2.0;
    const octomap::point3d c = it.getCoordinate();
    const Vec3 first(c.x() - half + res / 2, c.y() - half + res / 2, c.z() - half + res / 2);
    for (int dz = 0; dz < n; ++dz) {
      for (int dy = 0; dy < n; ++dy) {
        for (int dx = 0; dx < n; ++dx) out.push_back(first + res * Vec3(dx, dy, dz));
      }
    }
  }
  return out;
}

RegistrationResult register_maps(const OccupancyMap& source, const OccupancyMap& target,
                                 const core::RigidTransform& initial_guess,
                                 RegistrationOptions options) {
  options.leaf_m = std::max({options.leaf_m, source.resolution(), target.resolution()});
  return register_points(occupied_centres(source), occupied_centres(target), initial_guess,
                         options);
}

void OutlierFilter::validate() const {
  if (neighbours < 1) throw std::invalid_argument("OutlierFilter: neighbours must be >= 1");
  if (!(std::isfinite(stddev_factor) && stddev_factor > 0.0)) {
    throw std::invalid_argument("OutlierFilter: stddev_factor must be finite and > 0");
  }
}

FilteredPoints remove_statistical_outliers(std::span<const Vec3> points,
                                           const OutlierFilter& filter) {
  filter.validate();
  internal::require_finite(points, "remove_statistical_outliers: points");
  FilteredPoints out;
  if (points.size() <= static_cast<std::size_t>(filter.neighbours)) {
    out.points.assign(points.begin(), points.end());
    return out;
  }
  const Cloud::Ptr cloud = internal::to_cloud(points, internal::centroid(points));
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
  sor.setInputCloud(cloud);
  sor.setMeanK(filter.neighbours);
  sor.setStddevMulThresh(filter.stddev_factor);
  pcl::Indices kept;
  sor.filter(kept);
  std::sort(kept.begin(), kept.end());
  out.points.reserve(kept.size());
  for (const auto i : kept) out.points.push_back(points[static_cast<std::size_t>(i)]);
  out.removed = points.size() - out.points.size();
  return out;
}

}  // namespace adit::mapping
