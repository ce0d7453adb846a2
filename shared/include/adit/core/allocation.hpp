#pragma once

#include "adit/core/platform.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

// Task allocation over a fleet (METHOD.md §2): no two robots share a task, each robot takes
// the best-ranked (by default the closest) task first, and the fleet's finishing time
// (makespan) is kept low by relocate / swap moves between robots.

namespace adit::core {

/// A robot offered to the allocator.
struct AllocationRobot {
  std::string id;  ///< unique, non-empty
  PlatformKind platform{PlatformKind::kGround};
  std::uint32_t capabilities{0};  ///< bit flags the robot has (meaning agreed by the caller)
};

/// A task to allocate.
struct AllocationTask {
  std::int64_t id{0};                      ///< unique
  double priority{0.0};                    ///< higher is more urgent; finite
  std::optional<PlatformKind> platform;    ///< platform the task needs; nullopt: any
  std::uint32_t required_capabilities{0};  ///< bit flags a robot must all have
  double duration{0.0};  ///< cost of doing the task once entered (travel-cost units), >= 0
};

/// Travel costs the allocator asks for, by index into the robots and tasks given to
/// `allocate`; in any unit (metres of traversable path, seconds) as long as it is one unit
/// with `AllocationTask::duration`. nullopt means unreachable. Values must be finite and >= 0.
/// Called only from the thread running `allocate`, which asks `robot_to_task` once per pair
/// and `task_to_task` as often as its search needs (cache there if it is costly). The search
/// prunes with the triangle inequality, which shortest-path distances obey; other costs stay
/// valid but may leave some improving moves unfound.
class TravelCost {
 public:
  virtual ~TravelCost() = default;
  /// Cost for `robot` from where it is now to the entry of `task`.
  [[nodiscard]] virtual std::optional<double> robot_to_task(std::size_t robot,
                                                            std::size_t task) const = 0;
  /// Cost for `robot` from the end of task `from` to the entry of task `to`.
  [[nodiscard]] virtual std::optional<double> task_to_task(std::size_t robot, std::size_t from,
                                                           std::size_t to) const = 0;
};

/// Precomputed travel costs (the fast path of `allocate`): a robots x tasks matrix of entry
/// costs and one tasks x tasks matrix shared by the fleet; +infinity marks unreachable.
/// Immutable; thread-safe.
class MatrixTravelCost final : public TravelCost {
 public:
  /// Throws std::invalid_argument when `task_to_task` is not square, its size differs from the
  /// column count of `robot_to_task`, or an entry is NaN or negative.
  MatrixTravelCost(Eigen::MatrixXd robot_to_task, Eigen::MatrixXd task_to_task);

  [[nodiscard]] std::optional<double> robot_to_task(std::size_t robot,
                                                    std::size_t task) const override;
  [[nodiscard]] std::optional<double> task_to_task(std::size_t robot, std::size_t from,
                                                   std::size_t to) const override;

  /// Entry-cost matrix, rows = robots, columns = tasks.
  [[nodiscard]] const Eigen::MatrixXd& entry() const { return entry_; }
  /// Task-to-task matrix, row = from, column = to.
  [[nodiscard]] const Eigen::MatrixXd& between() const { return between_; }

 private:
  Eigen::MatrixXd entry_;
  Eigen::MatrixXd between_;
};

/// What the ranking metric sees for one candidate "robot takes this task next".
struct RankCandidate {
  double travel{0.0};    ///< travel cost from the robot's current end to the task's entry
  double arrival{0.0};   ///< the robot's committed route cost so far + travel
  double priority{0.0};  ///< the task's priority
};

/// Ranking metric of the construction: the candidate with the smallest value is allocated
/// next; ties go to the higher priority, then the lower task index, then the lower robot index.
/// Must be pure (same value for the same candidate).
using RankingMetric = std::function<double(const RankCandidate&)>;

/// Default metric: `arrival` (the closest task first, taken by the robot that gets there
/// first), priority only breaking ties.
[[nodiscard]] RankingMetric arrival_ranking();

/// `arrival - weight * priority`: priority traded against travel at `weight` cost units per
/// priority unit. Throws std::invalid_argument when `weight` is negative or not finite.
[[nodiscard]] RankingMetric priority_weighted_ranking(double weight);

/// Options of `allocate`.
struct AllocationOptions {
  RankingMetric ranking{arrival_ranking()};    ///< construction order; must not be empty
  std::size_t max_improvement_moves{100'000};  ///< makespan-improving moves; 0: construction only
};

/// Why a task was not allocated.
enum class UnassignedReason {
  kNoMatchingPlatform,  ///< no robot has the platform kind the task needs
  kMissingCapability,   ///< robots of that platform exist, none has all required capabilities
  kUnreachable,         ///< capable robots exist, none can reach the task
};

/// Stable lower-case name ("no_matching_platform", "missing_capability", "unreachable").
[[nodiscard]] std::string_view to_string(UnassignedReason reason);

/// One robot's ordered task list.
struct RobotRoute {
  std::string robot_id;
  std::vector<std::int64_t> task_ids;  ///< in visiting order; empty when idle
  double finish{0.0};                  ///< travel + durations along the route
};

/// A task left out, with the reason.
struct UnassignedTask {
  std::int64_t task_id{0};
  UnassignedReason reason{UnassignedReason::kUnreachable};
};

/// Result of `allocate`.
struct Allocation {
  std::vector<RobotRoute> routes;          ///< one per robot, in the order given
  std::vector<UnassignedTask> unassigned;  ///< in task order
  double makespan{0.0};                    ///< max of `finish` over the routes
  double total_cost{0.0};                  ///< sum of `finish` over the routes
};

/// Allocates `tasks` to `robots` (METHOD.md §2): every task goes to at most one robot; the
/// construction repeatedly gives the best-ranked feasible (robot, next task) pair, then
/// relocate / swap moves between robots and within a route lower the makespan. Deterministic.
/// Throws std::invalid_argument on an empty or duplicate robot id, a duplicate task id, a
/// non-finite priority, a negative or non-finite duration, an empty ranking metric, or a
/// travel cost that is NaN, infinite or negative.
[[nodiscard]] Allocation allocate(const std::vector<AllocationRobot>& robots,
                                  const std::vector<AllocationTask>& tasks, const TravelCost& costs,
                                  const AllocationOptions& options = {});

}  // namespace adit::core
