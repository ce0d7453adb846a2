#include "adit/core/mission.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace adit::core {

std::string_view to_string(TrackingMode v) {
  return v == TrackingMode::kGlobal ? "global" : "adaptive";
}

std::string_view to_string(TaskPhase v) {
  switch (v) {
    case TaskPhase::kIdle: return "idle";
    case TaskPhase::kNavigating: return "navigating";
    case TaskPhase::kInspecting: return "inspecting";
    case TaskPhase::kReturning: return "returning";
    case TaskPhase::kPaused: return "paused";
    case TaskPhase::kDone: return "done";
  }
  return "unknown";
}

std::string_view to_string(ResultStatus v) {
  switch (v) {
    case ResultStatus::kCompleted: return "completed";
    case ResultStatus::kUnreachable: return "unreachable";
    case ResultStatus::kAborted: return "aborted";
    case ResultStatus::kFailed: return "failed";
    case ResultStatus::kRefused: return "refused";
  }
  return "unknown";
}

std::string_view to_string(CommandKind v) {
  switch (v) {
    case CommandKind::kPause: return "pause";
    case CommandKind::kResume: return "resume";
    case CommandKind::kAbort: return "abort";
    case CommandKind::kReturnHome: return "return_home";
  }
  return "unknown";
}

std::string_view to_string(ErrorCode v) {
  switch (v) {
    case ErrorCode::kOk: return "ok";
    case ErrorCode::kInvalidArgument: return "invalid_argument";
    case ErrorCode::kStaleEpoch: return "stale_epoch";
    case ErrorCode::kUnknownMap: return "unknown_map";
    case ErrorCode::kBusy: return "busy";
    case ErrorCode::kInternal: return "internal";
  }
  return "unknown";
}

std::string_view to_string(DropReason v) {
  switch (v) {
    case DropReason::kInCollision: return "in_collision";
    case DropReason::kUnreachable: return "unreachable";
    case DropReason::kNoProgress: return "no_progress";
    case DropReason::kOther: return "other";
  }
  return "unknown";
}

namespace {

[[noreturn]] void fail(const std::string& field, const std::string& accepted, double got) {
  throw std::invalid_argument(field + " must be " + accepted + " (got " + std::to_string(got) +
                              ")");
}

void non_empty(const std::string& v, const char* field) {
  if (v.empty()) throw std::invalid_argument(std::string(field) + " must not be empty");
}

void counter(std::uint64_t v, const char* field) {
  if (v > kMaxCounter) {
    throw std::invalid_argument(std::string(field) + " is " + std::to_string(v) + "; at most " +
                                std::to_string(kMaxCounter) + " (2^63 - 1) is accepted");
  }
}

// Finite and >= 0; with `nan_allowed`, NaN too ("not measured").
void non_negative(double v, const char* field, bool nan_allowed = false) {
  if (nan_allowed && std::isnan(v)) return;
  if (!(std::isfinite(v) && v >= 0.0)) {
    fail(field, nan_allowed ? "finite and >= 0, or NaN" : "finite and >= 0", v);
  }
}

// In [0, 1]; with `nan_allowed`, NaN too.
void unit(double v, const char* field, bool nan_allowed = false) {
  if (nan_allowed && std::isnan(v)) return;
  if (!(v >= 0.0 && v <= 1.0)) fail(field, nan_allowed ? "in [0, 1] or NaN" : "in [0, 1]", v);
}

void finite(const ViewPose& p, const char* field) {
  if (!p.position.allFinite()) {
    throw std::invalid_argument(std::string(field) +
                                ".position must have finite coordinates (no NaN or infinity)");
  }
  if (!std::isfinite(p.yaw)) fail(std::string(field) + ".yaw", "finite", p.yaw);
}

}  // namespace

void RobotInfo::validate() const {
  non_empty(robot_id, "RobotInfo.robot_id");
  limits.validate();
}

void RobotState::validate() const {
  non_empty(robot_id, "RobotState.robot_id");
  non_negative(stamp_s, "RobotState.stamp_s");
  finite(pose, "RobotState.pose");
  unit(battery, "RobotState.battery");
  counter(epoch, "RobotState.epoch");
}

void Assignment::validate() const {
  non_empty(robot_id, "Assignment.robot_id");
  non_empty(assignment_id, "Assignment.assignment_id");
  counter(epoch, "Assignment.epoch");
}

void ProgressSample::validate() const {
  non_empty(robot_id, "ProgressSample.robot_id");
  non_empty(assignment_id, "ProgressSample.assignment_id");
  counter(epoch, "ProgressSample.epoch");
  counter(seq, "ProgressSample.seq");
  non_negative(stamp_s, "ProgressSample.stamp_s");
  finite(pose, "ProgressSample.pose");
  if (!(gamma_s >= 0.0 && gamma_s < 1.0)) fail("ProgressSample.gamma_s", "in [0, 1)", gamma_s);
  non_negative(viewing_distance, "ProgressSample.viewing_distance", true);
  non_negative(viewing_distance_error, "ProgressSample.viewing_distance_error", true);
  unit(utility, "ProgressSample.utility", true);
  non_negative(rmse_before, "ProgressSample.rmse_before");
  non_negative(rmse_after, "ProgressSample.rmse_after");
  non_negative(path_length, "ProgressSample.path_length");
  unit(coverage, "ProgressSample.coverage", true);
  non_negative(gsd_mm, "ProgressSample.gsd_mm", true);
}

void TaskResult::validate() const {
  non_empty(robot_id, "TaskResult.robot_id");
  non_empty(assignment_id, "TaskResult.assignment_id");
  counter(epoch, "TaskResult.epoch");
  non_negative(duration_s, "TaskResult.duration_s");
  non_negative(path_length, "TaskResult.path_length");
  unit(mean_utility, "TaskResult.mean_utility", true);
  unit(min_utility, "TaskResult.min_utility", true);
  non_negative(rms_distance_error, "TaskResult.rms_distance_error", true);
  unit(adaptive_share, "TaskResult.adaptive_share");
  unit(coverage_at_spec, "TaskResult.coverage_at_spec", true);
  non_negative(mean_gsd_mm, "TaskResult.mean_gsd_mm", true);
  non_negative(max_gsd_mm, "TaskResult.max_gsd_mm", true);
  non_negative(settle_time_s, "TaskResult.settle_time_s", true);
  non_negative(steady_rms_error, "TaskResult.steady_rms_error", true);
  check_dropped_views(*this);
}

void Command::validate() const {
  non_empty(robot_id, "Command.robot_id");
  counter(command_id, "Command.command_id");
  counter(epoch, "Command.epoch");
}

void CommandAck::validate() const {
  non_empty(robot_id, "CommandAck.robot_id");
  counter(command_id, "CommandAck.command_id");
}

void check_dropped_views(const TaskResult& r) {
  if (r.views_dropped != r.dropped.size()) {
    throw std::invalid_argument("TaskResult.views_dropped is " + std::to_string(r.views_dropped) +
                                "; it must equal the " + std::to_string(r.dropped.size()) +
                                " entries of TaskResult.dropped");
  }
  for (const auto& d : r.dropped) {
    if (static_cast<int>(d.reason) < 0 || d.reason > DropReason::kOther) {
      throw std::invalid_argument("TaskResult.dropped.reason must be a core::DropReason (got " +
                                  std::to_string(static_cast<int>(d.reason)) + ")");
    }
    if (d.plan_index >= r.views_planned) {
      throw std::invalid_argument("TaskResult.dropped.plan_index " + std::to_string(d.plan_index) +
                                  " must be below views_planned " +
                                  std::to_string(r.views_planned));
    }
  }
}

namespace {
constexpr std::string_view kObserved = "/observed/";
}  // namespace

std::string observed_map_id(const ObservedMapId& parts) {
  return parts.map_id + std::string(kObserved) + parts.robot_id + "/" + parts.assignment_id;
}

std::optional<ObservedMapId> parse_observed_map_id(std::string_view id) {
  const std::size_t at = id.rfind(kObserved);
  if (at == std::string_view::npos || at == 0) return std::nullopt;
  const std::string_view rest = id.substr(at + kObserved.size());
  const std::size_t slash = rest.find('/');
  if (slash == 0 || slash == std::string_view::npos || slash + 1 == rest.size()) {
    return std::nullopt;
  }
  return ObservedMapId{std::string(id.substr(0, at)), std::string(rest.substr(0, slash)),
                       std::string(rest.substr(slash + 1))};
}

}  // namespace adit::core
