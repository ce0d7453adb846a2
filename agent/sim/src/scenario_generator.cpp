#include "adit/sim/scenario.hpp"

#include "drift_grid.hpp"
#include "scenario_parts.hpp"

#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

namespace adit::sim {
namespace internal {

// A rectangle on a vertical wall from `a` to `b` (floor points), between heights z0 and z1,
// its vertex order chosen so that the polygon's normal points along `into_drift`.
core::Polygon wall_roi(const core::Vec3& a, const core::Vec3& b, double z0, double z1,
                       const core::Vec3& into_drift) {
  std::vector<core::Vec3> v = {
      {a.x(), a.y(), z0}, {b.x(), b.y(), z0}, {b.x(), b.y(), z1}, {a.x(), a.y(), z1}};
  core::Polygon p(v);
  if (p.normal().dot(into_drift) >= 0.0) return p;
  return core::Polygon({v.rbegin(), v.rend()});
}

ScenarioTask ground_task(std::string name, core::Polygon roi, core::ResultStatus expected) {
  return ScenarioTask{std::move(name), std::move(roi), core::CameraModel{},
                      core::PlatformKind::kGround, expected};
}

namespace {

constexpr double kDriftHeight = 3.5;     // m, floor to back (roof)
constexpr double kHalfWidth = 2.0;       // m: drifts are 4 m wide
constexpr double kRowHeight = 0.5;       // m, wall mesh rows
constexpr double kSurveyHeight = 1.5;    // m, height of the survey scanner
constexpr double kSlabThickness = 1.3;   // m, the rock slab of the receding case
constexpr double kRoughness = 0.03;      // m, wall roughness amplitude
constexpr double kFineCell = 0.25;       // m, plan grid of the single-drift scenarios
constexpr double kFineResolution = 0.1;  // m, their historical OctoMap
constexpr double kMineCell = 0.5;        // m, plan grid of the mine
constexpr double kMineResolution = 0.2;  // m, its historical OctoMap

ScenarioRobot quadruped(std::string name, double x, double y, double yaw) {
  return ScenarioRobot{std::move(name), core::PlatformLimits::quadruped(),
                       core::ViewPose{core::Vec3(x, y, kStartHeight), yaw}};
}

core::Path survey_at_height(std::initializer_list<std::pair<double, double>> xy) {
  core::Path path;
  for (const auto& [x, y] : xy) path.emplace_back(x, y, kSurveyHeight);
  return path;
}

// A slab of rock against a wall: a box from the wall (embedded 0.3 m into it) reaching
// `thickness` into the drift, floor to roof. `outward` is the wall's normal into the drift.
TriangleMesh slab(const core::Vec3& wall_point_a, const core::Vec3& wall_point_b,
                  const core::Vec3& outward, double thickness) {
  Eigen::AlignedBox3d box;
  for (const core::Vec3& w : {wall_point_a, wall_point_b}) {
    box.extend(core::Vec3(w.x(), w.y(), -0.1) - 0.3 * outward);
    box.extend(core::Vec3(w.x(), w.y(), kDriftHeight + 0.1) + thickness * outward);
  }
  return make_box(box);
}

// A rock fall closing a drift: a wall of rock across it (embedded in walls, floor and roof)
// with rubble blocks at its foot. `along` is the drift's axis (unit, horizontal).
TriangleMesh rock_fall(const core::Vec3& centre, const core::Vec3& along, std::mt19937_64& rng) {
  const double yaw = std::atan2(along.y(), along.x());
  TriangleMesh m =
      make_oriented_box(core::Vec3(centre.x(), centre.y(), 0.5 * kDriftHeight),
                        core::Vec3(0.8, kHalfWidth + 0.3, 0.5 * kDriftHeight + 0.1), yaw);
  std::uniform_real_distribution<double> size(0.25, 0.55);
  std::uniform_real_distribution<double> across(-1.4, 1.4);
  std::uniform_real_distribution<double> ahead(0.9, 1.5);
  std::uniform_real_distribution<double> turn(0.0, std::numbers::pi);
  const core::Vec3 side(-along.y(), along.x(), 0.0);
  for (int i = 0; i < 4; ++i) {
    const double sign = i % 2 == 0 ? 1.0 : -1.0;
    const core::Vec3 half(size(rng), size(rng), 0.6 * size(rng));
    const core::Vec3 c = centre + sign * ahead(rng) * along + across(rng) * side;
    m.append(make_oriented_box(core::Vec3(c.x(), c.y(), half.z() - 0.05), half, turn(rng)));
  }
  return m;
}

DriftGrid straight_drift_grid(double length) {
  DriftGrid grid(-1.0, -kHalfWidth - 1.0, length + 1.0, kHalfWidth + 1.0, kFineCell);
  grid.carve(0.0, -kHalfWidth, length, kHalfWidth);
  return grid;
}

Scenario straight_drift(std::string name, std::string description, std::uint64_t seed) {
  Scenario s;
  s.name = std::move(name);
  s.description = std::move(description);
  s.seed = seed;
  s.historical =
      straight_drift_grid(40.0).mesh(kDriftHeight, kRowHeight, Roughness(kRoughness, seed));
  s.truth = s.historical;
  s.survey = survey_at_height({{0.5, 0.0}, {39.5, 0.0}});
  s.map_resolution = kFineResolution;
  s.robots.push_back(quadruped("quadruped-1", 2.0, 0.0, 0.0));
  return s;
}

// The paper's R1: a 6 x 2 m patch of the north wall of a straight drift.
core::Polygon r1_roi(double wall_y) {
  return wall_roi(core::Vec3(18.0, wall_y, 0.0), core::Vec3(24.0, wall_y, 0.0), 0.5, 2.5,
                  -core::Vec3::UnitY());
}

Scenario nominal(std::uint64_t seed) {
  Scenario s = straight_drift("nominal",
                              "The paper's R1: a straight 40 m drift, 4 m wide and 3.5 m high, "
                              "and a 6 x 2 m wall ROI; the true world is the historical one.",
                              seed);
  s.tasks.push_back(ground_task("R1", r1_roi(kHalfWidth)));
  return s;
}

Scenario receding(std::uint64_t seed) {
  Scenario s = straight_drift(
      "receding",
      "Evolving morphology: a 1.3 m rock slab lay against the ROI wall in the historical map "
      "and has been removed, so the true surface is 1.3 m further away than the ROI.",
      seed);
  s.historical.append(slab(core::Vec3(17.0, kHalfWidth, 0), core::Vec3(25.0, kHalfWidth, 0),
                           -core::Vec3::UnitY(), kSlabThickness));
  s.tasks.push_back(ground_task("R1", r1_roi(kHalfWidth - kSlabThickness)));
  return s;
}

Scenario obstacle(std::uint64_t seed) {
  Scenario s = straight_drift(
      "obstacle",
      "A new object (1.2 x 1.0 x 1.6 m equipment) stands in front of the ROI where the view "
      "poses at 2 m from the wall lie; the drift stays passable on both sides.",
      seed);
  s.truth.append(
      make_box(Eigen::AlignedBox3d(core::Vec3(20.4, -0.5, 0.0), core::Vec3(21.6, 0.5, 1.6))));
  s.tasks.push_back(ground_task("R1", r1_roi(kHalfWidth)));
  return s;
}

// A 44 m drift with the ROI beyond a rock fall at x = 22; with `bypass`, a parallel drift
// around a 20 x 8 m pillar joins it before and after the fall.
Scenario rockfall(bool bypass, std::uint64_t seed) {
  Scenario s;
  s.seed = seed;
  s.map_resolution = kFineResolution;
  DriftGrid grid(-1.0, -kHalfWidth - 1.0, 45.0, bypass ? 15.0 : kHalfWidth + 1.0, kFineCell);
  grid.carve(0.0, -kHalfWidth, 44.0, kHalfWidth);
  if (bypass) {
    grid.carve(8.0, 0.0, 36.0, 14.0);
    grid.fill(12.0, kHalfWidth, 32.0, 10.0);  // the pillar
    s.name = "rockfall";
    s.description =
        "A rock fall blocks the straight 44 m drift between the robot and the ROI; a parallel "
        "drift around a pillar (cross-cuts at x = 10 and x = 34) still leads there.";
    s.survey = survey_at_height({{0.5, 0}, {43.5, 0}, {10, 0}, {10, 12}, {34, 12}, {34, 0}});
  } else {
    s.name = "rockfall_dead_end";
    s.description =
        "A rock fall blocks the only drift between the robot and the ROI: the task is "
        "unreachable.";
    s.survey = survey_at_height({{0.5, 0}, {43.5, 0}});
  }
  s.historical = grid.mesh(kDriftHeight, kRowHeight, Roughness(kRoughness, seed));
  s.truth = s.historical;
  std::mt19937_64 rng(seed);
  s.truth.append(rock_fall(core::Vec3(22.0, 0.0, 0.0), core::Vec3::UnitX(), rng));
  s.tasks.push_back(
      ground_task("R1",
                  wall_roi(core::Vec3(37.0, -kHalfWidth, 0), core::Vec3(43.0, -kHalfWidth, 0), 0.5,
                           2.5, core::Vec3::UnitY()),
                  bypass ? core::ResultStatus::kCompleted : core::ResultStatus::kUnreachable));
  s.robots.push_back(quadruped("quadruped-1", 2.0, 0.0, 0.0));
  return s;
}

// Rock relief, floor slope and rubble for a generated world (mine_rough).
struct RockRelief {
  /// (wavelength, amplitude) octaves of a smooth 3D displacement field, m: cm to m.
  std::vector<std::pair<double, double>> octaves{{6.0, 0.20}, {1.5, 0.06}, {0.5, 0.02}};
  double floor_share{0.25};  ///< the field's vertical part on the floor is scaled by this
  double slope{0.05};        ///< floor (and everything) rises this much per metre of x
  int rubble{10};            ///< rubble blocks (0.1-0.35 m half-size) along the south wall
};

// Moves every vertex of `m` (a DriftGrid mesh, floor at z = 0) by the relief field (a sum of
// seeded plane waves per octave, continuous, so the mesh stays closed), then shears z by the
// slope; appends the rubble (on the sloped floor) between x_min and x_max.
void roughen(TriangleMesh& m, const RockRelief& relief, double x_min, double x_max,
             std::uint64_t seed) {
  std::mt19937_64 rng(seed ^ 0x5EEDULL);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * std::numbers::pi);
  struct Wave {
    core::Vec3 k;
    double phase;
    double amplitude;
    int axis;
  };
  std::vector<Wave> waves;
  for (const auto& [wavelength, amplitude] : relief.octaves) {
    for (int axis = 0; axis < 3; ++axis) {
      for (int w = 0; w < 2; ++w) {  // two waves per axis and octave
        const double a = angle(rng);
        const double b = angle(rng);
        const core::Vec3 dir(std::cos(a) * std::cos(b), std::sin(a) * std::cos(b), std::sin(b));
        waves.push_back(
            {dir * (2.0 * std::numbers::pi / wavelength), angle(rng), amplitude / 2.0, axis});
      }
    }
  }
  for (core::Vec3& v : m.vertices) {
    core::Vec3 d = core::Vec3::Zero();
    for (const Wave& w : waves) d[w.axis] += w.amplitude * std::sin(w.k.dot(v) + w.phase);
    if (v.z() < 1e-6) d.z() *= relief.floor_share;
    v += d;
  }
  std::uniform_real_distribution<double> along(x_min, x_max);
  std::uniform_real_distribution<double> size(0.1, 0.35);
  std::uniform_real_distribution<double> across(-kHalfWidth + 0.3, -kHalfWidth + 0.9);
  for (int i = 0; i < relief.rubble; ++i) {
    const core::Vec3 half(size(rng), size(rng), 0.6 * size(rng));
    m.append(
        make_oriented_box(core::Vec3(along(rng), across(rng), half.z() - 0.1), half, angle(rng)));
  }
  for (core::Vec3& v : m.vertices) v.z() += relief.slope * v.x();
}

// The nominal drift with rock relief (20 cm at 6 m, 6 cm at 1.5 m, 2 cm at 0.5 m), a floor
// rising 5 % along x and rubble along the south wall; R1 on the north wall through the relief
// at its centre; the depth-camera effects on.
Scenario mine_rough(std::uint64_t seed) {
  Scenario s = straight_drift(
      "mine_rough",
      "The nominal drift made rough: rock relief at several scales (20 cm at 6 m, 6 cm at "
      "1.5 m, 2 cm at 0.5 m wavelength), a floor rising 5 % along the drift, rubble along the "
      "south wall; depth noise growing with z^2, grazing holes and dark patches.",
      seed);
  roughen(s.historical, RockRelief{}, 4.0, 38.0, seed);
  s.truth = s.historical;
  s.sensors = real_camera_effects();
  const RayCaster caster(s.historical);
  s.tasks.push_back(ground_task(
      "R1", real_wall_roi(caster, 21.0, 0.0, core::Vec3::UnitY(), 6.0, 0.5, 2.5, true)));
  for (core::Vec3& p : s.survey) p.z() += RockRelief{}.slope * p.x();
  for (auto& r : s.robots) {
    r.start.position.z() =
        floor_at(caster, r.start.position.x(), r.start.position.y()) + kStartHeight;
  }
  return s;
}

// A small mine: a 124 m main drift, four 82 m cross drifts and a 94 m parallel drift
// (loops), 12 ROIs; a slab removed at one ROI, a rock fall in one cross drift (bypassed by
// the loops) and one closing the dead-end south of another (beyond its ROIs).
Scenario mine(std::uint64_t seed) {
  Scenario s;
  s.name = "mine";
  s.description =
      "A drift network of about 500 m (main drift, four cross drifts, a parallel drift "
      "closing loops) with 12 ROIs (10 for quadrupeds, 2 high ones for the drone), 3 "
      "quadrupeds and a drone; a slab at ROI C50-east is gone, a rock fall closes cross "
      "drift 80 at y = 11 (every ROI stays reachable through the loops) and another the "
      "dead-end south of cross drift 110 at y = -34 (its face at y = -40 is cut off).";
  s.seed = seed;
  s.map_resolution = kMineResolution;
  const double crosses[] = {20.0, 50.0, 80.0, 110.0};
  DriftGrid grid(-1.0, -42.0, 126.0, 44.0, kMineCell);
  grid.carve(0.0, -kHalfWidth, 124.0, kHalfWidth);
  for (const double c : crosses) grid.carve(c - kHalfWidth, -40.0, c + kHalfWidth, 42.0);
  grid.carve(18.0, 38.0, 112.0, 42.0);
  s.historical = grid.mesh(kDriftHeight, kRowHeight, Roughness(kRoughness, seed));
  s.truth = s.historical;
  // History: a slab against the east wall of cross drift 50, gone today.
  s.historical.append(slab(core::Vec3(52.0, -31.0, 0), core::Vec3(52.0, -23.0, 0),
                           -core::Vec3::UnitX(), kSlabThickness));
  std::mt19937_64 rng(seed);
  s.truth.append(rock_fall(core::Vec3(80.0, 11.0, 0.0), core::Vec3::UnitY(), rng));
  s.truth.append(rock_fall(core::Vec3(110.0, -34.0, 0.0), core::Vec3::UnitY(), rng));

  for (const double c : crosses) {
    const std::string id = std::to_string(static_cast<int>(c));
    const double east = c + kHalfWidth - (c == 50.0 ? kSlabThickness : 0.0);
    s.tasks.push_back(ground_task(
        "C" + id + "-east", wall_roi(core::Vec3(east, -30.0, 0), core::Vec3(east, -24.0, 0), 0.5,
                                     2.5, -core::Vec3::UnitX())));
    s.tasks.push_back(ground_task("C" + id + "-west", wall_roi(core::Vec3(c - kHalfWidth, 24.0, 0),
                                                               core::Vec3(c - kHalfWidth, 30.0, 0),
                                                               0.5, 2.5, core::Vec3::UnitX())));
  }
  for (const double c : {20.0, 80.0}) {
    s.tasks.push_back(
        ground_task("C" + std::to_string(static_cast<int>(c)) + "-face",
                    wall_roi(core::Vec3(c - 1.5, -40.0, 0), core::Vec3(c + 1.5, -40.0, 0), 0.5, 2.5,
                             core::Vec3::UnitY())));
  }
  const auto aerial_task = [](std::string name, core::Polygon roi) {
    return ScenarioTask{std::move(name), std::move(roi), core::CameraModel{},
                        core::PlatformKind::kAerial, core::ResultStatus::kCompleted};
  };
  s.tasks.push_back(aerial_task(
      "M-north-high", wall_roi(core::Vec3(60, kHalfWidth, 0), core::Vec3(66, kHalfWidth, 0), 1.8,
                               3.2, -core::Vec3::UnitY())));
  s.tasks.push_back(aerial_task(
      "M-south-high", wall_roi(core::Vec3(95, -kHalfWidth, 0), core::Vec3(101, -kHalfWidth, 0), 1.8,
                               3.2, core::Vec3::UnitY())));

  s.robots.push_back(quadruped("quadruped-1", 2.0, -1.0, 0.0));
  s.robots.push_back(quadruped("quadruped-2", 4.0, 1.0, 0.0));
  s.robots.push_back(quadruped("quadruped-3", 6.0, -1.0, 0.0));
  s.robots.push_back(ScenarioRobot{"drone-1", core::PlatformLimits::aerial(),
                                   core::ViewPose{core::Vec3(8.0, 1.0, 1.5), 0.0}});
  s.survey = survey_at_height({{1, 0},
                               {123, 0},
                               {110, 0},
                               {110, -39},
                               {110, 40},
                               {80, 40},
                               {80, -39},
                               {80, 40},
                               {50, 40},
                               {50, -39},
                               {50, 40},
                               {20, 40},
                               {20, -39}});
  return s;
}

}  // namespace
}  // namespace internal

std::vector<std::string> scenario_names() {
  return {"nominal", "receding", "rockfall", "rockfall_dead_end", "obstacle", "mine", "mine_rough"};
}

std::vector<std::string> data_scenario_names() { return {"subt_cave", "jinchuan"}; }

Scenario generate_scenario(std::string_view name, std::uint64_t seed,
                           const std::filesystem::path& data) {
  if (name == "nominal") return internal::nominal(seed);
  if (name == "receding") return internal::receding(seed);
  if (name == "rockfall") return internal::rockfall(true, seed);
  if (name == "rockfall_dead_end") return internal::rockfall(false, seed);
  if (name == "obstacle") return internal::obstacle(seed);
  if (name == "mine") return internal::mine(seed);
  if (name == "mine_rough") return internal::mine_rough(seed);
  if (name == "subt_cave") return internal::subt_cave(data, seed);
  if (name == "jinchuan") return internal::jinchuan(data, seed);
  std::string accepted;
  for (const auto& n : scenario_names()) accepted += (accepted.empty() ? "" : ", ") + n;
  for (const auto& n : data_scenario_names()) accepted += ", " + n + " (with its data folder)";
  throw std::invalid_argument("unknown scenario '" + std::string(name) +
                              "'; accepted: " + accepted);
}

}  // namespace adit::sim
