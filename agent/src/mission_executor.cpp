#include "adit/agent/mission_executor.hpp"

#include "adit/core/inspection_quality.hpp"
#include "adit/core/polygon.hpp"
#include "adit/core/utility.hpp"
#include "adit/core/view_plan.hpp"
#include "adit/mapping/collision_checker.hpp"
#include "adit/mapping/occupancy_map.hpp"
#include "adit/mapping/pose_repair.hpp"
#include "inspection_phase.hpp"
#include "return_phase.hpp"
#include "route_phase.hpp"
#include "sensing.hpp"
#include "task_context.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace adit::agent {
namespace internal {

/// Everything one assignment needs while it runs (and after, for the way home): the phases'
/// shared context (M_C, the route driven, the newest sweep), each phase's own state, and the
/// measures the progress samples and the result report.
struct Task {
  core::Assignment assignment;
  TaskContext ctx;
  core::TaskPhase phase{core::TaskPhase::kNavigating};
  bool paused{false};
  bool returning{false};  // the route leads home, not to the task
  RoutePhase route;       // NavigateToTask
  InspectionPhase inspection;
  std::optional<ReturnPhase> home;  // from the first return-home command

  // Measures
  double start_s{0.0};
  double path_length{0.0};
  core::Vec3 last_position{core::Vec3::Zero()};
  std::uint64_t seq{0};
  std::uint64_t ticks{0};
  std::uint64_t depth_sequence{0};
  double utility{std::numeric_limits<double>::quiet_NaN()};
  double viewing_distance{std::numeric_limits<double>::quiet_NaN()};
  double utility_sum{0.0};
  std::uint64_t utility_count{0};
  double utility_min{std::numeric_limits<double>::infinity()};
  double error_sq_sum{0.0};
  std::uint64_t error_count{0};
  std::uint64_t inspect_ticks{0};
  std::uint64_t adaptive_ticks{0};
  core::TrackingMode mode{core::TrackingMode::kGlobal};
  double gamma_s{0.0};
  double rmse_before{0.0};
  double rmse_after{0.0};
  // Coverage at spec (issue 17), fed on the view-taking ticks: inspecting, no detour under way.
  std::unique_ptr<core::InspectionQuality> quality;
  std::vector<core::DistanceErrorSample> errors;  // |r - d_view| of the view-taking ticks
  bool taking_view{false};
  double gsd_mm{std::numeric_limits<double>::quiet_NaN()};  // of the latest view

  Task(core::Assignment a, mapping::OccupancyMap map, const core::Vec3& view_direction,
       RobotBackend& robot, const AgentConfig& config, TrackingController& controller,
       TickTrace& trace)
      : assignment(std::move(a)),
        ctx(robot, config, controller, trace, std::move(map)),
        inspection(assignment, view_direction) {}
  Task(const Task&) = delete;
  Task& operator=(const Task&) = delete;
};

}  // namespace internal

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The dropped notes of `repairs` as the result lists them, in the order dropped.
std::vector<core::DroppedView> dropped_views(const std::vector<PoseRepairNote>& repairs) {
  constexpr std::size_t kMaxDetail = 256;  // the wire carries at most 256 bytes of detail
  std::vector<core::DroppedView> out;
  for (const auto& n : repairs) {
    if (n.dropped) {
      out.push_back(core::DroppedView{static_cast<std::uint32_t>(n.index), n.cause,
                                      n.reason.substr(0, kMaxDetail)});
    }
  }
  return out;
}

}  // namespace

void ExecutorOutput::append(ExecutorOutput other) {
  for (auto& a : other.acks) acks.push_back(std::move(a));
  for (auto& p : other.progress) progress.push_back(std::move(p));
  if (other.result) result = std::move(other.result);
  if (other.observed_map) observed_map = std::move(other.observed_map);
}

MissionExecutor::MissionExecutor(RobotBackend& robot, AgentConfig config)
    : robot_(robot),
      config_([&] {
        config.tracking.step_s = 1.0 / config.tick_hz;
        config.validate();
        return config;
      }()),
      controller_(robot.limits(), config_.tracking),
      home_(robot.odometry().pose()) {}

MissionExecutor::~MissionExecutor() = default;

void MissionExecutor::add_map(const core::MapBlob& map) {
  (void)mapping::OccupancyMap::from_blob(map);  // validates checksum, format and bytes
  maps_[{map.map_id, map.version}] = map;
}

bool MissionExecutor::has_map(const std::string& map_id, std::uint64_t version) const {
  return maps_.count({map_id, version}) > 0;
}

core::TaskPhase MissionExecutor::phase() const {
  if (!task_) return core::TaskPhase::kIdle;
  if (task_->paused || (hold_ && busy())) return core::TaskPhase::kPaused;
  if (task_->returning && task_->phase == core::TaskPhase::kNavigating) {
    return core::TaskPhase::kReturning;
  }
  return task_->phase;
}

bool MissionExecutor::busy() const {
  return task_ && !task_->returning && task_->phase != core::TaskPhase::kDone;
}

const std::vector<PoseRepairNote>& MissionExecutor::repairs() const {
  static const std::vector<PoseRepairNote> kNone;
  return task_ ? task_->inspection.repairs() : kNone;
}

int MissionExecutor::replans() const {
  if (!task_) return 0;
  return task_->route.replans() + (task_->home ? task_->home->replans() : 0);
}

const core::InspectionQuality* MissionExecutor::inspection_quality() const {
  return task_ ? task_->quality.get() : nullptr;
}

const core::PoseSequence& MissionExecutor::tour() const {
  static const core::PoseSequence kNone;
  return task_ ? task_->inspection.tour() : kNone;
}

std::vector<bool> MissionExecutor::visited() const {
  if (!task_) return {};
  return task_->inspection.visited();
}

core::RobotState MissionExecutor::state() const {
  const Odometry odom = robot_.odometry();
  core::RobotState s;
  s.robot_id = config_.robot_id;
  s.stamp_s = odom.stamp_s;
  s.pose = odom.pose();
  s.phase = phase();
  s.mode = task_ ? task_->mode : core::TrackingMode::kGlobal;
  s.battery = robot_.battery();
  if (assignment_) {
    s.assignment_id = assignment_->assignment_id;
    s.epoch = assignment_->epoch;
  }
  return s;
}

void MissionExecutor::set_hold(bool hold) { hold_ = hold; }

std::optional<std::pair<core::ErrorCode, std::string>> MissionExecutor::validate(
    const core::Assignment& a) const {
  using core::ErrorCode;
  if (highest_epoch_ > 0 && a.epoch - highest_epoch_ > core::kMaxEpochJump) {
    return std::pair{ErrorCode::kStaleEpoch,
                     "epoch " + std::to_string(a.epoch) + " jumps more than " +
                         std::to_string(core::kMaxEpochJump) + " past the highest accepted (" +
                         std::to_string(highest_epoch_) + ")"};
  }
  if (a.view_plan.empty()) return std::pair{ErrorCode::kInvalidArgument, "view_plan is empty"};
  for (std::size_t i = 0; i < a.view_plan.size(); ++i) {
    const auto& pose = a.view_plan[i];
    if (!pose.position.allFinite() || !std::isfinite(pose.yaw)) {
      return std::pair{ErrorCode::kInvalidArgument,
                       "view_plan[" + std::to_string(i) + "] is not finite"};
    }
  }
  if (!(a.deviation_threshold > 0.0 && a.deviation_threshold < 1.0)) {
    return std::pair{ErrorCode::kInvalidArgument, "deviation_threshold must be in (0, 1)"};
  }
  if (a.horizon < 1 || a.horizon > 64) {
    return std::pair{ErrorCode::kInvalidArgument, "horizon must be in [1, 64]"};
  }
  try {
    const core::Polygon roi(a.roi);
    (void)core::viewing_direction(roi, a.view_plan);
  } catch (const std::invalid_argument& e) {
    return std::pair{ErrorCode::kInvalidArgument, std::string("roi: ") + e.what()};
  }
  if (!has_map(a.map_id, a.map_version)) {
    return std::pair{ErrorCode::kUnknownMap, "map '" + a.map_id + "' version " +
                                                 std::to_string(a.map_version) +
                                                 " is not known to this agent"};
  }
  return std::nullopt;
}

ExecutorOutput MissionExecutor::refuse(const core::Assignment& a, core::ErrorCode code,
                                       std::string reason) const {
  ExecutorOutput out;
  out.acks.push_back(core::CommandAck{config_.robot_id, 0, a.assignment_id, code, reason});
  core::TaskResult r;
  r.robot_id = config_.robot_id;
  r.assignment_id = a.assignment_id;
  r.epoch = a.epoch;
  r.task_id = a.task_id;
  r.status = core::ResultStatus::kRefused;
  r.reason = std::move(reason);
  r.views_planned = static_cast<std::uint32_t>(a.view_plan.size());
  out.result = std::move(r);
  return out;
}

ExecutorOutput MissionExecutor::handle(const core::Assignment& a) {
  if (a.robot_id != config_.robot_id || a.epoch < highest_epoch_) return {};
  const bool current = assignment_ && assignment_->assignment_id == a.assignment_id;
  if (a.revoked) {
    // Only a revoke of the assignment this agent holds raises the epoch: one of an assignment
    // it never had changes nothing here.
    if (!current || a.epoch - highest_epoch_ > core::kMaxEpochJump) return {};
    highest_epoch_ = std::max(highest_epoch_, a.epoch);
    if (busy()) return finish(core::ResultStatus::kAborted, "revoked by the server");
    return {};
  }
  if (current && a.epoch == assignment_->epoch) return {};  // a refresh of the current one
  // Validated first: a refused assignment leaves the epoch and the current task as they are,
  // so a bogus one with a huge epoch cannot fence out the real one that follows.
  if (const auto problem = validate(a)) return refuse(a, problem->first, problem->second);
  highest_epoch_ = a.epoch;
  ExecutorOutput out;
  if (busy()) {
    out =
        finish(core::ResultStatus::kAborted, "superseded by assignment '" + a.assignment_id + "'");
  }
  out.append(start(a));
  return out;
}

ExecutorOutput MissionExecutor::handle(const core::Command& c) {
  ExecutorOutput out;
  if (c.robot_id != config_.robot_id) return out;
  core::CommandAck ack{config_.robot_id, c.command_id,
                       assignment_ ? assignment_->assignment_id : std::string{},
                       core::ErrorCode::kOk, ""};
  const auto reply = [&](core::ErrorCode code, std::string message) {
    ack.code = code;
    ack.message = std::move(message);
    out.acks.push_back(ack);
    return out;
  };
  if (assignment_ && c.epoch < assignment_->epoch) {
    return reply(core::ErrorCode::kStaleEpoch, "command epoch " + std::to_string(c.epoch) +
                                                   " is older than the assignment's " +
                                                   std::to_string(assignment_->epoch));
  }
  switch (c.kind) {
    case core::CommandKind::kPause:
      if (!busy()) return reply(core::ErrorCode::kInvalidArgument, "no task to pause");
      task_->paused = true;
      robot_.stop();
      return reply(core::ErrorCode::kOk, "paused");
    case core::CommandKind::kResume:
      if (!task_ || !task_->paused) return reply(core::ErrorCode::kInvalidArgument, "not paused");
      task_->paused = false;
      return reply(core::ErrorCode::kOk, "resumed");
    case core::CommandKind::kAbort:
      if (!busy()) return reply(core::ErrorCode::kInvalidArgument, "no task to abort");
      out = finish(core::ResultStatus::kAborted, "aborted by command");
      return reply(core::ErrorCode::kOk, "aborted");
    case core::CommandKind::kReturnHome: {
      if (!task_) {
        return reply(core::ErrorCode::kInvalidArgument, "no map to plan the way home over");
      }
      if (busy()) out = finish(core::ResultStatus::kAborted, "returning home on command");
      const Odometry odom = robot_.odometry();
      if (!task_->home) task_->home.emplace(home_);
      const internal::ReturnStep route = task_->home->start(task_->ctx, odom);
      if (route.status == internal::ReturnStatus::kNoWay) {
        return reply(core::ErrorCode::kInternal, "no way home: " + route.detail);
      }
      task_->returning = true;
      task_->paused = false;
      task_->phase = core::TaskPhase::kNavigating;
      return reply(core::ErrorCode::kOk, route.status == internal::ReturnStatus::kWaiting
                                             ? "returning home (" + route.detail + "; trying again)"
                                             : "returning home");
    }
  }
  return reply(core::ErrorCode::kInvalidArgument, "unknown command kind");
}

ExecutorOutput MissionExecutor::start(const core::Assignment& a) {
  const core::MapBlob& blob = maps_.at({a.map_id, a.map_version});
  const core::Vec3 view_direction = core::viewing_direction(core::Polygon(a.roi), a.view_plan);
  task_ = std::make_unique<internal::Task>(a, mapping::OccupancyMap::from_blob(blob),
                                           view_direction, robot_, config_, controller_, trace_);
  assignment_ = a;
  controller_.reset();
  internal::Task& t = *task_;
  const Odometry odom = robot_.odometry();
  t.start_s = odom.stamp_s;
  t.last_position = odom.position;

  ExecutorOutput out;
  out.acks.push_back(
      core::CommandAck{config_.robot_id, 0, a.assignment_id, core::ErrorCode::kOk, "accepted"});

  // NavigateToTask: the entry pose is the valid view pose (over M_H) nearest to the robot.
  const mapping::RepairResult prior = mapping::update_plan(
      a.view_plan, -view_direction, a.camera.d_view(), t.ctx.map.whole_checker());
  if (prior.poses.empty()) {
    out.append(finish(core::ResultStatus::kUnreachable,
                      "every view pose is in collision in the historical map"));
    return out;
  }
  const core::ViewPose goal =
      *std::min_element(prior.poses.begin(), prior.poses.end(), [&](const auto& p, const auto& q) {
        return (p.position - odom.position).squaredNorm() <
               (q.position - odom.position).squaredNorm();
      });
  if (t.ctx.ground()) {
    const auto floor = t.ctx.map.body_point(odom.position);
    t.ctx.route.set_camera_height(floor ? odom.position.z() - floor->z()
                                        : robot_.limits().camera_z_min);
  }
  const internal::RouteStep route = t.route.start(t.ctx, odom, goal);
  if (route.status == internal::RouteStatus::kNoRoute) {
    out.append(finish(core::ResultStatus::kUnreachable,
                      "no route to the task over the historical map: " + route.detail));
    return out;
  }
  emit_progress(out, odom);
  return out;
}

ExecutorOutput MissionExecutor::tick() {
  const auto wall_start = std::chrono::steady_clock::now();
  ExecutorOutput out;
  const Odometry odom = robot_.odometry();
  trace_ = TickTrace{odom.stamp_s, phase(), TickActivity::kIdle, core::TrackingMode::kGlobal,
                     std::nullopt, 0.0};
  if (!task_ || task_->phase == core::TaskPhase::kDone) {
    robot_.stop();
  } else {
    internal::Task& t = *task_;
    t.path_length += (odom.position - t.last_position).norm();
    t.last_position = odom.position;
    if (t.paused || (hold_ && busy())) {
      robot_.stop();
      if (busy()) emit_progress(out, odom);
    } else if (busy() && odom.stamp_s - t.start_s > config_.task_timeout_s) {
      out = finish(core::ResultStatus::kFailed,
                   "timed out after " + std::to_string(config_.task_timeout_s) + " s");
    } else {
      t.ctx.map.update(odom, robot_);
      if (t.phase == core::TaskPhase::kNavigating && t.returning) {
        return_home(odom);
      } else if (t.phase == core::TaskPhase::kNavigating) {
        navigate(out, odom);
      } else if (t.phase == core::TaskPhase::kInspecting) {
        inspect(out, odom);
      }
    }
  }
  trace_.phase = phase();
  trace_.planning_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return out;
}

void MissionExecutor::navigate(ExecutorOutput& out, const Odometry& odom) {
  internal::Task& t = *task_;
  trace_.activity = TickActivity::kRoute;
  const internal::RouteStep step = t.route.step(t.ctx, odom);
  switch (step.status) {
    case internal::RouteStatus::kDriving:
    case internal::RouteStatus::kWaiting: emit_progress(out, odom); return;
    case internal::RouteStatus::kArrived: begin_inspection(out, odom); return;
    case internal::RouteStatus::kNoRoute:
      out.append(finish(core::ResultStatus::kUnreachable, step.detail));
      return;
  }
}

void MissionExecutor::return_home(const Odometry& odom) {
  internal::Task& t = *task_;
  trace_.activity = TickActivity::kReturn;
  const internal::ReturnStep step = t.home->step(t.ctx, odom);
  if (step.status == internal::ReturnStatus::kHome ||
      step.status == internal::ReturnStatus::kNoWay) {
    t.phase = core::TaskPhase::kDone;
  }
}

void MissionExecutor::begin_inspection(ExecutorOutput& out, const Odometry& odom) {
  internal::Task& t = *task_;
  t.ctx.map.update_now(odom, robot_);  // the freshest M_C for isCollisionFree
  t.phase = core::TaskPhase::kInspecting;
  if (!t.quality) {
    t.quality = std::make_unique<core::InspectionQuality>(core::Polygon(t.assignment.roi),
                                                          t.assignment.camera);
  }
  if (conclude(out, t.inspection.begin(t.ctx, odom))) return;
  inspect(out, odom);
}

bool MissionExecutor::conclude(ExecutorOutput& out, internal::InspectionStatus status) {
  const internal::InspectionPhase& inspection = task_->inspection;
  const bool some = inspection.views_visited() > 0;
  switch (status) {
    case internal::InspectionStatus::kTracking:
    case internal::InspectionStatus::kHolding: return false;
    case internal::InspectionStatus::kComplete:
      out.append(finish(core::ResultStatus::kCompleted, inspection.drop_reason()));
      return true;
    case internal::InspectionStatus::kNoneLeft:
      out.append(some ? finish(core::ResultStatus::kCompleted, inspection.drop_reason())
                      : finish(core::ResultStatus::kFailed,
                               "no view pose reachable: " + inspection.drop_reason()));
      return true;
    case internal::InspectionStatus::kNoneFree:
      out.append(some ? finish(core::ResultStatus::kCompleted, inspection.drop_reason())
                      : finish(core::ResultStatus::kFailed,
                               "every view pose is in collision in the current map"));
      return true;
  }
  return false;
}

void MissionExecutor::inspect(ExecutorOutput& out, const Odometry& odom) {
  internal::Task& t = *task_;
  trace_.activity = TickActivity::kView;
  if (!t.inspection.observe(t.ctx, odom)) return;
  const core::TickResult& r = t.inspection.last_tick();
  t.mode = t.inspection.mode();
  t.gamma_s = r.gamma_s;
  t.rmse_before = r.rmse_before;
  t.rmse_after = r.rmse_after;
  ++t.inspect_ticks;
  if (t.mode == core::TrackingMode::kAdaptive) ++t.adaptive_ticks;

  t.taking_view = !t.inspection.detouring();  // as the tick begins
  if (const auto depth = robot_.latest_depth(); depth && depth->sequence != t.depth_sequence) {
    t.depth_sequence = depth->sequence;
    const core::DepthImage image = depth->to_core();
    const core::ViewpointUtility u = core::viewpoint_utility(image, depth->intrinsics.max_range);
    t.utility = u.utility;
    t.viewing_distance = internal::central_depth(*depth);
    if (t.taking_view) {
      t.gsd_mm = t.quality
                     ->add_image(image, depth->world_from_camera, depth->intrinsics.max_range,
                                 depth->stamp_s)
                     .gsd_mm;
    }
    if (std::isfinite(t.utility) && t.taking_view) {
      t.utility_sum += t.utility;
      ++t.utility_count;
      t.utility_min = std::min(t.utility_min, t.utility);
    }
  }
  if (t.taking_view) {
    t.errors.push_back({odom.stamp_s, std::abs(t.viewing_distance - t.assignment.camera.d_view())});
  }
  if (std::isfinite(t.viewing_distance) && t.taking_view) {
    const double e = t.viewing_distance - t.assignment.camera.d_view();
    t.error_sq_sum += e * e;
    ++t.error_count;
  }
  emit_progress(out, odom);
  (void)conclude(out, t.inspection.act(t.ctx, odom));
}

void MissionExecutor::emit_progress(ExecutorOutput& out, const Odometry& odom) {
  internal::Task& t = *task_;
  const bool last = t.phase == core::TaskPhase::kDone;
  if (!last && t.ticks++ % config_.progress_every != 0) return;
  core::ProgressSample s;
  s.robot_id = config_.robot_id;
  s.assignment_id = t.assignment.assignment_id;
  s.epoch = t.assignment.epoch;
  s.seq = t.seq++;
  s.stamp_s = odom.stamp_s;
  s.phase = last ? core::TaskPhase::kDone : phase();
  s.pose = odom.pose();
  s.mode = t.mode;
  s.gamma_s = t.gamma_s;
  s.viewing_distance = t.phase == core::TaskPhase::kInspecting || last ? t.viewing_distance : kNaN;
  s.viewing_distance_error = std::abs(s.viewing_distance - t.assignment.camera.d_view());
  s.utility = t.phase == core::TaskPhase::kInspecting || last ? t.utility : kNaN;
  s.rmse_before = t.rmse_before;
  s.rmse_after = t.rmse_after;
  s.views_visited = static_cast<std::uint32_t>(t.inspection.views_visited());
  s.views_planned = static_cast<std::uint32_t>(t.assignment.view_plan.size());
  s.path_length = t.path_length;
  const std::vector<PoseRepairNote>& repairs = t.inspection.repairs();
  s.views_dropped = static_cast<std::uint32_t>(
      std::count_if(repairs.begin(), repairs.end(), [](const auto& n) { return n.dropped; }));
  s.taking_view = t.phase == core::TaskPhase::kInspecting && t.taking_view;
  s.coverage = t.quality ? t.quality->coverage() : 0.0;
  s.gsd_mm = t.gsd_mm;
  out.progress.push_back(std::move(s));
}

ExecutorOutput MissionExecutor::finish(core::ResultStatus status, std::string reason) {
  ExecutorOutput out;
  internal::Task& t = *task_;
  robot_.stop();
  const Odometry odom = robot_.odometry();
  t.phase = core::TaskPhase::kDone;
  t.paused = false;
  emit_progress(out, odom);
  core::TaskResult r;
  r.robot_id = config_.robot_id;
  r.assignment_id = t.assignment.assignment_id;
  r.epoch = t.assignment.epoch;
  r.task_id = t.assignment.task_id;
  r.status = status;
  r.reason = std::move(reason);
  r.duration_s = odom.stamp_s - t.start_s;
  r.path_length = t.path_length;
  r.views_visited = static_cast<std::uint32_t>(t.inspection.views_visited());
  r.views_planned = static_cast<std::uint32_t>(t.assignment.view_plan.size());
  r.mean_utility = t.utility_count > 0 ? t.utility_sum / double(t.utility_count) : kNaN;
  r.min_utility = t.utility_count > 0 ? t.utility_min : kNaN;
  r.rms_distance_error =
      t.error_count > 0 ? std::sqrt(t.error_sq_sum / double(t.error_count)) : kNaN;
  r.adaptive_share = t.inspect_ticks > 0 ? double(t.adaptive_ticks) / double(t.inspect_ticks) : 0.0;
  r.dropped = dropped_views(t.inspection.repairs());
  r.views_dropped = static_cast<std::uint32_t>(r.dropped.size());
  const bool viewed = t.quality && !t.quality->views().empty();
  r.coverage_at_spec = viewed ? t.quality->coverage() : kNaN;
  r.mean_gsd_mm = viewed ? t.quality->mean_gsd_mm() : kNaN;
  r.max_gsd_mm = viewed ? t.quality->max_gsd_mm() : kNaN;
  const core::DistanceErrorPhases phases = core::split_distance_error(t.errors);
  r.settle_time_s = phases.settle_time_s;
  r.steady_rms_error = phases.steady_rms;
  out.result = std::move(r);
  out.observed_map = t.ctx.map.map().to_blob(
      core::observed_map_id({t.assignment.map_id, config_.robot_id, t.assignment.assignment_id}),
      t.assignment.map_version);
  return out;
}

}  // namespace adit::agent
