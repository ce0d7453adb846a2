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
  kUnreachable,       ///< start and goal are not connected at the map's resolution
  kTimeout,           ///< connected, but no exact solution within the time budget
};

/// Stable lower-case name ("success", "start_in_collision", ...).
[[nodiscard]] std::string_view to_string(PlanStatus status);

/// A planned path, or why there is none.
struct PlanResult {
  PlanStatus status{PlanStatus::kTimeout};
  std::string reason;  ///< human-readable; empty on success
  core::Path path;     ///< start..goal (ground: floor points); empty unless kSuccess
  double length_m{0.0};
  double planning_time_s{0.0};

  [[nodiscard]] bool ok() const { return status == PlanStatus::kSuccess; }
};

/// Planner settings.
struct PlannerOptions {
  double time_budget_s{1.0};      ///< OMPL solve time, > 0
  double simplify_budget_s{0.2};  ///< path simplification time, >= 0
  /// 0: OMPL's own seed. Otherwise the planner's state sampler is seeded with it: the same
  /// problem gives the same samples, whatever other threads plan. (The simplifier draws from
  /// OMPL's process-wide generator: seed_planning_process.)
  std::uint32_t seed{0};

  /// Throws std::invalid_argument naming a non-finite or out-of-range field.
  void validate() const;
};

/// Seeds OMPL's process-wide generator (what the path simplifier draws): call once at process
/// start, before any planning (OMPL ignores later changes, with an error message). Throws
/// std::invalid_argument for 0. Not thread-safe.
void seed_planning_process(std::uint32_t seed);

/// Start -> goal paths with OMPL (RRT-Connect in R^3, sampling valid voxels, motions checked by
/// CollisionChecker::segment_free, validity resolution 0.5 voxel / extent, shortcut
/// simplification; only EXACT_SOLUTION counts). Ground robots plan over floor points; start
/// and goal go through CollisionChecker::snap. kUnreachable is decided before planning from
/// the connected components of the valid voxels (joined up to two voxels apart). For reproducible
/// runs set PlannerOptions::seed and call seed_planning_process once at start. OMPL logs at
/// WARN.
///
/// Refers to `checker`, which must outlive it. Each call builds its own OMPL problem, so
/// concurrent calls are safe.
class PathPlanner {
 public:
  /// Throws std::invalid_argument on bad options.
  explicit PathPlanner(const CollisionChecker& checker, PlannerOptions options = {});

  /// Plans from `start` to `goal` (ground: snapped to the floor within the body height).
  [[nodiscard]] PlanResult plan(const Vec3& start, const Vec3& goal) const;
  /// Re-plans the first blocked segment of `path` over this planner's (current) map: from the
  /// waypoint before the blockage to the first valid waypoint after it, spliced into the rest.
  /// kSuccess with the path unchanged when nothing is blocked; throws std::invalid_argument
  /// on an empty or non-finite path.
  [[nodiscard]] PlanResult replan_blocked(const core::Path& path) const;

 private:
  [[nodiscard]] std::optional<std::uint32_t> component_of(const Vec3& p) const;

  const CollisionChecker* checker_;
  PlannerOptions options_;
  std::vector<Vec3> cells_;                                ///< valid voxel positions
  std::unordered_map<std::uint64_t, std::uint32_t> cell_;  ///< voxel key -> index in cells_
  std::vector<std::uint32_t> component_;                   ///< component label per cell
};

}  // namespace adit::mapping
