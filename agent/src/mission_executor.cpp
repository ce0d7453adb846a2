#include "adit/agent/mission_executor.hpp"

#include "adit/core/adaptive_planner.hpp"
#include "adit/core/inspection_quality.hpp"
#include "adit/core/nearest_point.hpp"
#include "adit/core/polygon.hpp"
#include "adit/core/tour.hpp"
#include "adit/core/utility.hpp"
#include "adit/core/view_plan.hpp"
#include "adit/mapping/collision_checker.hpp"
#include "adit/mapping/occupancy_map.hpp"
#include "adit/mapping/path_planner.hpp"
#include "adit/mapping/pose_repair.hpp"
#include "sensing.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace adit::agent {
namespace internal {

/// Everything one assignment needs while it runs (and after, for the way home).
struct Task {
  core::Assignment assignment;
  core::Vec3 view_direction{core::Vec3::UnitX()};
  mapping::OccupancyMap current;  // M_C: M_H plus the scans of this run
  std::uint64_t map_revision{0};  // counts the scans inserted into `current`
  mapping::Box prior_bounds;      // M_H's box: the height range of the local checker
  // Over the whole of M_C, rebuilt when a query needs it (plans; points outside `local`).
  std::unique_ptr<mapping::CollisionChecker> checker;
  std::uint64_t checker_revision{0};
  // Over a box of M_C around the robot, rebuilt at each map update: the per-tick checks.
  std::unique_ptr<mapping::CollisionChecker> local;
  double last_map_update_s{-std::numeric_limits<double>::infinity()};
  core::TaskPhase phase{core::TaskPhase::kNavigating};
  bool paused{false};
  bool returning{false};  // the route leads home, not to the task

  // NavigateToTask
  core::Path route;                // body points (ground: floor points), cut into segments
  core::PoseSequence route_poses;  // camera poses along `route`, ending at the goal pose
  std::size_t next_waypoint{1};
  double camera_height{0.0};  // ground: camera above the floor point, m
  int replans{0};
  // A route request not yet planned: its goal, failed tries, the map update of the last try,
  // and whether the robot stood too tight to plan from (it backs off toward the route).
  bool route_pending{false};
  core::ViewPose route_goal;
  int route_failures{0};
  double route_tried_at_s{-std::numeric_limits<double>::infinity()};
  bool start_tight{false};
  std::optional<core::Vec3> blocked_near;  // where the route was blocked, for the reason

  // Inspection
  std::unique_ptr<core::AdaptivePlanner> planner;
  core::PoseSequence tour;
  std::vector<std::size_t> tour_plan_index;  // view-plan index of each tour pose
  std::size_t visited_before{0};             // visited under earlier tours of this task
  std::optional<double> camera_z;            // ground: the one inspection camera height
  double repaired_at_s{-1.0};                // map update the last re-repair used
  double progress_s{0.0};                    // last view pose visited or dropped
  double held_s{0.0};                        // time held (no clear target) since then
  // Detour: a route over M_C (in `route`, `route_poses`) to this tour pose when the straight
  // line to it is blocked, followed until the pose is visited; planned once per map update.
  std::optional<std::size_t> detour_to;
  double detour_planned_at_s{-1.0};
  std::vector<PoseRepairNote> repairs;
  std::unique_ptr<core::KdTreeCloud> cloud;
  std::uint64_t cloud_sequence{0};
  double feet_z{0.0};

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
  std::size_t views_visited{0};
  // Coverage at spec (issue 17), fed on the view-taking ticks: inspecting, no detour under way.
  std::unique_ptr<core::InspectionQuality> quality;
  std::vector<core::DistanceErrorSample> errors;  // |r - d_view| of the view-taking ticks
  bool taking_view{false};
  double gsd_mm{std::numeric_limits<double>::quiet_NaN()};  // of the latest view

  Task(core::Assignment a, mapping::OccupancyMap map)
      : assignment(std::move(a)), current(std::move(map)) {}
};

}  // namespace internal

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// What a commanded pose keeps from the newest LiDAR sweep beyond the body's radius, m.
constexpr double kSweepReach = 0.1;
// Distance between the waypoints of a detour (each is checked before it is commanded), m.
constexpr double kDetourSpacing = 0.5;
// Margin around the poses (and the robot) of the region the reach checker covers, m.
constexpr double kReachPad = 3.0;

bool is_ground(const core::PlatformLimits& limits) {
  return limits.kind == core::PlatformKind::kGround;
}

// "3.0" for 3: seconds and metres in reasons, one decimal.
std::string one_decimal(double v) {
  std::ostringstream out;
  out.precision(1);
  out << std::fixed << v;
  return out.str();
}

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

std::string format_point(const core::Vec3& p) {
  std::ostringstream s;
  s.precision(3);
  s << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return s.str();
}

// The valid body position nearest to `camera` for `checker` (ground: the floor point within
// `max_drop` below; aerial: the position itself), searched on rings one voxel apart out to
// `reach` metres: the current map may claim the robot's own place (a floor hole its LiDAR
// carved, a noisy voxel) while it stands there, and a route must start somewhere valid.
std::optional<core::Vec3> nearest_valid(const mapping::CollisionChecker& checker,
                                        const core::Vec3& camera, double max_drop, double reach) {
  const bool ground = checker.platform().kind == core::PlatformKind::kGround;
  const auto at = [&](const core::Vec3& p) -> std::optional<core::Vec3> {
    if (ground) return checker.valid_position(p, max_drop);
    return checker.is_free(p) ? std::optional<core::Vec3>(p) : std::nullopt;
  };
  if (const auto here = at(camera)) return here;
  const double step = checker.resolution();
  for (double r = step; r <= reach + 1e-9; r += step) {
    const int n = std::max(8, static_cast<int>(std::ceil(2.0 * std::numbers::pi * r / step)));
    for (int k = 0; k < n; ++k) {
      const double a = 2.0 * std::numbers::pi * k / n;
      if (const auto p = at(camera + core::Vec3(r * std::cos(a), r * std::sin(a), 0.0))) return p;
    }
  }
  return std::nullopt;
}

// The platform with its body's radius grown by `extra` metres.
core::PlatformLimits with_reach(core::PlatformLimits limits, double extra) {
  limits.radius += extra;
  return limits;
}

// The region of a checker over M_C that holds `lo`..`hi` with `pad` metres beside, over M_H's
// height `prior` (and the points') with the platform's body and camera reach above and below:
// points near the map's floor and roof keep their exact answers (CollisionChecker::exact_at).
// The checker keeps only the region's part over the map.
mapping::Box checker_region(const core::Vec3& lo, const core::Vec3& hi, double pad,
                            const mapping::Box& prior, const core::PlatformLimits& limits) {
  const double margin = 2.0 * (limits.height + limits.camera_z_max);
  return mapping::Box{
      core::Vec3(lo.x() - pad, lo.y() - pad, std::min(lo.z(), prior.min.z()) - margin),
      core::Vec3(hi.x() + pad, hi.y() + pad, std::max(hi.z(), prior.max.z()) + margin)};
}

// Inserts points every `spacing` metres so that no piece of the route is longer.
core::Path segment_route(const core::Path& path, double spacing) {
  core::Path out{path.front()};
  for (std::size_t i = 1; i < path.size(); ++i) {
    const core::Vec3 a = path[i - 1];
    const core::Vec3 b = path[i];
    const int pieces = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing)));
    for (int k = 1; k <= pieces; ++k) out.push_back(a + (b - a) * (double(k) / pieces));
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
  return task_ ? task_->repairs : kNone;
}

int MissionExecutor::replans() const { return task_ ? task_->replans : 0; }

const core::InspectionQuality* MissionExecutor::inspection_quality() const {
  return task_ ? task_->quality.get() : nullptr;
}

const core::PoseSequence& MissionExecutor::tour() const {
  static const core::PoseSequence kNone;
  return task_ ? task_->tour : kNone;
}

std::vector<bool> MissionExecutor::visited() const {
  if (!task_ || !task_->planner) return {};
  return task_->planner->visited();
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
      const RouteAttempt route = plan_route(odom.position, home_);
      if (route.outcome == RouteOutcome::kNoRoute) {
        return reply(core::ErrorCode::kInternal, "no way home: " + route.reason);
      }
      task_->returning = true;
      task_->paused = false;
      task_->phase = core::TaskPhase::kNavigating;
      task_->route_pending = route.outcome == RouteOutcome::kRetry;
      task_->blocked_near.reset();
      return reply(core::ErrorCode::kOk, task_->route_pending
                                             ? "returning home (" + route.reason + "; trying again)"
                                             : "returning home");
    }
  }
  return reply(core::ErrorCode::kInvalidArgument, "unknown command kind");
}

const mapping::CollisionChecker& MissionExecutor::whole_checker() {
  internal::Task& t = *task_;
  if (!t.checker || t.checker_revision != t.map_revision) {
    t.checker = std::make_unique<mapping::CollisionChecker>(t.current, robot_.limits());
    t.checker_revision = t.map_revision;
  }
  return *t.checker;
}

const mapping::CollisionChecker& MissionExecutor::checker_for(const core::Path& points) {
  const internal::Task& t = *task_;
  if (t.local && std::all_of(points.begin(), points.end(),
                             [&](const core::Vec3& p) { return t.local->exact_at(p); })) {
    return *t.local;
  }
  return whole_checker();
}

std::optional<core::Vec3> MissionExecutor::body_point(const core::Vec3& camera) {
  const mapping::CollisionChecker& checker = checker_for({camera});
  if (!is_ground(robot_.limits())) {
    return checker.is_free(camera) ? std::optional<core::Vec3>(camera) : std::nullopt;
  }
  return checker.valid_position(camera, robot_.limits().camera_z_max + task_->current.resolution());
}

mapping::CollisionChecker MissionExecutor::reach_checker(const core::Path& points,
                                                         double extra) const {
  const internal::Task& t = *task_;
  core::Vec3 lo = points.front();
  core::Vec3 hi = points.front();
  for (const core::Vec3& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return mapping::CollisionChecker(
      t.current, with_reach(robot_.limits(), extra),
      checker_region(lo, hi, kReachPad, t.prior_bounds, robot_.limits()));
}

MissionExecutor::RouteAttempt MissionExecutor::plan_route(const core::Vec3& from,
                                                          core::ViewPose goal) {
  return plan_route(from, goal, whole_checker(), config_.segment_length);
}

MissionExecutor::RouteAttempt MissionExecutor::plan_route(const core::Vec3& from,
                                                          core::ViewPose goal,
                                                          const mapping::CollisionChecker& checker,
                                                          double spacing) {
  internal::Task& t = *task_;
  if (goal.position != t.route_goal.position || goal.yaw != t.route_goal.yaw) {
    t.route_failures = 0;  // a new request
  }
  t.route_goal = goal;
  t.route_tried_at_s = t.last_map_update_s;
  // Not proven: another try at the next map update, until route_tries have failed.
  const auto retry = [&](std::string why) {
    ++t.route_failures;
    if (t.route_failures >= config_.route_tries) {
      return RouteAttempt{RouteOutcome::kNoRoute, "no route found in " +
                                                      std::to_string(t.route_failures) +
                                                      " tries (not proven unreachable): " + why};
    }
    return RouteAttempt{RouteOutcome::kRetry, std::move(why)};
  };
  const double reach = robot_.limits().radius;
  const auto start =
      nearest_valid(checker, from, robot_.limits().camera_z_max + t.current.resolution(), reach);
  const auto end = body_point(goal.position);
  t.start_tight = !start;
  if (!start) {
    return retry("the robot's position " + format_point(from) +
                 " is not valid in the map (nor any within " + one_decimal(reach) + " m)");
  }
  if (!end) {
    return {RouteOutcome::kNoRoute,
            "the goal " + format_point(goal.position) + " is not valid in the map"};
  }
  const int doublings = std::min(t.route_failures, 16);
  const mapping::PathPlanner planner(
      checker,
      mapping::PlannerOptions{config_.planner_iterations << doublings, config_.planner_time_cap_s,
                              static_cast<std::uint32_t>(config_.seed % 0xffffffffULL) + 1U});
  const mapping::PlanResult plan = planner.plan(*start, *end);
  const std::string why = std::string(mapping::to_string(plan.status)) + ": " + plan.reason;
  switch (plan.status) {
    case mapping::PlanStatus::kSuccess: break;
    case mapping::PlanStatus::kBudgetExhausted: return retry(why);
    case mapping::PlanStatus::kStartInCollision: t.start_tight = true; return retry(why);
    case mapping::PlanStatus::kGoalInCollision:
    case mapping::PlanStatus::kUnreachable: return {RouteOutcome::kNoRoute, why};
  }
  t.route_failures = 0;
  t.route_pending = false;
  t.route = segment_route(plan.path, spacing);
  t.route_poses.clear();
  const core::Vec3 lift(0, 0, t.camera_height);
  for (std::size_t i = 0; i < t.route.size(); ++i) {
    const core::Vec3 d = t.route[std::min(i + 1, t.route.size() - 1)] - t.route[i == 0 ? 0 : i - 1];
    t.route_poses.push_back({t.route[i] + lift, std::atan2(d.y(), d.x())});
  }
  t.route_poses.back() = goal;
  t.next_waypoint = 1;
  controller_.reset();
  return {RouteOutcome::kPlanned, {}};
}

ExecutorOutput MissionExecutor::start(const core::Assignment& a) {
  const core::MapBlob& blob = maps_.at({a.map_id, a.map_version});
  task_ = std::make_unique<internal::Task>(a, mapping::OccupancyMap::from_blob(blob));
  task_->current.set_sensor_model({config_.map_hit_probability, config_.map_miss_probability,
                                   config_.map_clamp_min, config_.map_clamp_max});
  assignment_ = a;
  controller_.reset();
  internal::Task& t = *task_;
  const Odometry odom = robot_.odometry();
  t.start_s = odom.stamp_s;
  t.progress_s = odom.stamp_s;
  t.last_position = odom.position;
  t.view_direction = core::viewing_direction(core::Polygon(a.roi), a.view_plan);
  t.prior_bounds = t.current.bounds().value_or(mapping::Box{});

  ExecutorOutput out;
  out.acks.push_back(
      core::CommandAck{config_.robot_id, 0, a.assignment_id, core::ErrorCode::kOk, "accepted"});

  // NavigateToTask: the entry pose is the valid view pose (over M_H) nearest to the robot.
  const mapping::RepairResult prior =
      mapping::update_plan(a.view_plan, -t.view_direction, a.camera.d_view(), whole_checker());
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
  if (is_ground(robot_.limits())) {
    const auto floor = body_point(odom.position);
    t.camera_height = floor ? odom.position.z() - floor->z() : robot_.limits().camera_z_min;
  }
  const RouteAttempt route = plan_route(odom.position, goal);
  if (route.outcome == RouteOutcome::kNoRoute) {
    out.append(finish(core::ResultStatus::kUnreachable,
                      "no route to the task over the historical map: " + route.reason));
    return out;
  }
  t.route_pending = route.outcome == RouteOutcome::kRetry;  // tried again at the next map update
  emit_progress(out, odom);
  return out;
}

void MissionExecutor::update_current_map(const Odometry& odom) {
  internal::Task& t = *task_;
  if (odom.stamp_s - t.last_map_update_s < 1.0 / config_.map_update_hz) return;
  const auto scan = robot_.latest_scan();
  if (!scan) return;
  t.last_map_update_s = odom.stamp_s;
  std::vector<core::Vec3> points;
  points.reserve(scan->points.size() / static_cast<std::size_t>(config_.map_scan_stride) + 1);
  for (std::size_t i = 0; i < scan->points.size();
       i += static_cast<std::size_t>(config_.map_scan_stride)) {
    points.push_back(scan->points[i]);
  }
  // Beams that saw nothing clear the space up to the sensor's range (capped as the returns).
  std::vector<core::Vec3> no_returns;
  if (scan->max_range > 0.0) {
    for (std::size_t i = 0; i < scan->no_returns.size();
         i += static_cast<std::size_t>(config_.map_scan_stride)) {
      no_returns.push_back(scan->no_returns[i]);
    }
  }
  const double range = scan->max_range > 0.0 ? std::min(config_.map_max_range, scan->max_range)
                                             : config_.map_max_range;
  t.current.insert_scan(scan->origin, points, range, no_returns);
  ++t.map_revision;
  // The box holds the two route pieces ahead (up to 2 segment lengths), the way driven until
  // the next update, and exact_at's margin (~2 m), over M_H's height; a check outside it falls
  // back to the whole-map checker (a rebuild per map update: slow, never wrong).
  const double reach =
      2.0 * config_.segment_length + config_.navigation_speed / config_.map_update_hz + 2.0;
  t.local = std::make_unique<mapping::CollisionChecker>(
      t.current, robot_.limits(),
      checker_region(odom.position, odom.position, reach, t.prior_bounds, robot_.limits()));
}

ExecutorOutput MissionExecutor::tick() {
  const auto wall_start = std::chrono::steady_clock::now();
  ExecutorOutput out;
  const Odometry odom = robot_.odometry();
  trace_ = TickTrace{odom.stamp_s, phase(), core::TrackingMode::kGlobal, std::nullopt, 0.0};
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
      update_current_map(odom);
      if (t.phase == core::TaskPhase::kNavigating) {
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

core::Path MissionExecutor::advance_route(const Odometry& odom) {
  internal::Task& t = *task_;
  while (t.next_waypoint + 1 < t.route_poses.size() &&
         (odom.position - t.route_poses[t.next_waypoint].position).norm() <
             config_.waypoint_tolerance) {
    ++t.next_waypoint;
  }
  core::Path ahead{t.route[t.next_waypoint - 1]};
  for (std::size_t i = t.next_waypoint; i < std::min(t.route.size(), t.next_waypoint + 2); ++i) {
    ahead.push_back(t.route[i]);
  }
  return ahead;
}

bool MissionExecutor::retry_route(ExecutorOutput& out, const Odometry& odom) {
  internal::Task& t = *task_;
  if (t.route_tried_at_s == t.last_map_update_s) {
    // Hold until the next map update; from a tight spot, back off along the route driven.
    if (t.start_tight && !t.route.empty()) {
      const core::PoseSequence back{t.route_poses[t.next_waypoint - 1]};
      robot_.command_velocity(
          controller_.solve(odom, back, 0.5 * config_.navigation_speed, nullptr));
    } else {
      robot_.stop();
    }
    if (!t.returning) emit_progress(out, odom);
    return false;
  }
  const core::Vec3 from = body_point(odom.position) || t.route.empty()
                              ? odom.position
                              : t.route_poses[t.next_waypoint - 1].position;
  const RouteAttempt route = plan_route(from, t.route_goal);
  if (route.outcome == RouteOutcome::kPlanned) return true;
  robot_.stop();
  if (route.outcome == RouteOutcome::kRetry) {
    if (!t.returning) emit_progress(out, odom);
    return false;
  }
  if (t.returning) {
    t.phase = core::TaskPhase::kDone;
    return false;
  }
  out.append(
      finish(core::ResultStatus::kUnreachable,
             (t.blocked_near ? "route blocked near " + format_point(*t.blocked_near) + " and "
                             : std::string()) +
                 "no route over the current map: " + route.reason));
  return false;
}

void MissionExecutor::navigate(ExecutorOutput& out, const Odometry& odom) {
  internal::Task& t = *task_;
  // The piece being driven and the next one must be free in M_C; else re-plan over M_C.
  if (!t.route_pending) {
    const core::Path ahead = advance_route(odom);
    if (const auto blocked = checker_for(ahead).first_blocked_segment(ahead)) {
      ++t.replans;
      t.route_pending = true;
      t.blocked_near = ahead[std::min(*blocked + 1, ahead.size() - 1)];
    }
  }
  if (t.route_pending && !retry_route(out, odom)) return;
  const core::ViewPose& goal = t.route_poses.back();
  if (t.next_waypoint + 1 >= t.route_poses.size() &&
      (odom.position - goal.position).norm() < config_.waypoint_tolerance) {
    if (t.returning) {
      t.phase = core::TaskPhase::kDone;
      robot_.stop();
      return;
    }
    begin_inspection(out, odom);
    return;
  }
  const core::PoseSequence reference(
      t.route_poses.begin() + static_cast<std::ptrdiff_t>(t.next_waypoint - 1),
      t.route_poses.end());
  robot_.command_velocity(controller_.solve(odom, reference, config_.navigation_speed, nullptr));
  trace_.reference = reference.size() > 1 ? reference[1] : reference.front();
  if (!t.returning) emit_progress(out, odom);
}

void MissionExecutor::begin_inspection(ExecutorOutput& out, const Odometry& odom) {
  internal::Task& t = *task_;
  t.last_map_update_s = -std::numeric_limits<double>::infinity();
  update_current_map(odom);  // the freshest M_C for isCollisionFree
  std::vector<std::size_t> all(t.assignment.view_plan.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  t.phase = core::TaskPhase::kInspecting;
  t.progress_s = odom.stamp_s;
  if (!t.quality) {
    t.quality = std::make_unique<core::InspectionQuality>(core::Polygon(t.assignment.roi),
                                                          t.assignment.camera);
  }
  if (!plan_views(out, odom, all)) return;
  inspect(out, odom);
}

bool MissionExecutor::plan_views(ExecutorOutput& out, const Odometry& odom,
                                 const std::vector<std::size_t>& plan_indices) {
  internal::Task& t = *task_;
  const core::Assignment& a = t.assignment;
  core::PoseSequence input;
  for (const std::size_t i : plan_indices) input.push_back(a.view_plan[i]);
  // A ground robot's Pi_LVP has no vertical step (METHOD.md §5.2), so a prediction can never
  // reach a pose that differs from the robot only in camera height, and the aligned
  // counterparts of CheckThreshold would sit at heights the robot does not hold. The agent
  // therefore inspects at one camera height per task - the median of the plan's (already
  // clamped) heights, commanded throughout and repaired at - and poses that differ only in
  // height are visited together.
  if (is_ground(robot_.limits())) {
    if (!t.camera_z) {
      std::vector<double> heights;
      for (const auto& p : input) heights.push_back(p.position.z());
      std::nth_element(heights.begin(), heights.begin() + heights.size() / 2, heights.end());
      t.camera_z = heights[heights.size() / 2];
      if (const auto floor = body_point(odom.position)) {
        t.camera_z = std::clamp(*t.camera_z, floor->z() + robot_.limits().camera_z_min,
                                floor->z() + robot_.limits().camera_z_max);
      }
    }
    for (auto& p : input) p.position.z() = *t.camera_z;
  }
  // With the body grown by the sweep's reach (and half a voxel: the checker measures to voxel
  // centres): a pose nearer a surface would never be commandable.
  core::Path region = core::positions(input);
  region.push_back(odom.position);
  const mapping::RepairResult repaired =
      mapping::update_plan(input, -t.view_direction, a.camera.d_view(),
                           reach_checker(region, kSweepReach + 0.5 * t.current.resolution()));
  t.detour_to.reset();
  std::vector<std::size_t> kept;  // plan index of each repaired pose
  for (const auto& d : repaired.details) {
    const std::size_t index = plan_indices[d.index];
    if (d.fix != mapping::PoseFix::kDropped) kept.push_back(index);
    if (d.fix == mapping::PoseFix::kUnchanged) continue;
    t.repairs.push_back(
        PoseRepairNote{index, d.fix == mapping::PoseFix::kDropped, d.moved_m,
                       d.fix == mapping::PoseFix::kDropped
                           ? d.reason + " in the current map"
                           : "moved " + std::to_string(d.moved_m) + " m out of collision"});
  }
  if (repaired.poses.empty()) {
    out.append(t.views_visited > 0 ? finish(core::ResultStatus::kCompleted, drop_reason())
                                   : finish(core::ResultStatus::kFailed,
                                            "every view pose is in collision in the current map"));
    return false;
  }
  core::PoseSequence poses = repaired.poses;
  if (is_ground(robot_.limits())) {
    for (auto& p : poses) p.position.z() = *t.camera_z;
  }
  core::TourOptions tour_options;
  tour_options.seed = config_.seed;
  tour_options.max_iterations = 200'000;
  const core::Tour tour =
      core::plan_visiting_tour(odom.position, core::positions(poses), tour_options);
  t.tour.clear();
  t.tour_plan_index.clear();
  for (const std::size_t i : tour.order) {
    t.tour.push_back(poses[i]);
    t.tour_plan_index.push_back(kept[i]);
  }
  core::AdaptiveOptions options;
  options.horizon = a.horizon;
  options.deviation_threshold = a.deviation_threshold;
  options.visit_tolerance = config_.visit_tolerance;
  t.planner = std::make_unique<core::AdaptivePlanner>(t.tour, a.camera, robot_.limits(),
                                                      t.view_direction, options);
  t.visited_before = t.views_visited;
  controller_.reset();
  return true;
}

std::string MissionExecutor::drop_reason() const {
  const internal::Task& t = *task_;
  std::vector<std::pair<std::string, std::string>> groups;  // (why, "#i #j") in first order
  std::size_t dropped = 0;
  for (const auto& n : t.repairs) {
    if (!n.dropped) continue;
    ++dropped;
    auto it = std::find_if(groups.begin(), groups.end(),
                           [&](const auto& g) { return g.first == n.reason; });
    if (it == groups.end()) it = groups.insert(groups.end(), {n.reason, ""});
    it->second += (it->second.empty() ? "#" : " #") + std::to_string(n.index);
  }
  if (dropped == 0) return {};
  std::string reason = std::to_string(t.views_visited) + " of " +
                       std::to_string(t.assignment.view_plan.size()) + " view poses visited, " +
                       std::to_string(dropped) + " dropped:";
  for (const auto& [why, which] : groups) reason += " " + which + ": " + why + ";";
  // The wire carries at most 1024 bytes of reason (every index is in `repairs()`).
  constexpr std::size_t kMaxReason = 1000;
  if (reason.size() > kMaxReason) reason = reason.substr(0, kMaxReason - 3) + "...";
  return reason;
}

void MissionExecutor::drop_next(ExecutorOutput& out, const Odometry& odom, core::DropReason cause,
                                std::string reason) {
  internal::Task& t = *task_;
  const core::Vec3 at = t.tour[t.planner->progress()].position;
  t.progress_s = odom.stamp_s;
  t.held_s = 0.0;
  // The poses the robot would visit together with it (ground: those differing only in
  // height) share its fate.
  std::vector<std::size_t> rest;
  const std::vector<bool>& visited = t.planner->visited();
  for (std::size_t i = 0; i < t.tour.size(); ++i) {
    if (visited[i]) continue;
    if ((t.tour[i].position - at).norm() < config_.visit_tolerance) {
      t.repairs.push_back(PoseRepairNote{t.tour_plan_index[i], true, 0.0, reason, cause});
    } else {
      rest.push_back(t.tour_plan_index[i]);
    }
  }
  robot_.stop();
  if (rest.empty()) {
    out.append(t.views_visited > 0 ? finish(core::ResultStatus::kCompleted, drop_reason())
                                   : finish(core::ResultStatus::kFailed,
                                            "no view pose reachable: " + drop_reason()));
    return;
  }
  (void)plan_views(out, odom, rest);
}

void MissionExecutor::inspect(ExecutorOutput& out, const Odometry& odom) {
  internal::Task& t = *task_;
  const bool ground = is_ground(robot_.limits());
  if (const auto scan = robot_.latest_scan(); scan && scan->sequence != t.cloud_sequence) {
    t.cloud = std::make_unique<core::KdTreeCloud>(scan->points);
    t.cloud_sequence = scan->sequence;
  }
  if (!t.cloud) {
    robot_.stop();
    return;
  }
  if (ground) {
    if (const auto floor = body_point(odom.position)) t.feet_z = floor->z();
  }
  const core::TickResult r = t.planner->tick(odom.pose(), t.feet_z, *t.cloud);
  if (t.visited_before + r.views_visited > t.views_visited) {
    t.progress_s = odom.stamp_s;
    t.held_s = 0.0;
  }
  t.views_visited = t.visited_before + r.views_visited;
  const bool baseline = config_.mode == AgentMode::kBaseline;
  t.mode = baseline ? core::TrackingMode::kGlobal : r.mode;
  t.gamma_s = r.gamma_s;
  t.rmse_before = r.rmse_before;
  t.rmse_after = r.rmse_after;
  ++t.inspect_ticks;
  if (t.mode == core::TrackingMode::kAdaptive) ++t.adaptive_ticks;

  t.taking_view = !t.detour_to;
  if (const auto depth = robot_.latest_depth(); depth && depth->sequence != t.depth_sequence) {
    t.depth_sequence = depth->sequence;
    const core::DepthImage image = internal::to_core(*depth);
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
  if (r.complete) {
    out.append(finish(core::ResultStatus::kCompleted, drop_reason()));
    return;
  }
  // A pose the robot cannot get to safely is dropped with its reason, and the tour goes on.
  if (odom.stamp_s - t.progress_s > config_.stall_timeout_s) {
    drop_next(out, odom, core::DropReason::kNoProgress,
              "no progress toward it for " + one_decimal(config_.stall_timeout_s) + " s");
    return;
  }

  // A detour ends at its pose (visited), or when the pose turns out not commandable (repaired
  // below, over the newest sweep).
  if (t.detour_to && (t.planner->visited()[*t.detour_to] || !commandable(t.tour[*t.detour_to]))) {
    t.detour_to.reset();
  }
  if (t.detour_to) {
    follow_detour(out, odom);
    return;
  }

  // The first pose of the chosen path goes to the tracker (METHOD.md §5.7); never a pose in
  // collision in M_C: else the next tour pose, else a detour to it, else hold.
  std::optional<core::ViewPose> target;
  const core::PoseSequence& chosen = baseline ? r.global_segment : r.path;
  if (!chosen.empty()) target = chosen.front();
  if (target && ground) target->position.z() = t.tour.front().position.z();  // one height
  // Clear = commandable and a free straight line to it in M_C: the inside of a new object is
  // free in M_C (its prior M_H had nothing there and the scans only see its surface), so a
  // pose deep inside it can be commandable.
  const auto here = body_point(odom.position);
  const auto clear = [&](const core::ViewPose& p) {
    if (!commandable(p)) return false;
    const auto there = body_point(p.position);
    if (!here) return true;
    if (!there) return false;
    const core::Path line{*here, *there};
    return !checker_for(line).first_blocked_segment(line);
  };
  if (target && !clear(*target)) target.reset();
  if (!target && !r.global_segment.empty()) {
    const core::ViewPose& next = r.global_segment.front();
    if (clear(next)) {
      target = next;
    } else if (commandable(next) && t.detour_planned_at_s != t.last_map_update_s) {
      // Only the way to it is blocked (a new object in between): a route around over M_C.
      t.detour_planned_at_s = t.last_map_update_s;
      const RouteAttempt detour = plan_detour(odom, next);
      if (detour.outcome == RouteOutcome::kRetry) {
        robot_.stop();  // tried again at the next map update
        return;
      }
      if (detour.outcome == RouteOutcome::kNoRoute) {
        drop_next(out, odom, core::DropReason::kUnreachable,
                  "no collision-free route in the current map: " + detour.reason);
        return;
      }
      t.detour_to = r.segment_indices.front();
      follow_detour(out, odom);
      return;
    }
  }
  if (!target) {
    // What the robot sees has changed since UpdatePlan: with the newest sweep in M_C, repair
    // the poses still to visit and plan a new tour (once per map update; else hold).
    robot_.stop();
    t.held_s += 1.0 / config_.tick_hz;
    if (t.held_s > config_.hold_timeout_s) {
      const core::ViewPose& next = t.tour[t.planner->progress()];
      const bool valid = mapping::pose_valid(next, checker_for({next.position}));
      drop_next(out, odom, valid ? core::DropReason::kUnreachable : core::DropReason::kInCollision,
                (valid ? "not reachable safely: it and its repairs stay within the body's reach of "
                         "the LiDAR sweep"
                       : "in collision in the current map, and so are its repairs") +
                    std::string(" (held ") + one_decimal(config_.hold_timeout_s) + " s)");
      return;
    }
    if (t.repaired_at_s == t.last_map_update_s) return;
    t.last_map_update_s = -std::numeric_limits<double>::infinity();
    update_current_map(odom);
    t.repaired_at_s = t.last_map_update_s;
    std::vector<std::size_t> unvisited;
    const std::vector<bool>& visited = t.planner->visited();
    for (std::size_t i = 0; i < t.tour.size(); ++i) {
      if (!visited[i]) unvisited.push_back(t.tour_plan_index[i]);
    }
    (void)plan_views(out, odom, unvisited);
    return;
  }
  const core::PoseSequence safe{*target};
  robot_.command_velocity(
      controller_.solve(odom, safe, config_.inspection_speed, sweep_obstacles()));
  trace_.mode = t.mode;
  trace_.reference = safe.front();
}

bool MissionExecutor::commandable(const core::ViewPose& p) {
  const internal::Task& t = *task_;
  if (!mapping::pose_valid(p, checker_for({p.position}))) return false;
  core::PointFilter body;
  body.max_range = robot_.limits().radius + kSweepReach;
  if (!is_ground(robot_.limits())) return !t.cloud->nearest(p.position, body);
  body.min_z = t.feet_z + 0.2;
  const core::Vec3 mid(p.position.x(), p.position.y(), 0.5 * (p.position.z() + t.feet_z));
  return !t.cloud->nearest(p.position, body) && !t.cloud->nearest(mid, body);
}

ObstacleQuery MissionExecutor::sweep_obstacles() const {
  const internal::Task& t = *task_;
  core::PointFilter filter;
  filter.max_range = robot_.limits().radius + config_.tracking.clearance + 0.3;
  if (is_ground(robot_.limits())) filter.min_z = t.feet_z + 0.25;
  const core::KdTreeCloud* cloud = t.cloud.get();
  return [cloud, filter](const core::Vec3& p) -> std::optional<core::Vec3> {
    const auto n = cloud->nearest(p, filter);
    if (!n) return std::nullopt;
    return n->point;
  };
}

MissionExecutor::RouteAttempt MissionExecutor::plan_detour(const Odometry& odom,
                                                           core::ViewPose goal) {
  internal::Task& t = *task_;
  if (is_ground(robot_.limits())) t.camera_height = goal.position.z() - t.feet_z;
  // Grown by the sweep's reach only, to keep narrow passages open: each waypoint is checked
  // against the sweep before it is commanded.
  return plan_route(odom.position, goal, reach_checker({odom.position, goal.position}, kSweepReach),
                    kDetourSpacing);
}

void MissionExecutor::follow_detour(ExecutorOutput& out, const Odometry& odom) {
  internal::Task& t = *task_;
  // The pieces ahead free in M_C and the next waypoint commandable; else re-plan from here
  // over the newest sweep (once per map update; else hold).
  const core::Path ahead = advance_route(odom);
  const core::ViewPose& waypoint = t.route_poses[std::min(t.next_waypoint, t.route.size() - 1)];
  if (checker_for(ahead).first_blocked_segment(ahead) || !commandable(waypoint)) {
    robot_.stop();
    if (t.detour_planned_at_s == t.last_map_update_s) {
      t.held_s += 1.0 / config_.tick_hz;
      if (t.held_s > config_.hold_timeout_s) {
        drop_next(
            out, odom, core::DropReason::kUnreachable,
            "no collision-free route in the current map: the route around stayed blocked (held " +
                one_decimal(config_.hold_timeout_s) + " s)");
      }
      return;
    }
    t.last_map_update_s = -std::numeric_limits<double>::infinity();
    update_current_map(odom);
    t.detour_planned_at_s = t.last_map_update_s;
    const RouteAttempt detour = plan_detour(odom, t.route_poses.back());
    if (detour.outcome == RouteOutcome::kNoRoute) {
      drop_next(out, odom, core::DropReason::kUnreachable,
                "no collision-free route in the current map: " + detour.reason);
    }
    return;  // a new route is checked like the old one from the next tick; else tried again
  }
  const core::PoseSequence reference(
      t.route_poses.begin() + static_cast<std::ptrdiff_t>(t.next_waypoint - 1),
      t.route_poses.end());
  robot_.command_velocity(
      controller_.solve(odom, reference, config_.inspection_speed, sweep_obstacles()));
  trace_.mode = t.mode;
  trace_.reference = reference.size() > 1 ? reference[1] : reference.front();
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
  s.views_visited = static_cast<std::uint32_t>(t.views_visited);
  s.views_planned = static_cast<std::uint32_t>(t.assignment.view_plan.size());
  s.path_length = t.path_length;
  s.views_dropped = static_cast<std::uint32_t>(
      std::count_if(t.repairs.begin(), t.repairs.end(), [](const auto& n) { return n.dropped; }));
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
  r.views_visited = static_cast<std::uint32_t>(t.views_visited);
  r.views_planned = static_cast<std::uint32_t>(t.assignment.view_plan.size());
  r.mean_utility = t.utility_count > 0 ? t.utility_sum / double(t.utility_count) : kNaN;
  r.min_utility = t.utility_count > 0 ? t.utility_min : kNaN;
  r.rms_distance_error =
      t.error_count > 0 ? std::sqrt(t.error_sq_sum / double(t.error_count)) : kNaN;
  r.adaptive_share = t.inspect_ticks > 0 ? double(t.adaptive_ticks) / double(t.inspect_ticks) : 0.0;
  r.dropped = dropped_views(t.repairs);
  r.views_dropped = static_cast<std::uint32_t>(r.dropped.size());
  const bool viewed = t.quality && !t.quality->views().empty();
  r.coverage_at_spec = viewed ? t.quality->coverage() : kNaN;
  r.mean_gsd_mm = viewed ? t.quality->mean_gsd_mm() : kNaN;
  r.max_gsd_mm = viewed ? t.quality->max_gsd_mm() : kNaN;
  const core::DistanceErrorPhases phases = core::split_distance_error(t.errors);
  r.settle_time_s = phases.settle_time_s;
  r.steady_rms_error = phases.steady_rms;
  out.result = std::move(r);
  out.observed_map = t.current.to_blob(
      core::observed_map_id({t.assignment.map_id, config_.robot_id, t.assignment.assignment_id}),
      t.assignment.map_version);
  return out;
}

}  // namespace adit::agent
