#include "convert.hpp"

#include "wire_limits.hpp"

#include <stdexcept>
#include <string>
#include <utility>

namespace adit::wire::internal {

namespace {

// Enums: the IDL and core enumerators are listed in the same order; a received value past
// the last one is rejected (a newer peer or a corrupt sample).
template <class Core, class Idl>
Core enum_from(Idl v, Core last, const char* field) {
  const auto raw = static_cast<std::uint32_t>(v);
  if (raw > static_cast<std::uint32_t>(last)) {
    throw std::invalid_argument(std::string(field) + ": unknown value " + std::to_string(raw));
  }
  return static_cast<Core>(raw);
}

template <class Idl, class Core>
Idl enum_to(Core v) {
  return static_cast<Idl>(static_cast<std::uint32_t>(v));
}

msg::Vec3 vec(const core::Vec3& v) {
  msg::Vec3 m;
  m.x(v.x());
  m.y(v.y());
  m.z(v.z());
  return m;
}

core::Vec3 vec(const msg::Vec3& m) { return {m.x(), m.y(), m.z()}; }

msg::ViewPose pose(const core::ViewPose& p) {
  msg::ViewPose m;
  m.position(vec(p.position));
  m.yaw(p.yaw);
  return m;
}

core::ViewPose pose(const msg::ViewPose& m) {
  core::ViewPose p;
  p.position = vec(m.position());
  p.yaw = m.yaw();
  return p;
}

msg::PlatformLimits limits(const core::PlatformLimits& l) {
  msg::PlatformLimits m;
  m.kind(enum_to<msg::PlatformKind>(l.kind));
  m.camera_z_min(l.camera_z_min);
  m.camera_z_max(l.camera_z_max);
  m.max_speed(l.max_speed);
  m.max_accel(l.max_accel);
  m.max_yaw_rate(l.max_yaw_rate);
  m.radius(l.radius);
  m.height(l.height);
  return m;
}

core::PlatformLimits limits(const msg::PlatformLimits& m) {
  core::PlatformLimits l;
  l.kind = enum_from(m.kind(), core::PlatformKind::kAerial, "PlatformLimits.kind");
  l.camera_z_min = m.camera_z_min();
  l.camera_z_max = m.camera_z_max();
  l.max_speed = m.max_speed();
  l.max_accel = m.max_accel();
  l.max_yaw_rate = m.max_yaw_rate();
  l.radius = m.radius();
  l.height = m.height();
  return l;
}

core::TaskPhase phase(msg::TaskPhase v) { return enum_from(v, core::TaskPhase::kDone, "phase"); }

core::TrackingMode mode(msg::TrackingMode v) {
  return enum_from(v, core::TrackingMode::kAdaptive, "mode");
}

}  // namespace

msg::RobotInfo to_idl(const core::RobotInfo& v) {
  check_fits(v);
  msg::RobotInfo m;
  m.robot_id(v.robot_id);
  m.limits(limits(v.limits));
  m.sensors(v.sensors);
  m.software_version(v.software_version);
  return m;
}

core::RobotInfo from_idl(const msg::RobotInfo& m) {
  core::RobotInfo v;
  v.robot_id = m.robot_id();
  v.limits = limits(m.limits());
  v.sensors = m.sensors();
  v.software_version = m.software_version();
  v.validate();
  return v;
}

msg::RobotState to_idl(const core::RobotState& v) {
  check_fits(v);
  msg::RobotState m;
  m.robot_id(v.robot_id);
  m.stamp_s(v.stamp_s);
  m.pose(pose(v.pose));
  m.phase(enum_to<msg::TaskPhase>(v.phase));
  m.mode(enum_to<msg::TrackingMode>(v.mode));
  m.battery(v.battery);
  m.assignment_id(v.assignment_id);
  m.epoch(v.epoch);
  return m;
}

core::RobotState from_idl(const msg::RobotState& m) {
  core::RobotState v;
  v.robot_id = m.robot_id();
  v.stamp_s = m.stamp_s();
  v.pose = pose(m.pose());
  v.phase = phase(m.phase());
  v.mode = mode(m.mode());
  v.battery = m.battery();
  v.assignment_id = m.assignment_id();
  v.epoch = m.epoch();
  v.validate();
  return v;
}

msg::Assignment to_idl(const core::Assignment& v) {
  check_fits(v);
  msg::Assignment m;
  m.robot_id(v.robot_id);
  m.assignment_id(v.assignment_id);
  m.epoch(v.epoch);
  m.task_id(v.task_id);
  m.task_name(v.task_name);
  m.map_id(v.map_id);
  m.map_version(v.map_version);
  m.roi().reserve(v.roi.size());
  for (const auto& p : v.roi) m.roi().push_back(vec(p));
  msg::CameraModel cam;
  cam.alpha_deg(v.camera.alpha_deg());
  cam.beta_deg(v.camera.beta_deg());
  cam.d_view(v.camera.d_view());
  cam.gamma_h(v.camera.gamma_h());
  cam.gamma_v(v.camera.gamma_v());
  m.camera(cam);
  m.view_plan().reserve(v.view_plan.size());
  for (const auto& p : v.view_plan) m.view_plan().push_back(pose(p));
  m.deviation_threshold(v.deviation_threshold);
  m.horizon(v.horizon);
  m.revoked(v.revoked);
  return m;
}

core::Assignment from_idl(const msg::Assignment& m) {
  core::Assignment v;
  v.robot_id = m.robot_id();
  v.assignment_id = m.assignment_id();
  v.epoch = m.epoch();
  v.task_id = m.task_id();
  v.task_name = m.task_name();
  v.map_id = m.map_id();
  v.map_version = m.map_version();
  v.roi.reserve(m.roi().size());
  for (const auto& p : m.roi()) v.roi.push_back(vec(p));
  const auto& c = m.camera();
  v.camera = core::CameraModel(c.alpha_deg(), c.beta_deg(), c.d_view(), c.gamma_h(), c.gamma_v());
  v.view_plan.reserve(m.view_plan().size());
  for (const auto& p : m.view_plan()) v.view_plan.push_back(pose(p));
  v.deviation_threshold = m.deviation_threshold();
  v.horizon = m.horizon();
  v.revoked = m.revoked();
  v.validate();
  return v;
}

msg::Progress to_idl(const core::ProgressSample& v) {
  check_fits(v);
  msg::Progress m;
  m.robot_id(v.robot_id);
  m.assignment_id(v.assignment_id);
  m.epoch(v.epoch);
  m.seq(v.seq);
  m.stamp_s(v.stamp_s);
  m.phase(enum_to<msg::TaskPhase>(v.phase));
  m.pose(pose(v.pose));
  m.mode(enum_to<msg::TrackingMode>(v.mode));
  m.gamma_s(v.gamma_s);
  m.viewing_distance(v.viewing_distance);
  m.viewing_distance_error(v.viewing_distance_error);
  m.utility(v.utility);
  m.rmse_before(v.rmse_before);
  m.rmse_after(v.rmse_after);
  m.views_visited(v.views_visited);
  m.views_planned(v.views_planned);
  m.path_length(v.path_length);
  m.views_dropped(v.views_dropped);
  m.taking_view(v.taking_view);
  m.coverage(v.coverage);
  m.gsd_mm(v.gsd_mm);
  return m;
}

core::ProgressSample from_idl(const msg::Progress& m) {
  core::ProgressSample v;
  v.robot_id = m.robot_id();
  v.assignment_id = m.assignment_id();
  v.epoch = m.epoch();
  v.seq = m.seq();
  v.stamp_s = m.stamp_s();
  v.phase = phase(m.phase());
  v.pose = pose(m.pose());
  v.mode = mode(m.mode());
  v.gamma_s = m.gamma_s();
  v.viewing_distance = m.viewing_distance();
  v.viewing_distance_error = m.viewing_distance_error();
  v.utility = m.utility();
  v.rmse_before = m.rmse_before();
  v.rmse_after = m.rmse_after();
  v.views_visited = m.views_visited();
  v.views_planned = m.views_planned();
  v.path_length = m.path_length();
  v.views_dropped = m.views_dropped();
  v.taking_view = m.taking_view();
  v.coverage = m.coverage();
  v.gsd_mm = m.gsd_mm();
  v.validate();
  return v;
}

msg::TaskResult to_idl(const core::TaskResult& v) {
  check_fits(v);
  msg::TaskResult m;
  m.robot_id(v.robot_id);
  m.assignment_id(v.assignment_id);
  m.epoch(v.epoch);
  m.task_id(v.task_id);
  m.status(enum_to<msg::ResultStatus>(v.status));
  m.reason(v.reason);
  m.duration_s(v.duration_s);
  m.path_length(v.path_length);
  m.views_visited(v.views_visited);
  m.views_planned(v.views_planned);
  m.mean_utility(v.mean_utility);
  m.min_utility(v.min_utility);
  m.rms_distance_error(v.rms_distance_error);
  m.adaptive_share(v.adaptive_share);
  m.views_dropped(v.views_dropped);
  m.dropped().reserve(v.dropped.size());
  for (const auto& d : v.dropped) {
    msg::DroppedView w;
    w.plan_index(d.plan_index);
    w.reason(enum_to<msg::DropReason>(d.reason));
    w.detail(d.detail);
    m.dropped().push_back(std::move(w));
  }
  m.coverage_at_spec(v.coverage_at_spec);
  m.mean_gsd_mm(v.mean_gsd_mm);
  m.max_gsd_mm(v.max_gsd_mm);
  m.settle_time_s(v.settle_time_s);
  m.steady_rms_error(v.steady_rms_error);
  return m;
}

core::TaskResult from_idl(const msg::TaskResult& m) {
  core::TaskResult v;
  v.robot_id = m.robot_id();
  v.assignment_id = m.assignment_id();
  v.epoch = m.epoch();
  v.task_id = m.task_id();
  v.status = enum_from(m.status(), core::ResultStatus::kRefused, "TaskResult.status");
  v.reason = m.reason();
  v.duration_s = m.duration_s();
  v.path_length = m.path_length();
  v.views_visited = m.views_visited();
  v.views_planned = m.views_planned();
  v.mean_utility = m.mean_utility();
  v.min_utility = m.min_utility();
  v.rms_distance_error = m.rms_distance_error();
  v.adaptive_share = m.adaptive_share();
  v.views_dropped = m.views_dropped();
  check_dropped_views_fit(m.dropped().size());
  v.dropped.reserve(m.dropped().size());
  for (std::size_t i = 0; i < m.dropped().size(); ++i) {
    const msg::DroppedView& w = m.dropped()[i];
    const std::string field = "TaskResult.dropped[" + std::to_string(i) + "].reason";
    v.dropped.push_back(core::DroppedView{
        w.plan_index(), enum_from(w.reason(), core::DropReason::kOther, field.c_str()),
        w.detail().to_string()});
  }
  v.coverage_at_spec = m.coverage_at_spec();
  v.mean_gsd_mm = m.mean_gsd_mm();
  v.max_gsd_mm = m.max_gsd_mm();
  v.settle_time_s = m.settle_time_s();
  v.steady_rms_error = m.steady_rms_error();
  v.validate();
  return v;
}

msg::Command to_idl(const core::Command& v) {
  check_fits(v);
  msg::Command m;
  m.robot_id(v.robot_id);
  m.command_id(v.command_id);
  m.kind(enum_to<msg::CommandKind>(v.kind));
  m.epoch(v.epoch);
  return m;
}

core::Command from_idl(const msg::Command& m) {
  core::Command v;
  v.robot_id = m.robot_id();
  v.command_id = m.command_id();
  v.kind = enum_from(m.kind(), core::CommandKind::kReturnHome, "Command.kind");
  v.epoch = m.epoch();
  v.validate();
  return v;
}

msg::CommandAck to_idl(const core::CommandAck& v) {
  check_fits(v);
  msg::CommandAck m;
  m.robot_id(v.robot_id);
  m.command_id(v.command_id);
  m.assignment_id(v.assignment_id);
  m.code(enum_to<msg::ErrorCode>(v.code));
  m.message(v.message);
  return m;
}

core::CommandAck from_idl(const msg::CommandAck& m) {
  core::CommandAck v;
  v.robot_id = m.robot_id();
  v.command_id = m.command_id();
  v.assignment_id = m.assignment_id();
  v.code = enum_from(m.code(), core::ErrorCode::kInternal, "CommandAck.code");
  v.message = m.message();
  v.validate();
  return v;
}

msg::MapChunk to_idl(const MapChunk& v) {
  if (v.sender_id.size() > kIdBound || v.map_id.size() > kIdBound ||
      v.format.size() > kFormatBound || v.bytes.size() > BusOptions::kMaxChunkBytes) {
    throw std::invalid_argument(
        "MapChunk: sender_id/map_id over 64 bytes, format over 16 "
        "bytes or more than 1 MiB of bytes");
  }
  msg::MapChunk m;
  m.sender_id(v.sender_id);
  m.map_id(v.map_id);
  m.index(v.index);
  m.version(v.version);
  m.count(v.count);
  m.offset(v.offset);
  m.total_size(v.total_size);
  m.checksum(v.checksum);
  m.format(v.format);
  m.bytes(v.bytes);
  return m;
}

MapChunk from_idl(msg::MapChunk&& m) {
  MapChunk v;
  v.sender_id = m.sender_id();
  v.map_id = m.map_id();
  v.index = m.index();
  v.version = m.version();
  v.count = m.count();
  v.offset = m.offset();
  v.total_size = m.total_size();
  v.checksum = m.checksum();
  v.format = m.format();
  v.bytes = std::move(m.bytes());
  return v;
}

msg::MapRequest to_idl(const MapRequest& v) {
  msg::MapRequest m;
  m.requester_id(v.requester_id);
  m.sender_id(v.sender_id);
  m.map_id(v.map_id);
  m.version(v.version);
  m.missing(v.missing);
  return m;
}

MapRequest from_idl(const msg::MapRequest& m) {
  MapRequest v;
  v.requester_id = m.requester_id();
  v.sender_id = m.sender_id();
  v.map_id = m.map_id();
  v.version = m.version();
  v.missing = m.missing();
  return v;
}

}  // namespace adit::wire::internal
