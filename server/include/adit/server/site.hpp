#pragma once

#include "adit/core/camera.hpp"
#include "adit/core/geometry.hpp"
#include "adit/core/mission.hpp"
#include "adit/core/platform.hpp"
#include "adit/mapping/collision_checker.hpp"
#include "adit/mapping/occupancy_map.hpp"
#include "adit/mapping/pathway_graph.hpp"
#include "adit/storage/records.hpp"
#include "adit/storage/sqlite_store.hpp"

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

/// How the Site imports maps and builds graphs.
struct SiteOptions {
  /// Voxel edge for point clouds and meshes (.pcd .ply .obj), m; OctoMap files keep theirs.
  double import_resolution_m{0.1};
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

/// The current version of one map, loaded once: occupancy, per platform checker + graph (each
/// built with the platform's reference limits, server::reference_limits). Immutable;
/// thread-safe.
class LoadedMap {
 public:
  /// Graph of the map for a platform, given its checker (built or loaded by the Site).
  using GraphSource =
      std::function<mapping::PathwayGraph(const mapping::CollisionChecker&, core::PlatformKind)>;

  /// Builds the checkers of `map` and gets each platform's graph from `graphs`; throws
  /// std::invalid_argument when the map holds no known voxel.
  LoadedMap(storage::MapVersionInfo info, core::MapBlob blob, mapping::OccupancyMap map,
            const GraphSource& graphs);
  LoadedMap(const LoadedMap&) = delete;
  LoadedMap& operator=(const LoadedMap&) = delete;

  [[nodiscard]] const storage::MapVersionInfo& info() const { return info_; }
  /// The stored bytes (`.bt`), as published to agents.
  [[nodiscard]] const core::MapBlob& blob() const { return blob_; }
  [[nodiscard]] const mapping::OccupancyMap& map() const { return map_; }
  [[nodiscard]] const mapping::PathwayGraph& graph(core::PlatformKind kind) const;
  [[nodiscard]] const mapping::CollisionChecker& checker(core::PlatformKind kind) const;

 private:
  friend class Site;  // sets info_ to the stored record before sharing the map
  storage::MapVersionInfo info_;
  core::MapBlob blob_;
  mapping::OccupancyMap map_;
  std::array<std::unique_ptr<mapping::CollisionChecker>, 2> checkers_;  // by PlatformKind
  std::array<std::unique_ptr<mapping::PathwayGraph>, 2> graphs_;        // refer to checkers_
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
  /// the store; a graph that is missing or fails to load (e.g. built for another checksum) is
  /// rebuilt and stored. Tasks without a plan on their map's current version for an allowed
  /// platform are planned (an import cut short). Throws std::invalid_argument on bad options,
  /// storage::StorageError when a stored map is corrupt.
  Site(storage::SqliteStore& store, SiteOptions options);

  /// Imports a map file (`.bt .ot .pcd .ply .obj`, mapping::import_map) as the next version of
  /// `map_id` (stored as `.bt`, provenance the file), with its graph per platform, the change
  /// from the version before (when both have one resolution) and every non-deleted task of the
  /// map re-planned on it. Throws std::invalid_argument naming the file when it fails to
  /// import or holds no known voxel, or on an empty or observed map id: nothing stored.
  storage::Result<storage::MapVersionInfo> import_map(const std::filesystem::path& file,
                                                      std::string_view map_id,
                                                      std::string_view actor);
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
  std::mutex write_mutex_;    // serialises changes
  mutable std::mutex mutex_;  // guards maps_
  std::map<std::string, std::shared_ptr<const LoadedMap>, std::less<>> maps_;
};

}  // namespace adit::server
