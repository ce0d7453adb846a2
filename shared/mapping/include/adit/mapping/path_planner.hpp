#pragma once

#include "adit/mapping/collision_checker.hpp"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

namespace adit::mapping {

/// Outcome of a planning request.
enum class PlanStatus {
  kSuccess,           ///< an exact, collision-free path
  kStartInCollision,  ///< the start is not a valid position
  kGoalInCollision,   ///< the goal is not a valid position
  kUnreachable,       ///< start and goal are not connected at the map's resolution (proven)
  /// Not proven unreachable, but no exact solution within the iteration budget (or, rarely,
  /// the wall-clock safety cap: PlanResult::time_capped). Worth a retry with a larger budget.
  kBudgetExhausted,
};

/// Stable lower-case name ("success", "start_in_collision", ...).
[[nodiscard]] std::string_view to_string(PlanStatus status);

/// A planned path, or why there is none.
struct PlanResult {
  PlanStatus status{PlanStatus::kBudgetExhausted};
  std::string reason;  ///< human-readable; empty on success
  core::Path path;     ///< start..goal (ground: floor points); empty unless kSuccess
  double length_m{0.0};
  std::uint64_t iterations{0};  ///< RRT-Connect iterations used (0 when none were needed)
  bool time_capped{false};      ///< the wall-clock safety cap ended the search (load-dependent)
  double planning_time_s{0.0};  ///< wall time, for reports only

  [[nodiscard]] bool ok() const { return status == PlanStatus::kSuccess; }
};

/// Planner settings. The search is bounded by work (iterations), so the same problem and seed
/// give the same path on any machine load; the wall-clock cap is a safety net only.
struct PlannerOptions {
  std::uint64_t max_iterations{20'000};  ///< RRT-Connect iterations, > 0
  double time_cap_s{30.0};               ///< wall-clock safety cap, s, > 0 (reported when hit)
  /// Seeds the planner's own sampler (no process-wide generator is drawn), > 0.
  std::uint32_t seed{1};

  /// Throws std::invalid_argument naming a non-finite or out-of-range field.
  void validate() const;
};

/// Shortens a collision-free `path` deterministically (no random draws): the path is resampled
/// at the checker's step, then from each kept point the farthest later point reached by a free
/// straight segment (CollisionChecker::segment_free, growing until the first blocked one) is
/// kept next; two passes. Same endpoints; every segment of the result is free when every
/// segment of `path` is. Throws std::invalid_argument on an empty or non-finite path.
[[nodiscard]] core::Path shorten_path(const core::Path& path, const CollisionChecker& checker);

/// Start -> goal paths with OMPL (RRT-Connect in R^3, sampling valid voxels, motions checked by
/// CollisionChecker::segment_free, validity resolution 0.5 voxel / extent; only EXACT_SOLUTION
/// counts), then a deterministic shortcut pass (shorten_path). Ground robots plan over floor
/// points; start and goal go through CollisionChecker::snap. kUnreachable is decided before
/// planning from the connected components of the valid voxels (joined up to two voxels apart).
/// Same problem + options: same result, whatever the load or other threads. OMPL logs at WARN.
///
/// Refers to `checker`, which must outlive it. Each call builds its own OMPL problem, so
/// concurrent calls are safe.
class PathPlanner {
 public:
  /// Throws std::invalid_argument on bad options.
  explicit PathPlanner(const CollisionChecker& checker, PlannerOptions options = {});

  /// Plans from `start` to `goal` (ground: snapped to the floor within the body height).
  [[nodiscard]] PlanResult plan(const Vec3& start, const Vec3& goal) const;

 private:
  [[nodiscard]] std::optional<std::uint32_t> component_of(const Vec3& p) const;

  const CollisionChecker* checker_;
  PlannerOptions options_;
  std::vector<Vec3> cells_;                                ///< valid voxel positions
  std::unordered_map<std::uint64_t, std::uint32_t> cell_;  ///< voxel key -> index in cells_
  std::vector<std::uint32_t> component_;                   ///< component label per cell
};

}  // namespace adit::mapping
