#include "adit/server/mission_planner.hpp"

#include <algorithm>
#include <cstddef>
#include <limits>
#include <optional>
#include <unordered_map>
#include <utility>

namespace adit::server {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The graph costs with the pairs a robot cannot afford even alone taken out.
class AffordableCost final : public core::TravelCost {
 public:
  AffordableCost(const GraphTravelCost& costs, std::vector<std::vector<char>> affordable)
      : costs_(costs), affordable_(std::move(affordable)) {}

  [[nodiscard]] std::optional<double> robot_to_task(std::size_t robot,
                                                    std::size_t task) const override {
    if (affordable_[robot][task] == 0) return std::nullopt;
    return costs_.robot_to_task(robot, task);
  }
  [[nodiscard]] std::optional<double> task_to_task(std::size_t robot, std::size_t from,
                                                   std::size_t to) const override {
    if (affordable_[robot][to] == 0) return std::nullopt;
    return costs_.task_to_task(robot, from, to);
  }
  [[nodiscard]] std::optional<double> task_to_home(std::size_t robot,
                                                   std::size_t task) const override {
    if (affordable_[robot][task] == 0) return std::nullopt;
    return costs_.task_to_home(robot, task);
  }

 private:
  const GraphTravelCost& costs_;
  std::vector<std::vector<char>> affordable_;
};

// State of charge for robot r to inspect task t (its platform's plan; 0 when it has none).
double inspection_energy(const PlanningRobot& r, const PlanningTask& t) {
  const TaskGeometry* g = t.for_platform(r.platform);
  return g == nullptr ? 0.0 : r.energy.inspection(g->length_m, g->duration_s, r.speed_mps);
}

// State of charge for robot r to do task t alone and come home; nullopt when it cannot.
std::optional<double> alone_energy(const GraphTravelCost& costs, std::size_t r, std::size_t t) {
  const PlanningRobot& robot = costs.robots()[r];
  const auto there = costs.distance_m(r, t);
  const auto back = costs.home_m(r, t);
  if (!there || !back) return std::nullopt;
  return robot.energy.moving(*there + *back, robot.speed_mps) +
         inspection_energy(robot, costs.tasks()[t]);
}

}  // namespace

std::string_view to_string(BatteryLimit limit) {
  switch (limit) {
    case BatteryLimit::kAlone: return "battery_alone";
    case BatteryLimit::kRouteCut: return "battery_route_cut";
  }
  return "unknown";
}

MissionPlan plan_mission(const std::vector<PlanningRobot>& robots,
                         const std::vector<PlanningTask>& tasks, const GraphFor& graph_for,
                         const core::AllocationOptions& options) {
  return plan_mission(GraphTravelCost(robots, tasks, graph_for), options);
}

MissionPlan plan_mission(const std::vector<PlanningRobot>& robots,
                         const std::vector<PlanningTask>& tasks, const TaskAnchorCache& cache,
                         const core::AllocationOptions& options) {
  return plan_mission(GraphTravelCost(robots, tasks, cache), options);
}

MissionPlan plan_mission(const GraphTravelCost& costs, const core::AllocationOptions& options) {
  const std::vector<PlanningRobot>& robots = costs.robots();
  const std::vector<PlanningTask>& tasks = costs.tasks();

  // Pairs each robot can afford alone; per task the least energy a reaching robot needs.
  std::vector<std::vector<char>> affordable(robots.size(), std::vector<char>(tasks.size(), 0));
  std::vector<double> least_needed(tasks.size(), kInf);
  for (std::size_t r = 0; r < robots.size(); ++r) {
    for (std::size_t t = 0; t < tasks.size(); ++t) {
      const auto e = alone_energy(costs, r, t);
      if (!e) continue;
      const double needed = *e + robots[r].energy.reserve;
      least_needed[t] = std::min(least_needed[t], needed);
      affordable[r][t] = needed <= robots[r].battery ? 1 : 0;
    }
  }

  std::vector<core::AllocationRobot> fleet;
  fleet.reserve(robots.size());
  for (const PlanningRobot& r : robots) fleet.push_back({r.id, r.platform, 0});
  std::vector<core::AllocationTask> work;
  work.reserve(tasks.size());
  std::unordered_map<std::int64_t, std::size_t> index;
  for (std::size_t t = 0; t < tasks.size(); ++t) {
    const PlanningTask& task = tasks[t];
    work.push_back({task.id, task.priority, task.platform, 0, task.base_duration_s()});
    index.emplace(task.id, t);
  }
  const core::Allocation allocation =
      core::allocate(fleet, work, AffordableCost(costs, std::move(affordable)), options);

  MissionPlan plan;
  plan.makespan_s = allocation.makespan;
  // Left out by the allocator: reachable by a capable robot means left out for battery.
  for (const core::UnassignedTask& u : allocation.unassigned) {
    const std::size_t t = index.at(u.task_id);
    if (u.reason == core::UnassignedReason::kUnreachable && least_needed[t] < kInf) {
      plan.battery_limited.push_back({u.task_id, BatteryLimit::kAlone, {}, least_needed[t]});
    } else {
      plan.unassigned.push_back(u);
    }
  }
  // Each route up to its first task it cannot afford with the way home.
  for (std::size_t r = 0; r < robots.size(); ++r) {
    const PlanningRobot& robot = robots[r];
    const core::RobotRoute& allocated = allocation.routes[r];
    PlannedRoute route;
    route.robot_id = robot.id;
    double used = 0.0;  // along the allocated route, to the current task's exit
    bool cut = false;
    std::optional<std::size_t> previous;
    for (const std::int64_t id : allocated.task_ids) {
      const std::size_t t = index.at(id);
      const auto leg = previous ? costs.between_m(r, *previous, t) : costs.distance_m(r, t);
      const auto back = costs.home_m(r, t);
      double with_home = kInf;
      if (leg && back) {
        used += robot.energy.moving(*leg, robot.speed_mps) + inspection_energy(robot, tasks[t]);
        with_home = used + robot.energy.moving(*back, robot.speed_mps);
      } else {
        used = kInf;
      }
      const double needed = with_home + robot.energy.reserve;
      if (!cut && needed <= robot.battery) {
        route.task_ids.push_back(id);
        route.distance_m.push_back(*leg);
        route.home_m = *back;
        route.energy = with_home;
      } else {
        cut = true;
        plan.battery_limited.push_back({id, BatteryLimit::kRouteCut, robot.id, needed});
      }
      previous = t;
    }
    plan.routes.push_back(std::move(route));
  }
  return plan;
}

std::vector<FirstPick> first_picks(const GraphTravelCost& costs) {
  const std::vector<PlanningRobot>& robots = costs.robots();
  struct Pair {
    double cost;
    std::size_t robot;
    std::size_t task;
  };
  std::vector<Pair> pairs;
  for (std::size_t r = 0; r < robots.size(); ++r) {
    for (std::size_t t = 0; t < costs.tasks().size(); ++t) {
      const auto cost = costs.robot_to_task(r, t);
      const auto e = cost ? alone_energy(costs, r, t) : std::nullopt;
      if (!e || *e + robots[r].energy.reserve > robots[r].battery) continue;
      pairs.push_back({*cost, r, t});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    if (a.cost != b.cost) return a.cost < b.cost;
    return a.robot != b.robot ? a.robot < b.robot : a.task < b.task;
  });
  std::vector<char> robot_done(robots.size(), 0);
  std::vector<char> task_done(costs.tasks().size(), 0);
  std::vector<FirstPick> picks;
  for (const Pair& p : pairs) {
    if (robot_done[p.robot] != 0 || task_done[p.task] != 0) continue;
    robot_done[p.robot] = task_done[p.task] = 1;
    picks.push_back(
        {robots[p.robot].id, costs.tasks()[p.task].id, *costs.distance_m(p.robot, p.task)});
    if (picks.size() == robots.size()) break;
  }
  return picks;
}

}  // namespace adit::server
