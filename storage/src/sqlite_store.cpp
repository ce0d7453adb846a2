#include "adit/storage/sqlite_store.hpp"

#include "adit/core/checksum.hpp"
#include "adit/core/polygon.hpp"
#include "schema.hpp"
#include "store_impl.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace adit::storage {

using internal::Connection;
using internal::Query;
using internal::refuse;

namespace {

constexpr std::string_view kMemory = ":memory:";

void require_checksum(std::span<const std::uint8_t> bytes, std::uint64_t checksum,
                      std::string_view field) {
  if (core::checksum64(bytes) != checksum) {
    throw std::invalid_argument(std::string(field) +
                                ".checksum does not match core::checksum64 of its bytes");
  }
}

void require_version(std::uint64_t version, std::string_view field) {
  if (version > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
    throw std::invalid_argument(std::string(field) + " must be below 2^63");
  }
}

// The storage row id of a map version, if stored.
std::optional<std::int64_t> map_version_id(Connection& c, std::string_view map_id,
                                           std::uint64_t version) {
  Query q(c.prepare("SELECT id FROM map_versions WHERE map_id = ? AND version = ?"));
  q.bind(1, map_id).bind(2, version);
  if (!q.step()) return std::nullopt;
  return q.int64(0);
}

void require_platform(core::PlatformKind platform, std::string_view field) {
  if (platform != core::PlatformKind::kGround && platform != core::PlatformKind::kAerial) {
    throw std::invalid_argument(std::string(field) + " must be ground or aerial, got " +
                                std::to_string(static_cast<int>(platform)));
  }
}

// Stored bytes must still match the checksum stored with them.
void verify_checksum(std::span<const std::uint8_t> bytes, std::uint64_t checksum,
                     const std::string& what) {
  if (core::checksum64(bytes) != checksum) {
    throw StorageError(StorageErrorKind::kCorrupt, "stored " + what + " fails its checksum");
  }
}

std::string version_name(std::string_view map_id, std::uint64_t version) {
  return "map:" + std::string(map_id) + "@" + std::to_string(version);
}

constexpr const char* kMapInfoColumns =
    "map_id, version, format, resolution, checksum, size_bytes, source_file, source_mission, "
    "created_s";

MapVersionInfo map_info_row(const Query& q) {
  MapVersionInfo m;
  m.map_id = q.text(0);
  m.version = q.uint64(1);
  m.format = q.text(2);
  m.resolution = q.real(3);
  m.checksum = q.uint64(4);
  m.size_bytes = q.uint64(5);
  m.provenance.imported_file = q.text(6);
  if (!q.is_null(7)) m.provenance.mission = q.int64(7);
  m.created_s = q.real(8);
  return m;
}

constexpr const char* kTaskColumns =
    "id, map_id, name, roi, alpha_deg, beta_deg, d_view, gamma_h, gamma_v, priority, platform, "
    "deviation_threshold, horizon, status, deleted_s, created_s, updated_s";

TaskRecord task_row(const Query& q) {
  TaskRecord t;
  t.id = q.int64(0);
  t.task.map_id = q.text(1);
  t.task.name = q.text(2);
  t.task.roi = internal::unpack_points(q.blob(3));
  t.task.camera = core::CameraModel(q.real(4), q.real(5), q.real(6), q.real(7), q.real(8));
  t.task.priority = q.integer(9);
  if (!q.is_null(10)) t.task.platform = internal::enum_column<core::PlatformKind>(q, 10, 2);
  t.task.deviation_threshold = q.real(11);
  t.task.horizon = q.integer(12);
  t.status = internal::enum_column<TaskStatus>(q, 13, 3);
  t.deleted_s = q.opt_real(14);
  t.created_s = q.real(15);
  t.updated_s = q.real(16);
  return t;
}

constexpr const char* kRobotColumns =
    "robot_id, platform, camera_z_min, camera_z_max, max_speed, max_accel, max_yaw_rate, "
    "radius, height, sensors, software_version, first_seen_s, last_seen_s, battery, pose_x, "
    "pose_y, pose_z, pose_yaw, home_x, home_y, home_z, home_yaw";

// A pose stored in four nullable columns from `first` (x, y, z, yaw); nullopt when unset.
std::optional<core::ViewPose> pose_columns(const Query& q, int first) {
  if (q.is_null(first)) return std::nullopt;
  return core::ViewPose{core::Vec3(q.real(first), q.real(first + 1), q.real(first + 2)),
                        q.real(first + 3)};
}

RobotRecord robot_row(const Query& q) {
  RobotRecord r;
  r.info.robot_id = q.text(0);
  r.info.limits.kind = internal::enum_column<core::PlatformKind>(q, 1, 2);
  r.info.limits.camera_z_min = q.real(2);
  r.info.limits.camera_z_max = q.real(3);
  r.info.limits.max_speed = q.real(4);
  r.info.limits.max_accel = q.real(5);
  r.info.limits.max_yaw_rate = q.real(6);
  r.info.limits.radius = q.real(7);
  r.info.limits.height = q.real(8);
  r.info.sensors = q.text(9);
  r.info.software_version = q.text(10);
  r.first_seen_s = q.real(11);
  r.last_seen_s = q.real(12);
  r.battery = q.opt_real(13);
  r.pose = pose_columns(q, 14);
  r.home = pose_columns(q, 18);
  return r;
}

// "SELECT <columns> FROM <rest>", built once per call site and kept for the statement cache.
std::string select(const char* columns, std::string_view rest) {
  return std::string("SELECT ") + columns + " FROM " + std::string(rest);
}

}  // namespace

double SqliteStore::Impl::now() const {
  if (options.clock) return options.clock();
  const auto since = std::chrono::system_clock::now().time_since_epoch();
  return std::chrono::duration<double>(since).count();
}

std::int64_t SqliteStore::Impl::event(Connection& c, std::string_view actor,
                                      std::string_view action, std::string_view subject,
                                      std::string_view detail) const {
  Query q(c.prepare(
      "INSERT INTO events (stamp_s, actor, action, subject, detail) VALUES (?, ?, ?, ?, ?)"));
  q.bind(1, now()).bind(2, actor).bind(3, action).bind(4, subject).bind(5, detail).run();
  return c.last_insert_id();
}

std::optional<std::string> SqliteStore::Impl::blob_too_large(std::string_view what,
                                                             std::size_t size) const {
  if (size <= options.max_blob_bytes) return std::nullopt;
  return std::string(what) + " of " + std::to_string(size) + " bytes exceeds the limit of " +
         std::to_string(options.max_blob_bytes) + " bytes (StoreOptions::max_blob_bytes)";
}

void internal::ReaderPool::add(std::unique_ptr<Connection> connection) {
  const std::lock_guard lock(mutex_);
  idle_.push_back(connection.get());
  all_.push_back(std::move(connection));
}

internal::ReaderPool::Lease::Lease(ReaderPool& pool) : pool_(pool) {
  std::unique_lock lock(pool_.mutex_);
  if (!pool_.idle_.empty() && pool_.waiters_.empty()) {
    connection_ = pool_.idle_.back();
    pool_.idle_.pop_back();
    return;
  }
  Waiter me;
  pool_.waiters_.push_back(&me);
  me.handed.wait(lock, [&] { return me.connection != nullptr; });
  connection_ = me.connection;
}

internal::ReaderPool::Lease::~Lease() {
  const std::lock_guard lock(pool_.mutex_);
  if (pool_.waiters_.empty()) {
    pool_.idle_.push_back(connection_);
    return;
  }
  Waiter* next = pool_.waiters_.front();  // the longest waiting: one wake-up, no stampede
  pool_.waiters_.pop_front();
  next->connection = connection_;
  next->handed.notify_one();
}

SqliteStore::SqliteStore(StoreOptions options) : impl_(std::make_unique<Impl>()) {
  if (options.path.empty()) throw std::invalid_argument("StoreOptions.path must not be empty");
  if (options.read_connections == 0) {
    throw std::invalid_argument("StoreOptions.read_connections must be >= 1");
  }
  if (options.busy_timeout_ms < 0) {
    throw std::invalid_argument("StoreOptions.busy_timeout_ms must be >= 0");
  }
  if (options.max_blob_bytes == 0) {
    throw std::invalid_argument("StoreOptions.max_blob_bytes must be > 0");
  }
  impl_->options = std::move(options);
  const auto& path = impl_->options.path;
  const bool in_memory = path == kMemory;
  try {
    impl_->writer = std::make_unique<Connection>(path, false, impl_->options.busy_timeout_ms);
    const auto length_limit = sqlite3_limit(impl_->writer->get(), SQLITE_LIMIT_LENGTH, -1);
    if (impl_->options.max_blob_bytes > static_cast<std::size_t>(length_limit)) {
      throw std::invalid_argument(
          "StoreOptions.max_blob_bytes must not exceed SQLite's length "
          "limit of " +
          std::to_string(length_limit) + " bytes");
    }
    internal::open_schema(*impl_->writer, !in_memory);
    if (!in_memory) {
      for (std::size_t i = 0; i < impl_->options.read_connections; ++i) {
        impl_->readers.add(
            std::make_unique<Connection>(path, true, impl_->options.busy_timeout_ms));
      }
    }
  } catch (const StorageError& e) {
    throw StorageError(e.kind(), "refusing database " + path.string() + ": " + e.what());
  }
}

SqliteStore::SqliteStore(const std::filesystem::path& path)
    : SqliteStore([&] {
        StoreOptions o;
        o.path = path;
        return o;
      }()) {}

SqliteStore::~SqliteStore() = default;

int SqliteStore::schema_version() const {
  return impl_->read(
      [](Connection& c) { return static_cast<int>(c.scalar("PRAGMA user_version")); });
}

std::string SqliteStore::integrity_check() const {
  return impl_->read([](Connection& c) {
    std::string out;
    Query q(c.prepare("PRAGMA integrity_check"));
    while (q.step()) out += (out.empty() ? "" : "; ") + q.text(0);
    return out;
  });
}

void SqliteStore::backup_to(const std::filesystem::path& target) const {
  if (std::filesystem::exists(target)) {
    throw std::invalid_argument("backup target " + target.string() + " exists already");
  }
  // Copied into "<target>.partial" and renamed when complete: a failed backup leaves no
  // file that looks like one.
  std::filesystem::path partial = target;
  partial += ".partial";
  const auto remove_partial = [&] {
    std::error_code ignored;
    for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
      std::filesystem::path p = partial;
      p += suffix;
      std::filesystem::remove(p, ignored);
    }
  };
  remove_partial();  // left by a backup that was killed
  try {
    {
      Connection destination(partial, false, impl_->options.busy_timeout_ms);
      // Read from a read connection so that writers go on; ":memory:" copies from the writer.
      impl_->read([&](Connection& source) {
        sqlite3_backup* backup =
            sqlite3_backup_init(destination.get(), "main", source.get(), "main");
        if (backup == nullptr) {
          internal::fail(destination.get(), sqlite3_errcode(destination.get()), "starting backup");
        }
        // All pages in one step, inside the read connection's snapshot; writers go on (WAL).
        const int rc = sqlite3_backup_step(backup, -1);
        const int finish = sqlite3_backup_finish(backup);
        if (rc != SQLITE_DONE)
          internal::fail(destination.get(), rc, "copying to " + target.string());
        if (finish != SQLITE_OK) internal::fail(destination.get(), finish, "finishing backup");
        return 0;
      });
    }  // closed: the copy is whole in `partial`
    std::filesystem::rename(partial, target);
  } catch (const std::filesystem::filesystem_error& e) {
    remove_partial();
    throw StorageError(StorageErrorKind::kIo, "backup to " + target.string() + ": " + e.what());
  } catch (...) {
    remove_partial();
    throw;
  }
}

// ---- maps ---------------------------------------------------------------------------

Result<MapVersionInfo> SqliteStore::put_map_version(const NewMapVersion& map,
                                                    std::string_view actor) {
  const core::MapBlob& blob = map.blob;
  internal::require_text(blob.map_id, "NewMapVersion.blob.map_id");
  internal::require_text(blob.format, "NewMapVersion.blob.format");
  require_version(blob.version, "NewMapVersion.blob.version");
  if (blob.bytes.empty()) throw std::invalid_argument("NewMapVersion.blob.bytes must not be empty");
  if (!std::isfinite(map.resolution) || map.resolution <= 0.0) {
    throw std::invalid_argument("NewMapVersion.resolution must be finite and > 0 m");
  }
  if (auto why = impl_->blob_too_large("map " + blob.map_id, blob.bytes.size())) {
    return refuse<MapVersionInfo>(Outcome::kTooLarge, *why);
  }
  require_checksum(blob.bytes, blob.checksum, "NewMapVersion.blob");
  return impl_->write([&](Connection& c) -> Result<MapVersionInfo> {
    if (map.provenance.mission) {
      Query q(c.prepare("SELECT 1 FROM missions WHERE id = ?"));
      if (!q.bind(1, *map.provenance.mission).step()) {
        return refuse<MapVersionInfo>(
            Outcome::kNotFound,
            "mission " + std::to_string(*map.provenance.mission) + " not found");
      }
    }
    {
      Query q(c.prepare("SELECT max(version) FROM map_versions WHERE map_id = ?"));
      q.bind(1, blob.map_id);
      if (q.step() && !q.is_null(0) && q.uint64(0) >= blob.version) {
        return refuse<MapVersionInfo>(
            Outcome::kConflict, "map " + blob.map_id + " version " + std::to_string(blob.version) +
                                    " is not above the latest stored version " +
                                    std::to_string(q.uint64(0)));
      }
    }
    const double now = impl_->now();
    Query(c.prepare("INSERT OR IGNORE INTO maps (map_id, created_s) VALUES (?, ?)"))
        .bind(1, blob.map_id)
        .bind(2, now)
        .run();
    Query(c.prepare("INSERT INTO map_versions (map_id, version, format, resolution, checksum, "
                    "size_bytes, source_file, source_mission, created_s, bytes) "
                    "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)"))
        .bind(1, blob.map_id)
        .bind(2, blob.version)
        .bind(3, blob.format)
        .bind(4, map.resolution)
        .bind(5, blob.checksum)
        .bind(6, static_cast<std::uint64_t>(blob.bytes.size()))
        .bind(7, map.provenance.imported_file)
        .bind(8, map.provenance.mission)
        .bind(9, now)
        .bind(10, std::span<const std::uint8_t>(blob.bytes))
        .run();
    impl_->event(c, actor, "map.version", version_name(blob.map_id, blob.version),
                 blob.format + ", " + std::to_string(blob.bytes.size()) + " bytes" +
                     (map.provenance.imported_file.empty()
                          ? ""
                          : ", imported from " + map.provenance.imported_file));
    Result<MapVersionInfo> r;
    r.value = MapVersionInfo{blob.map_id,   blob.version,      blob.format,    map.resolution,
                             blob.checksum, blob.bytes.size(), map.provenance, now};
    return r;
  });
}

std::optional<core::MapBlob> SqliteStore::map_blob(std::string_view map_id,
                                                   std::uint64_t version) const {
  return impl_->read([&](Connection& c) -> std::optional<core::MapBlob> {
    Query q(c.prepare(
        "SELECT format, checksum, bytes FROM map_versions WHERE map_id = ? AND version = ?"));
    q.bind(1, map_id).bind(2, version);
    if (!q.step()) return std::nullopt;
    core::MapBlob b{std::string(map_id), version, q.text(0), q.blob(2), q.uint64(1)};
    verify_checksum(b.bytes, b.checksum, version_name(map_id, version));
    return b;
  });
}

std::optional<MapVersionInfo> SqliteStore::latest_map_version(std::string_view map_id) const {
  static const std::string sql =
      select(kMapInfoColumns, "map_versions WHERE map_id = ? ORDER BY version DESC LIMIT 1");
  return impl_->read([&](Connection& c) -> std::optional<MapVersionInfo> {
    Query q(c.prepare(sql.c_str()));
    q.bind(1, map_id);
    if (!q.step()) return std::nullopt;
    return map_info_row(q);
  });
}

PageOf<MapVersionInfo> SqliteStore::map_versions(std::string_view map_id, Page page) const {
  static constexpr internal::Keyset key{"map_versions", "version", "i"};
  static const auto sql =
      internal::paged_sql(key, kMapInfoColumns, "map_versions", "map_id = ?1", 2);
  const auto cursor = internal::check_page(page, key);
  return impl_->read([&](Connection& c) {
    Query q(c.prepare(sql.get(cursor)));
    q.bind(1, map_id);
    internal::bind_page(q, 2, page, cursor);
    return internal::collect<MapVersionInfo>(q, page, key, map_info_row);
  });
}

PageOf<std::string> SqliteStore::maps(Page page) const {
  static constexpr internal::Keyset key{"maps", "map_id", "s"};
  static const auto sql = internal::paged_sql(key, "map_id", "maps", "", 1);
  const auto cursor = internal::check_page(page, key);
  return impl_->read([&](Connection& c) {
    Query q(c.prepare(sql.get(cursor)));
    internal::bind_page(q, 1, page, cursor);
    return internal::collect<std::string>(q, page, key, [](const Query& r) { return r.text(0); });
  });
}

Result<> SqliteStore::put_map_change(const MapChange& change) {
  internal::require_text(change.map_id, "MapChange.map_id");
  require_version(change.to_version, "MapChange.to_version");
  if (change.from_version >= change.to_version) {
    throw std::invalid_argument("MapChange.from_version must be below to_version");
  }
  for (const Box& b : change.regions) {
    core::require_finite(b.min, "MapChange.regions min");
    core::require_finite(b.max, "MapChange.regions max");
    if ((b.min.array() > b.max.array()).any()) {
      throw std::invalid_argument("MapChange.regions: min must not exceed max on any axis");
    }
  }
  const auto regions = internal::pack_boxes(change.regions);
  if (auto why = impl_->blob_too_large("change regions", regions.size())) {
    return refuse(Outcome::kTooLarge, *why);
  }
  return impl_->write([&](Connection& c) -> Result<> {
    const auto from = map_version_id(c, change.map_id, change.from_version);
    const auto to = map_version_id(c, change.map_id, change.to_version);
    if (!from || !to) {
      return refuse(Outcome::kNotFound,
                    version_name(change.map_id, from ? change.to_version : change.from_version) +
                        " not found");
    }
    Query q(
        c.prepare("INSERT OR IGNORE INTO map_changes (from_version_id, to_version_id, added, "
                  "removed, changed, regions) VALUES (?, ?, ?, ?, ?, ?)"));
    q.bind(1, *from).bind(2, *to).bind(3, change.added).bind(4, change.removed);
    q.bind(5, change.changed).bind(6, std::span<const std::uint8_t>(regions)).run();
    if (c.changes() == 0) {
      return refuse(Outcome::kConflict,
                    "the change " + version_name(change.map_id, change.from_version) + " -> " +
                        std::to_string(change.to_version) + " is stored already");
    }
    impl_->event(c, "mapping", "map.change", version_name(change.map_id, change.to_version),
                 "from " + std::to_string(change.from_version) + ": +" +
                     std::to_string(change.added) + " -" + std::to_string(change.removed) + " ~" +
                     std::to_string(change.changed));
    return {};
  });
}

std::optional<MapChange> SqliteStore::map_change(std::string_view map_id,
                                                 std::uint64_t from_version,
                                                 std::uint64_t to_version) const {
  return impl_->read([&](Connection& c) -> std::optional<MapChange> {
    Query q(
        c.prepare("SELECT m.added, m.removed, m.changed, m.regions FROM map_changes m "
                  "JOIN map_versions f ON f.id = m.from_version_id "
                  "JOIN map_versions t ON t.id = m.to_version_id "
                  "WHERE f.map_id = ?1 AND f.version = ?2 AND t.map_id = ?1 AND t.version = ?3"));
    q.bind(1, map_id).bind(2, from_version).bind(3, to_version);
    if (!q.step()) return std::nullopt;
    return MapChange{std::string(map_id),
                     from_version,
                     to_version,
                     q.uint64(0),
                     q.uint64(1),
                     q.uint64(2),
                     internal::unpack_boxes(q.blob(3))};
  });
}

Result<> SqliteStore::put_pathway_graph(const PathwayGraph& graph) {
  internal::require_text(graph.map_id, "PathwayGraph.map_id");
  internal::require_text(graph.format, "PathwayGraph.format");
  if (auto why = impl_->blob_too_large("pathway graph", graph.bytes.size())) {
    return refuse(Outcome::kTooLarge, *why);
  }
  require_checksum(graph.bytes, graph.checksum, "PathwayGraph");
  return impl_->write([&](Connection& c) -> Result<> {
    const auto id = map_version_id(c, graph.map_id, graph.map_version);
    if (!id) {
      return refuse(Outcome::kNotFound,
                    version_name(graph.map_id, graph.map_version) + " not found");
    }
    Query(c.prepare("INSERT OR REPLACE INTO pathway_graphs (map_version_id, platform, format, "
                    "checksum, created_s, bytes) VALUES (?, ?, ?, ?, ?, ?)"))
        .bind(1, *id)
        .bind(2, static_cast<int>(graph.platform))
        .bind(3, graph.format)
        .bind(4, graph.checksum)
        .bind(5, impl_->now())
        .bind(6, std::span<const std::uint8_t>(graph.bytes))
        .run();
    impl_->event(c, "mapping", "map.graph", version_name(graph.map_id, graph.map_version),
                 std::string(core::to_string(graph.platform)) + ", " +
                     std::to_string(graph.bytes.size()) + " bytes");
    return {};
  });
}

std::optional<PathwayGraph> SqliteStore::pathway_graph(std::string_view map_id,
                                                       std::uint64_t map_version,
                                                       core::PlatformKind platform) const {
  return impl_->read([&](Connection& c) -> std::optional<PathwayGraph> {
    Query q(
        c.prepare("SELECT g.format, g.checksum, g.bytes FROM pathway_graphs g "
                  "JOIN map_versions v ON v.id = g.map_version_id "
                  "WHERE v.map_id = ? AND v.version = ? AND g.platform = ?"));
    q.bind(1, map_id).bind(2, map_version).bind(3, static_cast<int>(platform));
    if (!q.step()) return std::nullopt;
    PathwayGraph g{std::string(map_id), map_version, platform, q.text(0), q.blob(2), q.uint64(1)};
    verify_checksum(g.bytes, g.checksum, "pathway graph of " + version_name(map_id, map_version));
    return g;
  });
}

// ---- tasks --------------------------------------------------------------------------

namespace {

// Throws std::invalid_argument naming the first bad field of `task`.
void check_task(const NewTask& task) {
  internal::require_text(task.map_id, "NewTask.map_id");
  internal::require_text(task.name, "NewTask.name");
  static_cast<void>(core::Polygon(task.roi));  // throws std::invalid_argument naming the flaw
  if (!(task.deviation_threshold > 0.0 && task.deviation_threshold < 1.0)) {
    throw std::invalid_argument("NewTask.deviation_threshold must be in (0, 1)");
  }
  if (task.horizon < 1) throw std::invalid_argument("NewTask.horizon must be >= 1");
}

// Binds a task's definition to parameters 1..12 (map_id .. horizon) of an INSERT or UPDATE.
void bind_task(Query& q, const NewTask& task, std::span<const std::uint8_t> roi) {
  const auto& cam = task.camera;
  q.bind(1, task.map_id).bind(2, task.name).bind(3, roi);
  q.bind(4, cam.alpha_deg()).bind(5, cam.beta_deg()).bind(6, cam.d_view());
  q.bind(7, cam.gamma_h()).bind(8, cam.gamma_v()).bind(9, task.priority);
  if (task.platform) {
    q.bind(10, static_cast<int>(*task.platform));
  } else {
    q.bind(10, std::nullopt);
  }
  q.bind(11, task.deviation_threshold).bind(12, task.horizon);
}

}  // namespace

Result<std::int64_t> SqliteStore::add_task(const NewTask& task, std::string_view actor) {
  check_task(task);
  const auto roi = internal::pack_points(task.roi);
  if (auto why = impl_->blob_too_large("task ROI", roi.size())) {
    return refuse<std::int64_t>(Outcome::kTooLarge, *why);
  }
  return impl_->write([&](Connection& c) -> Result<std::int64_t> {
    if (!Query(c.prepare("SELECT 1 FROM maps WHERE map_id = ?")).bind(1, task.map_id).step()) {
      return refuse<std::int64_t>(Outcome::kNotFound, "map " + task.map_id + " not found");
    }
    const double now = impl_->now();
    Query q(
        c.prepare("INSERT INTO tasks (map_id, name, roi, alpha_deg, beta_deg, d_view, "
                  "gamma_h, gamma_v, priority, platform, deviation_threshold, horizon, "
                  "status, deleted_s, created_s, updated_s) "
                  "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, NULL, ?, ?)"));
    bind_task(q, task, roi);
    q.bind(13, static_cast<int>(TaskStatus::kActive)).bind(14, now).bind(15, now).run();
    Result<std::int64_t> r;
    r.value = c.last_insert_id();
    impl_->event(c, actor, "task.add", "task:" + std::to_string(r.value), task.name);
    return r;
  });
}

std::optional<TaskRecord> SqliteStore::task(std::int64_t id) const {
  static const std::string sql = select(kTaskColumns, "tasks WHERE id = ?");
  return impl_->read([&](Connection& c) -> std::optional<TaskRecord> {
    Query q(c.prepare(sql.c_str()));
    if (!q.bind(1, id).step()) return std::nullopt;
    return task_row(q);
  });
}

PageOf<TaskRecord> SqliteStore::tasks(Page page, bool include_deleted) const {
  static constexpr internal::Keyset key{"tasks", "id", "i"};
  static const auto sql =
      internal::paged_sql(key, kTaskColumns, "tasks", "?1 OR deleted_s IS NULL", 2);
  const auto cursor = internal::check_page(page, key);
  return impl_->read([&](Connection& c) {
    Query q(c.prepare(sql.get(cursor)));
    q.bind(1, include_deleted ? 1 : 0);
    internal::bind_page(q, 2, page, cursor);
    return internal::collect<TaskRecord>(q, page, key, task_row);
  });
}

Result<> SqliteStore::update_task(std::int64_t id, const NewTask& task, std::string_view actor) {
  check_task(task);
  const auto roi = internal::pack_points(task.roi);
  if (auto why = impl_->blob_too_large("task ROI", roi.size())) {
    return refuse(Outcome::kTooLarge, *why);
  }
  return impl_->write([&](Connection& c) -> Result<> {
    if (!Query(c.prepare("SELECT 1 FROM maps WHERE map_id = ?")).bind(1, task.map_id).step()) {
      return refuse(Outcome::kNotFound, "map " + task.map_id + " not found");
    }
    Query q(
        c.prepare("UPDATE tasks SET map_id = ?, name = ?, roi = ?, alpha_deg = ?, "
                  "beta_deg = ?, d_view = ?, gamma_h = ?, gamma_v = ?, priority = ?, "
                  "platform = ?, deviation_threshold = ?, horizon = ?, updated_s = ? "
                  "WHERE id = ? AND deleted_s IS NULL"));
    bind_task(q, task, roi);
    q.bind(13, impl_->now());
    q.bind(14, id).run();
    if (c.changes() == 0) {
      return refuse(Outcome::kNotFound, "task " + std::to_string(id) + " not found");
    }
    Query(c.prepare("DELETE FROM view_plans WHERE task_id = ?")).bind(1, id).run();
    impl_->event(c, actor, "task.edit", "task:" + std::to_string(id), task.name);
    return {};
  });
}

Result<> SqliteStore::set_task_status(std::int64_t id, TaskStatus status, std::string_view actor) {
  return impl_->write([&](Connection& c) -> Result<> {
    Query(
        c.prepare("UPDATE tasks SET status = ?, updated_s = ? WHERE id = ? AND deleted_s IS NULL"))
        .bind(1, static_cast<int>(status))
        .bind(2, impl_->now())
        .bind(3, id)
        .run();
    if (c.changes() == 0) {
      return refuse(Outcome::kNotFound, "task " + std::to_string(id) + " not found");
    }
    impl_->event(c, actor, "task.status", "task:" + std::to_string(id),
                 std::string(to_string(status)));
    return {};
  });
}

Result<> SqliteStore::delete_task(std::int64_t id, std::string_view actor) {
  return impl_->write([&](Connection& c) -> Result<> {
    const double now = impl_->now();
    Query(c.prepare("UPDATE tasks SET deleted_s = ?1, updated_s = ?1 WHERE id = ?2 AND "
                    "deleted_s IS NULL"))
        .bind(1, now)
        .bind(2, id)
        .run();
    if (c.changes() == 0) {
      return refuse(Outcome::kNotFound, "task " + std::to_string(id) + " not found");
    }
    impl_->event(c, actor, "task.delete", "task:" + std::to_string(id), "");
    return {};
  });
}

Result<> SqliteStore::put_view_plan(std::int64_t task_id, std::uint64_t map_version,
                                    core::PlatformKind platform, const core::PoseSequence& poses) {
  require_version(map_version, "map_version");
  require_platform(platform, "view plan platform");
  if (poses.empty()) throw std::invalid_argument("view plan poses must not be empty");
  for (const auto& p : poses) {
    core::require_finite(p.position, "view plan position");
    core::require_finite(p.yaw, "view plan yaw");
  }
  const auto blob = internal::pack_poses(poses);
  if (auto why = impl_->blob_too_large("view plan", blob.size())) {
    return refuse(Outcome::kTooLarge, *why);
  }
  return impl_->write([&](Connection& c) -> Result<> {
    if (!Query(c.prepare("SELECT 1 FROM tasks WHERE id = ?")).bind(1, task_id).step()) {
      return refuse(Outcome::kNotFound, "task " + std::to_string(task_id) + " not found");
    }
    Query(c.prepare("INSERT OR REPLACE INTO view_plans (task_id, map_version, platform, "
                    "created_s, poses) VALUES (?, ?, ?, ?, ?)"))
        .bind(1, task_id)
        .bind(2, map_version)
        .bind(3, static_cast<int>(platform))
        .bind(4, impl_->now())
        .bind(5, std::span<const std::uint8_t>(blob))
        .run();
    impl_->event(c, "server", "task.view_plan", "task:" + std::to_string(task_id),
                 std::to_string(poses.size()) + " poses on map version " +
                     std::to_string(map_version) + " for " +
                     std::string(core::to_string(platform)));
    return {};
  });
}

std::optional<ViewPlanRecord> SqliteStore::view_plan(std::int64_t task_id,
                                                     std::uint64_t map_version,
                                                     core::PlatformKind platform) const {
  return impl_->read([&](Connection& c) -> std::optional<ViewPlanRecord> {
    Query q(
        c.prepare("SELECT created_s, poses FROM view_plans WHERE task_id = ? AND map_version = ? "
                  "AND platform = ?"));
    if (!q.bind(1, task_id).bind(2, map_version).bind(3, static_cast<int>(platform)).step()) {
      return std::nullopt;
    }
    return ViewPlanRecord{task_id, map_version, platform, internal::unpack_poses(q.blob(1)),
                          q.real(0)};
  });
}

// ---- robots -------------------------------------------------------------------------

Result<> SqliteStore::upsert_robot(const core::RobotInfo& info) {
  internal::require_text(info.robot_id, "RobotInfo.robot_id");
  info.limits.validate();
  return impl_->write([&](Connection& c) -> Result<> {
    const double now = impl_->now();
    const auto& l = info.limits;
    Query q(c.prepare(
        "INSERT INTO robots (robot_id, platform, camera_z_min, camera_z_max, max_speed, "
        "max_accel, max_yaw_rate, radius, height, sensors, software_version, first_seen_s, "
        "last_seen_s) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?12) "
        "ON CONFLICT (robot_id) DO UPDATE SET platform = ?2, camera_z_min = ?3, "
        "camera_z_max = ?4, max_speed = ?5, max_accel = ?6, max_yaw_rate = ?7, radius = ?8, "
        "height = ?9, sensors = ?10, software_version = ?11, last_seen_s = ?12"));
    q.bind(1, info.robot_id).bind(2, static_cast<int>(l.kind)).bind(3, l.camera_z_min);
    q.bind(4, l.camera_z_max).bind(5, l.max_speed).bind(6, l.max_accel);
    q.bind(7, l.max_yaw_rate).bind(8, l.radius).bind(9, l.height).bind(10, info.sensors);
    q.bind(11, info.software_version).bind(12, now).run();
    impl_->event(c, info.robot_id, "robot.announce", "robot:" + info.robot_id,
                 std::string(core::to_string(l.kind)) + ", " + info.software_version);
    return {};
  });
}

Result<> SqliteStore::record_robot_seen(std::string_view robot_id, double battery,
                                        const core::ViewPose& pose) {
  internal::require_text(robot_id, "robot_id");
  if (!(battery >= 0.0 && battery <= 1.0)) {
    throw std::invalid_argument("robot battery must be a state of charge in [0, 1], got " +
                                std::to_string(battery));
  }
  core::require_finite(pose.position, "robot pose position");
  core::require_finite(pose.yaw, "robot pose yaw");
  return impl_->write([&](Connection& c) -> Result<> {
    bool had_home = false;
    {
      Query q(c.prepare("SELECT home_x IS NOT NULL FROM robots WHERE robot_id = ?"));
      if (!q.bind(1, robot_id).step()) {
        return refuse(Outcome::kNotFound, "robot " + std::string(robot_id) + " not found");
      }
      had_home = q.integer(0) != 0;
    }
    const auto& p = pose.position;
    Query(c.prepare("UPDATE robots SET last_seen_s = ?2, battery = ?3, pose_x = ?4, pose_y = ?5, "
                    "pose_z = ?6, pose_yaw = ?7, home_x = coalesce(home_x, ?4), "
                    "home_y = coalesce(home_y, ?5), home_z = coalesce(home_z, ?6), "
                    "home_yaw = coalesce(home_yaw, ?7) WHERE robot_id = ?1"))
        .bind(1, robot_id)
        .bind(2, impl_->now())
        .bind(3, battery)
        .bind(4, p.x())
        .bind(5, p.y())
        .bind(6, p.z())
        .bind(7, pose.yaw)
        .run();
    if (!had_home) {
      impl_->event(c, robot_id, "robot.home", "robot:" + std::string(robot_id),
                   "(" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ", " +
                       std::to_string(p.z()) + ")");
    }
    return {};
  });
}

std::optional<RobotRecord> SqliteStore::robot(std::string_view robot_id) const {
  static const std::string sql = select(kRobotColumns, "robots WHERE robot_id = ?");
  return impl_->read([&](Connection& c) -> std::optional<RobotRecord> {
    Query q(c.prepare(sql.c_str()));
    if (!q.bind(1, robot_id).step()) return std::nullopt;
    return robot_row(q);
  });
}

PageOf<RobotRecord> SqliteStore::robots(Page page) const {
  static constexpr internal::Keyset key{"robots", "robot_id", "s"};
  static const auto sql = internal::paged_sql(key, kRobotColumns, "robots", "", 1);
  const auto cursor = internal::check_page(page, key);
  return impl_->read([&](Connection& c) {
    Query q(c.prepare(sql.get(cursor)));
    internal::bind_page(q, 1, page, cursor);
    return internal::collect<RobotRecord>(q, page, key, robot_row);
  });
}

// ---- audit log ----------------------------------------------------------------------

std::int64_t SqliteStore::append_event(std::string_view actor, std::string_view action,
                                       std::string_view subject, std::string_view detail) {
  internal::require_text(actor, "event actor");
  internal::require_text(action, "event action");
  return impl_->write(
      [&](Connection& c) { return impl_->event(c, actor, action, subject, detail); });
}

PageOf<Event> SqliteStore::events(double from_s, double to_s, Page page) const {
  static constexpr internal::Keyset key{"events", "stamp_s, id", "ri"};
  static const auto sql = internal::paged_sql(key, "id, stamp_s, actor, action, subject, detail",
                                              "events", "stamp_s BETWEEN ?1 AND ?2", 3);
  const auto cursor = internal::check_page(page, key);
  return impl_->read([&](Connection& c) {
    Query q(c.prepare(sql.get(cursor)));
    q.bind(1, from_s).bind(2, to_s);
    internal::bind_page(q, 3, page, cursor);
    return internal::collect<Event>(q, page, key, [](const Query& r) {
      return Event{r.int64(0), r.real(1), r.text(2), r.text(3), r.text(4), r.text(5)};
    });
  });
}

}  // namespace adit::storage
