#pragma once

#include "adit/core/allocation.hpp"
#include "adit/core/mission.hpp"
#include "adit/server/fleet.hpp"
#include "adit/server/mission_planner.hpp"
#include "adit/storage/records.hpp"
#include "adit/wire/bus.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace adit::storage {
class SqliteStore;
}

namespace adit::server {

class EventHub;
class EventLog;
class LoadedMap;
class Site;

/// Settings of the Coordinator (the `[fleet]` and `[allocation]` sections of site.toml).
struct CoordinatorOptions {
  double lease_s{3.0};    ///< a robot silent this long loses its task (> 0), s
  double refresh_s{1.0};  ///< open assignments are re-published this often (> 0), s
  /// After a restart with open assignments, the coordinator publishes nothing to the agents
  /// for this long (s, >= 0; must exceed the agents' link timeout, 3 s by default): every agent
  /// then sees its link lost and, at the first refresh, sends again all it sent of its current
  /// assignment - the samples it sent while no server was up are lost on the wire otherwise.
  double restart_silence_s{4.0};
  core::AllocationOptions allocation;  ///< objective, route ends, priority weight, budgets, seed
  /// A mission with more (idle robot, pending task) pairs than this dispatches each idle
  /// robot's nearest affordable task first (first_picks: one graph search per robot), then
  /// computes its whole plan for the rest: 50 robots x 2,000 tasks plan in seconds, the first
  /// picks in a fraction of one.
  std::size_t quick_start_pairs{5'000};

  /// Throws std::invalid_argument naming the field and what is accepted.
  void validate() const;
};

/// What an operator (or a schedule) asks for.
struct MissionRequest {
  std::string name;                    ///< label; empty: "mission on <map>"
  std::string map_id;                  ///< the map its tasks are on
  std::vector<std::int64_t> task_ids;  ///< empty: every active task of the map
  std::string requested_by;            ///< operator name or "schedule:<id>"
};

/// One task of a running mission, as the coordinator sees it now.
struct MissionTaskState {
  std::int64_t task_id{0};
  enum class Phase { kPending, kQueued, kAssigned, kDone, kGivenUp } phase{Phase::kPending};
  std::string robot_id;            ///< queued for / assigned to; empty when pending
  std::string assignment_id;       ///< the open or last assignment; empty before the first
  std::string reason;              ///< why it is pending again or was given up
  std::uint32_t views_visited{0};  ///< of the open or last assignment, as last reported
  std::uint32_t views_planned{0};  ///< of the open or last assignment, as last reported
};

/// Stable lower-case name ("pending", "queued", "assigned", "done", "given_up").
[[nodiscard]] std::string_view to_string(MissionTaskState::Phase phase);

/// A running mission's state (Coordinator::missions).
struct MissionState {
  std::int64_t mission_id{0};
  std::string map_id;
  std::uint64_t map_version{0};
  std::vector<MissionTaskState> tasks;  ///< in the mission's task order
};

/// The site's state machine over the Bus and the database (issue 12): robots, missions,
/// ranking and allocation by traversable distance, dispatch, next-task hand-out,
/// re-allocation on failure, leases and fencing epochs, low-battery return home, restart.
///
/// Threading: Bus handlers only queue what arrives. One thread calls `step` (and through it
/// everything that decides); `start_mission`, `missions` and `fleet_snapshot` may be called
/// from any thread (they take the state mutex). Lifetime: store, bus, site and log outlive it.
///
/// Stateless beyond the database: the constructor rebuilds running missions from it (their
/// open assignments are re-published with their epochs on the first `step`).
class Coordinator {
 public:
  /// Subscribes on `bus` and restores running missions from `store`. Throws
  /// std::invalid_argument on bad options.
  /// With a `hub` (it outlives the coordinator), live events are published to it:
  /// robot.state (on a change of availability, phase or assignment, else at most 1 Hz per
  /// robot), progress, task.finished, robot.lost and mission.ended (server/openapi.yaml).
  Coordinator(storage::SqliteStore& store, wire::Bus& bus, Site& site, EventLog& log,
              CoordinatorOptions options, EventHub* hub = nullptr);
  ~Coordinator();
  Coordinator(const Coordinator&) = delete;
  Coordinator& operator=(const Coordinator&) = delete;

  /// Starts a mission over the request's tasks with the robots online (allocated at the next
  /// `step`). kNotFound for an unknown map or task (named), kConflict for a deleted task, a
  /// task of another map, or no task at all; nothing is stored then.
  storage::Result<std::int64_t> start_mission(const MissionRequest& request);

  /// Cancels a running mission: its open assignments are revoked (their robots stop), its
  /// queued tasks dropped, and it is stored kAborted. kNotFound when it is not running.
  storage::Result<> cancel_mission(std::int64_t mission_id, std::string_view actor);
  /// Sends a command to a robot and returns its id: pause / resume as they are; abort takes
  /// its task back and offers it to the others; return-home takes its tasks back and holds it
  /// (offered no task) until a resume. kNotFound for a robot never heard of, kConflict when
  /// it is not present.
  storage::Result<std::uint64_t> command_robot(const std::string& robot_id, core::CommandKind kind,
                                               std::string_view actor);

  /// Handles everything that arrived, then the periodic work at server time `now_s` (Unix
  /// seconds; a smaller value than before counts as the one before): leases, battery, due
  /// schedules (each starts a mission, requested by "schedule:<id>"), allocation of pending
  /// tasks, re-publication of open assignments every `refresh_s`.
  void step(double now_s);

  /// Running missions (ended ones are in the database).
  [[nodiscard]] std::vector<MissionState> missions() const;
  /// The fleet as known now.
  [[nodiscard]] std::vector<FleetRobot> fleet_snapshot() const;

 private:
  struct OpenAssignment;
  struct Mission;
  using Inbound =
      std::variant<core::RobotInfo, core::RobotState, core::ProgressSample, core::TaskResult,
                   core::CommandAck, core::MapBlob, wire::LivelinessEvent>;

  void restore();
  storage::Result<std::int64_t> start_locked(const MissionRequest& request);
  void drain(double now_s);
  void on_info(const core::RobotInfo& info);
  void on_state(const core::RobotState& state, double now_s);
  void on_progress(std::vector<core::ProgressSample> batch);
  void flush_progress();
  void on_result(const core::TaskResult& result);
  void on_observed_map(const core::MapBlob& blob);
  void on_liveliness(const wire::LivelinessEvent& event);
  void on_fleet_change(const FleetChange& change);
  void persist_robots(double now_s);
  void publish(std::string type, nlohmann::json data);
  void publish_robot_state(const FleetRobot& r);
  void publish_mission_ended(std::int64_t mission_id, storage::MissionStatus status,
                             std::size_t completed, std::size_t not_done, std::string_view why);

  [[nodiscard]] PlanningRobot planning_robot(const FleetRobot& r) const;
  [[nodiscard]] std::optional<PlanningTask> planning_task(const Mission& m,
                                                          std::int64_t task_id) const;
  [[nodiscard]] MissionPlan plan(const Mission& m, const std::vector<PlanningRobot>& robots,
                                 const std::vector<PlanningTask>& tasks) const;
  void replan_all();
  void quick_start(Mission& m);
  void allocate(Mission& m);
  bool dispatch(Mission& m, std::int64_t task_id, const std::string& robot_id, double distance_m,
                int rank);
  void hand_out_next(const std::string& robot_id);
  struct Revoked {
    std::string robot_id;
    std::int64_t task_id{0};
    std::int64_t mission_id{0};
  };
  // Revokes an open assignment (stored, published with a raised epoch, forgotten, logged with
  // `then` saying what follows); nullopt when it is not open.
  std::optional<Revoked> revoke(const std::string& assignment_id, const std::string& reason,
                                std::string_view then);
  void take_back(const std::string& assignment_id, const std::string& reason, bool exclude_robot);
  void send_home(const std::string& robot_id);
  void finish_if_done(Mission& m);
  void refresh(double now_s);
  // The highest epoch ever sent to a robot / the next one. The agent fences by robot, not by
  // assignment: anything below the highest epoch it accepted is ignored, so every new
  // assignment and every revoke for a robot carries an epoch above all before it.
  std::uint64_t robot_epoch(const std::string& robot_id);
  std::uint64_t raise_epoch(const std::string& robot_id);
  void run_schedules(double now_s);
  void refuse_report(const std::string& assignment_id, std::uint64_t epoch,
                     const std::string& what);
  [[nodiscard]] std::optional<core::Assignment> make_assignment(const Mission& m,
                                                                std::int64_t task_id,
                                                                const std::string& robot_id) const;
  Mission* mission_of(const std::string& assignment_id);

  storage::SqliteStore& store_;
  wire::Bus& bus_;
  Site& site_;
  EventLog& log_;
  CoordinatorOptions options_;
  EventHub* hub_;

  std::mutex inbox_mutex_;
  std::deque<Inbound> inbox_;

  mutable std::mutex mutex_;  // everything below
  Fleet fleet_;
  std::map<std::int64_t, std::unique_ptr<Mission>> missions_;    // running, by id
  std::map<std::string, std::unique_ptr<OpenAssignment>> open_;  // by assignment id
  std::set<std::pair<std::string, std::uint64_t>> refused_;      // (assignment, epoch) logged
  std::set<std::pair<std::string, std::uint64_t>> reconciled_;   // revokes sent again
  std::set<std::string> unknown_reported_;                       // assignment ids logged
  std::vector<core::ProgressSample> pending_progress_;           // drained, not stored yet
  std::set<std::int64_t> replan_;                                // missions to allocate
  std::map<std::string, double> persisted_s_;         // robot -> when its state was last stored
  std::map<std::string, std::uint64_t> robot_epoch_;  // see robot_epoch()
  struct Published {  // what robot.state last said of a robot, and when
    std::string availability, phase, assignment_id;
    double at_s{-1e300};
  };
  std::map<std::string, Published> published_state_;
  std::uint64_t next_command_id_{1};
  double last_refresh_s_{-1e300};
  double now_s_{0.0};
  double last_schedules_s_{-1e300};
  std::map<std::int64_t, double> schedule_failed_due_;  // schedule -> due time that failed
  bool restored_open_{false};  // the database held open assignments at construction
  bool started_{false};
  double start_s_{0.0};

  std::vector<wire::Subscription> subscriptions_;  // last: reset first on destruction
};

}  // namespace adit::server
