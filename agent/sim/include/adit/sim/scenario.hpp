#pragma once

#include "adit/core/camera.hpp"
#include "adit/core/geometry.hpp"
#include "adit/core/mission.hpp"
#include "adit/core/platform.hpp"
#include "adit/core/polygon.hpp"
#include "adit/mapping/occupancy_map.hpp"
#include "adit/sim/mesh.hpp"
#include "adit/sim/sensors.hpp"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace octomap {
class OcTree;
}

namespace adit::sim {

/// One inspection task of a scenario: an ROI on the historical surface and its camera.
struct ScenarioTask {
  std::string name;   ///< unique within the scenario
  core::Polygon roi;  ///< on the historical surface; the normal points into the drift
  core::CameraModel camera;
  core::PlatformKind platform{core::PlatformKind::kGround};  ///< platform meant to inspect it
  /// What a correct agent achieves: kCompleted, or kUnreachable when the true world blocks
  /// every route (rockfall without alternative).
  core::ResultStatus expected{core::ResultStatus::kCompleted};
};

/// One robot of a scenario and where it starts.
struct ScenarioRobot {
  std::string name;             ///< unique within the scenario
  core::PlatformLimits limits;  ///< platform kind and motion / body limits
  core::ViewPose start;         ///< camera mount pose; a ground robot's z is its camera height
};

/// The depth-camera effects a scenario turns on (agent/sim/SCENARIOS.md, "Sensors"); the
/// defaults leave the camera as it is (constant noise, no holes).
struct ScenarioSensors {
  double depth_noise_quadratic{0.0};  ///< DepthCameraConfig::depth_noise_quadratic, 1/m
  double grazing_limit_deg{90.0};     ///< DepthCameraConfig::grazing_limit_deg
  double dark_fraction{0.0};          ///< DepthCameraConfig::dark_fraction

  /// `camera` with these effects (validated there).
  void apply(DepthCameraConfig& camera) const {
    camera.depth_noise_quadratic = depth_noise_quadratic;
    camera.grazing_limit_deg = grazing_limit_deg;
    camera.dark_fraction = dark_fraction;
  }
};

/// A scenario: a historical world (what the map knows), the true world (what the robots
/// meet), tasks and robots. See agent/sim/SCENARIOS.md for the file format.
struct Scenario {
  std::string name;                   ///< one of `scenario_names()` for generated scenarios
  std::string description;            ///< what the scenario is for, free text
  TriangleMesh historical;            ///< the world as the historical map saw it
  TriangleMesh truth;                 ///< the world as it is now
  std::vector<ScenarioTask> tasks;    ///< the inspection tasks
  std::vector<ScenarioRobot> robots;  ///< the robots and their start poses
  core::Path survey;                  ///< path of the survey that made the historical map, m
  double map_resolution{0.1};         ///< voxel size of the historical OctoMap, m
  std::uint64_t seed{1};              ///< seed the generator used
  ScenarioSensors sensors;            ///< depth-camera effects the robots' cameras get
  /// The historical OctoMap file: set by `write_scenario` and `load_scenario`.
  std::filesystem::path historical_map_path;
};

/// Names of the procedural scenarios (`generate_scenario` needs nothing else): nominal,
/// receding, rockfall, rockfall_dead_end, obstacle, mine, mine_rough.
[[nodiscard]] std::vector<std::string> scenario_names();

/// Names of the scenarios built from real geometry in the data folder (`generate_scenario`'s
/// `data`): subt_cave (maps/subt_cave/straight.obj, corner01.obj), jinchuan
/// (maps/jinchuan_mine/21_all_25_all_downsampled.pcd).
[[nodiscard]] std::vector<std::string> data_scenario_names();

/// Generates a scenario deterministically from `seed` (wall roughness, rock shapes); the
/// data scenarios read their geometry from `data` (the folder holding `maps/`). Throws
/// std::invalid_argument for an unknown name, listing the accepted ones, or for a data
/// scenario whose files are not in `data`, naming the file.
[[nodiscard]] Scenario generate_scenario(std::string_view name, std::uint64_t seed = 1,
                                         const std::filesystem::path& data = {});

/// The historical OctoMap of a world as a survey along `survey` would have left it: surface
/// voxels seen from the survey occupied, the space between them and the survey free,
/// everything else unknown. Throws std::invalid_argument for an empty survey or a
/// non-positive resolution.
[[nodiscard]] std::unique_ptr<octomap::OcTree> build_historical_octree(
    const TriangleMesh& historical, const core::Path& survey, double resolution);

/// Writes `scenario.json`, `historical.obj`, `true.obj`, `historical.bt` (built with
/// `build_historical_octree`) and `site.json` (write_site_json) into `dir` (created if needed)
/// and sets `scenario.historical_map_path`. Throws std::runtime_error when a file cannot be
/// written.
void write_scenario(Scenario& scenario, const std::filesystem::path& dir);

/// Writes `dir/site.json`, the scenario as a site for adit-server (server/README.md, "Site
/// folders"): map id `scenario.name` from `historical.bt`, every task with its platform and
/// priority 0. Throws std::runtime_error when the file cannot be written.
void write_site_json(const Scenario& scenario, const std::filesystem::path& dir);

/// Reads an OctoMap binary file (a scenario's `historical_map_path`) whole, through
/// mapping::OccupancyMap::from_bytes (every node the header announces is checked before OctoMap
/// reads it). Throws std::invalid_argument naming the file when it cannot be read, is not a
/// `.bt` file, or is truncated or corrupt.
[[nodiscard]] mapping::OccupancyMap read_historical_map(const std::filesystem::path& file);

/// Loads and validates a scenario folder; throws std::invalid_argument naming the file and
/// field for a missing file, malformed JSON, an unsupported format version, a missing or
/// mistyped field, an invalid polygon, camera or platform, or a bad mesh.
[[nodiscard]] Scenario load_scenario(const std::filesystem::path& dir);

}  // namespace adit::sim
