#include "store_impl.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace adit::storage::internal {

static_assert(std::endian::native == std::endian::little,
              "BLOBs of doubles are stored little-endian; add byte swapping for this host");

void require_text(std::string_view value, std::string_view field) {
  if (value.empty()) throw std::invalid_argument(std::string(field) + " must not be empty");
}

std::vector<std::uint8_t> pack(std::span<const double> values) {
  std::vector<std::uint8_t> out(values.size() * sizeof(double));
  if (!values.empty()) std::memcpy(out.data(), values.data(), out.size());
  return out;
}

std::vector<double> unpack(const std::vector<std::uint8_t>& blob, std::size_t stride,
                           std::string_view what) {
  if (blob.size() % (stride * sizeof(double)) != 0) {
    throw StorageError(StorageErrorKind::kCorrupt,
                       "stored " + std::string(what) + " has " + std::to_string(blob.size()) +
                           " bytes, not a multiple of " + std::to_string(stride * 8));
  }
  std::vector<double> out(blob.size() / sizeof(double));
  if (!out.empty()) std::memcpy(out.data(), blob.data(), blob.size());
  return out;
}

std::vector<std::uint8_t> pack_points(const std::vector<core::Vec3>& points) {
  std::vector<double> v;
  v.reserve(points.size() * 3);
  for (const auto& p : points) v.insert(v.end(), {p.x(), p.y(), p.z()});
  return pack(v);
}

std::vector<core::Vec3> unpack_points(const std::vector<std::uint8_t>& blob) {
  const auto v = unpack(blob, 3, "polygon");
  std::vector<core::Vec3> out;
  for (std::size_t i = 0; i < v.size(); i += 3) out.emplace_back(v[i], v[i + 1], v[i + 2]);
  return out;
}

std::vector<std::uint8_t> pack_poses(const core::PoseSequence& poses) {
  std::vector<double> v;
  v.reserve(poses.size() * 4);
  for (const auto& p : poses) {
    v.insert(v.end(), {p.position.x(), p.position.y(), p.position.z(), p.yaw});
  }
  return pack(v);
}

core::PoseSequence unpack_poses(const std::vector<std::uint8_t>& blob) {
  const auto v = unpack(blob, 4, "view plan");
  core::PoseSequence out;
  for (std::size_t i = 0; i < v.size(); i += 4) {
    out.push_back(core::ViewPose{core::Vec3(v[i], v[i + 1], v[i + 2]), v[i + 3]});
  }
  return out;
}

std::vector<std::uint8_t> pack_boxes(const std::vector<Box>& boxes) {
  std::vector<double> v;
  v.reserve(boxes.size() * 6);
  for (const auto& b : boxes) {
    v.insert(v.end(), {b.min.x(), b.min.y(), b.min.z(), b.max.x(), b.max.y(), b.max.z()});
  }
  return pack(v);
}

std::vector<Box> unpack_boxes(const std::vector<std::uint8_t>& blob) {
  const auto v = unpack(blob, 6, "change regions");
  std::vector<Box> out;
  for (std::size_t i = 0; i < v.size(); i += 6) {
    out.push_back(
        Box{core::Vec3(v[i], v[i + 1], v[i + 2]), core::Vec3(v[i + 3], v[i + 4], v[i + 5])});
  }
  return out;
}

double nan_column(const Query& q, int col) {
  return q.is_null(col) ? std::numeric_limits<double>::quiet_NaN() : q.real(col);
}

AssignmentRecord assignment_row(const Query& q, int c) {
  AssignmentRecord r;
  r.assignment.assignment_id = q.text(c);
  r.assignment.mission_id = q.int64(c + 1);
  r.assignment.task_id = q.int64(c + 2);
  r.assignment.robot_id = q.text(c + 3);
  r.assignment.epoch = q.uint64(c + 4);
  r.assignment.rank = q.integer(c + 5);
  r.assignment.traversable_distance = q.real(c + 6);
  r.status = enum_column<AssignmentStatus>(q, c + 7, 8);
  r.created_s = q.real(c + 8);
  r.started_s = q.opt_real(c + 9);
  r.ended_s = q.opt_real(c + 10);
  r.reason = q.text(c + 11);
  return r;
}

core::ProgressSample progress_row(const Query& q, int c) {
  core::ProgressSample s;
  s.robot_id = q.text(c);
  s.assignment_id = q.text(c + 1);
  s.epoch = q.uint64(c + 2);
  s.seq = q.uint64(c + 3);
  s.stamp_s = q.real(c + 4);
  s.phase = enum_column<core::TaskPhase>(q, c + 5, 6);
  s.pose.position = core::Vec3(q.real(c + 6), q.real(c + 7), q.real(c + 8));
  s.pose.yaw = q.real(c + 9);
  s.mode = enum_column<core::TrackingMode>(q, c + 10, 2);
  s.gamma_s = nan_column(q, c + 11);
  s.viewing_distance = nan_column(q, c + 12);
  s.viewing_distance_error = nan_column(q, c + 13);
  s.utility = nan_column(q, c + 14);
  s.rmse_before = nan_column(q, c + 15);
  s.rmse_after = nan_column(q, c + 16);
  s.views_visited = static_cast<std::uint32_t>(q.int64(c + 17));
  s.views_planned = static_cast<std::uint32_t>(q.int64(c + 18));
  s.path_length = nan_column(q, c + 19);
  s.views_dropped = static_cast<std::uint32_t>(q.int64(c + 20));
  s.taking_view = q.int64(c + 21) != 0;
  s.coverage = nan_column(q, c + 22);
  s.gsd_mm = nan_column(q, c + 23);
  return s;
}

std::optional<core::TaskResult> result_row(const Query& q, int c, const AssignmentRecord& a) {
  if (q.is_null(c)) return std::nullopt;
  core::TaskResult r;
  r.robot_id = a.assignment.robot_id;
  r.assignment_id = a.assignment.assignment_id;
  r.task_id = a.assignment.task_id;
  r.status = enum_column<core::ResultStatus>(q, c, 5);
  r.epoch = q.uint64(c + 1);
  r.reason = q.text(c + 2);
  r.duration_s = nan_column(q, c + 3);
  r.path_length = nan_column(q, c + 4);
  r.views_visited = static_cast<std::uint32_t>(q.int64(c + 5));
  r.views_planned = static_cast<std::uint32_t>(q.int64(c + 6));
  r.mean_utility = nan_column(q, c + 7);
  r.min_utility = nan_column(q, c + 8);
  r.rms_distance_error = nan_column(q, c + 9);
  r.adaptive_share = nan_column(q, c + 10);
  r.views_dropped = static_cast<std::uint32_t>(q.int64(c + 11));
  r.coverage_at_spec = nan_column(q, c + 12);
  r.mean_gsd_mm = nan_column(q, c + 13);
  r.max_gsd_mm = nan_column(q, c + 14);
  r.settle_time_s = nan_column(q, c + 15);
  r.steady_rms_error = nan_column(q, c + 16);
  return r;
}

std::vector<core::DroppedView> dropped_views(Connection& c, std::int64_t assignment_row) {
  Query q(c.prepare(
      "SELECT plan_index, reason, detail FROM dropped_views WHERE assignment = ? ORDER BY "
      "position"));
  q.bind(1, assignment_row);
  std::vector<core::DroppedView> out;
  while (q.step()) {
    out.push_back(core::DroppedView{static_cast<std::uint32_t>(q.int64(0)),
                                    enum_column<core::DropReason>(q, 1, 4), q.text(2)});
  }
  return out;
}

}  // namespace adit::storage::internal
