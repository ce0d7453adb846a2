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

// Task allocation over a fleet (METHOD.md §2): no two robots share a task. Small missions are
// solved exactly (a subset dynamic programme over route orders and task splits); larger ones
// start from a ranked construction (each robot takes the best-ranked, by default the closest,
// task first) improved by relocate / swap moves and a seeded ruin-and-recreate search.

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
/// Called only from the thread running `allocate`, which asks `robot_to_task` (and, for closed
/// routes, `task_to_home`) once per pair and `task_to_task` as often as its search needs
/// (cache there if it is costly). The search prunes with the triangle inequality, which
/// shortest-path distances obey; other costs stay valid but may leave some improving moves
/// unfound.
class TravelCost {
 public:
  virtual ~TravelCost() = default;
  /// Cost for `robot` from where it is now to the entry of `task`.
  [[nodiscard]] virtual std::optional<double> robot_to_task(std::size_t robot,
                                                            std::size_t task) const = 0;
  /// Cost for `robot` from the end of task `from` to the entry of task `to`.
  [[nodiscard]] virtual std::optional<double> task_to_task(std::size_t robot, std::size_t from,
                                                           std::size_t to) const = 0;
  /// Cost for `robot` from the end of `task` back to where it started (closed routes only).
  /// Default: `robot_to_task(robot, task)`, right when paths are the same both ways.
  [[nodiscard]] virtual std::optional<double> task_to_home(std::size_t robot,
                                                           std::size_t task) const {
    return robot_to_task(robot, task);
  }
};

/// Precomputed travel costs (the fast path of `allocate`): a robots x tasks matrix of entry
/// costs, one tasks x tasks matrix shared by the fleet and a robots x tasks matrix of costs
/// back home; +infinity marks unreachable. Immutable; thread-safe.
class MatrixTravelCost final : public TravelCost {
 public:
  /// Costs home are the entry costs (paths the same both ways). Throws std::invalid_argument
  /// when `task_to_task` is not square, its size differs from the column count of
  /// `robot_to_task`, or an entry is NaN or negative.
  MatrixTravelCost(Eigen::MatrixXd robot_to_task, Eigen::MatrixXd task_to_task);
  /// With its own robots x tasks `task_to_home` matrix; throws std::invalid_argument as above,
  /// and when `task_to_home` is not the shape of `robot_to_task`.
  MatrixTravelCost(Eigen::MatrixXd robot_to_task, Eigen::MatrixXd task_to_task,
                   Eigen::MatrixXd task_to_home);

  [[nodiscard]] std::optional<double> robot_to_task(std::size_t robot,
                                                    std::size_t task) const override;
  [[nodiscard]] std::optional<double> task_to_task(std::size_t robot, std::size_t from,
                                                   std::size_t to) const override;
  [[nodiscard]] std::optional<double> task_to_home(std::size_t robot,
                                                   std::size_t task) const override;

  /// Entry-cost matrix, rows = robots, columns = tasks.
  [[nodiscard]] const Eigen::MatrixXd& entry() const { return entry_; }
  /// Task-to-task matrix, row = from, column = to.
  [[nodiscard]] const Eigen::MatrixXd& between() const { return between_; }
  /// Cost-home matrix, rows = robots, columns = tasks.
  [[nodiscard]] const Eigen::MatrixXd& home() const { return home_; }

 private:
  Eigen::MatrixXd entry_;
  Eigen::MatrixXd between_;
  Eigen::MatrixXd home_;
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

/// What `allocate` minimises. Each route has a value: its cost (travel + durations, with closed
/// routes the way home included) plus `priority_weight` x the sum over its tasks of
/// max(priority, 0) x the task's arrival time (when the robot reaches its entry, counted from
/// the mission start). Priority thus pulls urgent tasks earlier in every objective; with a
/// weight of 0 (the default) a route's value is its cost.
enum class AllocationObjective {
  kMakespan,  ///< the largest route value (min-max: the fleet's finishing time)
  kTotal,     ///< the sum of route values (weight 0: total travel, durations being fixed)
};

/// Where a route ends.
enum class RouteEnd {
  kOpen,    ///< at its last task
  kClosed,  ///< back where the robot started (`TravelCost::task_to_home`)
};

/// Options of `allocate`. Every budget counts work, never time: the result depends only on the
/// input and the options (seed included), not on the machine or its load.
struct AllocationOptions {
  RankingMetric ranking{arrival_ranking()};  ///< construction order; must not be empty
  AllocationObjective objective{AllocationObjective::kMakespan};  ///< what is minimised
  RouteEnd route_end{RouteEnd::kOpen};                            ///< open or closed routes
  double priority_weight{0.0};  ///< cost units per priority unit per arrival-time unit; >= 0
  /// Ruin-and-recreate iterations (slack-induced string removals, Christiaens and Vanden
  /// Berghe 2020) from the construction; each removes about 10 nearby tasks and reinserts them
  /// at their best places. 0: none. Not used when the exact solver runs.
  std::size_t search_iterations{8'000};
  /// Relocate / swap moves with the last-finishing robot after the search (or the
  /// construction); makespan objective without priority weight only.
  std::size_t max_improvement_moves{100'000};
  std::uint64_t seed{1};  ///< random seed of the ruin-and-recreate search
  /// The exact solver runs when robots x (3^n + n^2 x 2^n) <= this, n being the number of
  /// tasks that can be allocated (default: up to 4 robots x 12 tasks, 11 x 11, 30 x 10; 4 x 12
  /// takes about 1 ms). 0: never (heuristic only; with both budgets 0: construction only).
  std::size_t exact_work_limit{5'000'000};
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
  double objective{0.0};                   ///< the value minimised (`AllocationObjective`)
  bool optimal{
      false};  ///< the exact solver ran: no allocation of these tasks has a lower objective
};

/// Allocates `tasks` to `robots` (METHOD.md §2): every task goes to at most one robot. The
/// construction repeatedly gives the best-ranked feasible (robot, next task) pair; below
/// `exact_work_limit` the exact solver then finds an optimal allocation (the construction's is
/// kept when it is as good), above it relocate / swap moves and the ruin-and-recreate search
/// lower the objective. Deterministic for given options. Throws std::invalid_argument on an
/// empty or duplicate robot id, a duplicate task id, a non-finite priority, a negative or
/// non-finite duration, an empty ranking metric, a negative or non-finite priority weight, or a
/// travel cost that is NaN, infinite or negative.
[[nodiscard]] Allocation allocate(const std::vector<AllocationRobot>& robots,
                                  const std::vector<AllocationTask>& tasks, const TravelCost& costs,
                                  const AllocationOptions& options = {});

}  // namespace adit::core
