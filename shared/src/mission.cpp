#include "adit/core/mission.hpp"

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
