#pragma once

#include "adit/core/allocation.hpp"
#include "adit/core/geometry.hpp"
#include "adit/core/platform.hpp"
#include "adit/mapping/pathway_graph.hpp"
#include "adit/server/energy.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace adit::server {

/// A robot offered to the mission planner.
struct PlanningRobot {
  std::string id;  ///< unique, non-empty
  core::PlatformKind platform{core::PlatformKind::kGround};
  double speed_mps{1.0};                    ///< travel speed the plan assumes, > 0
  core::Vec3 position{core::Vec3::Zero()};  ///< where it is now, metres
  core::Vec3 home{core::Vec3::Zero()};      ///< where it must return to, metres
  double battery{1.0};                      ///< state of charge now, [0, 1]
  EnergyModel energy;                       ///< its consumption model (EnergyModel::for_platform)

  /// Throws std::invalid_argument naming the robot and the first bad field (empty id, speed not
  /// finite and > 0, non-finite position or home, battery outside [0, 1], a bad energy model).
  void validate() const;
};

/// One task's view plan for one platform, as the planner needs it.
struct TaskGeometry {
  core::Vec3 entry{core::Vec3::Zero()};  ///< the view plan's first position, metres
  core::Vec3 exit{core::Vec3::Zero()};   ///< its last position, metres
  double length_m{0.0};                  ///< path length along the plan, >= 0
  double duration_s{0.0};                ///< time to fly / walk it and take the views, >= 0
};

/// A task offered to the mission planner.
struct PlanningTask {
  std::int64_t id{0};                          ///< unique
  double priority{0.0};                        ///< higher is more urgent; finite
  std::optional<core::PlatformKind> platform;  ///< the platform it needs; nullopt: either
  /// Per platform (index static_cast<int>(kind)): the view plan there; nullopt when the task
  /// has no plan for that platform (no robot of it can do the task).
  std::array<std::optional<TaskGeometry>, 2> geometry;

  /// Throws std::invalid_argument naming the task and the first bad field (non-finite
  /// priority, a geometry with non-finite positions, a negative or non-finite length or
  /// duration).
  void validate() const;
  /// The geometry for `kind`, when the task allows that platform and has a plan there.
  [[nodiscard]] const TaskGeometry* for_platform(core::PlatformKind kind) const;
  /// `AllocationTask::duration` of the task: the least inspection time over the platforms
  /// that can do it (0 when none can). A robot whose platform takes longer has the difference
  /// added to its travel cost into the task.
  [[nodiscard]] double base_duration_s() const;
};

/// The pathway graph of each platform on the mission's map version (nullptr: none, no robot of
/// that platform can move).
using GraphFor = std::function<const mapping::PathwayGraph*(core::PlatformKind)>;

/// `core::TravelCost` in seconds over per-platform pathway graphs: traversable metres / the
/// robot's speed (plus, into a task, how much longer the robot's platform takes to inspect it
/// than `PlanningTask::base_duration_s`). A robot cannot do a task its platform may not, or
/// that has no plan for its platform, or that its graph does not connect: nullopt.
///
/// Graph searches: the task positions are anchored once per platform at construction; then one
/// search per robot from its position to every task entry, one per robot from its home to every
/// task exit (the graph is undirected), and, lazily, one per (platform, from task) to every task
/// entry, cached. Not thread-safe (the cache): call from one thread at a time, as
/// `core::allocate` does. The graphs must outlive it.
class GraphTravelCost final : public core::TravelCost {
 public:
  /// Validates every robot and task (throws std::invalid_argument as their validate()), then
  /// runs the robot searches.
  GraphTravelCost(std::vector<PlanningRobot> robots, std::vector<PlanningTask> tasks,
                  const GraphFor& graph_for);

  [[nodiscard]] std::optional<double> robot_to_task(std::size_t robot,
                                                    std::size_t task) const override;
  [[nodiscard]] std::optional<double> task_to_task(std::size_t robot, std::size_t from,
                                                   std::size_t to) const override;
  [[nodiscard]] std::optional<double> task_to_home(std::size_t robot,
                                                   std::size_t task) const override;

  /// Traversable metres from the robot's position to the task's entry; nullopt as above.
  [[nodiscard]] std::optional<double> distance_m(std::size_t robot, std::size_t task) const;
  /// Traversable metres from the exit of `from` to the entry of `to` on the robot's graph.
  [[nodiscard]] std::optional<double> between_m(std::size_t robot, std::size_t from,
                                                std::size_t to) const;
  /// Traversable metres from the task's exit to the robot's home.
  [[nodiscard]] std::optional<double> home_m(std::size_t robot, std::size_t task) const;

  [[nodiscard]] const std::vector<PlanningRobot>& robots() const { return robots_; }
  [[nodiscard]] const std::vector<PlanningTask>& tasks() const { return tasks_; }
  /// Graph searches run so far (robot and home searches, plus the task rows computed).
  [[nodiscard]] std::size_t searches() const { return searches_; }

 private:
  struct PerPlatform {
    const mapping::PathwayGraph* graph{nullptr};
    std::vector<std::optional<mapping::Anchor>> entry;  ///< per task; nullopt: cannot do
    std::vector<std::optional<mapping::Anchor>> exit;   ///< per task; nullopt: cannot do
    std::vector<double> extra_s;                    ///< per task: duration here - base_duration_s()
    mutable std::vector<std::vector<double>> rows;  ///< metres exit(from) -> entry(to), lazy
  };
  void check(std::size_t robot, std::size_t task) const;
  [[nodiscard]] const PerPlatform& of(std::size_t robot) const;

  std::vector<PlanningRobot> robots_;
  std::vector<PlanningTask> tasks_;
  std::array<PerPlatform, 2> platforms_;
  std::vector<std::vector<double>> to_task_m_;  ///< robots x tasks; +inf: cannot
  std::vector<std::vector<double>> home_m_;     ///< robots x tasks; +inf: cannot
  mutable std::size_t searches_{0};
};

}  // namespace adit::server
