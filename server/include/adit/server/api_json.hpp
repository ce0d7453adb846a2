#pragma once

// The JSON of every record the REST API and the live events speak (server/openapi.yaml):
// member names as in C++ (snake_case), enums by their to_string names, a position [x, y, z],
// a pose {x, y, z, yaw}, absent optionals and NaN measures null, 64-bit checksums as
// 16-digit hex strings (JSON numbers lose bits past 2^53). Times are seconds, lengths metres.

#include "adit/core/mission.hpp"
#include "adit/server/coordinator.hpp"
#include "adit/server/fleet.hpp"
#include "adit/server/json_reader.hpp"
#include "adit/server/json_writer.hpp"
#include "adit/server/site.hpp"
#include "adit/storage/records.hpp"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

namespace adit::server {

using nlohmann::json;

/// The records listed in long pages (history, runs, progress) written as JSON text, with
/// the same members as their json_of (which reads this text back): positions, poses,
/// assignments, results, runs, progress samples, dropped views, view and run hits.
void write_json(JsonWriter& w, const core::Vec3& p);
void write_json(JsonWriter& w, const core::ViewPose& pose);
void write_json(JsonWriter& w, const core::PoseSequence& poses);
void write_json(JsonWriter& w, const storage::AssignmentRecord& assignment);
void write_json(JsonWriter& w, const core::TaskResult& result);
void write_json(JsonWriter& w, const storage::TaskRun& run);
void write_json(JsonWriter& w, const core::ProgressSample& sample);
void write_json(JsonWriter& w, const storage::DroppedViewHit& hit);
void write_json(JsonWriter& w, const storage::ViewHit& hit);
void write_json(JsonWriter& w, const storage::RunHit& hit);

/// The JSON text of a record that has a write_json.
template <typename T>
[[nodiscard]] std::string json_text_of(const T& record) {
  std::string out;
  JsonWriter w(out);
  write_json(w, record);
  return out;
}

[[nodiscard]] json json_of(const core::Vec3& p);
[[nodiscard]] json json_of(const core::ViewPose& pose);
[[nodiscard]] json json_of(const core::PoseSequence& poses);
[[nodiscard]] json json_of(const core::CameraModel& camera);
[[nodiscard]] json json_of(const core::PlatformLimits& limits);
[[nodiscard]] json json_of(const storage::MapVersionInfo& info);
[[nodiscard]] json json_of(const storage::MapChange& change);
[[nodiscard]] json json_of(const storage::TaskRecord& task);
[[nodiscard]] json json_of(const storage::ViewPlanRecord& plan);
[[nodiscard]] json json_of(const storage::MissionRecord& mission);
[[nodiscard]] json json_of(const MissionState& state);
[[nodiscard]] json json_of(const storage::AssignmentRecord& assignment);
[[nodiscard]] json json_of(const core::TaskResult& result);
[[nodiscard]] json json_of(const storage::TaskRun& run);
[[nodiscard]] json json_of(const core::ProgressSample& sample);
[[nodiscard]] json json_of(const storage::DroppedViewHit& hit);
[[nodiscard]] json json_of(const storage::ViewHit& hit);
[[nodiscard]] json json_of(const storage::RunHit& hit);
[[nodiscard]] json json_of(const storage::ScheduleRecord& schedule);
[[nodiscard]] json json_of(const storage::Event& event);
[[nodiscard]] json json_of(const core::RobotState& state);
/// A robot as the API shows it: its stored record and what the fleet knows now (either may
/// be absent, not both): id, platform, limits, availability, present, battery, pose, home,
/// phase, mode, assignment_id, epoch, first/last seen.
[[nodiscard]] json json_of_robot(const storage::RobotRecord* stored, const FleetRobot* live);

/// A task definition from a JSON object (site.json's task entries, the REST API's task
/// bodies): name, roi, camera {alpha_deg, beta_deg, d_view, gamma_h, gamma_v}, priority,
/// platform ("ground" | "aerial" | null), deviation_threshold, horizon; `map` too when
/// `map_id` is empty. Unknown members are refused. Throws JsonFieldError naming the path.
[[nodiscard]] TaskDefinition task_definition_of(const JsonReader& reader, const json& object,
                                                const std::string& path, std::string map_id);

}  // namespace adit::server
