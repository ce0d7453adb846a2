#pragma once

// Pieces the scenario generators share (scenario_generator.cpp, real_worlds.cpp).

#include "adit/sim/ray_caster.hpp"
#include "adit/sim/scenario.hpp"

#include <filesystem>
#include <string>

namespace adit::sim::internal {

/// Height of a quadruped's camera above the floor at its start, m.
inline constexpr double kStartHeight = 0.8;

/// A rectangle on a vertical wall from `a` to `b` (floor points), between heights z0 and z1,
/// its vertex order chosen so that the polygon's normal points along `into_drift`.
[[nodiscard]] core::Polygon wall_roi(const core::Vec3& a, const core::Vec3& b, double z0, double z1,
                                     const core::Vec3& into_drift);

/// A ground task with the paper's camera.
[[nodiscard]] ScenarioTask ground_task(
    std::string name, core::Polygon roi,
    core::ResultStatus expected = core::ResultStatus::kCompleted);

/// The first surface above (x, y, `below`) in `caster`'s world (the floor where nothing lies
/// under it), m; throws std::logic_error when there is none.
[[nodiscard]] double floor_at(const RayCaster& caster, double x, double y, double below = -3.0);

/// An ROI on a real (irregular) wall: rays cast from the standoff point (`x`, `y`, heights
/// [z0, z1] above its floor) along `toward` (horizontal, unit) over a `width` grid find the
/// wall; the ROI is the rectangle through the centre ray's hit (the hits' median depth where
/// that ray meets a hole), vertical when `vertical` (else in the hits' least-squares plane),
/// moved `offset` m along its normal. Throws std::logic_error when the rays find no wall.
[[nodiscard]] core::Polygon real_wall_roi(const RayCaster& caster, double x, double y,
                                          const core::Vec3& toward, double width, double z0,
                                          double z1, bool vertical, double offset = 0.0,
                                          double below = -3.0);

/// The depth-camera effects of the newer scenarios (SCENARIOS.md, "Sensors"): a
/// stereo-like sigma(z) = 5 mm + 0.0025 z^2 (1 cm at 2 m, 4.5 cm at 4 m), no depth beyond
/// 80 deg incidence, 3 % of the surface dark.
[[nodiscard]] inline ScenarioSensors real_camera_effects() {
  return ScenarioSensors{0.0025, 80.0, 0.03};
}

/// The scenarios built from real geometry in the data folder (`data` is the folder holding
/// `maps/`): subt_cave and jinchuan (real_worlds.cpp). Throw std::invalid_argument naming the
/// missing file.
[[nodiscard]] Scenario subt_cave(const std::filesystem::path& data, std::uint64_t seed);
[[nodiscard]] Scenario jinchuan(const std::filesystem::path& data, std::uint64_t seed);

}  // namespace adit::sim::internal
