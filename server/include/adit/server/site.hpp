#pragma once

#include "adit/core/camera.hpp"
#include "adit/core/geometry.hpp"
#include "adit/core/mission.hpp"
#include "adit/core/platform.hpp"
#include "adit/mapping/map_import.hpp"
#include "adit/mapping/collision_checker.hpp"
#include "adit/mapping/occupancy_map.hpp"
#include "adit/mapping/pathway_graph.hpp"
#include "adit/storage/records.hpp"
#include "adit/storage/sqlite_store.hpp"
#include "adit/server/travel_cost.hpp"

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

// The site's maps and tasks (issue 12, items 2 and 3): map files imported as versions with a
// pathway graph per platform and the change from the version before; tasks validated, with a
// global view plan per platform on the current version of their map, re-planned on each new
// version. Everything is stored in the SqliteStore; the Site keeps each map's current version
// loaded.

namespace adit::server {

class EventHub;

/// How the Site imports maps and builds graphs.
struct SiteOptions {
  /// Voxel edge for point clouds and meshes (.pcd .ply .obj), m; OctoMap files keep theirs.
  double import_resolution_m{0.1};
  /// Voxel edge of the map the ground pathway graph and its checker are built over, m: each
  /// map version coarsened to it (mapping::coarsened), a coarser map keeping its own. The
  /// graphs rank tasks by traversable distance, where metres suffice (agents plan on the full
  /// map); a passage narrower than a body plus about two such voxels may close on them. In
  /// [OccupancyMap::kMinResolution, kMaxResolution].
  double graph_resolution_m{0.25};
  /// As graph_resolution_m, for the aerial graph, whose fine grid fills the drifts' volume
  /// (the `mine` scenario, 0.2 m: 61 s to build and 30 s to load at 0.25 m, 0.7 s and 0.6 s
  /// at 0.5 m). A drone's pose within about 0.6 m of the floor or a wall lies in no valid
  /// voxel of the 0.5 m map: the travel costs anchor it at the nearest valid point within
  /// kAnchorReach (server::anchor_near).
  double aerial_graph_resolution_m{0.5};

  /// graph_resolution_m or aerial_graph_resolution_m, by platform.
  [[nodiscard]] double graph_resolution(core::PlatformKind kind) const {
    return kind == core::PlatformKind::kAerial ? aerial_graph_resolution_m : graph_resolution_m;
  }
  /// Pathway graph parameters (both platforms).
  mapping::GraphOptions graph;
};

/// What an operator defines as a task: an ROI on a map and how to inspect it.
struct TaskDefinition {
  std::string map_id;
  std::string name;             ///< operator's label
  std::vector<core::Vec3> roi;  ///< polygon vertices on the map, m (core::Polygon)
  core::CameraModel camera;
  int priority{0};                             ///< larger first
  std::optional<core::PlatformKind> platform;  ///< nullopt: either platform may do it
  double deviation_threshold{0.5};             ///< Gamma_t, (0, 1)
  int horizon{8};                              ///< N, >= 1

  /// Throws std::invalid_argument naming the field: an empty map id or name, an ROI that is
  /// not a valid polygon, a threshold outside (0, 1) or a horizon below 1.
  void validate() const;
};

/// The current version of one map, loaded once: occupancy at full resolution (as stored and
/// sent to agents), and per platform a checker + graph over graph_map(), the map coarsened to
/// SiteOptions::graph_resolution (each built with the platform's reference limits,
/// server::reference_limits). Immutable; thread-safe.
class LoadedMap {
 public:
  /// Graph of the map for a platform, given its checker (built or loaded by the Site). Called
  /// once per platform, for the two platforms at once on two threads: must be thread-safe.
  using GraphSource =
      std::function<mapping::PathwayGraph(const mapping::CollisionChecker&, core::PlatformKind)>;

  /// Coarsens `map` per platform to `options`.graph_resolution (a coarser map is kept as it
  /// is), builds the checkers over that and gets each platform's graph from `graphs`; throws
  /// std::invalid_argument when the map holds no known voxel or a resolution is out of range
  /// (mapping::coarsened).
  LoadedMap(storage::MapVersionInfo info, core::MapBlob blob, mapping::OccupancyMap map,
            const SiteOptions& options, const GraphSource& graphs);
  LoadedMap(const LoadedMap&) = delete;
  LoadedMap& operator=(const LoadedMap&) = delete;

  [[nodiscard]] const storage::MapVersionInfo& info() const { return info_; }
  /// The stored bytes (`.bt`), as published to agents.
  [[nodiscard]] const core::MapBlob& blob() const { return blob_; }
  /// The map at full resolution (view planning, change detection).
  [[nodiscard]] const mapping::OccupancyMap& map() const { return map_; }
  /// The map a platform's checker and graph are built over: map() coarsened to the Site's
  /// graph resolution for it, or map() itself when that is as coarse. The graph is bound to
  /// this map's checksum (PathwayGraph::to_bytes), not to the stored blob's.
  [[nodiscard]] const mapping::OccupancyMap& graph_map(core::PlatformKind kind) const;
  [[nodiscard]] const mapping::PathwayGraph& graph(core::PlatformKind kind) const;
  [[nodiscard]] const mapping::CollisionChecker& checker(core::PlatformKind kind) const;
  /// The tasks' anchors and task-to-task rows on this version's graphs, by task id, kept for
  /// the life of the version: every mission and re-plan on it ranks its tasks without anchoring
  /// them or searching their rows again (thread-safe, see TaskAnchorCache).
  [[nodiscard]] const TaskAnchorCache& task_anchors() const { return *task_anchors_; }
  /// Anchors the first and last pose of task `task_id`'s plan for `kind` into task_anchors()
  /// (when not empty), replacing what was kept for it there.
  void warm(std::int64_t task_id, const core::PoseSequence& plan, core::PlatformKind kind) const;

 private:
  friend class Site;  // sets info_ to the stored record before sharing the map
  storage::MapVersionInfo info_;
  core::MapBlob blob_;
  mapping::OccupancyMap map_;
  std::array<std::optional<mapping::OccupancyMap>, 2> graph_maps_;      // nullopt: map_ itself
  std::array<std::unique_ptr<mapping::CollisionChecker>, 2> checkers_;  // by PlatformKind
  std::array<std::unique_ptr<mapping::PathwayGraph>, 2> graphs_;        // refer to checkers_
  std::unique_ptr<TaskAnchorCache> task_anchors_;                       // over graphs_
};

/// What import_site stored.
struct SiteImport {
  std::vector<storage::MapVersionInfo> maps;  ///< in file order
  std::vector<std::int64_t> task_ids;         ///< in file order
};

/// The site's maps and tasks over the store (which must outlive the Site).
///
/// Bad input throws std::invalid_argument naming what was wrong and leaves the database as it
/// was; expected outcomes (unknown map or task, a version stored already, an ROI that gets no
/// view pose) are storage::Result values with a reason. Thread-safe: changes are serialised,
/// readers run beside them (a LoadedMap is shared: a mission keeps the version it started on).
class Site {
 public:
  /// Loads every map's latest version (maps observed by robots excepted) and its graphs from
  /// the store; a graph that is missing or fails to load (e.g. built for another checksum, as
  /// after a change of a graph resolution) is rebuilt and stored. Tasks without a plan on their
  /// map's current version for an allowed platform are planned (an import cut short). Throws
  /// std::invalid_argument on bad options, storage::StorageError when a stored map is corrupt.
  /// With a `hub` (outliving the Site), an imported version that changed the map publishes a
  /// live `map.changed` event (the stored MapChange).
  Site(storage::SqliteStore& store, SiteOptions options, EventHub* hub = nullptr);

  /// Imports a map file (`.bt .ot .pcd .ply .obj`, mapping::import_map with `options`: up
  /// axis, scale) as the next version of `map_id` (stored as `.bt`, provenance the file), with
  /// its graph per platform, the change from the version before (when both have one
  /// resolution) and every non-deleted task of the map re-planned on it; a `map.import` event
  /// carries the import report's summary (counts read, dropped and why, used), which is also
  /// written to `report` when given. Throws std::invalid_argument naming the file when it
  /// fails to import or holds no known voxel, or on an empty or observed map id or bad
  /// options: nothing stored.
  storage::Result<storage::MapVersionInfo> import_map(const std::filesystem::path& file,
                                                      std::string_view map_id,
                                                      std::string_view actor,
                                                      const mapping::ImportOptions& options = {},
                                                      mapping::ImportReport* report = nullptr);
  /// Stores a map a robot observed during a mission as a map version with provenance
  /// `mission_id` (kNotFound for an unknown mission, kConflict when that version is stored).
  /// Throws std::invalid_argument when blob.map_id is not a core::observed_map_id or the blob
  /// does not parse (checksum, format, bytes): nothing stored.
  storage::Result<storage::MapVersionInfo> store_observed_map(const core::MapBlob& blob,
                                                              std::int64_t mission_id,
                                                              std::string_view actor);

  /// Validates (TaskDefinition::validate, throws) and stores a task with its view plan per
  /// allowed platform on the current version of its map. kNotFound for a map that is not
  /// loaded; kConflict, naming the platforms tried, when no allowed platform gets a view pose
  /// (nothing stored).
  storage::Result<std::int64_t> add_task(const TaskDefinition& task, std::string_view actor);
  /// Replaces a task's definition (validated as add_task) and re-plans it; kNotFound for an
  /// absent or deleted task or an unknown map, kConflict as add_task (nothing changed).
  storage::Result<> edit_task(std::int64_t id, const TaskDefinition& task, std::string_view actor);
  /// Soft-deletes a task (its history stays); kNotFound if absent or deleted already.
  storage::Result<> delete_task(std::int64_t id, std::string_view actor);

  /// Imports a site folder: `DIR/site.json` (format in server/README.md) names maps (files
  /// relative to DIR) and their tasks; every map is imported, then every task added. The file
  /// is checked whole first: a malformed one throws std::invalid_argument naming the file and
  /// the JSON path, and nothing is stored. The first entry refused (a Result not ok) stops the
  /// import and is returned with its reason naming the entry; what was stored before stays.
  storage::Result<SiteImport> import_site(const std::filesystem::path& dir, std::string_view actor);

  /// The current version of a map; null when the map has none loaded.
  [[nodiscard]] std::shared_ptr<const LoadedMap> current_map(std::string_view map_id) const;
  /// One version of a map: the current one, or an older one loaded from the store (with its
  /// plans' anchors; kept while someone holds it, e.g. a mission restored after a newer
  /// version was imported). Null when the store has no such version. Throws
  /// storage::StorageError when its bytes are corrupt.
  [[nodiscard]] std::shared_ptr<const LoadedMap> map_version(std::string_view map_id,
                                                             std::uint64_t version);
  /// The task's view plan for `platform` on the current version of its map; nullopt when the
  /// task is deleted, not for that platform, or has no plan there.
  [[nodiscard]] std::optional<core::PoseSequence> view_plan(std::int64_t task_id,
                                                            core::PlatformKind platform) const;

 private:
  [[nodiscard]] std::shared_ptr<const LoadedMap> load(const storage::MapVersionInfo& info);
  [[nodiscard]] std::vector<storage::TaskRecord> tasks_of(std::string_view map_id) const;
  void publish(std::shared_ptr<const LoadedMap> map);

  storage::SqliteStore& store_;
  SiteOptions options_;
  EventHub* hub_;
  std::mutex write_mutex_;    // serialises changes
  mutable std::mutex mutex_;  // guards maps_
  std::map<std::string, std::shared_ptr<const LoadedMap>, std::less<>> maps_;
};

}  // namespace adit::server
