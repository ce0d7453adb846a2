#pragma once

#include "adit/core/alignment.hpp"
#include "adit/mapping/occupancy_map.hpp"

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

// Registration between visits (issue 15): aligns a new scan, or the occupied voxels of an
// observed map, onto a historical map, over PCL's Generalized-ICP (plane-to-plane), coarse to
// fine. PCL types stay in the .cpp; this API speaks Eigen (core::Vec3, core::RigidTransform).
//
// Method (all bounded by iteration counts, no random numbers, no wall clock, so a result is
// the same on every machine and under any load):
//   1. both clouds are voxel-downsampled (centroid per voxel) at each level's leaf size;
//   2. optional coarse global step for a scan in its own frame (`yaw_candidates` > 1): mine
//      maps are gravity aligned (z up), so the unknown part of a visit's frame is mostly a yaw
//      and a translation. Each candidate yaw about the source's centroid (the guess's yaw plus
//      k * 360 deg / candidates) is refined at the coarsest level and the best fitness wins;
//   3. GICP at each level (`levels`, coarsest first), the correspondence distance shrinking
//      with the leaf size, each from the previous level's result;
//   4. the result is scored on the finest level: fitness = fraction of source points whose
//      nearest target point lies within `inlier_distance_m`, RMSE over those inliers.
// A result that does not converge, has too few points or too low a fitness is a value with a
// reason, never an exception.

namespace adit::mapping {

/// Parameters of `register_points`. Defaults suit 0.2-0.5 m mine maps.
struct RegistrationOptions {
  double leaf_m{0.5};                 ///< finest downsampling leaf, m (> 0)
  int levels{3};                      ///< coarse-to-fine levels, leaf doubling per level, [1, 6]
  double correspondence_factor{4.0};  ///< max correspondence distance = factor * level leaf
  int max_iterations{40};             ///< GICP iterations per level (work bound), >= 1
  int yaw_candidates{1};              ///< coarse global step: yaws tried (1 = the guess only)
  double inlier_distance_m{0.0};      ///< fitness inlier distance, m; 0 = leaf_m
  double min_fitness{0.3};            ///< below this the result is refused, in [0, 1]
  std::size_t min_points{50};         ///< fewer downsampled points in either cloud: refused

  /// Throws std::invalid_argument naming the first out-of-range field.
  void validate() const;
};

/// Why a registration was refused (or kConverged).
enum class RegistrationStatus { kConverged, kTooFewPoints, kNotConverged, kLowFitness };

/// Stable lower-case name ("converged", "too_few_points", "not_converged", "low_fitness").
[[nodiscard]] std::string_view to_string(RegistrationStatus status);

/// Outcome of a registration: the transform taking source coordinates into the target frame,
/// and how well the source then lies on the target.
struct RegistrationResult {
  RegistrationStatus status{RegistrationStatus::kNotConverged};
  std::string reason;              ///< empty when converged; otherwise what went wrong
  core::RigidTransform transform;  ///< source -> target (the best estimate even if refused)
  double fitness{0.0};             ///< inlier fraction of the downsampled source, [0, 1]
  double rmse_m{0.0};              ///< RMSE of the inliers' nearest distances, m
  double inlier_distance_m{0.0};   ///< the distance `fitness` counted within, m
  std::size_t source_points{0};    ///< downsampled source points scored
  std::size_t target_points{0};    ///< downsampled target points scored

  /// True when status is kConverged.
  [[nodiscard]] bool ok() const { return status == RegistrationStatus::kConverged; }
};

/// Aligns `source` onto `target` from `initial_guess` (source -> target, e.g. odometry or
/// identity). Throws std::invalid_argument on bad options or a non-finite point or guess;
/// every other outcome is a value (see RegistrationStatus). Thread-safe (no shared state).
[[nodiscard]] RegistrationResult register_points(std::span<const Vec3> source,
                                                 std::span<const Vec3> target,
                                                 const core::RigidTransform& initial_guess = {},
                                                 const RegistrationOptions& options = {});

/// Centres of the occupied voxels of `map` at full resolution (the surface a map holds).
[[nodiscard]] std::vector<Vec3> occupied_centres(const OccupancyMap& map);

/// register_points on the occupied voxel centres of two maps (an observed map onto the
/// historical one); the finest leaf is at least the coarser map's resolution.
[[nodiscard]] RegistrationResult register_maps(const OccupancyMap& source,
                                               const OccupancyMap& target,
                                               const core::RigidTransform& initial_guess = {},
                                               RegistrationOptions options = {});

/// Parameters of `remove_statistical_outliers` (PCL StatisticalOutlierRemoval): a point is
/// an outlier when its mean distance to its `neighbours` nearest points exceeds the mean of
/// that quantity over the cloud by more than `stddev_factor` standard deviations.
struct OutlierFilter {
  int neighbours{16};         ///< k of the mean neighbour distance, >= 1
  double stddev_factor{3.0};  ///< threshold in standard deviations, > 0

  /// Throws std::invalid_argument naming the first out-of-range field.
  void validate() const;
};

/// Points kept by an outlier filter and how many it removed.
struct FilteredPoints {
  std::vector<Vec3> points;  ///< the kept points, in input order
  std::size_t removed{0};    ///< input points dropped as outliers
};

/// Removes isolated points (spray, dust, a stray return metres from any surface) from a scan.
/// Deterministic; a cloud of at most `neighbours` points comes back whole. Throws
/// std::invalid_argument on bad parameters or a non-finite point. Thread-safe.
[[nodiscard]] FilteredPoints remove_statistical_outliers(std::span<const Vec3> points,
                                                         const OutlierFilter& filter = {});

}  // namespace adit::mapping
