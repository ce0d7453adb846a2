#include "adit/server/api_json.hpp"

#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <utility>

namespace adit::server {

namespace {

// One member of object(): the value is moved into the object (mutable, so that it can be
// moved out of the initializer list, whose elements are const).
struct Member {
  const char* name;
  mutable json value;
};

// An object built straight from its members, each value moved in: nlohmann's nested
// initializer list first makes every member a two-element array and copies nested objects,
// about three times the time and allocations of a page of records.
json object(std::initializer_list<Member> members) {
  json out(json::value_t::object);
  auto& map = out.get_ref<json::object_t&>();
  for (const Member& m : members) map.emplace(m.name, std::move(m.value));
  return out;
}

template <typename T>
json optional_of(const std::optional<T>& v) {
  return v ? json(*v) : json(nullptr);
}

// Empty text as null (reasons, details that were not given).
std::optional<std::string_view> text_or_null(const std::string& text) {
  if (text.empty()) return std::nullopt;
  return text;
}

std::string hex64(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

}  // namespace

// The records listed in long pages, written straight as text (JsonWriter); their json_of
// reads that text back, so each record's JSON is defined once.

void write_json(JsonWriter& w, const core::Vec3& p) {
  w.begin_array().value(p.x()).value(p.y()).value(p.z()).end_array();
}

void write_json(JsonWriter& w, const core::ViewPose& pose) {
  w.begin_object()
      .member("x", pose.position.x())
      .member("y", pose.position.y())
      .member("z", pose.position.z())
      .member("yaw", pose.yaw)
      .end_object();
}

void write_json(JsonWriter& w, const core::PoseSequence& poses) {
  w.begin_array();
  for (const core::ViewPose& p : poses) write_json(w, p);
  w.end_array();
}

void write_json(JsonWriter& w, const storage::AssignmentRecord& r) {
  const storage::NewAssignment& a = r.assignment;
  w.begin_object()
      .member("assignment_id", a.assignment_id)
      .member("mission_id", a.mission_id)
      .member("task_id", a.task_id)
      .member("robot_id", a.robot_id)
      .member("epoch", a.epoch)
      .member("rank", a.rank)
      .member("traversable_distance", a.traversable_distance)
      .member("status", to_string(r.status))
      .member("created_s", r.created_s)
      .member("started_s", r.started_s)
      .member("ended_s", r.ended_s)
      .member("reason", text_or_null(r.reason))
      .end_object();
}

void write_json(JsonWriter& w, const core::TaskResult& r) {
  w.begin_object()
      .member("robot_id", r.robot_id)
      .member("assignment_id", r.assignment_id)
      .member("epoch", r.epoch)
      .member("task_id", r.task_id)
      .member("status", to_string(r.status))
      .member("reason", text_or_null(r.reason))
      .member("duration_s", r.duration_s)
      .member("path_length", r.path_length)
      .member("views_visited", r.views_visited)
      .member("views_planned", r.views_planned)
      .member("mean_utility", r.mean_utility)
      .member("min_utility", r.min_utility)
      .member("rms_distance_error", r.rms_distance_error)
      .member("adaptive_share", r.adaptive_share)
      .member("views_dropped", r.views_dropped)
      .member("coverage_at_spec", r.coverage_at_spec)
      .member("mean_gsd_mm", r.mean_gsd_mm)
      .member("max_gsd_mm", r.max_gsd_mm)
      .member("settle_time_s", r.settle_time_s)
      .member("steady_rms_error", r.steady_rms_error)
      .key("dropped")
      .begin_array();
  for (const core::DroppedView& d : r.dropped) {
    w.begin_object()
        .member("plan_index", d.plan_index)
        .member("reason", to_string(d.reason))
        .member("detail", d.detail)
        .end_object();
  }
  w.end_array().end_object();
}

void write_json(JsonWriter& w, const storage::TaskRun& run) {
  w.begin_object().key("assignment");
  write_json(w, run.assignment);
  w.key("result");
  if (run.result) {
    write_json(w, *run.result);
  } else {
    w.null();
  }
  w.end_object();
}

void write_json(JsonWriter& w, const core::ProgressSample& s) {
  w.begin_object()
      .member("robot_id", s.robot_id)
      .member("assignment_id", s.assignment_id)
      .member("epoch", s.epoch)
      .member("seq", s.seq)
      .member("stamp_s", s.stamp_s)
      .member("phase", to_string(s.phase))
      .key("pose");
  write_json(w, s.pose);
  w.member("mode", to_string(s.mode))
      .member("gamma_s", s.gamma_s)
      .member("viewing_distance", s.viewing_distance)
      .member("viewing_distance_error", s.viewing_distance_error)
      .member("utility", s.utility)
      .member("rmse_before", s.rmse_before)
      .member("rmse_after", s.rmse_after)
      .member("views_visited", s.views_visited)
      .member("views_planned", s.views_planned)
      .member("path_length", s.path_length)
      .member("views_dropped", s.views_dropped)
      .member("taking_view", s.taking_view)
      .member("coverage", s.coverage)
      .member("gsd_mm", s.gsd_mm)
      .end_object();
}

void write_json(JsonWriter& w, const storage::DroppedViewHit& hit) {
  w.begin_object()
      .member("assignment_id", hit.assignment_id)
      .member("robot_id", hit.robot_id)
      .member("recorded_s", hit.recorded_s)
      .member("plan_index", hit.view.plan_index)
      .member("reason", to_string(hit.view.reason))
      .member("detail", hit.view.detail)
      .end_object();
}

void write_json(JsonWriter& w, const storage::ViewHit& hit) {
  w.begin_object()
      .member("mission_id", hit.mission_id)
      .member("task_id", hit.task_id)
      .key("sample");
  write_json(w, hit.sample);
  w.end_object();
}

void write_json(JsonWriter& w, const storage::RunHit& hit) {
  w.begin_object()
      .member("mission_id", hit.mission_id)
      .member("task_id", hit.task_id)
      .member("assignment_id", hit.assignment_id)
      .member("robot_id", hit.robot_id)
      .member("samples", hit.samples)
      .member("first_s", hit.first_s)
      .member("last_s", hit.last_s)
      .end_object();
}

json json_of(const core::Vec3& p) { return json::parse(json_text_of(p)); }
json json_of(const core::ViewPose& pose) { return json::parse(json_text_of(pose)); }
json json_of(const core::PoseSequence& poses) { return json::parse(json_text_of(poses)); }
json json_of(const storage::AssignmentRecord& r) { return json::parse(json_text_of(r)); }
json json_of(const core::TaskResult& r) { return json::parse(json_text_of(r)); }
json json_of(const storage::TaskRun& run) { return json::parse(json_text_of(run)); }
json json_of(const core::ProgressSample& s) { return json::parse(json_text_of(s)); }
json json_of(const storage::DroppedViewHit& hit) { return json::parse(json_text_of(hit)); }
json json_of(const storage::ViewHit& hit) { return json::parse(json_text_of(hit)); }
json json_of(const storage::RunHit& hit) { return json::parse(json_text_of(hit)); }

json json_of(const core::CameraModel& camera) {
  return object({{"alpha_deg", camera.alpha_deg()},
                 {"beta_deg", camera.beta_deg()},
                 {"d_view", camera.d_view()},
                 {"gamma_h", camera.gamma_h()},
                 {"gamma_v", camera.gamma_v()}});
}

json json_of(const core::PlatformLimits& l) {
  return object({{"kind", to_string(l.kind)},
                 {"camera_z_min", l.camera_z_min},
                 {"camera_z_max", l.camera_z_max},
                 {"max_speed", l.max_speed},
                 {"max_accel", l.max_accel},
                 {"max_yaw_rate", l.max_yaw_rate},
                 {"radius", l.radius},
                 {"height", l.height}});
}

json json_of(const storage::MapVersionInfo& info) {
  return object(
      {{"map_id", info.map_id},
       {"version", info.version},
       {"format", info.format},
       {"resolution", info.resolution},
       {"checksum", hex64(info.checksum)},
       {"size_bytes", info.size_bytes},
       {"provenance", object({{"imported_file", info.provenance.imported_file.empty()
                                                    ? json(nullptr)
                                                    : json(info.provenance.imported_file)},
                              {"mission", optional_of(info.provenance.mission)}})},
       {"created_s", info.created_s}});
}

json json_of(const storage::MapChange& change) {
  json regions = json::array();
  for (const storage::Box& b : change.regions) {
    regions.push_back(object({{"min", json_of(b.min)}, {"max", json_of(b.max)}}));
  }
  return object({{"map_id", change.map_id},
                 {"from_version", change.from_version},
                 {"to_version", change.to_version},
                 {"added", change.added},
                 {"removed", change.removed},
                 {"changed", change.changed},
                 {"regions", std::move(regions)}});
}

json json_of(const storage::TaskRecord& r) {
  json roi = json::array();
  for (const core::Vec3& p : r.task.roi) roi.push_back(json_of(p));
  return object({{"id", r.id},
                 {"map_id", r.task.map_id},
                 {"name", r.task.name},
                 {"roi", std::move(roi)},
                 {"camera", json_of(r.task.camera)},
                 {"priority", r.task.priority},
                 {"platform", r.task.platform ? json(to_string(*r.task.platform)) : json(nullptr)},
                 {"deviation_threshold", r.task.deviation_threshold},
                 {"horizon", r.task.horizon},
                 {"status", to_string(r.status)},
                 {"created_s", r.created_s},
                 {"updated_s", r.updated_s},
                 {"deleted_s", optional_of(r.deleted_s)}});
}

json json_of(const storage::ViewPlanRecord& plan) {
  return object({{"task_id", plan.task_id},
                 {"map_version", plan.map_version},
                 {"platform", to_string(plan.platform)},
                 {"poses", json_of(plan.poses)},
                 {"created_s", plan.created_s}});
}

json json_of(const storage::MissionRecord& r) {
  return object({{"id", r.id},
                 {"name", r.mission.name},
                 {"map_id", r.mission.map_id},
                 {"map_version", r.mission.map_version},
                 {"task_ids", r.mission.task_ids},
                 {"requested_by", r.mission.requested_by},
                 {"status", to_string(r.status)},
                 {"created_s", r.created_s},
                 {"started_s", optional_of(r.started_s)},
                 {"ended_s", optional_of(r.ended_s)}});
}

json json_of(const MissionState& state) {
  json tasks = json::array();
  for (const MissionTaskState& t : state.tasks) {
    tasks.push_back(
        object({{"task_id", t.task_id},
                {"phase", to_string(t.phase)},
                {"robot_id", t.robot_id.empty() ? json(nullptr) : json(t.robot_id)},
                {"assignment_id", t.assignment_id.empty() ? json(nullptr) : json(t.assignment_id)},
                {"reason", t.reason.empty() ? json(nullptr) : json(t.reason)},
                {"views_visited", t.views_visited},
                {"views_planned", t.views_planned}}));
  }
  return object({{"mission_id", state.mission_id},
                 {"map_id", state.map_id},
                 {"map_version", state.map_version},
                 {"tasks", std::move(tasks)}});
}

json json_of(const storage::ScheduleRecord& r) {
  return object({{"id", r.id},
                 {"name", r.schedule.name},
                 {"spec", r.schedule.spec},
                 {"map_id", r.schedule.map_id},
                 {"task_ids", r.schedule.task_ids},
                 {"created_by", r.schedule.created_by},
                 {"next_due_s", r.schedule.next_due_s},
                 {"enabled", r.enabled},
                 {"last_run_s", optional_of(r.last_run_s)},
                 {"last_mission", optional_of(r.last_mission)},
                 {"created_s", r.created_s},
                 {"deleted_s", optional_of(r.deleted_s)}});
}

json json_of(const storage::Event& e) {
  return object({{"id", e.id},
                 {"stamp_s", e.stamp_s},
                 {"actor", e.actor},
                 {"action", e.action},
                 {"subject", e.subject},
                 {"detail", e.detail}});
}

json json_of(const core::RobotState& s) {
  return object({{"robot_id", s.robot_id},
                 {"stamp_s", s.stamp_s},
                 {"pose", json_of(s.pose)},
                 {"phase", to_string(s.phase)},
                 {"mode", to_string(s.mode)},
                 {"battery", s.battery},
                 {"assignment_id", s.assignment_id.empty() ? json(nullptr) : json(s.assignment_id)},
                 {"epoch", s.epoch}});
}

json json_of_robot(const storage::RobotRecord* stored, const FleetRobot* live) {
  const core::RobotInfo* info = live && live->info ? &*live->info
                                : stored           ? &stored->info
                                                   : nullptr;
  const core::RobotState* state = live && live->state ? &*live->state : nullptr;
  json out;
  out["robot_id"] = live ? live->robot_id : stored ? stored->info.robot_id : std::string();
  out["platform"] = info ? json(to_string(info->limits.kind)) : json(nullptr);
  out["limits"] = info ? json_of(info->limits) : json(nullptr);
  out["sensors"] = info ? json(info->sensors) : json(nullptr);
  out["software_version"] = info ? json(info->software_version) : json(nullptr);
  out["availability"] = live ? json(to_string(live->availability)) : json("offline");
  out["present"] = live && live->present;
  out["battery"] = state    ? json(state->battery)
                   : stored ? optional_of(stored->battery)
                            : json(nullptr);
  out["pose"] = state                    ? json_of(state->pose)
                : stored && stored->pose ? json_of(*stored->pose)
                                         : json(nullptr);
  const std::optional<core::ViewPose> home = live && live->home ? live->home
                                             : stored           ? stored->home
                                                                : std::nullopt;
  out["home"] = home ? json_of(*home) : json(nullptr);
  out["phase"] = state ? json(to_string(state->phase)) : json(nullptr);
  out["mode"] = state ? json(to_string(state->mode)) : json(nullptr);
  out["assignment_id"] =
      state && !state->assignment_id.empty() ? json(state->assignment_id) : json(nullptr);
  out["epoch"] = state ? json(state->epoch) : json(nullptr);
  out["first_seen_s"] = stored ? json(stored->first_seen_s) : json(nullptr);
  out["last_seen_s"] = stored ? json(std::max(stored->last_seen_s, live ? live->last_heard_s : 0.0))
                       : live ? json(live->last_heard_s)
                              : json(nullptr);
  return out;
}

TaskDefinition task_definition_of(const JsonReader& r, const json& j, const std::string& path,
                                  std::string map_id) {
  TaskDefinition t;
  if (map_id.empty()) {
    r.only(
        j, path,
        {"map", "name", "roi", "camera", "priority", "platform", "deviation_threshold", "horizon"});
    t.map_id = r.text(r.field(j, path, "map"), path + ".map");
  } else {
    r.only(j, path,
           {"name", "roi", "camera", "priority", "platform", "deviation_threshold", "horizon"});
    t.map_id = std::move(map_id);
  }
  t.name = r.text(r.field(j, path, "name"), path + ".name");
  const json& roi = r.array(j, path, "roi");
  for (std::size_t i = 0; i < roi.size(); ++i) {
    t.roi.push_back(r.vec3(roi[i], path + ".roi[" + std::to_string(i) + "]"));
  }
  if (const json* cam = r.find(j, path, "camera")) {
    const std::string p = path + ".camera";
    r.only(*cam, p, {"alpha_deg", "beta_deg", "d_view", "gamma_h", "gamma_v"});
    t.camera = r.checked(p, [&] {
      return core::CameraModel(r.number(*cam, p, "alpha_deg"), r.number(*cam, p, "beta_deg"),
                               r.number(*cam, p, "d_view"), r.number(*cam, p, "gamma_h"),
                               r.number(*cam, p, "gamma_v"));
    });
  }
  if (const json* v = r.find(j, path, "priority")) t.priority = r.integer(*v, path + ".priority");
  if (const json* v = r.find(j, path, "platform")) {
    const std::string name = r.text(*v, path + ".platform");
    t.platform =
        r.checked(path + ".platform", [&] { return core::platform_kind_from_string(name); });
  }
  if (const json* v = r.find(j, path, "deviation_threshold")) {
    t.deviation_threshold = r.number(*v, path + ".deviation_threshold");
  }
  if (const json* v = r.find(j, path, "horizon")) t.horizon = r.integer(*v, path + ".horizon");
  r.checked(path, [&] { t.validate(); });
  return t;
}

}  // namespace adit::server
