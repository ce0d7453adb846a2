#include "adit/core/mission.hpp"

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

}  // namespace adit::core
