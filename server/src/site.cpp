#include "adit/server/site.hpp"

#include "adit/core/checksum.hpp"
#include "adit/core/polygon.hpp"
#include "adit/mapping/map_change.hpp"
#include "adit/mapping/map_import.hpp"
#include "adit/mapping/registration.hpp"
#include "adit/server/api_json.hpp"
#include "adit/server/event_hub.hpp"
#include "adit/server/view_planning.hpp"

#include <nlohmann/json.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <future>
#include <iterator>
#include <numbers>
#include <set>
#include <stdexcept>
#include <utility>

namespace adit::server {
namespace {

constexpr std::array<core::PlatformKind, 2> kPlatforms{core::PlatformKind::kGround,
                                                       core::PlatformKind::kAerial};
constexpr const char* kGraphFormat = "adit-graph-1";

std::size_t index_of(core::PlatformKind kind) { return static_cast<std::size_t>(kind); }

bool allowed(const std::optional<core::PlatformKind>& only, core::PlatformKind kind) {
  return !only || *only == kind;
}

template <typename T = std::monostate>
storage::Result<T> refuse(storage::Outcome outcome, std::string reason) {
  storage::Result<T> r;
  r.outcome = outcome;
  r.reason = std::move(reason);
  return r;
}

std::string version_name(std::string_view map_id, std::uint64_t version) {
  return "map '" + std::string(map_id) + "' version " + std::to_string(version);
}

// The view poses of a task per platform (index PlatformKind); empty where the platform is not
// allowed or got no pose.
using Plans = std::array<core::PoseSequence, 2>;

Plans plan_task(const mapping::OccupancyMap& map, const std::vector<core::Vec3>& roi,
                const core::CameraModel& camera, const std::optional<core::PlatformKind>& only) {
  const core::Polygon polygon(roi);
  Plans plans;
  for (const auto kind : kPlatforms) {
    if (allowed(only, kind)) {
      plans[index_of(kind)] = plan_view_poses(map, polygon, camera, reference_limits(kind));
    }
  }
  return plans;
}

bool any_pose(const Plans& plans) { return !plans[0].empty() || !plans[1].empty(); }

// Why a task got no view pose: the platforms tried, on which map version.
std::string no_pose_reason(const std::optional<core::PlatformKind>& only, const LoadedMap& map) {
  std::string tried;
  for (const auto kind : kPlatforms) {
    if (!allowed(only, kind)) continue;
    if (!tried.empty()) tried += " or ";
    tried += std::string(core::to_string(kind)) + " (reference limits)";
  }
  return "the ROI got no view pose for " + tried + " on " +
         version_name(map.info().map_id, map.info().version) +
         ": it has no free side within the camera's viewing distance there";
}

storage::NewTask to_new_task(const TaskDefinition& t) {
  storage::NewTask n;
  n.map_id = t.map_id;
  n.name = t.name;
  n.roi = t.roi;
  n.camera = t.camera;
  n.priority = t.priority;
  n.platform = t.platform;
  n.deviation_threshold = t.deviation_threshold;
  n.horizon = t.horizon;
  return n;
}

storage::MapChange to_record(const mapping::MapChange& c, std::string_view map_id,
                             std::uint64_t from, std::uint64_t to) {
  storage::MapChange r;
  r.map_id = std::string(map_id);
  r.from_version = from;
  r.to_version = to;
  r.added = c.became_occupied;
  r.removed = c.became_free;
  r.changed = 0;  // compare_maps counts surface that appeared or vanished: the two above
  for (const auto& region : c.regions) r.regions.push_back({region.box.min, region.box.max});
  return r;
}

storage::PathwayGraph to_record(const mapping::PathwayGraph& g, const storage::MapVersionInfo& info,
                                core::PlatformKind kind) {
  storage::PathwayGraph r;
  r.map_id = info.map_id;
  r.map_version = info.version;
  r.platform = kind;
  r.format = kGraphFormat;
  r.bytes = g.to_bytes();
  r.checksum = core::checksum64(r.bytes);
  return r;
}

// ---- site.json ----------------------------------------------------------------------------

using nlohmann::json;

struct SiteMapEntry {
  std::string id;
  std::filesystem::path file;
  mapping::ImportOptions options;
  std::vector<TaskDefinition> tasks;
};

std::vector<SiteMapEntry> read_site(const std::filesystem::path& dir) {
  const std::filesystem::path file = dir / "site.json";
  const JsonReader r(file.string());
  std::ifstream in(file);
  if (!in) {
    throw std::invalid_argument(file.string() + ": cannot be read (a site folder holds site.json)");
  }
  const json j = r.parse(std::string(std::istreambuf_iterator<char>(in), {}));
  if (r.text(r.field(j, "$", "format"), "$.format") != "adit-site") {
    r.fail("$.format", "expected \"adit-site\"");
  }
  if (r.integer(r.field(j, "$", "version"), "$.version") != 1) {
    r.fail("$.version", "unsupported version; accepted: 1");
  }
  std::vector<SiteMapEntry> out;
  std::set<std::string> ids;
  const json& maps = r.array(j, "$", "maps");
  for (std::size_t i = 0; i < maps.size(); ++i) {
    const std::string path = "$.maps[" + std::to_string(i) + "]";
    SiteMapEntry e;
    e.id = r.text(r.field(maps[i], path, "id"), path + ".id");
    if (e.id.empty()) r.fail(path + ".id", "must not be empty");
    if (core::parse_observed_map_id(e.id)) {
      r.fail(path + ".id", "'" + e.id + "' is an observed map's id (robots store those)");
    }
    if (!ids.insert(e.id).second) r.fail(path + ".id", "'" + e.id + "' appears twice");
    const std::string name = r.text(r.field(maps[i], path, "file"), path + ".file");
    const std::filesystem::path relative(name);
    if (name.empty() || relative.is_absolute()) {
      r.fail(path + ".file", "expected a file name relative to " + dir.string());
    }
    e.file = dir / relative;
    if (const json* up = r.find(maps[i], path, "up")) {
      e.options.up = r.checked(path + ".up",
                               [&] { return mapping::parse_up_axis(r.text(*up, path + ".up")); });
    }
    if (const json* scale = r.find(maps[i], path, "scale")) {
      e.options.scale = r.checked(path + ".scale", [&] {
        return scale->is_string()
                   ? mapping::parse_scale(r.text(*scale, path + ".scale"))
                   : mapping::parse_scale(std::to_string(r.number(*scale, path + ".scale")));
      });
    }
    if (!std::filesystem::is_regular_file(e.file)) {
      r.fail(path + ".file", e.file.string() + " is not a file");
    }
    if (r.find(maps[i], path, "tasks") != nullptr) {
      const json& tasks = r.array(maps[i], path, "tasks");
      for (std::size_t k = 0; k < tasks.size(); ++k) {
        e.tasks.push_back(
            task_definition_of(r, tasks[k], path + ".tasks[" + std::to_string(k) + "]", e.id));
      }
    }
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace

// ---- TaskDefinition, LoadedMap --------------------------------------------------------------

void TaskDefinition::validate() const {
  if (map_id.empty()) throw std::invalid_argument("TaskDefinition.map_id must not be empty");
  if (name.empty()) throw std::invalid_argument("TaskDefinition.name must not be empty");
  try {
    static_cast<void>(core::Polygon(roi));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("TaskDefinition.roi: ") + e.what());
  }
  if (!(deviation_threshold > 0.0 && deviation_threshold < 1.0)) {
    throw std::invalid_argument("TaskDefinition.deviation_threshold must be in (0, 1), got " +
                                std::to_string(deviation_threshold));
  }
  if (horizon < 1) {
    throw std::invalid_argument("TaskDefinition.horizon must be >= 1, got " +
                                std::to_string(horizon));
  }
}

LoadedMap::LoadedMap(storage::MapVersionInfo info, core::MapBlob blob, mapping::OccupancyMap map,
                     const SiteOptions& options, const GraphSource& graphs)
    : info_(std::move(info)), blob_(std::move(blob)), map_(std::move(map)) {
  if (!map_.bounds()) {
    throw std::invalid_argument(version_name(info_.map_id, info_.version) +
                                " holds no known voxel (an empty map)");
  }
  // Each platform writes its own slots only; the two run side by side.
  const auto build = [&](core::PlatformKind kind) {
    const double resolution = options.graph_resolution(kind);
    if (resolution > map_.resolution()) {
      graph_maps_[index_of(kind)] = mapping::coarsened(map_, resolution);
    }
    auto checker =
        std::make_unique<mapping::CollisionChecker>(graph_map(kind), reference_limits(kind));
    graphs_[index_of(kind)] = std::make_unique<mapping::PathwayGraph>(graphs(*checker, kind));
    checkers_[index_of(kind)] = std::move(checker);
  };
  auto aerial = std::async(std::launch::async, build, core::PlatformKind::kAerial);
  build(core::PlatformKind::kGround);  // on a throw, the future's destructor waits for aerial
  aerial.get();
  task_anchors_ = std::make_unique<TaskAnchorCache>(
      [this](core::PlatformKind kind) { return graphs_[index_of(kind)].get(); });
}

const mapping::OccupancyMap& LoadedMap::graph_map(core::PlatformKind kind) const {
  const auto& coarse = graph_maps_.at(index_of(kind));
  return coarse ? *coarse : map_;
}

const mapping::PathwayGraph& LoadedMap::graph(core::PlatformKind kind) const {
  return *graphs_.at(index_of(kind));
}

const mapping::CollisionChecker& LoadedMap::checker(core::PlatformKind kind) const {
  return *checkers_.at(index_of(kind));
}

// ---- Site -----------------------------------------------------------------------------------

void LoadedMap::warm(std::int64_t task_id, const core::PoseSequence& plan,
                     core::PlatformKind kind) const {
  if (plan.empty()) return;
  task_anchors_->warm(task_id, kind, plan.front().position, plan.back().position);
}

Site::Site(storage::SqliteStore& store, SiteOptions options, EventHub* hub)
    : store_(store), options_(std::move(options)), hub_(hub) {
  options_.graph.validate();
  for (const auto& [name, value] :
       {std::pair{"import_resolution_m", options_.import_resolution_m},
        std::pair{"graph_resolution_m", options_.graph_resolution_m},
        std::pair{"aerial_graph_resolution_m", options_.aerial_graph_resolution_m}}) {
    if (!(value >= mapping::OccupancyMap::kMinResolution &&
          value <= mapping::OccupancyMap::kMaxResolution)) {
      throw std::invalid_argument(std::string("SiteOptions.") + name + " must be in [" +
                                  std::to_string(mapping::OccupancyMap::kMinResolution) + ", " +
                                  std::to_string(mapping::OccupancyMap::kMaxResolution) +
                                  "] m, got " + std::to_string(value));
    }
  }
  const std::lock_guard write(write_mutex_);
  storage::Page page{0, storage::Page::kMaxLimit};
  for (bool more = true; more; page.offset += page.limit) {
    const auto ids = store_.maps(page);
    more = ids.more;
    for (const auto& id : ids.items) {
      if (core::parse_observed_map_id(id)) continue;  // records of missions, not site maps
      const auto info = store_.latest_map_version(id);
      if (!info) continue;
      const auto loaded = load(*info);
      // Plans an import cut short did not store.
      for (const auto& t : tasks_of(id)) {
        for (const auto kind : kPlatforms) {
          if (!allowed(t.task.platform, kind)) continue;
          if (const auto stored = store_.view_plan(t.id, info->version, kind)) {
            loaded->warm(t.id, stored->poses, kind);
            continue;
          }
          const auto poses = plan_view_poses(loaded->map(), core::Polygon(t.task.roi),
                                             t.task.camera, reference_limits(kind));
          if (poses.empty()) continue;
          const auto r = store_.put_view_plan(t.id, info->version, kind, poses);
          if (r.ok()) loaded->warm(t.id, poses, kind);
          if (!r.ok()) {
            store_.append_event("server", "task.view_plan", "task:" + std::to_string(t.id),
                                "not stored: " + r.reason);
          }
        }
      }
      publish(loaded);
    }
  }
}

std::shared_ptr<const LoadedMap> Site::load(const storage::MapVersionInfo& info) {
  const auto blob = store_.map_blob(info.map_id, info.version);
  if (!blob) {
    throw storage::StorageError(
        storage::StorageErrorKind::kInternal,
        version_name(info.map_id, info.version) + " is listed but its bytes are absent");
  }
  mapping::OccupancyMap map = [&] {
    try {
      return mapping::OccupancyMap::from_blob(*blob);
    } catch (const std::invalid_argument& e) {
      throw storage::StorageError(
          storage::StorageErrorKind::kCorrupt,
          version_name(info.map_id, info.version) + " does not parse: " + e.what());
    }
  }();
  // The stored graphs read here; LoadedMap loads (or rebuilds) both platforms' at once.
  std::array<std::optional<storage::PathwayGraph>, 2> stored;
  for (const auto kind : kPlatforms) {
    try {
      stored[index_of(kind)] = store_.pathway_graph(info.map_id, info.version, kind);
    } catch (const storage::StorageError& e) {
      if (e.kind() != storage::StorageErrorKind::kCorrupt) throw;  // else: rebuilt below
    }
  }
  std::array<bool, 2> rebuilt{false, false};
  const auto graphs = [&](const mapping::CollisionChecker& checker, core::PlatformKind kind) {
    const auto& record = stored[index_of(kind)];
    if (record && record->format == kGraphFormat) {
      try {
        return mapping::PathwayGraph::from_bytes(record->bytes, checker);
      } catch (const std::invalid_argument&) {
        // another checksum (map or graph resolution), platform or build: rebuilt below
      }
    }
    rebuilt[index_of(kind)] = true;
    return mapping::PathwayGraph::build(checker, options_.graph);
  };
  auto loaded = std::make_shared<const LoadedMap>(info, *blob, std::move(map), options_, graphs);
  for (const auto kind : kPlatforms) {
    if (!rebuilt[index_of(kind)]) continue;
    const auto r = store_.put_pathway_graph(to_record(loaded->graph(kind), info, kind));
    if (!r.ok()) {
      store_.append_event("server", "map.graph", "map:" + info.map_id,
                          std::string(core::to_string(kind)) + " graph of version " +
                              std::to_string(info.version) + " not stored: " + r.reason);
    }
  }
  return loaded;
}

std::vector<storage::TaskRecord> Site::tasks_of(std::string_view map_id) const {
  std::vector<storage::TaskRecord> out;
  storage::Page page{0, storage::Page::kMaxLimit};
  for (bool more = true; more; page.offset += page.limit) {
    auto tasks = store_.tasks(page);
    more = tasks.more;
    for (auto& t : tasks.items) {
      if (t.task.map_id == map_id) out.push_back(std::move(t));
    }
  }
  return out;
}

void Site::publish(std::shared_ptr<const LoadedMap> map) {
  const std::lock_guard lock(mutex_);
  std::string id = map->info().map_id;
  maps_[std::move(id)] = std::move(map);
}

storage::Result<storage::MapVersionInfo> Site::import_map(const std::filesystem::path& file,
                                                          std::string_view map_id,
                                                          std::string_view actor,
                                                          const mapping::ImportOptions& options,
                                                          mapping::ImportReport* report) {
  if (map_id.empty()) throw std::invalid_argument("import_map: the map id must not be empty");
  if (core::parse_observed_map_id(map_id)) {
    throw std::invalid_argument("import_map: '" + std::string(map_id) +
                                "' is an observed map's id (robots store those)");
  }
  const std::lock_guard write(write_mutex_);
  auto [map, import_report] = [&] {
    try {
      return mapping::import_map(file, options_.import_resolution_m, options);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("import_map: " + file.string() + ": " + e.what());
    }
  }();
  if (!map.bounds()) {
    throw std::invalid_argument("import_map: " + file.string() +
                                ": holds no known voxel (an empty map)");
  }
  const auto latest = store_.latest_map_version(map_id);
  storage::MapVersionInfo info;
  info.map_id = std::string(map_id);
  info.version = latest ? latest->version + 1 : 1;
  core::MapBlob blob = map.to_blob(info.map_id, info.version);
  info.format = blob.format;
  info.resolution = map.resolution();
  info.checksum = blob.checksum;
  info.size_bytes = blob.bytes.size();
  info.provenance.imported_file = file.string();

  // Everything computed before anything is stored.
  // The change from the version before: registered onto it first (a new survey has its own
  // frame), compared only when the registration converged.
  std::optional<mapping::MapChange> change;
  std::optional<mapping::RegistrationResult> registration;
  const auto compare = [&](const mapping::OccupancyMap& before) {
    if (before.resolution() != map.resolution()) return;
    registration = mapping::register_maps(map, before);
    if (registration->ok()) change = mapping::compare_maps(before, map, registration->transform);
  };
  if (latest) {
    const auto previous = current_map(map_id);
    if (previous && previous->info().version == latest->version) {
      compare(previous->map());
    } else if (const auto old = store_.map_blob(map_id, latest->version)) {
      compare(mapping::OccupancyMap::from_blob(*old));
    }
  }
  auto loaded = std::make_shared<LoadedMap>(
      info, blob, std::move(map), options_,
      [&](const mapping::CollisionChecker& checker, core::PlatformKind) {
        return mapping::PathwayGraph::build(checker, options_.graph);
      });
  std::vector<std::pair<std::int64_t, Plans>> plans;
  for (const auto& t : tasks_of(map_id)) {
    plans.emplace_back(t.id, plan_task(loaded->map(), t.task.roi, t.task.camera, t.task.platform));
  }

  storage::NewMapVersion version{std::move(blob), info.resolution, info.provenance};
  auto stored = store_.put_map_version(version, actor);
  if (!stored.ok()) return stored;
  loaded->info_ = stored.value;
  const std::string subject = "map:" + info.map_id;
  store_.append_event(std::string(actor), "map.import", subject,
                      "version " + std::to_string(info.version) + " from " + file.string() + ": " +
                          import_report.summary());
  if (report != nullptr) *report = import_report;
  const auto note = [&](const std::string& what, const std::string& reason) {
    store_.append_event(
        std::string(actor), "map.import", subject,
        what + " of version " + std::to_string(info.version) + " not stored: " + reason);
  };
  for (const auto kind : kPlatforms) {
    const auto r = store_.put_pathway_graph(to_record(loaded->graph(kind), stored.value, kind));
    if (!r.ok()) note(std::string(core::to_string(kind)) + " graph", r.reason);
  }
  if (change) {
    const storage::MapChange record = to_record(*change, map_id, latest->version, info.version);
    const auto r = store_.put_map_change(record);
    if (!r.ok()) note("change", r.reason);
    if (r.ok() && hub_ != nullptr && (record.added + record.removed + record.changed) > 0) {
      hub_->publish("map.changed", json_of(record), stored.value.created_s);
    }
  } else if (latest) {
    note("change from version " + std::to_string(latest->version),
         registration ? "registration refused (" + std::string(to_string(registration->status)) +
                            "): " + registration->reason
                      : std::string("the versions differ in resolution"));
  }
  if (registration && registration->ok()) {
    const core::RigidTransform& t = registration->transform;
    char text[256];
    std::snprintf(text, sizeof text,
                  "version %llu onto %llu: fitness %.3f, RMSE %.3f m, rotation %.2f deg, "
                  "translation (%.3f, %.3f, %.3f) m",
                  static_cast<unsigned long long>(info.version),
                  static_cast<unsigned long long>(latest->version), registration->fitness,
                  registration->rmse_m,
                  Eigen::AngleAxisd(t.rotation).angle() * 180.0 / std::numbers::pi,
                  t.translation.x(), t.translation.y(), t.translation.z());
    store_.append_event(std::string(actor), "map.register", subject, text);
  }
  for (const auto& [task_id, task_plans] : plans) {
    for (const auto kind : kPlatforms) {
      const auto& poses = task_plans[index_of(kind)];
      if (poses.empty()) continue;
      const auto r = store_.put_view_plan(task_id, info.version, kind, poses);
      if (!r.ok()) note("view plan of task " + std::to_string(task_id), r.reason);
      if (r.ok()) loaded->warm(task_id, poses, kind);
    }
  }
  publish(std::move(loaded));
  return stored;
}

storage::Result<storage::MapVersionInfo> Site::store_observed_map(const core::MapBlob& blob,
                                                                  std::int64_t mission_id,
                                                                  std::string_view actor) {
  if (!core::parse_observed_map_id(blob.map_id)) {
    throw std::invalid_argument(
        "store_observed_map: '" + blob.map_id +
        "' is not an observed map id (<map_id>/observed/<robot_id>/<assignment_id>)");
  }
  const mapping::OccupancyMap map = [&] {
    try {
      return mapping::OccupancyMap::from_blob(blob);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("store_observed_map: " + version_name(blob.map_id, blob.version) +
                                  ": " + e.what());
    }
  }();
  const std::lock_guard write(write_mutex_);
  return store_.put_map_version({blob, map.resolution(), {"", mission_id}}, actor);
}

storage::Result<std::int64_t> Site::add_task(const TaskDefinition& task, std::string_view actor) {
  task.validate();
  const std::lock_guard write(write_mutex_);
  const auto map = current_map(task.map_id);
  if (!map) {
    return refuse<std::int64_t>(storage::Outcome::kNotFound,
                                "map '" + task.map_id + "' has no version (import one first)");
  }
  const Plans plans = plan_task(map->map(), task.roi, task.camera, task.platform);
  if (!any_pose(plans)) {
    return refuse<std::int64_t>(storage::Outcome::kConflict, no_pose_reason(task.platform, *map));
  }
  auto added = store_.add_task(to_new_task(task), actor);
  if (!added.ok()) return added;
  for (const auto kind : kPlatforms) {
    const auto& poses = plans[index_of(kind)];
    if (poses.empty()) continue;
    const auto r = store_.put_view_plan(added.value, map->info().version, kind, poses);
    if (!r.ok()) return refuse<std::int64_t>(r.outcome, r.reason);
    map->warm(added.value, poses, kind);
  }
  return added;
}

storage::Result<> Site::edit_task(std::int64_t id, const TaskDefinition& task,
                                  std::string_view actor) {
  task.validate();
  const std::lock_guard write(write_mutex_);
  const auto stored = store_.task(id);
  if (!stored || stored->deleted_s) {
    return refuse(storage::Outcome::kNotFound, "task " + std::to_string(id) + " not found");
  }
  const auto map = current_map(task.map_id);
  if (!map) {
    return refuse(storage::Outcome::kNotFound,
                  "map '" + task.map_id + "' has no version (import one first)");
  }
  const Plans plans = plan_task(map->map(), task.roi, task.camera, task.platform);
  if (!any_pose(plans)) {
    return refuse(storage::Outcome::kConflict, no_pose_reason(task.platform, *map));
  }
  auto updated = store_.update_task(id, to_new_task(task), actor);
  if (!updated.ok()) return updated;
  // Its anchors go with its old plans (on its old map too); the new plans are anchored below.
  if (const auto old_map = current_map(stored->task.map_id)) old_map->task_anchors().forget(id);
  map->task_anchors().forget(id);
  for (const auto kind : kPlatforms) {
    const auto& poses = plans[index_of(kind)];
    if (poses.empty()) continue;
    const auto r = store_.put_view_plan(id, map->info().version, kind, poses);
    if (!r.ok()) return r;
    map->warm(id, poses, kind);
  }
  return updated;
}

storage::Result<> Site::delete_task(std::int64_t id, std::string_view actor) {
  const std::lock_guard write(write_mutex_);
  const auto stored = store_.task(id);
  auto deleted = store_.delete_task(id, actor);
  if (deleted.ok() && stored) {
    if (const auto map = current_map(stored->task.map_id)) map->task_anchors().forget(id);
  }
  return deleted;
}

storage::Result<SiteImport> Site::import_site(const std::filesystem::path& dir,
                                              std::string_view actor) {
  const std::vector<SiteMapEntry> entries = read_site(dir);
  storage::Result<SiteImport> out;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const auto r = import_map(entries[i].file, entries[i].id, actor, entries[i].options);
    if (!r.ok()) {
      return refuse<SiteImport>(r.outcome, "site.json $.maps[" + std::to_string(i) + "] ('" +
                                               entries[i].id + "'): " + r.reason);
    }
    out.value.maps.push_back(r.value);
  }
  for (std::size_t i = 0; i < entries.size(); ++i) {
    for (std::size_t k = 0; k < entries[i].tasks.size(); ++k) {
      const auto& t = entries[i].tasks[k];
      const auto r = add_task(t, actor);
      if (!r.ok()) {
        return refuse<SiteImport>(r.outcome, "site.json $.maps[" + std::to_string(i) + "].tasks[" +
                                                 std::to_string(k) + "] ('" + t.name +
                                                 "'): " + r.reason);
      }
      out.value.task_ids.push_back(r.value);
    }
  }
  return out;
}

std::shared_ptr<const LoadedMap> Site::map_version(std::string_view map_id, std::uint64_t version) {
  if (auto current = current_map(map_id); current && current->info().version == version) {
    return current;
  }
  const std::lock_guard write(write_mutex_);
  storage::Page page{0, storage::Page::kMaxLimit};
  for (bool more = true; more; page.offset += page.limit) {
    const auto versions = store_.map_versions(map_id, page);
    more = versions.more;
    for (const auto& info : versions.items) {
      if (info.version != version) continue;
      auto loaded = load(info);
      for (const auto& t : tasks_of(map_id)) {
        for (const auto kind : kPlatforms) {
          if (!allowed(t.task.platform, kind)) continue;
          if (const auto plan = store_.view_plan(t.id, version, kind))
            loaded->warm(t.id, plan->poses, kind);
        }
      }
      return loaded;
    }
  }
  return nullptr;
}

std::shared_ptr<const LoadedMap> Site::current_map(std::string_view map_id) const {
  const std::lock_guard lock(mutex_);
  const auto it = maps_.find(map_id);
  return it == maps_.end() ? nullptr : it->second;
}

std::optional<core::PoseSequence> Site::view_plan(std::int64_t task_id,
                                                  core::PlatformKind platform) const {
  const auto task = store_.task(task_id);
  if (!task || task->deleted_s || !allowed(task->task.platform, platform)) return std::nullopt;
  const auto map = current_map(task->task.map_id);
  if (!map) return std::nullopt;
  auto plan = store_.view_plan(task_id, map->info().version, platform);
  if (!plan) return std::nullopt;
  return std::move(plan->poses);
}

}  // namespace adit::server
