#include "adit/server/coordinator.hpp"

#include "adit/server/api_json.hpp"
#include "adit/server/event_hub.hpp"

#include "adit/server/energy.hpp"
#include "adit/server/event_log.hpp"
#include "adit/server/mission_planner.hpp"
#include "adit/server/schedule.hpp"
#include "adit/server/site.hpp"
#include "adit/storage/sqlite_store.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace adit::server {

std::string_view to_string(MissionTaskState::Phase phase) {
  switch (phase) {
    case MissionTaskState::Phase::kPending: return "pending";
    case MissionTaskState::Phase::kQueued: return "queued";
    case MissionTaskState::Phase::kAssigned: return "assigned";
    case MissionTaskState::Phase::kDone: return "done";
    case MissionTaskState::Phase::kGivenUp: return "given_up";
  }
  return "unknown";
}
namespace {

using Phase = MissionTaskState::Phase;
using spdlog::level::debug;
using spdlog::level::info;
using spdlog::level::warn;

// A robot's state is stored at most this often (50 robots at 10 Hz would otherwise be 500
// durable transactions a second for a "last seen" column).
constexpr double kRobotPersistPeriodS = 5.0;
constexpr std::size_t kRobotWritesPerStep = 2;
// A robot sent home is offered tasks again once its battery is this far above the reserve.
constexpr double kRechargeMargin = 0.2;
// robot.state is published on a change, else at most this often per robot, s.
constexpr double kRobotStatePeriod_s = 1.0;
// Due schedules are looked for this often, s.
constexpr double kSchedulePeriodS = 1.0;
// Time spent at each view pose of a plan, s (camera settling and capture), in the travel
// costs of the allocation.
constexpr double kViewDwellS = 1.0;

std::string fmt_m(double v) {
  std::ostringstream s;
  s.precision(1);
  s << std::fixed << v << " m";
  return s.str();
}

// Every task a plan left out, with why, in words.
std::vector<std::pair<std::int64_t, std::string>> left_out(const MissionPlan& plan) {
  std::vector<std::pair<std::int64_t, std::string>> out;
  for (const core::UnassignedTask& u : plan.unassigned) {
    out.emplace_back(u.task_id, std::string(core::to_string(u.reason)));
  }
  for (const BatteryLimitedTask& b : plan.battery_limited) {
    std::ostringstream why;
    why.precision(3);
    why << to_string(b.reason) << ": needs " << b.energy_needed << " of the battery"
        << (b.robot_id.empty() ? std::string(" (any capable robot)") : " (" + b.robot_id + ")");
    out.emplace_back(b.task_id, why.str());
  }
  return out;
}

std::string task_subject(std::int64_t id) { return "task:" + std::to_string(id); }
std::string mission_subject(std::int64_t id) { return "mission:" + std::to_string(id); }

double path_length(const core::PoseSequence& poses) {
  double length = 0.0;
  for (std::size_t i = 1; i < poses.size(); ++i) {
    length += (poses[i].position - poses[i - 1].position).norm();
  }
  return length;
}

template <class T, class Fn>
void each_page(Fn&& fetch, const std::function<void(const T&)>& use) {
  storage::Page page{0, storage::Page::kMaxLimit};
  for (;;) {
    const storage::PageOf<T> p = fetch(page);
    for (const T& item : p.items) use(item);
    if (!p.more) break;
    page.offset += p.items.size();
  }
}

}  // namespace

void CoordinatorOptions::validate() const {
  if (!std::isfinite(lease_s) || lease_s <= 0.0) {
    throw std::invalid_argument("fleet lease_s: " + std::to_string(lease_s) +
                                " is not a positive number of seconds");
  }
  if (!std::isfinite(refresh_s) || refresh_s <= 0.0) {
    throw std::invalid_argument("fleet refresh_s: " + std::to_string(refresh_s) +
                                " is not a positive number of seconds");
  }
  if (!std::isfinite(restart_silence_s) || restart_silence_s < 0.0) {
    throw std::invalid_argument("fleet restart_silence_s: " + std::to_string(restart_silence_s) +
                                " is not a number of seconds >= 0");
  }
  if (!std::isfinite(allocation.priority_weight) || allocation.priority_weight < 0.0) {
    throw std::invalid_argument("allocation priority_weight: must be finite and >= 0");
  }
}

struct Coordinator::OpenAssignment {
  std::int64_t mission_id{0};
  core::Assignment published;  // as last published: its epoch is the current one
  bool active{false};          // progress arrived
};

struct Coordinator::Mission {
  std::int64_t id{0};
  std::shared_ptr<const LoadedMap> map;
  std::uint64_t map_version{0};
  std::vector<MissionTaskState> tasks;
  std::map<std::int64_t, std::size_t> index;                // task id -> position in tasks
  std::map<std::string, std::deque<std::int64_t>> queues;   // robot -> its next tasks
  std::set<std::pair<std::int64_t, std::string>> excluded;  // (task, robot) failed here
  std::size_t attempts{0};                                  // assignments made: numbers the next id

  MissionTaskState& task(std::int64_t id) { return tasks.at(index.at(id)); }
  [[nodiscard]] bool queued_or_open() const {
    return std::any_of(tasks.begin(), tasks.end(), [](const MissionTaskState& t) {
      return t.phase == Phase::kQueued || t.phase == Phase::kAssigned;
    });
  }
  void unqueue(const std::string& robot_id) {
    const auto it = queues.find(robot_id);
    if (it == queues.end()) return;
    for (const std::int64_t id : it->second) {
      MissionTaskState& t = task(id);
      if (t.phase == Phase::kQueued) {
        t.phase = Phase::kPending;
        t.robot_id.clear();
      }
    }
    queues.erase(it);
  }
};

Coordinator::Coordinator(storage::SqliteStore& store, wire::Bus& bus, Site& site, EventLog& log,
                         CoordinatorOptions options, EventHub* hub)
    : store_(store),
      bus_(bus),
      site_(site),
      log_(log),
      options_((options.validate(), std::move(options))),
      hub_(hub),
      fleet_(options_.lease_s) {
  restore();
  restored_open_ = !open_.empty();
  const auto queue = [this](auto record) {
    const std::lock_guard lock(inbox_mutex_);
    inbox_.emplace_back(std::move(record));
  };
  subscriptions_.push_back(bus_.subscribe_robot_info(queue));
  subscriptions_.push_back(bus_.subscribe_robot_state(queue));
  subscriptions_.push_back(bus_.subscribe_progress(queue));
  subscriptions_.push_back(bus_.subscribe_task_result(queue));
  subscriptions_.push_back(bus_.subscribe_command_ack(queue));
  subscriptions_.push_back(bus_.subscribe_observed_map(queue));
  subscriptions_.push_back(bus_.subscribe_liveliness(queue));
}

Coordinator::~Coordinator() { subscriptions_.clear(); }

// ---- restart --------------------------------------------------------------------------

void Coordinator::restore() {
  // The current version of every map, latched for the agents.
  each_page<std::string>([&](storage::Page p) { return store_.maps(p); },
                         [&](const std::string& id) {
                           if (core::parse_observed_map_id(id)) return;
                           if (const auto map = site_.current_map(id)) bus_.publish(map->blob());
                         });
  each_page<storage::RobotRecord>([&](storage::Page p) { return store_.robots(p); },
                                  [&](const storage::RobotRecord& r) {
                                    fleet_.announce(r.info);
                                    if (r.home) fleet_.restore_home(r.info.robot_id, *r.home);
                                  });
  storage::MissionQuery running{-std::numeric_limits<double>::max(),
                                std::numeric_limits<double>::max(),
                                storage::MissionStatus::kRunning};
  std::vector<storage::MissionRecord> records;
  each_page<storage::MissionRecord>([&](storage::Page p) { return store_.missions(running, p); },
                                    [&](const storage::MissionRecord& r) { records.push_back(r); });
  for (const storage::MissionRecord& r : records) {
    auto m = std::make_unique<Mission>();
    m->id = r.id;
    m->map = site_.map_version(r.mission.map_id, r.mission.map_version);
    m->map_version = r.mission.map_version;
    for (const std::int64_t id : r.mission.task_ids) {
      m->index[id] = m->tasks.size();
      m->tasks.push_back({id, Phase::kPending, "", "", ""});
    }
    each_page<storage::AssignmentRecord>(
        [&](storage::Page p) { return store_.mission_assignments(r.id, p); },
        [&](const storage::AssignmentRecord& a) {
          ++m->attempts;
          const auto& na = a.assignment;
          if (!m->index.count(na.task_id)) return;
          MissionTaskState& t = m->task(na.task_id);
          t.assignment_id = na.assignment_id;
          switch (a.status) {
            case storage::AssignmentStatus::kCompleted:
              t.phase = Phase::kDone;
              t.robot_id = na.robot_id;
              break;
            case storage::AssignmentStatus::kPending:
            case storage::AssignmentStatus::kActive: {
              const auto assignment = make_assignment(*m, na.task_id, na.robot_id);
              if (!assignment) break;
              auto open = std::make_unique<OpenAssignment>();
              open->mission_id = r.id;
              open->published = *assignment;
              open->published.assignment_id = na.assignment_id;
              open->published.epoch = na.epoch;
              open->active = a.status == storage::AssignmentStatus::kActive;
              open_[na.assignment_id] = std::move(open);
              t.phase = Phase::kAssigned;
              t.robot_id = na.robot_id;
              break;
            }
            case storage::AssignmentStatus::kUnreachable:
            case storage::AssignmentStatus::kFailed:
            case storage::AssignmentStatus::kRefused:
              m->excluded.insert({na.task_id, na.robot_id});
              t.reason = a.reason;
              break;
            default: t.reason = a.reason; break;
          }
        });
    log_.record(
        info, "server", "mission.restore", mission_subject(r.id),
        std::to_string(open_.size()) + " open assignment(s) re-published with their epochs");
    if (m->map) bus_.publish(m->map->blob());
    replan_.insert(r.id);
    missions_[r.id] = std::move(m);
  }
}

// ---- operator requests ----------------------------------------------------------------

storage::Result<std::int64_t> Coordinator::start_mission(const MissionRequest& request) {
  const std::lock_guard lock(mutex_);
  return start_locked(request);
}

storage::Result<> Coordinator::cancel_mission(std::int64_t mission_id, std::string_view actor) {
  const std::lock_guard lock(mutex_);
  const auto mit = missions_.find(mission_id);
  if (mit == missions_.end()) {
    storage::Result<> r;
    r.outcome = storage::Outcome::kNotFound;
    r.reason =
        "mission " + std::to_string(mission_id) + " is not running (ended, or never started)";
    return r;
  }
  const std::string why =
      "mission " + std::to_string(mission_id) + " cancelled by " + std::string(actor);
  std::vector<std::string> held;
  for (const auto& [aid, open] : open_) {
    if (open->mission_id == mission_id) held.push_back(aid);
  }
  for (const std::string& aid : held) static_cast<void>(revoke(aid, why, "the mission ends"));
  std::size_t done = 0;
  for (const MissionTaskState& t : mit->second->tasks) done += t.phase == Phase::kDone ? 1 : 0;
  const auto set =
      store_.set_mission_status(mission_id, storage::MissionStatus::kAborted, std::string(actor));
  if (!set.ok()) {
    log_.record(warn, "server", "mission.status_failed", mission_subject(mission_id), set.reason);
  }
  log_.record(warn, std::string(actor), "mission.end", mission_subject(mission_id),
              "aborted: cancelled; " + std::to_string(done) + " task(s) completed before, " +
                  std::to_string(mit->second->tasks.size() - done) + " not done",
              {{"mission_id", mission_id}});
  publish_mission_ended(mission_id, storage::MissionStatus::kAborted, done,
                        mit->second->tasks.size() - done, "cancelled by " + std::string(actor));
  replan_.erase(mission_id);
  missions_.erase(mit);
  // Robots that were queued tasks of it are free for the other missions now.
  for (const auto& [id, m] : missions_) replan_.insert(id);
  return {};
}

storage::Result<std::uint64_t> Coordinator::command_robot(const std::string& robot_id,
                                                          core::CommandKind kind,
                                                          std::string_view actor) {
  const std::lock_guard lock(mutex_);
  storage::Result<std::uint64_t> out;
  const FleetRobot* r = fleet_.find(robot_id);
  if (r == nullptr) {
    out.outcome = storage::Outcome::kNotFound;
    out.reason = "robot '" + robot_id + "' was never heard of by this server";
    return out;
  }
  if (!r->present) {
    out.outcome = storage::Outcome::kConflict;
    out.reason = "robot '" + robot_id + "' is not present (" +
                 std::string(to_string(r->availability)) + "): a command would not reach it";
    return out;
  }
  const std::string who = std::string(actor);
  const std::string name(core::to_string(kind));
  std::vector<std::string> held;
  for (const auto& [aid, open] : open_) {
    if (open->published.robot_id == robot_id) held.push_back(aid);
  }
  switch (kind) {
    case core::CommandKind::kAbort:
      // Its task goes to another robot (this one is not offered it again in this mission).
      for (const std::string& aid : held) take_back(aid, "aborted by " + who, true);
      break;
    case core::CommandKind::kReturnHome:
      fleet_.set_held(robot_id, true);
      for (const std::string& aid : held) take_back(aid, "sent home by " + who, false);
      for (auto& [id, m] : missions_) m->unqueue(robot_id);
      break;
    case core::CommandKind::kResume:
      if (fleet_.find(robot_id)->held) {
        fleet_.set_held(robot_id, false);
        for (const auto& [id, m] : missions_) replan_.insert(id);
      }
      break;
    case core::CommandKind::kPause: break;
  }
  core::Command command;
  command.robot_id = robot_id;
  command.command_id = next_command_id_++;
  command.kind = kind;
  // Not older than anything the robot was sent (the agent refuses a command below it).
  command.epoch = std::max(fleet_.find(robot_id)->state->epoch, robot_epoch(robot_id));
  bus_.publish(command);
  log_.record(info, who, "robot.command", "robot:" + robot_id,
              name + " (command " + std::to_string(command.command_id) + ")");
  out.value = command.command_id;
  return out;
}

storage::Result<std::int64_t> Coordinator::start_locked(const MissionRequest& request) {
  using storage::Outcome;
  const auto refuse = [](Outcome o, std::string reason) {
    storage::Result<std::int64_t> r;
    r.outcome = o;
    r.reason = std::move(reason);
    return r;
  };
  const std::shared_ptr<const LoadedMap> map = site_.current_map(request.map_id);
  if (!map) {
    return refuse(Outcome::kNotFound, "mission: no map '" + request.map_id + "' on this site");
  }
  std::vector<std::int64_t> ids = request.task_ids;
  if (ids.empty()) {
    each_page<storage::TaskRecord>(
        [&](storage::Page p) { return store_.tasks(p); },
        [&](const storage::TaskRecord& t) {
          if (t.task.map_id == request.map_id && t.status == storage::TaskStatus::kActive) {
            ids.push_back(t.id);
          }
        });
    if (ids.empty()) {
      return refuse(Outcome::kConflict,
                    "mission: map '" + request.map_id + "' has no active task to inspect");
    }
  }
  std::set<std::int64_t> seen;
  for (const std::int64_t id : ids) {
    if (!seen.insert(id).second) {
      return refuse(Outcome::kConflict, "mission: task " + std::to_string(id) + " given twice");
    }
    const auto t = store_.task(id);
    if (!t) return refuse(Outcome::kNotFound, "mission: no task " + std::to_string(id));
    if (t->deleted_s) {
      return refuse(Outcome::kConflict, "mission: task " + std::to_string(id) + " is deleted");
    }
    if (t->task.map_id != request.map_id) {
      return refuse(Outcome::kConflict, "mission: task " + std::to_string(id) + " is on map '" +
                                            t->task.map_id + "', not '" + request.map_id + "'");
    }
  }
  storage::NewMission nm;
  nm.name = request.name.empty() ? "mission on " + request.map_id : request.name;
  nm.map_id = request.map_id;
  nm.map_version = map->info().version;
  nm.task_ids = ids;
  nm.requested_by = request.requested_by.empty() ? "operator" : request.requested_by;
  auto created = store_.create_mission(nm, nm.requested_by);
  if (!created.ok()) return created;
  const auto running =
      store_.set_mission_status(created.value, storage::MissionStatus::kRunning, "server");
  if (!running.ok()) return refuse(running.outcome, running.reason);
  auto m = std::make_unique<Mission>();
  m->id = created.value;
  m->map = map;
  m->map_version = nm.map_version;
  for (const std::int64_t id : ids) {
    m->index[id] = m->tasks.size();
    m->tasks.push_back({id, Phase::kPending, "", "", ""});
  }
  bus_.publish(map->blob());
  log_.record(info, nm.requested_by, "mission.start", mission_subject(m->id),
              std::to_string(ids.size()) + " task(s) on map '" + nm.map_id + "' version " +
                  std::to_string(nm.map_version),
              {{"mission_id", m->id}});
  replan_.insert(m->id);
  missions_[m->id] = std::move(m);
  return created;
}

std::vector<MissionState> Coordinator::missions() const {
  const std::lock_guard lock(mutex_);
  std::vector<MissionState> out;
  for (const auto& [id, m] : missions_) {
    out.push_back({id, m->map ? m->map->info().map_id : std::string{}, m->map_version, m->tasks});
  }
  return out;
}

std::vector<FleetRobot> Coordinator::fleet_snapshot() const {
  const std::lock_guard lock(mutex_);
  std::vector<FleetRobot> out;
  for (const auto& [id, r] : fleet_.robots()) out.push_back(r);
  return out;
}

// ---- the loop -------------------------------------------------------------------------

void Coordinator::step(double now_s) {
  const std::lock_guard lock(mutex_);
  now_s_ = std::max(now_s_, now_s);
  if (!started_) {
    started_ = true;
    start_s_ = now_s_;
  }
  drain(now_s_);
  persist_robots(now_s_);
  // A server that just started hears its fleet within a lease: no robot is judged lost and
  // nothing allocated before.
  const bool settled = now_s_ - start_s_ >= options_.lease_s;
  if (settled) {
    for (const FleetChange& lost : fleet_.expire(now_s_)) on_fleet_change(lost);
    // Open assignments whose robot never reported since the start (restart, robot gone).
    std::vector<std::string> orphaned;
    for (const auto& [aid, open] : open_) {
      const FleetRobot* r = fleet_.find(open->published.robot_id);
      if (!r || !r->present) orphaned.push_back(aid);
    }
    for (const std::string& aid : orphaned) {
      take_back(aid, "robot silent for " + std::to_string(options_.lease_s) + " s (its lease)",
                false);
    }
    if (now_s_ - last_schedules_s_ >= kSchedulePeriodS) run_schedules(now_s_);
    const std::set<std::int64_t> todo = std::move(replan_);
    replan_.clear();
    for (const std::int64_t id : todo) {
      const auto it = missions_.find(id);
      if (it != missions_.end()) allocate(*it->second);
    }
  }
  if (now_s_ - last_refresh_s_ >= options_.refresh_s) refresh(now_s_);
}

void Coordinator::drain(double now_s) {
  std::deque<Inbound> batch;
  {
    const std::lock_guard lock(inbox_mutex_);
    batch.swap(inbox_);
  }
  for (Inbound& in : batch) {
    // Progress is stored in one batch (one durable transaction per step for the whole fleet),
    // before a result and before anything revokes an assignment (take_back), so that what
    // arrived before either counts under the epoch it was sent with.
    if (auto* p = std::get_if<core::ProgressSample>(&in)) {
      pending_progress_.push_back(std::move(*p));
      continue;
    }
    if (std::holds_alternative<core::TaskResult>(in)) flush_progress();
    std::visit(
        [&](const auto& record) {
          using T = std::decay_t<decltype(record)>;
          if constexpr (std::is_same_v<T, core::RobotInfo>) {
            on_info(record);
          } else if constexpr (std::is_same_v<T, core::RobotState>) {
            on_state(record, now_s);
          } else if constexpr (std::is_same_v<T, core::TaskResult>) {
            on_result(record);
          } else if constexpr (std::is_same_v<T, core::CommandAck>) {
            if (record.code != core::ErrorCode::kOk) {
              log_.record(warn, record.robot_id, "command.refused",
                          "command:" + std::to_string(record.command_id),
                          std::string(core::to_string(record.code)) + ": " + record.message);
            }
          } else if constexpr (std::is_same_v<T, core::MapBlob>) {
            on_observed_map(record);
          } else if constexpr (std::is_same_v<T, wire::LivelinessEvent>) {
            on_liveliness(record);
          }
        },
        in);
  }
  flush_progress();
}

void Coordinator::flush_progress() {
  if (pending_progress_.empty()) return;
  std::vector<core::ProgressSample> batch;
  batch.swap(pending_progress_);
  on_progress(std::move(batch));
}

// ---- what arrives ---------------------------------------------------------------------

void Coordinator::on_info(const core::RobotInfo& announced) {
  const std::string& id = announced.robot_id;
  const FleetRobot* before = fleet_.find(id);
  const bool first = !before || !before->info;
  fleet_.announce(announced);
  const auto stored = store_.upsert_robot(announced);
  if (!stored.ok()) {
    log_.record(warn, id, "robot.refused", "robot:" + id, stored.reason);
    return;
  }
  if (first) {
    log_.record(info, id, "robot.announce", "robot:" + id,
                std::string(core::to_string(announced.limits.kind)) + " robot, software " +
                    announced.software_version);
    replan_all();
  }
}

void Coordinator::on_state(const core::RobotState& state, double now_s) {
  if (const auto change = fleet_.heard(state, now_s)) on_fleet_change(*change);
  const FleetRobot* r = fleet_.find(state.robot_id);
  // Reconciliation: a robot still working on an assignment the server took away is told so
  // again (the latched revoke may have been overwritten by a newer assignment of its own).
  if (!state.assignment_id.empty() && state.phase != core::TaskPhase::kDone &&
      state.phase != core::TaskPhase::kIdle && !open_.count(state.assignment_id)) {
    const auto a = store_.assignment(state.assignment_id);
    if (a && a->status == storage::AssignmentStatus::kRevoked &&
        a->assignment.epoch > state.epoch &&
        reconciled_.insert({state.assignment_id, state.epoch}).second) {
      core::Assignment revoke;
      revoke.robot_id = state.robot_id;
      revoke.assignment_id = state.assignment_id;
      revoke.epoch = a->assignment.epoch;
      revoke.task_id = a->assignment.task_id;
      revoke.revoked = true;
      bus_.publish(revoke);
      log_.record(info, "server", "robot.reconcile", "robot:" + state.robot_id,
                  "still on assignment " + state.assignment_id + " (epoch " +
                      std::to_string(state.epoch) + ") which was revoked at epoch " +
                      std::to_string(a->assignment.epoch) + ": revoke sent again");
    }
  }
  publish_robot_state(*r);
  if (!r->info) return;
  const double reserve = EnergyModel::for_platform(r->info->limits.kind).reserve;
  if (!r->sent_home && state.battery < reserve) {
    send_home(state.robot_id);
  } else if (r->sent_home && state.battery >= reserve + kRechargeMargin) {
    fleet_.set_sent_home(state.robot_id, false);
    log_.record(info, "server", "robot.recharged", "robot:" + state.robot_id,
                "battery " + std::to_string(state.battery) + ": offered tasks again");
    replan_all();
  }
}

void Coordinator::persist_robots(double now_s) {
  // The stalest robots first, a few per step: 50 robots every 5 s are a write or two per step,
  // never a burst of them in one.
  std::vector<std::pair<double, const FleetRobot*>> due;
  for (const auto& [id, r] : fleet_.robots()) {
    if (!r.info || !r.state || !r.present) continue;
    const auto it = persisted_s_.find(id);
    const double last = it == persisted_s_.end() ? -1e300 : it->second;
    if (now_s - last >= kRobotPersistPeriodS) due.emplace_back(last, &r);
  }
  std::sort(due.begin(), due.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first < b.first : a.second->robot_id < b.second->robot_id;
  });
  if (due.size() > kRobotWritesPerStep) due.resize(kRobotWritesPerStep);
  for (const auto& [last, r] : due) {
    persisted_s_[r->robot_id] = now_s;
    const auto seen = store_.record_robot_seen(r->robot_id, r->state->battery, r->state->pose);
    if (!seen.ok()) spdlog::debug("robot {}: state not stored: {}", r->robot_id, seen.reason);
  }
}

void Coordinator::on_fleet_change(const FleetChange& change) {
  switch (change.kind) {
    case FleetChange::Kind::kJoined:
    case FleetChange::Kind::kReturned:
      log_.record(info, change.robot_id, "robot.present", "robot:" + change.robot_id,
                  change.kind == FleetChange::Kind::kJoined ? "joined" : "back after a silence");
      break;
    case FleetChange::Kind::kLost: {
      log_.record(warn, "server", "robot.lost", "robot:" + change.robot_id,
                  "no state for " + std::to_string(options_.lease_s) + " s (its lease)");
      if (const FleetRobot* r = fleet_.find(change.robot_id)) {
        nlohmann::json lost = {
            {"robot_id", change.robot_id},
            {"last_heard_s", r->last_heard_s},
            {"lease_s", options_.lease_s},
            {"pose", r->state ? json_of(r->state->pose) : nlohmann::json()},
            {"battery", r->state ? nlohmann::json(r->state->battery) : nlohmann::json()}};
        publish("robot.lost", std::move(lost));
        publish_robot_state(*r);
      }
      std::vector<std::string> held;
      for (const auto& [aid, open] : open_) {
        if (open->published.robot_id == change.robot_id) held.push_back(aid);
      }
      for (const std::string& aid : held) {
        take_back(aid, "robot silent for " + std::to_string(options_.lease_s) + " s (its lease)",
                  false);
      }
      for (auto& [id, m] : missions_) m->unqueue(change.robot_id);
      break;
    }
  }
  replan_all();
}

void Coordinator::on_liveliness(const wire::LivelinessEvent& event) {
  if (!event.duplicate) return;
  fleet_.conflict(event.robot_id);
  log_.record(warn, "server", "robot.conflict", "robot:" + event.robot_id,
              "two live agents claim this robot id: it gets no task until one is gone");
  std::vector<std::string> held;
  for (const auto& [aid, open] : open_) {
    if (open->published.robot_id == event.robot_id) held.push_back(aid);
  }
  for (const std::string& aid : held) {
    take_back(aid, "two live agents claim robot id '" + event.robot_id + "'", false);
  }
  for (auto& [id, m] : missions_) m->unqueue(event.robot_id);
}

void Coordinator::on_progress(std::vector<core::ProgressSample> batch) {
  for (const core::ProgressSample& s : batch) {
    const auto it = open_.find(s.assignment_id);
    if (it != open_.end() && s.epoch == it->second->published.epoch) {
      it->second->active = true;
      const auto mit = missions_.find(it->second->mission_id);
      if (mit != missions_.end()) {
        MissionTaskState& t = mit->second->task(it->second->published.task_id);
        t.views_visited = s.views_visited;
        t.views_planned = s.views_planned;
      }
    } else if (it != open_.end() && s.epoch < it->second->published.epoch) {
      refuse_report(s.assignment_id, s.epoch, "progress");
    }
  }
  const storage::ProgressBatchResult r = store_.append_progress(batch);
  if (hub_ != nullptr) {
    for (const core::ProgressSample& s : batch) {
      const auto it = open_.find(s.assignment_id);
      if (it == open_.end() || s.epoch != it->second->published.epoch) continue;
      nlohmann::json e = json_of(s);
      e["mission_id"] = it->second->mission_id;
      e["task_id"] = it->second->published.task_id;
      publish("progress", std::move(e));
    }
  }
  if (r.stale > 0 || r.unknown > 0) {
    for (const core::ProgressSample& s : batch) {
      if (open_.count(s.assignment_id)) continue;
      const auto a = store_.assignment(s.assignment_id);
      if (!a) {
        if (unknown_reported_.insert(s.assignment_id).second) {
          log_.record(warn, s.robot_id, "report.refused", "assignment:" + s.assignment_id,
                      "progress for an assignment this site never made");
        }
      } else if (a->assignment.epoch > s.epoch) {
        refuse_report(s.assignment_id, s.epoch, "progress");
      }
    }
  }
}

void Coordinator::on_result(const core::TaskResult& result) {
  const auto stored = store_.record_result(result);
  using storage::Outcome;
  if (stored.outcome == Outcome::kStaleEpoch) {
    refuse_report(result.assignment_id, result.epoch, "result");
    return;
  }
  if (stored.outcome == Outcome::kNotFound) {
    if (unknown_reported_.insert(result.assignment_id).second) {
      log_.record(warn, result.robot_id, "report.refused", "assignment:" + result.assignment_id,
                  "result for an assignment this site never made");
    }
    return;
  }
  if (!stored.ok()) {  // kConflict: re-sent after a reconnect, stored already
    spdlog::debug("result of {} not stored again: {}", result.assignment_id, stored.reason);
    return;
  }
  const auto it = open_.find(result.assignment_id);
  if (it == open_.end()) return;
  const std::int64_t mission_id = it->second->mission_id;
  open_.erase(it);
  {
    nlohmann::json e = json_of(result);
    e["mission_id"] = mission_id;
    publish("task.finished", std::move(e));
  }
  const auto mit = missions_.find(mission_id);
  if (mit == missions_.end()) return;
  Mission& m = *mit->second;
  MissionTaskState& t = m.task(result.task_id);
  if (result.status == core::ResultStatus::kCompleted) {
    t.phase = Phase::kDone;
    log_.record(info, result.robot_id, "task.completed", task_subject(result.task_id),
                "assignment " + result.assignment_id + ": " + std::to_string(result.views_visited) +
                    "/" + std::to_string(result.views_planned) + " views",
                {{"mission_id", m.id},
                 {"task_id", result.task_id},
                 {"robot_id", result.robot_id},
                 {"assignment_id", result.assignment_id}});
  } else {
    const bool exclude = result.status != core::ResultStatus::kAborted;
    t.phase = Phase::kPending;
    t.reason = std::string(core::to_string(result.status)) + " by " + result.robot_id + ": " +
               result.reason;
    t.robot_id.clear();
    if (exclude) m.excluded.insert({result.task_id, result.robot_id});
    log_.record(warn, result.robot_id, "task.reoffer", task_subject(result.task_id),
                t.reason + (exclude ? "; offered to another robot, not to " + result.robot_id +
                                          " on this map version"
                                    : "; offered again"),
                {{"mission_id", m.id},
                 {"task_id", result.task_id},
                 {"robot_id", result.robot_id},
                 {"assignment_id", result.assignment_id},
                 {"reason", t.reason}});
    replan_.insert(m.id);
  }
  hand_out_next(result.robot_id);
  finish_if_done(m);
}

void Coordinator::on_observed_map(const core::MapBlob& blob) {
  const auto parts = core::parse_observed_map_id(blob.map_id);
  if (!parts) return;
  const auto a = store_.assignment(parts->assignment_id);
  if (!a) {
    log_.record(warn, parts->robot_id, "map.refused", "map:" + blob.map_id,
                "observed during an assignment this site never made");
    return;
  }
  try {
    const auto stored = site_.store_observed_map(blob, a->assignment.mission_id, parts->robot_id);
    if (!stored.ok() && stored.outcome != storage::Outcome::kConflict) {
      log_.record(warn, parts->robot_id, "map.refused", "map:" + blob.map_id, stored.reason);
    }
  } catch (const std::invalid_argument& e) {
    log_.record(warn, parts->robot_id, "map.refused", "map:" + blob.map_id, e.what());
  }
}

// ---- decisions ------------------------------------------------------------------------

std::optional<core::Assignment> Coordinator::make_assignment(const Mission& m, std::int64_t task_id,
                                                             const std::string& robot_id) const {
  const FleetRobot* r = fleet_.find(robot_id);
  const auto task = store_.task(task_id);
  if (!r || !r->info || !task) return std::nullopt;
  const auto plan = store_.view_plan(task_id, m.map_version, r->info->limits.kind);
  if (!plan) return std::nullopt;
  core::Assignment a;
  a.robot_id = robot_id;
  a.epoch = 1;
  a.task_id = task_id;
  a.task_name = task->task.name;
  a.map_id = task->task.map_id;
  a.map_version = m.map_version;
  a.roi = task->task.roi;
  a.camera = task->task.camera;
  a.view_plan = plan->poses;
  a.deviation_threshold = task->task.deviation_threshold;
  a.horizon = task->task.horizon;
  return a;
}

PlanningRobot Coordinator::planning_robot(const FleetRobot& r) const {
  PlanningRobot pr;
  pr.id = r.robot_id;
  pr.platform = r.info->limits.kind;
  pr.speed_mps = r.info->limits.max_speed;
  pr.position = r.state->pose.position;
  pr.home = r.home ? r.home->position : pr.position;
  pr.battery = r.state->battery;
  pr.energy = EnergyModel::for_platform(pr.platform);
  return pr;
}

std::optional<PlanningTask> Coordinator::planning_task(const Mission& m,
                                                       std::int64_t task_id) const {
  const auto record = store_.task(task_id);
  if (!record || record->deleted_s) return std::nullopt;
  PlanningTask pt;
  pt.id = task_id;
  pt.priority = record->task.priority;
  pt.platform = record->task.platform;
  for (const core::PlatformKind kind : {core::PlatformKind::kGround, core::PlatformKind::kAerial}) {
    if (pt.platform && *pt.platform != kind) continue;
    const auto plan = store_.view_plan(task_id, m.map_version, kind);
    if (!plan || plan->poses.empty()) continue;
    const double speed = kind == core::PlatformKind::kAerial
                             ? core::PlatformLimits::aerial().max_speed
                             : core::PlatformLimits::quadruped().max_speed;
    TaskGeometry g;
    g.entry = plan->poses.front().position;
    g.exit = plan->poses.back().position;
    g.length_m = path_length(plan->poses);
    g.duration_s = g.length_m / speed + kViewDwellS * double(plan->poses.size());
    pt.geometry[static_cast<std::size_t>(kind)] = g;
  }
  for (const auto& [excluded_task, robot_id] : m.excluded) {
    if (excluded_task == task_id) pt.excluded_robots.push_back(robot_id);
  }
  return pt;
}

MissionPlan Coordinator::plan(const Mission& m, const std::vector<PlanningRobot>& robots,
                              const std::vector<PlanningTask>& tasks) const {
  return plan_mission(robots, tasks, m.map->task_anchors(), options_.allocation);
}

void Coordinator::quick_start(Mission& m) {
  std::set<std::string> busy;
  for (const auto& [aid, open] : open_) busy.insert(open->published.robot_id);
  std::vector<PlanningRobot> idle;
  for (const FleetRobot* r : fleet_.available()) {
    if (!busy.count(r->robot_id)) idle.push_back(planning_robot(*r));
  }
  std::vector<PlanningTask> tasks;
  for (const MissionTaskState& t : m.tasks) {
    if (t.phase != Phase::kPending) continue;
    if (auto pt = planning_task(m, t.task_id)) tasks.push_back(std::move(*pt));
  }
  if (idle.empty() || idle.size() * tasks.size() <= options_.quick_start_pairs) return;
  const GraphTravelCost costs(idle, tasks, m.map->task_anchors());
  const std::vector<FirstPick> picks = first_picks(costs);
  for (const FirstPick& p : picks) dispatch(m, p.task_id, p.robot_id, p.distance_m, 0);
  spdlog::info("mission {}: {} robot(s) x {} task(s): {} first task(s) dispatched before the plan",
               m.id, idle.size(), tasks.size(), picks.size());
  refresh(now_s_);  // the plan below may take seconds: the leases are renewed first
}

void Coordinator::allocate(Mission& m) {
  if (!m.map) return;
  quick_start(m);
  // Every robot that may take a task of this mission: idle ones from where they are, busy
  // ones (on this mission) from the end of their current task.
  std::vector<PlanningRobot> robots;
  std::map<std::string, std::string> busy_with;  // robot -> open assignment id
  for (const auto& [aid, open] : open_) busy_with[open->published.robot_id] = aid;
  for (const FleetRobot* r : fleet_.available()) {
    PlanningRobot pr = planning_robot(*r);
    if (const auto b = busy_with.find(r->robot_id); b != busy_with.end()) {
      const OpenAssignment& open = *open_.at(b->second);
      if (open.mission_id != m.id) continue;  // working for another mission
      if (!open.published.view_plan.empty()) {
        pr.position = open.published.view_plan.back().position;
      }
    }
    robots.push_back(std::move(pr));
  }
  for (const PlanningRobot& r : robots) m.unqueue(r.id);

  std::vector<PlanningTask> tasks;
  for (const MissionTaskState& t : m.tasks) {
    if (t.phase != Phase::kPending) continue;
    if (auto pt = planning_task(m, t.task_id)) tasks.push_back(std::move(*pt));
  }
  if (tasks.empty()) {
    finish_if_done(m);
    return;
  }
  if (robots.empty()) return;  // waits for a robot

  const MissionPlan plan = this->plan(m, robots, tasks);
  for (const PlannedRoute& route : plan.routes) {
    if (route.task_ids.empty()) continue;
    const bool idle = !busy_with.count(route.robot_id);
    std::size_t first = 0;
    if (idle) {
      if (dispatch(m, route.task_ids.front(), route.robot_id, route.distance_m.front(), 0)) {
        first = 1;
      }
    }
    auto& queue = m.queues[route.robot_id];
    for (std::size_t i = first; i < route.task_ids.size(); ++i) {
      MissionTaskState& t = m.task(route.task_ids[i]);
      if (t.phase != Phase::kPending) continue;
      t.phase = Phase::kQueued;
      t.robot_id = route.robot_id;
      queue.push_back(route.task_ids[i]);
    }
  }
  const auto left = left_out(plan);
  for (const auto& [task_id, reason] : left) {
    MissionTaskState& t = m.task(task_id);
    if (t.phase == Phase::kPending) t.reason = reason;
  }
  // Tasks that no robot can do: given up once nothing else of the mission is under way and
  // no known robot that could still do them is away (a lost robot may come back).
  if (!m.queued_or_open()) {
    for (const auto& [task_id, reason] : left) {
      MissionTaskState& t = m.task(task_id);
      if (t.phase != Phase::kPending) continue;
      bool someone_away = false;
      for (const auto& [id, r] : fleet_.robots()) {
        if (r.availability == RobotAvailability::kAvailable || !r.info) continue;
        const auto record = store_.task(t.task_id);
        const bool fits =
            !record || !record->task.platform || *record->task.platform == r.info->limits.kind;
        if (fits && !m.excluded.count({t.task_id, id})) someone_away = true;
      }
      if (someone_away) continue;
      t.phase = Phase::kGivenUp;
      t.reason = reason;
      log_.record(warn, "server", "task.given_up", task_subject(t.task_id),
                  "mission " + std::to_string(m.id) + ": " + reason,
                  {{"mission_id", m.id}, {"task_id", t.task_id}});
    }
  }
  finish_if_done(m);
}

bool Coordinator::dispatch(Mission& m, std::int64_t task_id, const std::string& robot_id,
                           double distance_m, int rank) {
  auto assignment = make_assignment(m, task_id, robot_id);
  MissionTaskState& t = m.task(task_id);
  if (!assignment) {
    t.reason = "no view plan of task " + std::to_string(task_id) + " for robot " + robot_id;
    return false;
  }
  assignment->assignment_id = "m" + std::to_string(m.id) + "-t" + std::to_string(task_id) + "-" +
                              robot_id + "-" + std::to_string(++m.attempts);
  assignment->epoch = raise_epoch(robot_id);
  storage::NewAssignment na;
  na.assignment_id = assignment->assignment_id;
  na.mission_id = m.id;
  na.task_id = task_id;
  na.robot_id = robot_id;
  na.epoch = assignment->epoch;
  na.rank = rank;
  na.traversable_distance = distance_m;
  const auto stored = store_.create_assignment(na, "server");
  if (!stored.ok()) {
    t.reason = "assignment not stored: " + stored.reason;
    log_.record(warn, "server", "assignment.failed", task_subject(task_id), t.reason);
    return false;
  }
  bus_.publish(*assignment);
  auto open = std::make_unique<OpenAssignment>();
  open->mission_id = m.id;
  open->published = *assignment;
  open_[assignment->assignment_id] = std::move(open);
  t.phase = Phase::kAssigned;
  t.robot_id = robot_id;
  t.assignment_id = assignment->assignment_id;
  log_.record(info, "server", "assignment.dispatch", task_subject(task_id),
              "to " + robot_id + " as " + assignment->assignment_id + ": traversable distance " +
                  fmt_m(distance_m) + " from its position (mission " + std::to_string(m.id) + ")",
              {{"mission_id", m.id},
               {"task_id", task_id},
               {"robot_id", robot_id},
               {"assignment_id", assignment->assignment_id},
               {"traversable_distance", distance_m}});
  return true;
}

void Coordinator::hand_out_next(const std::string& robot_id) {
  const FleetRobot* r = fleet_.find(robot_id);
  if (!r || r->availability != RobotAvailability::kAvailable) return;
  for (const auto& [aid, open] : open_) {
    if (open->published.robot_id == robot_id) return;  // still busy
  }
  for (auto& [id, m] : missions_) {
    const auto q = m->queues.find(robot_id);
    if (q == m->queues.end()) continue;
    while (!q->second.empty()) {
      const std::int64_t task_id = q->second.front();
      q->second.pop_front();
      MissionTaskState& t = m->task(task_id);
      if (t.phase != Phase::kQueued || t.robot_id != robot_id) continue;
      t.phase = Phase::kPending;
      t.robot_id.clear();
      // Planned again for this robot alone, from where it is now with the battery it has
      // now: the way there, the inspection and the way home must still be affordable.
      const auto pt = planning_task(*m, task_id);
      if (!pt) continue;
      const MissionPlan p = plan(*m, {planning_robot(*r)}, {*pt});
      if (p.routes.empty() || p.routes.front().task_ids.empty()) {
        const auto why = left_out(p);
        t.reason = why.empty() ? "no longer affordable" : why.front().second;
        replan_.insert(id);
        continue;
      }
      if (dispatch(*m, task_id, robot_id, p.routes.front().distance_m.front(), 0)) return;
    }
  }
  replan_all();  // nothing queued for it: it may take a pending task
}

void Coordinator::replan_all() {
  for (const auto& [id, m] : missions_) replan_.insert(id);
}

std::optional<Coordinator::Revoked> Coordinator::revoke(const std::string& assignment_id,
                                                        const std::string& reason,
                                                        std::string_view then) {
  flush_progress();
  const auto it = open_.find(assignment_id);
  if (it == open_.end()) return std::nullopt;
  OpenAssignment& open = *it->second;
  const std::uint64_t new_epoch = raise_epoch(open.published.robot_id);
  const auto revoked = store_.revoke_assignment(assignment_id, new_epoch, reason, "server");
  if (!revoked.ok()) {
    log_.record(warn, "server", "assignment.revoke_failed", "assignment:" + assignment_id,
                revoked.reason);
  }
  core::Assignment revoke = open.published;
  revoke.epoch = new_epoch;
  revoke.revoked = true;
  bus_.publish(revoke);
  Revoked out{open.published.robot_id, open.published.task_id, open.mission_id};
  open_.erase(it);
  log_.record(warn, "server", "assignment.revoke", task_subject(out.task_id),
              assignment_id + " taken from " + out.robot_id + " (epoch " +
                  std::to_string(new_epoch) + "): " + reason + "; " + std::string(then),
              {{"mission_id", out.mission_id},
               {"task_id", out.task_id},
               {"robot_id", out.robot_id},
               {"assignment_id", assignment_id},
               {"reason", reason}});
  return out;
}

void Coordinator::take_back(const std::string& assignment_id, const std::string& reason,
                            bool exclude_robot) {
  const auto revoked = revoke(assignment_id, reason, "the task is offered again");
  if (!revoked) return;
  const auto mit = missions_.find(revoked->mission_id);
  if (mit == missions_.end()) return;
  MissionTaskState& t = mit->second->task(revoked->task_id);
  t.phase = Phase::kPending;
  t.robot_id.clear();
  t.reason = reason;
  if (exclude_robot) mit->second->excluded.insert({revoked->task_id, revoked->robot_id});
  replan_.insert(revoked->mission_id);
}

void Coordinator::send_home(const std::string& robot_id) {
  const FleetRobot* r = fleet_.find(robot_id);
  if (!r || !r->state) return;
  fleet_.set_sent_home(robot_id, true);
  const double reserve = EnergyModel::for_platform(r->info->limits.kind).reserve;
  const std::string why = "battery " + std::to_string(r->state->battery) + " below the reserve " +
                          std::to_string(reserve);
  std::vector<std::string> held;
  for (const auto& [aid, open] : open_) {
    if (open->published.robot_id == robot_id) held.push_back(aid);
  }
  for (const std::string& aid : held) take_back(aid, why + ": sent home", false);
  // Not older than anything the robot was sent (the agent refuses a command below it).
  const std::uint64_t epoch = std::max(r->state->epoch, robot_epoch(robot_id));
  for (auto& [id, m] : missions_) m->unqueue(robot_id);
  core::Command home;
  home.robot_id = robot_id;
  home.command_id = next_command_id_++;
  home.kind = core::CommandKind::kReturnHome;
  home.epoch = epoch;
  bus_.publish(home);
  log_.record(warn, "server", "robot.return_home", "robot:" + robot_id, why);
}

void Coordinator::finish_if_done(Mission& m) {
  std::size_t done = 0;
  std::size_t given_up = 0;
  for (const MissionTaskState& t : m.tasks) {
    if (t.phase == Phase::kDone) {
      ++done;
    } else if (t.phase == Phase::kGivenUp) {
      ++given_up;
    } else {
      return;
    }
  }
  const auto status =
      given_up == 0 ? storage::MissionStatus::kCompleted : storage::MissionStatus::kFailed;
  const auto set = store_.set_mission_status(m.id, status, "server");
  if (!set.ok()) {
    log_.record(warn, "server", "mission.status_failed", mission_subject(m.id), set.reason);
  }
  log_.record(given_up == 0 ? info : warn, "server", "mission.end", mission_subject(m.id),
              std::string(storage::to_string(status)) + ": " + std::to_string(done) +
                  " task(s) completed, " + std::to_string(given_up) + " given up",
              {{"mission_id", m.id}});
  publish_mission_ended(m.id, status, done, given_up, "every task reached a final state");
  const std::int64_t id = m.id;
  replan_.erase(id);
  missions_.erase(id);  // `m` is gone after this line
}

void Coordinator::publish(std::string type, nlohmann::json data) {
  if (hub_ != nullptr) hub_->publish(std::move(type), std::move(data), now_s_);
}

void Coordinator::publish_robot_state(const FleetRobot& r) {
  if (hub_ == nullptr) return;
  Published now{std::string(to_string(r.availability)),
                r.state ? std::string(core::to_string(r.state->phase)) : std::string(),
                r.state ? r.state->assignment_id : std::string(), now_s_};
  Published& last = published_state_[r.robot_id];
  const bool changed = now.availability != last.availability || now.phase != last.phase ||
                       now.assignment_id != last.assignment_id;
  if (!changed && now_s_ - last.at_s < kRobotStatePeriod_s) return;
  last = now;
  nlohmann::json e = {{"robot_id", r.robot_id},
                      {"availability", now.availability},
                      {"present", r.present},
                      {"platform", r.info ? nlohmann::json(core::to_string(r.info->limits.kind))
                                          : nlohmann::json()}};
  if (r.state) {
    e["battery"] = r.state->battery;
    e["pose"] = json_of(r.state->pose);
    e["phase"] = now.phase;
    e["mode"] = core::to_string(r.state->mode);
    e["assignment_id"] =
        now.assignment_id.empty() ? nlohmann::json() : nlohmann::json(now.assignment_id);
  }
  publish("robot.state", std::move(e));
}

void Coordinator::publish_mission_ended(std::int64_t mission_id, storage::MissionStatus status,
                                        std::size_t completed, std::size_t not_done,
                                        std::string_view why) {
  publish("mission.ended", {{"mission_id", mission_id},
                            {"status", storage::to_string(status)},
                            {"completed", completed},
                            {"not_done", not_done},
                            {"reason", why}});
}

std::uint64_t Coordinator::robot_epoch(const std::string& robot_id) {
  const auto it = robot_epoch_.find(robot_id);
  if (it != robot_epoch_.end()) return it->second;
  // Not known since the start: the highest epoch of any of its assignments in the database.
  std::uint64_t highest = 0;
  each_page<storage::TaskRun>(
      [&](storage::Page p) { return store_.robot_runs(robot_id, false, p); },
      [&](const storage::TaskRun& run) {
        highest = std::max(highest, run.assignment.assignment.epoch);
      });
  for (const auto& [aid, open] : open_) {
    if (open->published.robot_id == robot_id) highest = std::max(highest, open->published.epoch);
  }
  robot_epoch_[robot_id] = highest;
  return highest;
}

std::uint64_t Coordinator::raise_epoch(const std::string& robot_id) {
  const std::uint64_t next = robot_epoch(robot_id) + 1;
  robot_epoch_[robot_id] = next;
  return next;
}

void Coordinator::refresh(double now_s) {
  if (restored_open_ && now_s - start_s_ < options_.restart_silence_s) return;
  last_refresh_s_ = now_s;
  for (const auto& [aid, open] : open_) bus_.publish(open->published);
}

void Coordinator::run_schedules(double now_s) {
  last_schedules_s_ = now_s;
  std::vector<storage::ScheduleRecord> due;
  each_page<storage::ScheduleRecord>([&](storage::Page p) { return store_.schedules(p); },
                                     [&](const storage::ScheduleRecord& r) {
                                       if (r.enabled && r.schedule.next_due_s <= now_s) {
                                         due.push_back(r);
                                       }
                                     });
  for (const storage::ScheduleRecord& r : due) {
    const auto failed = schedule_failed_due_.find(r.id);
    if (failed != schedule_failed_due_.end() && failed->second == r.schedule.next_due_s) continue;
    const std::string who = "schedule:" + std::to_string(r.id);
    MissionRequest request{r.schedule.name, r.schedule.map_id, r.schedule.task_ids, who};
    const storage::Result<std::int64_t> started = start_locked(request);
    if (!started.ok()) {
      schedule_failed_due_[r.id] = r.schedule.next_due_s;
      log_.record(warn, "server", "schedule.failed", who,
                  "'" + r.schedule.name + "' (" + r.schedule.spec + "): " + started.reason +
                      "; tried again at the next due time");
      continue;
    }
    const double next = Recurrence::parse(r.schedule.spec).next_due(r.schedule.next_due_s, now_s);
    const auto ran = store_.record_schedule_run(r.id, started.value, now_s, next);
    if (!ran.ok()) log_.record(warn, "server", "schedule.failed", who, ran.reason);
  }
}

void Coordinator::refuse_report(const std::string& assignment_id, std::uint64_t epoch,
                                const std::string& what) {
  if (!refused_.insert({assignment_id, epoch}).second) return;
  log_.record(warn, "server", "report.refused", "assignment:" + assignment_id,
              what + " with epoch " + std::to_string(epoch) +
                  ", older than the assignment's: the task was taken away; ignored (logged "
                  "once per epoch)");
}

}  // namespace adit::server
