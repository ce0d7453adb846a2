// Simulation speed with the agent's planning and control in the loop, and agent tick times.
//
//   build/tests/bench/bench_agent
//
// Each benchmark runs one mission (or a fixed stretch of simulated time) once; the counters
// give simulated seconds per wall second (sim_x, target >= 10 with LiDAR and camera on) and
// the agent's tick time (planning + control) p50 / p99 in ms. Baselines in the same run:
// BM_SimulatorOnly (the same robot and sensors stepped with no agent) and
// BM_MineThreeAgents/0 (the three agents on one thread, against /1: a thread each, as three
// adit-agent processes would run). ADIT_MAP_HZ overrides the agents' current-map update rate
// (AgentConfig::map_update_hz, default 1 Hz).

#include "../agent/mission_harness.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>

namespace {

using adit::test::HarnessOptions;
using adit::test::MissionHarness;
using adit::test::scenario_data;

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * double(v.size() - 1))];
}

void report(benchmark::State& state, const MissionHarness& h, double sim_s, double wall_s) {
  state.counters["sim_s"] = sim_s;
  state.counters["sim_x"] = sim_s / wall_s;
  state.counters["tick_p50_ms"] = 1e3 * percentile(h.tick_times(), 0.5);
  state.counters["tick_p99_ms"] = 1e3 * percentile(h.tick_times(), 0.99);
  state.counters["agents"] = double(h.size());
}

void run_mission(benchmark::State& state, const std::string& scenario, HarnessOptions options,
                 double max_sim_s) {
  const auto& data = scenario_data(scenario);  // generated once, outside the timing
  for (auto _ : state) {
    MissionHarness h(data, options);
    if (!h.start()) state.SkipWithError("agents did not take their assignments");
    const double t0 = h.now();
    const auto w0 = std::chrono::steady_clock::now();
    const double t1 = h.run(max_sim_s);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    report(state, h, t1 - t0, wall);
  }
}

void BM_NominalOneAgent(benchmark::State& state) {
  run_mission(state, "nominal", HarnessOptions{}, 300.0);
}

// Arg 1: each agent and its robot on a thread of its own (as separate adit-agent processes
// would run); arg 0: all three on one thread (the baseline).
void BM_MineThreeAgents(benchmark::State& state) {
  const auto& data = scenario_data("mine");
  HarnessOptions options;
  options.threads = state.range(0) != 0;
  options.robot_tasks = adit::test::ground_fleet(data, 3);
  run_mission(state, "mine", options, 120.0);
}

void BM_SimulatorOnly(benchmark::State& state) {
  const auto& data = scenario_data("nominal");
  const auto world = std::make_shared<const adit::sim::World>(data.scenario.truth);
  for (auto _ : state) {
    const auto& r = data.scenario.robots.front();
    adit::sim::SimulatedRobot robot(world, r.limits, r.start);
    const auto w0 = std::chrono::steady_clock::now();
    robot.command_velocity({adit::core::Vec3(0.5, 0, 0), 0.0});
    for (int i = 0; i < 300; ++i) {
      robot.command_velocity({adit::core::Vec3(0.5, 0, 0), 0.0});
      robot.wait_until(robot.now() + 0.1);
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    state.counters["sim_x"] = robot.now() / wall;
  }
}

BENCHMARK(BM_SimulatorOnly)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_NominalOneAgent)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_MineThreeAgents)->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
