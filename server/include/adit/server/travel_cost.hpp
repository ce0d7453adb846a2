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
#include <memory>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <tuple>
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
  /// Robots that may not be given it (they failed it on this map version).
  std::vector<std::string> excluded_robots;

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

/// The tasks' view-plan entries and exits anchored on each platform's pathway graph, and the
/// task-to-task distances computed so far: the part of the travel costs that depends only on the
/// tasks and the map version, so a caller may keep it across missions on one version (anchoring
/// 2,000 tasks, and the one graph search per task row, cost far more than the robots'
/// searches). Thread-safe (the rows are computed under a mutex, once each). The graphs must
/// outlive it.
/// How far a position may be moved to join a graph, m: a server graph is over a map coarsened
/// to up to 0.5 m (Site), whose voxels next to floors and walls may not be valid.
inline constexpr double kAnchorReach = 0.75;
/// Spacing of the positions tried within kAnchorReach, m.
inline constexpr double kAnchorStep = 0.25;

/// `graph.anchor(p)`, or when `p` does not join the graph, the anchor of the nearest point
/// within kAnchorReach (on a lattice of kAnchorStep) that does; nullopt when none does.
[[nodiscard]] std::optional<mapping::Anchor> anchor_near(const mapping::PathwayGraph& graph,
                                                         const core::Vec3& p);

/// Anchors of positions on pathway graphs, each computed once: a mission keeps one for its
/// map version, so that planning again after a robot joins or a task fails does not anchor its
/// tasks again. Thread-safe. The graphs must outlive it.
class AnchorCache {
 public:
  /// `graph.anchor(p)`, computed on the first call for (graph, p).
  [[nodiscard]] std::optional<mapping::Anchor> anchor(const mapping::PathwayGraph& graph,
                                                      const core::Vec3& p) const;
  /// Positions anchored so far (joined or not).
  [[nodiscard]] std::size_t size() const;

 private:
  using Key = std::tuple<const mapping::PathwayGraph*, double, double, double>;
  mutable std::mutex mutex_;
  mutable std::map<Key, std::optional<mapping::Anchor>> anchors_;
};

class TaskAnchors {
 public:
  /// Validates every task (throws std::invalid_argument as PlanningTask::validate), then anchors
  /// each on the graph of every platform that may do it and that `graph_for` gives.
  /// With `cache`, anchors come from it (and are added to it).
  TaskAnchors(std::vector<PlanningTask> tasks, const GraphFor& graph_for,
              const AnchorCache* cache = nullptr);

  [[nodiscard]] const std::vector<PlanningTask>& tasks() const { return tasks_; }
  /// The graph of `kind` (nullptr: none).
  [[nodiscard]] const mapping::PathwayGraph* graph(core::PlatformKind kind) const;
  /// Per task, its entry / exit on `kind`'s graph; nullopt where that platform cannot do it.
  [[nodiscard]] const std::vector<std::optional<mapping::Anchor>>& entry(
      core::PlatformKind kind) const;
  [[nodiscard]] const std::vector<std::optional<mapping::Anchor>>& exit(
      core::PlatformKind kind) const;
  /// Per task, how much longer `kind` takes to inspect it than `base_duration_s()`, seconds.
  [[nodiscard]] const std::vector<double>& extra_s(core::PlatformKind kind) const;
  /// Metres on `kind`'s graph from the exit of task `from` to every task's entry (+inf:
  /// unreachable); one graph search the first time, then kept. `from` must have an exit anchor
  /// on `kind`. The reference stays valid for the anchors' lifetime.
  [[nodiscard]] const std::vector<double>& row(core::PlatformKind kind, std::size_t from) const;
  /// Task rows computed so far (graph searches run by row()).
  [[nodiscard]] std::size_t rows_computed() const;

 private:
  struct PerPlatform {
    const mapping::PathwayGraph* graph{nullptr};
    std::vector<std::optional<mapping::Anchor>> entry;
    std::vector<std::optional<mapping::Anchor>> exit;
    std::vector<double> extra_s;
    std::vector<std::unique_ptr<const std::vector<double>>> rows;  ///< per from task, lazy
  };
  std::vector<PlanningTask> tasks_;
  mutable std::array<PerPlatform, 2> platforms_;
  mutable std::mutex mutex_;  ///< guards the rows
  mutable std::size_t rows_computed_{0};
};

/// `core::TravelCost` in seconds over per-platform pathway graphs: traversable metres / the
/// robot's speed (plus, into a task, how much longer the robot's platform takes to inspect it
/// than `PlanningTask::base_duration_s`). A robot cannot do a task its platform may not, or
/// that has no plan for its platform, or that its graph does not connect: nullopt.
///
/// Graph searches: over the tasks' anchors (`TaskAnchors`), one search per robot from its
/// position to every task entry and one from its home to every task exit (the graph is
/// undirected); the task-to-task rows come from `TaskAnchors::row` (one search per (platform,
/// from task), kept there across missions). Not thread-safe (a local cache of the rows): call
/// from one thread at a time, as `core::allocate` does. The graphs must outlive it.
class GraphTravelCost final : public core::TravelCost {
 public:
  /// Validates every robot (throws std::invalid_argument as PlanningRobot::validate), then runs
  /// the robot searches; `anchors` must not be null.
  GraphTravelCost(std::vector<PlanningRobot> robots, std::shared_ptr<const TaskAnchors> anchors);
  /// Anchors the tasks first, on the platforms the robots have only.
  GraphTravelCost(std::vector<PlanningRobot> robots, std::vector<PlanningTask> tasks,
                  const GraphFor& graph_for, const AnchorCache* cache = nullptr);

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
  [[nodiscard]] const std::vector<PlanningTask>& tasks() const { return anchors_->tasks(); }
  /// The robot and home searches run at construction.
  [[nodiscard]] std::size_t searches() const { return searches_; }
  /// The tasks' anchors and rows (shared; e.g. kept for the next mission on this map version).
  [[nodiscard]] const std::shared_ptr<const TaskAnchors>& anchors() const { return anchors_; }

 private:
  void check(std::size_t robot, std::size_t task) const;
  [[nodiscard]] core::PlatformKind kind(std::size_t robot) const { return robots_[robot].platform; }

  std::vector<PlanningRobot> robots_;
  std::shared_ptr<const TaskAnchors> anchors_;
  /// Per platform, per from task: the anchors' row once fetched (null: not yet).
  mutable std::array<std::vector<const std::vector<double>*>, 2> rows_;
  std::vector<std::vector<double>> to_task_m_;  ///< robots x tasks; +inf: cannot
  std::vector<std::vector<double>> home_m_;     ///< robots x tasks; +inf: cannot
  std::vector<std::vector<bool>> excluded_;     ///< robots x tasks: PlanningTask::excluded_robots
  std::size_t searches_{0};
};

}  // namespace adit::server
