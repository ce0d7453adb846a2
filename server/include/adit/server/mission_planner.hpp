#pragma once

#include "adit/core/allocation.hpp"
#include "adit/server/travel_cost.hpp"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace adit::server {

/// One robot's planned tasks, each affordable with the way home (see `plan_mission`).
struct PlannedRoute {
  std::string robot_id;
  std::vector<std::int64_t> task_ids;  ///< in visiting order; empty when idle
  /// Traversable metres to reach each task's entry: from the robot's position for the first,
  /// from the previous task's exit for the others.
  std::vector<double> distance_m;
  double home_m{0.0};  ///< traversable metres from the last task's exit home (0 when idle)
  /// State of charge the route uses: travel, inspections and the way home (reserve not
  /// included); the robot's battery - energy >= its reserve.
  double energy{0.0};
};

/// Why a task that some robot could reach was left out for battery.
enum class BatteryLimit {
  kAlone,     ///< no capable robot can afford it even alone (there, inspect, back home)
  kRouteCut,  ///< allocated, but its robot's route up to it and back home is over its battery
};

/// Stable lower-case name ("battery_alone", "battery_route_cut").
[[nodiscard]] std::string_view to_string(BatteryLimit limit);

/// A task left out for battery.
struct BatteryLimitedTask {
  std::int64_t task_id{0};
  BatteryLimit reason{BatteryLimit::kAlone};
  std::string robot_id;  ///< kRouteCut: the robot whose route it was cut from; kAlone: empty
  /// State of charge it needed, the reserve included: kAlone the least over the capable robots
  /// that reach it, for it alone; kRouteCut its robot's route as allocated up to and including
  /// it, then home. Always above that robot's battery.
  double energy_needed{0.0};
};

/// Result of `plan_mission`. Every task given is in exactly one of routes, unassigned and
/// battery_limited.
struct MissionPlan {
  std::vector<PlannedRoute> routes;                 ///< one per robot, in the order given
  std::vector<core::UnassignedTask> unassigned;     ///< core::allocate's reasons, in task order
  std::vector<BatteryLimitedTask> battery_limited;  ///< kAlone in task order, then the cuts
  double makespan_s{0.0};  ///< core::allocate's makespan before the cuts, seconds
};

/// Ranks and allocates `tasks` to `robots` (issue 12 item 5): travel costs in seconds over the
/// platforms' pathway graphs (`GraphTravelCost`), `core::allocate` with `options`. A task never
/// goes to a robot whose platform may not do it or has no plan for it, nor to one that cannot
/// reach it. Endurance: a pair (robot, task) whose energy alone - to the task, its inspection,
/// back home - plus the robot's reserve is over its battery is excluded before allocation;
/// after it, each route is cut at its first task where the route so far, that task and the way
/// home, plus the reserve, is over the battery, and the cut tasks are reported in
/// `battery_limited`. So every route satisfies energy + reserve <= battery. Deterministic: the
/// same input and options give the same plan. Throws std::invalid_argument on a bad robot or
/// task (`PlanningRobot::validate`, `PlanningTask::validate`) and whatever `core::allocate`
/// throws for (duplicate ids, bad options).
[[nodiscard]] MissionPlan plan_mission(const std::vector<PlanningRobot>& robots,
                                       const std::vector<PlanningTask>& tasks,
                                       const GraphFor& graph_for,
                                       const core::AllocationOptions& options);

/// As above over the task anchors and rows `cache` keeps for its map version (on its graphs):
/// only the robots are anchored and searched from; the same plan as anchoring anew.
[[nodiscard]] MissionPlan plan_mission(const std::vector<PlanningRobot>& robots,
                                       const std::vector<PlanningTask>& tasks,
                                       const TaskAnchorCache& cache,
                                       const core::AllocationOptions& options);

/// As above over costs already built (e.g. kept by the caller for its logs: distance_m).
[[nodiscard]] MissionPlan plan_mission(const GraphTravelCost& costs,
                                       const core::AllocationOptions& options);

/// A robot's first task, picked without the whole plan.
struct FirstPick {
  std::string robot_id;
  std::int64_t task_id{0};
  double distance_m{0.0};  ///< traversable metres from the robot to the task's entry
};

/// The first task of each robot from `costs` alone (one graph search per robot, no task-to-task
/// distances): the pairs (robot, task) by increasing travel cost, each robot and each task
/// taken at most once, a pair only when the robot can afford the task alone (there, its
/// inspection, back home, plus the reserve) - what a large mission dispatches before its whole
/// plan is computed. Deterministic (ties by robot, then task index).
[[nodiscard]] std::vector<FirstPick> first_picks(const GraphTravelCost& costs);

}  // namespace adit::server
