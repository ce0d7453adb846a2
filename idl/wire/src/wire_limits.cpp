#include "wire_limits.hpp"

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

}  // namespace

void check_fits(const core::RobotInfo& v) {
  v.validate();
  bounded(v.robot_id, kIdBound, "RobotInfo.robot_id");
  bounded(v.sensors, kTextBound, "RobotInfo.sensors");
  bounded(v.software_version, kIdBound, "RobotInfo.software_version");
}

void check_fits(const core::RobotState& v) {
  v.validate();
  bounded(v.robot_id, kIdBound, "RobotState.robot_id");
  bounded(v.assignment_id, kIdBound, "RobotState.assignment_id");
}

void check_fits(const core::Assignment& v) {
  v.validate();
  bounded(v.robot_id, kIdBound, "Assignment.robot_id");
  bounded(v.assignment_id, kIdBound, "Assignment.assignment_id");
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
  v.validate();
  bounded(v.robot_id, kIdBound, "ProgressSample.robot_id");
  bounded(v.assignment_id, kIdBound, "ProgressSample.assignment_id");
}

void check_fits(const core::TaskResult& v) {
  bounded(v.robot_id, kIdBound, "TaskResult.robot_id");
  bounded(v.assignment_id, kIdBound, "TaskResult.assignment_id");
  bounded(v.reason, kTextBound, "TaskResult.reason");
  check_dropped_views_fit(v.dropped.size());
  for (const auto& d : v.dropped) bounded(d.detail, kDetailBound, "TaskResult.dropped.detail");
  v.validate();
}

void check_dropped_views_fit(std::size_t entries) {
  if (entries > kMaxDroppedViews) {
    throw std::invalid_argument("TaskResult.dropped has " + std::to_string(entries) +
                                " entries; at most " + std::to_string(kMaxDroppedViews));
  }
}

void check_fits(const core::Command& v) {
  v.validate();
  bounded(v.robot_id, kIdBound, "Command.robot_id");
}

void check_fits(const core::CommandAck& v) {
  v.validate();
  bounded(v.robot_id, kIdBound, "CommandAck.robot_id");
  bounded(v.assignment_id, kIdBound, "CommandAck.assignment_id");
  bounded(v.message, kTextBound, "CommandAck.message");
}

}  // namespace adit::wire::internal
