#include "adit/storage/records.hpp"

#include "store_impl.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace adit::storage {

std::string_view to_string(Outcome v) {
  switch (v) {
    case Outcome::kOk: return "ok";
    case Outcome::kNotFound: return "not_found";
    case Outcome::kConflict: return "conflict";
    case Outcome::kStaleEpoch: return "stale_epoch";
    case Outcome::kTooLarge: return "too_large";
  }
  return "unknown";
}

std::string_view to_string(TaskStatus v) {
  switch (v) {
    case TaskStatus::kActive: return "active";
    case TaskStatus::kSuspended: return "suspended";
    case TaskStatus::kRetired: return "retired";
  }
  return "unknown";
}

std::string_view to_string(MissionStatus v) {
  switch (v) {
    case MissionStatus::kPlanned: return "planned";
    case MissionStatus::kRunning: return "running";
    case MissionStatus::kCompleted: return "completed";
    case MissionStatus::kAborted: return "aborted";
    case MissionStatus::kFailed: return "failed";
  }
  return "unknown";
}

std::string_view to_string(AssignmentStatus v) {
  switch (v) {
    case AssignmentStatus::kPending: return "pending";
    case AssignmentStatus::kActive: return "active";
    case AssignmentStatus::kCompleted: return "completed";
    case AssignmentStatus::kUnreachable: return "unreachable";
    case AssignmentStatus::kAborted: return "aborted";
    case AssignmentStatus::kFailed: return "failed";
    case AssignmentStatus::kRefused: return "refused";
    case AssignmentStatus::kRevoked: return "revoked";
  }
  return "unknown";
}

AssignmentStatus assignment_status_of(core::ResultStatus status) {
  switch (status) {
    case core::ResultStatus::kCompleted: return AssignmentStatus::kCompleted;
    case core::ResultStatus::kUnreachable: return AssignmentStatus::kUnreachable;
    case core::ResultStatus::kAborted: return AssignmentStatus::kAborted;
    case core::ResultStatus::kFailed: return AssignmentStatus::kFailed;
    case core::ResultStatus::kRefused: return AssignmentStatus::kRefused;
  }
  return AssignmentStatus::kFailed;
}

void internal::check_times(double from_s, double to_s, std::string_view what) {
  if (std::isnan(from_s) || std::isnan(to_s) || from_s > to_s) {
    throw std::invalid_argument(std::string(what) + ": from_s must not be NaN or after to_s (got " +
                                std::to_string(from_s) + ", " + std::to_string(to_s) + ")");
  }
}

SpatialQuery::SpatialQuery(const Box& bounds, std::optional<double> radius, double from_s,
                           double to_s)
    : bounds_(bounds), radius_(radius), from_s_(from_s), to_s_(to_s) {}

SpatialQuery SpatialQuery::in_box(const Box& box, double from_s, double to_s) {
  core::require_finite(box.min, "SpatialQuery box.min");
  core::require_finite(box.max, "SpatialQuery box.max");
  if ((box.min.array() > box.max.array()).any()) {
    throw std::invalid_argument("SpatialQuery box: min must not exceed max on any axis");
  }
  internal::check_times(from_s, to_s, "SpatialQuery");
  return {box, std::nullopt, from_s, to_s};
}

SpatialQuery SpatialQuery::near(const core::Vec3& center, double radius, double from_s,
                                double to_s) {
  core::require_finite(center, "SpatialQuery center");
  if (!std::isfinite(radius) || radius <= 0.0) {
    throw std::invalid_argument("SpatialQuery radius must be finite and > 0 (got " +
                                std::to_string(radius) + ")");
  }
  internal::check_times(from_s, to_s, "SpatialQuery");
  const core::Vec3 half = core::Vec3::Constant(radius);
  return {Box{center - half, center + half}, radius, from_s, to_s};
}

}  // namespace adit::storage
