// Simulator benchmarks: simulated seconds per wall second with LiDAR and depth camera on, and
// rays per second of the Embree caster against OctoMap castRay on the same world and rays.
//   ./build/tests/bench/bench_sim --benchmark_min_time=2
#include "adit/sim/scenario.hpp"
#include "adit/sim/simulated_robot.hpp"

#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <vector>

namespace {

using adit::core::Vec3;
namespace sim = adit::sim;

struct Rays {
  std::vector<Vec3> origins;
  std::vector<Vec3> directions;
};

constexpr double kRayRange = 20.0;

// 100,000 random rays from random points on the drift axis of the nominal scenario.
const Rays& nominal_rays() {
  static const Rays rays = [] {
    Rays r;
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> x(2.0, 38.0);
    std::normal_distribution<double> n(0.0, 1.0);
    for (int i = 0; i < 100000; ++i) {
      r.origins.emplace_back(x(rng), 0.0, 1.5);
      r.directions.push_back(Vec3(n(rng), n(rng), n(rng)).normalized());
    }
    return r;
  }();
  return rays;
}

const sim::Scenario& scenario(const std::string& name) {
  static std::map<std::string, sim::Scenario> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, sim::generate_scenario(name)).first;
  return it->second;
}

void BM_RaysEmbreeSingle(benchmark::State& state) {
  const sim::RayCaster caster(scenario("nominal").historical);
  const Rays& rays = nominal_rays();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(caster.cast(rays.origins[i], rays.directions[i], kRayRange));
    i = (i + 1) % rays.origins.size();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.counters["triangles"] = static_cast<double>(caster.triangle_count());
}
BENCHMARK(BM_RaysEmbreeSingle);

// Whole LiDAR sweeps (32 x 512, coherent 16-ray packets) from points on the drift axis.
void BM_RaysLidarSweep(benchmark::State& state) {
  const sim::RayCaster caster(scenario("nominal").historical);
  const sim::Lidar lidar(sim::LidarConfig{});
  const Rays& rays = nominal_rays();
  std::mt19937_64 rng(1);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        lidar.scan(caster, rays.origins[i], 0.1 * static_cast<double>(i), 0.0, 1, rng));
    i = (i + 1) % rays.origins.size();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * 32 * 512);
}
BENCHMARK(BM_RaysLidarSweep)->Unit(benchmark::kMillisecond);

// Baseline: OctoMap castRay on the scenario's historical map (0.1 m), same rays.
void BM_RaysOctomapCastRay(benchmark::State& state) {
  const sim::Scenario& s = scenario("nominal");
  static const auto tree = sim::build_historical_octree(s.historical, s.survey, s.map_resolution);
  const Rays& rays = nominal_rays();
  std::size_t i = 0;
  octomap::point3d end;
  for (auto _ : state) {
    const Vec3& o = rays.origins[i];
    const Vec3& d = rays.directions[i];
    benchmark::DoNotOptimize(
        tree->castRay(octomap::point3d(static_cast<float>(o.x()), 0.0f, 1.5f),
                      octomap::point3d(static_cast<float>(d.x()), static_cast<float>(d.y()),
                                       static_cast<float>(d.z())),
                      end, true, kRayRange));
    i = (i + 1) % rays.origins.size();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.counters["leaves"] = static_cast<double>(tree->getNumLeafNodes());
}
BENCHMARK(BM_RaysOctomapCastRay);

// LiDAR 32 x 512 at 10 Hz and depth camera 160 x 100 at 5 Hz (the defaults), 10 ms steps.
sim::SimulationConfig sensors_on() { return sim::SimulationConfig{}; }

// Runs `robots` of `scenario_name` in lockstep for 10 simulated seconds per iteration, each
// walking its drift at 0.8 m/s with a slow turn; reports simulated seconds per wall second.
void run_fleet(benchmark::State& state, const std::string& scenario_name, std::size_t robots) {
  const sim::Scenario& s = scenario(scenario_name);
  const auto world = std::make_shared<const sim::World>(s.truth);
  std::vector<std::unique_ptr<sim::SimulatedRobot>> fleet;
  for (std::size_t r = 0; r < robots; ++r) {
    sim::SimulationConfig config = sensors_on();
    config.seed = r + 1;
    fleet.push_back(std::make_unique<sim::SimulatedRobot>(world, s.robots[r].limits,
                                                          s.robots[r].start, config));
  }
  constexpr double kTick = 0.1;  // the agent's command rate, 10 Hz
  constexpr double kSpan = 10.0;
  double simulated = 0.0;
  std::uint64_t rays = 0;
  for (auto _ : state) {
    const double t0 = fleet.front()->now();
    for (double t = t0 + kTick; t <= t0 + kSpan + 1e-9; t += kTick) {
      for (auto& robot : fleet) {
        const double turn = 0.3 * std::sin(0.5 * t);
        robot->command_velocity({Vec3(0.8, 0, 0), turn, adit::agent::CommandFrame::kBody});
        robot->wait_until(t);
      }
    }
    simulated += kSpan;
  }
  for (const auto& robot : fleet) rays += robot->rays_cast();
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
  state.counters["rays_per_s"] =
      benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
  state.counters["robots"] = static_cast<double>(robots);
}

void BM_SimNominalOneRobot(benchmark::State& state) { run_fleet(state, "nominal", 1); }
BENCHMARK(BM_SimNominalOneRobot)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SimMineThreeRobots(benchmark::State& state) { run_fleet(state, "mine", 3); }
BENCHMARK(BM_SimMineThreeRobots)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
