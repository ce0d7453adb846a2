#include "wire_limits.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace adit::wire::internal {

namespace {

void bounded(const std::string& s, std::size_t bound, const char* field) {
  if (s.size() > bound) {
    throw std::invalid_argument(std::string(field) + " has " + std::to_string(s.size()) +
                                " bytes; at most " + std::to_string(bound) + " fit the wire");
  }
}

void id(const std::string& s, const char* field) {
  if (s.empty()) throw std::invalid_argument(std::string(field) + " must not be empty");
  bounded(s, kIdBound, field);
}

void finite(const core::Vec3& v, const char* field) {
  if (!v.allFinite()) throw std::invalid_argument(std::string(field) + " must be finite");
}

void finite(const core::ViewPose& p, const char* field) {
  finite(p.position, field);
  if (!std::isfinite(p.yaw))
    throw std::invalid_argument(std::string(field) + ".yaw must be finite");
}

}  // namespace

void check_fits(const core::RobotInfo& v) {
  id(v.robot_id, "RobotInfo.robot_id");
  bounded(v.sensors, kTextBound, "RobotInfo.sensors");
  bounded(v.software_version, kIdBound, "RobotInfo.software_version");
}

void check_fits(const core::RobotState& v) {
  id(v.robot_id, "RobotState.robot_id");
  bounded(v.assignment_id, kIdBound, "RobotState.assignment_id");
  finite(v.pose, "RobotState.pose");
}

void check_fits(const core::Assignment& v) {
  id(v.robot_id, "Assignment.robot_id");
  id(v.assignment_id, "Assignment.assignment_id");
  bounded(v.task_name, kTextBound, "Assignment.task_name");
  bounded(v.map_id, kIdBound, "Assignment.map_id");
  if (v.roi.size() > kMaxRoiVertices) {
    throw std::invalid_argument("Assignment.roi has " + std::to_string(v.roi.size()) +
                                " vertices; at most " + std::to_string(kMaxRoiVertices));
  }
  if (v.view_plan.size() > kMaxViewPoses) {
    throw std::invalid_argument("Assignment.view_plan has " + std::to_string(v.view_plan.size()) +
                                " poses; at most " + std::to_string(kMaxViewPoses));
  }
}

void check_fits(const core::ProgressSample& v) {
  id(v.robot_id, "ProgressSample.robot_id");
  bounded(v.assignment_id, kIdBound, "ProgressSample.assignment_id");
}

void check_fits(const core::TaskResult& v) {
  id(v.robot_id, "TaskResult.robot_id");
  id(v.assignment_id, "TaskResult.assignment_id");
  bounded(v.reason, kTextBound, "TaskResult.reason");
  check_dropped_views_fit(v.dropped.size());
  for (const auto& d : v.dropped) bounded(d.detail, kDetailBound, "TaskResult.dropped.detail");
  core::check_dropped_views(v);
}

void check_dropped_views_fit(std::size_t entries) {
  if (entries > kMaxDroppedViews) {
    throw std::invalid_argument("TaskResult.dropped has " + std::to_string(entries) +
                                " entries; at most " + std::to_string(kMaxDroppedViews));
  }
}

void check_fits(const core::Command& v) { id(v.robot_id, "Command.robot_id"); }

void check_fits(const core::CommandAck& v) {
  id(v.robot_id, "CommandAck.robot_id");
  bounded(v.assignment_id, kIdBound, "CommandAck.assignment_id");
  bounded(v.message, kTextBound, "CommandAck.message");
}

}  // namespace adit::wire::internal
