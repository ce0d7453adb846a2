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
#include <shared_mutex>
#include <optional>
#include <span>
#include <string>
#include <tuple>
#include <unordered_map>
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

/// How far a position may be moved to join a graph, m: a server graph is over a map coarsened
/// to up to 0.5 m (Site), whose voxels next to floors and walls may not be valid.
inline constexpr double kAnchorReach = 0.75;
/// Spacing of the positions tried within kAnchorReach, m.
inline constexpr double kAnchorStep = 0.25;

/// `graph.anchor(p)`, or when `p` does not join the graph, the anchor of the nearest point
/// within kAnchorReach (on a lattice of kAnchorStep) that does; nullopt when none does.
[[nodiscard]] std::optional<mapping::Anchor> anchor_near(const mapping::PathwayGraph& graph,
                                                         const core::Vec3& p);

/// The part of the travel costs that depends only on the tasks and one map version, kept by
/// task id across rankings (issue 15 item 3): per platform, each task's view-plan entry and exit
/// anchored on that platform's graph (anchor_near), and the task-to-task rows (metres from a
/// task's exit to every kept task's entry, one graph search each) and the rows from robots'
/// homes (which do not move) to every exit, computed so far. A LoadedMap
/// keeps one for its version; a new version has a new one. A task is kept with the positions
/// it was anchored at: a ranking that gives other positions for it (its plan was edited)
/// anchors it again, so what is kept never disagrees with the plan ranked; forget() drops a
/// task that was edited or deleted.
///
/// Thread-safe: a std::shared_mutex; lookups, and the row searches themselves, run under the
/// shared lock (many readers at once: the coordinator's thread and the REST API's); anchoring
/// runs with no lock held; only adding a task's anchors, storing a row and forget() take the
/// exclusive lock, briefly. The graphs must outlive it.
class TaskAnchorCache {
 public:
  /// Over the graphs `graph_for` gives (nullptr: that platform has none).
  explicit TaskAnchorCache(const GraphFor& graph_for);
  TaskAnchorCache(const TaskAnchorCache&) = delete;
  TaskAnchorCache& operator=(const TaskAnchorCache&) = delete;

  /// The graph of `kind` (nullptr: none).
  [[nodiscard]] const mapping::PathwayGraph* graph(core::PlatformKind kind) const;
  /// Anchors a task's plan on `kind`'s graph (entry and exit, metres) unless it is kept with
  /// those positions already (the Site, when it stores a plan). No-op without a graph.
  void warm(std::int64_t task_id, core::PlatformKind kind, const core::Vec3& entry,
            const core::Vec3& exit) const;
  /// Drops what is kept for the task on every platform (edited, deleted); no-op if none.
  void forget(std::int64_t task_id) const;
  /// Metres on `kind`'s graph from `home` (a robot's home, which does not move) to the exit of
  /// each slot below `cover` (+inf: unreachable), one graph search the first time per home;
  /// nullptr when `home` does not join the graph. At most kMaxHomes homes are kept (all are
  /// dropped when more come).
  [[nodiscard]] std::shared_ptr<const std::vector<double>> home_row(core::PlatformKind kind,
                                                                    const core::Vec3& home,
                                                                    std::size_t cover) const;
  static constexpr std::size_t kMaxHomes = 256;
  /// (task, platform) pairs kept.
  [[nodiscard]] std::size_t size() const;
  /// Plans anchored (a task on a platform, each edit again), over the cache's life.
  [[nodiscard]] std::size_t anchored() const;
  /// Task rows computed (graph searches), over the cache's life.
  [[nodiscard]] std::size_t rows_computed() const;

 private:
  friend class TaskAnchors;
  struct Slot {
    std::int64_t task_id{0};
    core::Vec3 entry_at{core::Vec3::Zero()};  ///< the positions anchored
    core::Vec3 exit_at{core::Vec3::Zero()};
  };
  struct Home {
    std::optional<mapping::Anchor> anchor;
    std::shared_ptr<const std::vector<double>> row;  ///< to each slot's exit; null: none yet
  };
  using HomeKey = std::tuple<double, double, double>;
  /// Per platform. Slots only grow: an edited or forgotten task leaves its slot (its anchors,
  /// for rankings that hold it; its row is dropped) and an edited one gets a new one, so a slot
  /// index stays valid for the cache's life. Memory: two anchors per slot and, per row kept,
  /// 8 bytes per slot.
  struct Platform {
    const mapping::PathwayGraph* graph{nullptr};
    std::vector<Slot> slots;
    std::vector<std::optional<mapping::Anchor>> entries;  ///< per slot (targets of the rows)
    std::vector<std::optional<mapping::Anchor>> exits;    ///< per slot (targets of home rows)
    std::map<HomeKey, Home> homes;
    std::unordered_map<std::int64_t, std::size_t> live;  ///< task id -> its slot
    /// Per slot: metres from its exit to each slot's entry, over the slots there were then.
    std::vector<std::shared_ptr<const std::vector<double>>> rows;
  };
  struct Wanted {
    std::int64_t task_id;
    core::Vec3 entry;
    core::Vec3 exit;
  };
  /// The slots of `wanted` on `kind` (anchoring those not kept, with no lock held).
  [[nodiscard]] std::vector<std::size_t> slots(core::PlatformKind kind,
                                               const std::vector<Wanted>& wanted) const;
  /// Copies of the slots' entry anchors (into ends[0, n)) and exit anchors (ends[n, 2n)) at
  /// `at[k]` for slot k (n = ends.size() / 2).
  void anchors_of(core::PlatformKind kind, const std::vector<std::size_t>& slots,
                  const std::vector<std::size_t>& at,
                  std::vector<std::optional<mapping::Anchor>>& ends) const;
  /// The row of `slot`, covering at least the slots below `cover` (one search if not kept).
  [[nodiscard]] std::shared_ptr<const std::vector<double>> row(core::PlatformKind kind,
                                                               std::size_t slot,
                                                               std::size_t cover) const;

  mutable std::shared_mutex mutex_;
  mutable std::array<Platform, 2> platforms_;
  mutable std::size_t rows_computed_{0};
};

/// The tasks of one ranking anchored on each platform's pathway graph, and the task-to-task
/// distances computed so far (anchoring 2,000 tasks, and the one graph search per task row,
/// cost far more than the robots' searches): built anew, or over a TaskAnchorCache that keeps
/// both across rankings on one map version. Thread-safe (the rows are fetched under a mutex,
/// once each). The graphs (and the cache) must outlive it.
class TaskAnchors {
 public:
  /// Validates every task (throws std::invalid_argument as PlanningTask::validate), then anchors
  /// each on the graph of every platform that may do it and that `graph_for` gives.
  TaskAnchors(std::vector<PlanningTask> tasks, const GraphFor& graph_for);
  /// As above on the cache's graphs of the platforms in `platforms` (index: PlatformKind),
  /// anchors and rows coming from the cache (and added to it): exactly the values anchoring
  /// anew gives.
  TaskAnchors(std::vector<PlanningTask> tasks, const TaskAnchorCache& cache,
              std::array<bool, 2> platforms = {true, true});
  [[nodiscard]] const std::vector<PlanningTask>& tasks() const { return tasks_; }
  /// The graph of `kind` (nullptr: none).
  [[nodiscard]] const mapping::PathwayGraph* graph(core::PlatformKind kind) const;
  /// Per task, its entry / exit on `kind`'s graph; nullopt where that platform cannot do it.
  [[nodiscard]] std::span<const std::optional<mapping::Anchor>> entry(
      core::PlatformKind kind) const;
  [[nodiscard]] std::span<const std::optional<mapping::Anchor>> exit(core::PlatformKind kind) const;
  /// entry(kind) followed by exit(kind) (the targets of one search to both).
  [[nodiscard]] std::span<const std::optional<mapping::Anchor>> ends(core::PlatformKind kind) const;
  /// With a cache: metres from `home` to every task's exit on `kind`'s graph from the cache's
  /// home rows (TaskAnchorCache::home_row); nullopt without a cache or when `home` does not
  /// join the graph.
  [[nodiscard]] std::optional<std::vector<double>> home_row(core::PlatformKind kind,
                                                            const core::Vec3& home) const;
  /// Per task, how much longer `kind` takes to inspect it than `base_duration_s()`, seconds.
  [[nodiscard]] const std::vector<double>& extra_s(core::PlatformKind kind) const;
  /// Metres on `kind`'s graph from the exit of task `from` to every task's entry (+inf:
  /// unreachable); one graph search the first time (none when the cache has it), then kept.
  /// `from` must have an exit anchor on `kind`. The reference stays valid for the anchors'
  /// lifetime.
  [[nodiscard]] const std::vector<double>& row(core::PlatformKind kind, std::size_t from) const;
  /// Task rows fetched so far (each one graph search, unless the cache had it).
  [[nodiscard]] std::size_t rows_computed() const;

 private:
  struct PerPlatform {
    const mapping::PathwayGraph* graph{nullptr};
    std::vector<std::optional<mapping::Anchor>> ends;  ///< entries, then exits, per task
    std::vector<double> extra_s;
    std::vector<std::size_t> slot;  ///< with a cache: per task, its slot there (kNoSlot: none)
    std::size_t cover{0};           ///< with a cache: 1 + the largest slot
    std::vector<std::unique_ptr<const std::vector<double>>> rows;  ///< per from task, lazy
  };
  static constexpr std::size_t kNoSlot = static_cast<std::size_t>(-1);
  void prepare(const GraphFor& graph_for);

  std::vector<PlanningTask> tasks_;
  const TaskAnchorCache* cache_{nullptr};
  mutable std::array<PerPlatform, 2> platforms_;
  mutable std::mutex mutex_;  ///< guards the rows
  mutable std::size_t rows_computed_{0};
};

/// `core::TravelCost` in seconds over per-platform pathway graphs: traversable metres / the
/// robot's speed (plus, into a task, how much longer the robot's platform takes to inspect it
/// than `PlanningTask::base_duration_s`). A robot cannot do a task its platform may not, or
/// that has no plan for its platform, or that its graph does not connect: nullopt.
///
/// Graph searches: over the tasks' anchors (`TaskAnchors`), per robot one search from its
/// position to every task entry and, when its home is elsewhere, one from its home to every task
/// exit (the graph is undirected; with a TaskAnchorCache the home's row is kept there, so only
/// the robots' positions are searched from per ranking); the task-to-task rows come from
/// `TaskAnchors::row` (one search per (platform, from task), kept there, or in the cache,
/// across missions). Not thread-safe (a local cache of the rows): call from one thread at a
/// time, as `core::allocate` does; many may share one TaskAnchors or cache. The graphs must
/// outlive it.
class GraphTravelCost final : public core::TravelCost {
 public:
  /// Validates every robot (throws std::invalid_argument as PlanningRobot::validate), then runs
  /// the robot searches; `anchors` must not be null.
  GraphTravelCost(std::vector<PlanningRobot> robots, std::shared_ptr<const TaskAnchors> anchors);
  /// Anchors the tasks first, on the platforms the robots have only.
  GraphTravelCost(std::vector<PlanningRobot> robots, std::vector<PlanningTask> tasks,
                  const GraphFor& graph_for);
  /// As above over the anchors and rows `cache` keeps (on its graphs): only the robots are
  /// anchored and searched from; the same costs as anchoring anew.
  GraphTravelCost(std::vector<PlanningRobot> robots, std::vector<PlanningTask> tasks,
                  const TaskAnchorCache& cache);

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
  /// The robot and home searches run at construction (home rows a cache had not counted).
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
