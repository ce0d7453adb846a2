// Mapping benchmarks. Run: build/tests/bench/bench_mapping --benchmark_min_time=0.05
// (ADIT_DATA_DIR=<shared/data> for the Jinchuan cases; they skip without it.)
//
// - GraphBuild: pathway-graph build time and size (nodes, edges, serialised bytes) for the real
//   Jinchuan mine (ground robot, 0.5 m; with the checker's build time and the floor's
//   connectivity: standing voxels, pieces, largest piece in % of all standing voxels and of those
//   the robot can move from) and a synthetic 1 km drift network (ground and aerial).
// - Ranking: 20 robots x 2,000 tasks after the graph is built (distance_matrix), with, in the
//   same run, the naive way (one OMPL query per robot-task pair) timed on a sample of pairs
//   and extrapolated to all 40,000: counter naive_s and ratio = naive / graph.
// - OmplTunnel: OMPL start -> goal across the door of the synthetic tunnel; counters
//   median_ms and length_ratio (median of path length / fine-grid optimum).

#include "adit/mapping/map_import.hpp"
#include "adit/mapping/path_planner.hpp"
#include "adit/mapping/pathway_graph.hpp"
#include "synthetic_maps.hpp"
#include "test_support.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <random>

namespace {

using adit::core::PlatformLimits;
using namespace adit::mapping;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

const OccupancyMap& network_map() {
  static const OccupancyMap map =
      map_from_points(test::surface_cloud(test::drift_network(1000.0), 0.25), 0.5);
  return map;
}

std::unique_ptr<OccupancyMap> jinchuan_map() {
  const auto file = adit::test::data_file("maps/jinchuan_mine/21_all_25_all_downsampled.pcd");
  if (!file) return nullptr;
  return std::make_unique<OccupancyMap>(import_map(*file, 0.5));
}

void report_graph(benchmark::State& state, const PathwayGraph& g) {
  state.counters["nodes"] = static_cast<double>(g.node_count());
  state.counters["edges"] = static_cast<double>(g.edge_count());
  state.counters["bytes"] = static_cast<double>(g.to_bytes().size());
}

void BM_GraphBuildJinchuanGround(benchmark::State& state) {
  const auto map = jinchuan_map();
  if (!map) {
    state.SkipWithError("real data absent (set ADIT_DATA_DIR)");
    return;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const CollisionChecker checker(*map, PlatformLimits::quadruped());
  state.counters["checker_ms"] = 1e3 * seconds_since(t0);
  for (auto _ : state) {
    const PathwayGraph g = PathwayGraph::build(checker);
    report_graph(state, g);
  }
  // Connectivity of the floor (fine grid): standing voxels, pieces, and the largest piece's
  // share of all standing voxels and of those with a free segment to a neighbour.
  const test::FineGrid grid(checker);
  const test::FineGrid::Pieces pieces = grid.pieces();
  std::size_t movable = 0;
  for (std::size_t k = 0; k < grid.nodes().size(); ++k) movable += grid.degree(k) > 0 ? 1 : 0;
  const auto largest = static_cast<double>(pieces.sizes.front());
  state.counters["standing"] = static_cast<double>(grid.nodes().size());
  state.counters["pieces"] = static_cast<double>(pieces.sizes.size());
  state.counters["largest_pct"] = 100.0 * largest / static_cast<double>(grid.nodes().size());
  state.counters["largest_of_movable_pct"] = 100.0 * largest / static_cast<double>(movable);
}
BENCHMARK(BM_GraphBuildJinchuanGround)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_GraphBuildNetwork1km(benchmark::State& state) {
  const PlatformLimits platform =
      state.range(0) == 0 ? PlatformLimits::quadruped() : PlatformLimits::aerial();
  const CollisionChecker checker(network_map(), platform);
  for (auto _ : state) {
    const PathwayGraph g = PathwayGraph::build(checker);
    report_graph(state, g);
  }
  state.SetLabel(state.range(0) == 0 ? "ground" : "aerial");
}
BENCHMARK(BM_GraphBuildNetwork1km)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_Ranking20x2000(benchmark::State& state) {
  const CollisionChecker checker(network_map(), PlatformLimits::quadruped());
  const PathwayGraph graph = PathwayGraph::build(checker);
  const std::vector<Vec3> cells = checker.valid_positions();
  std::mt19937 rng(3);
  std::uniform_int_distribution<std::size_t> pick(0, cells.size() - 1);
  std::vector<Vec3> robots(20);
  std::vector<Vec3> tasks(2000);
  for (Vec3& r : robots) r = cells[pick(rng)];
  for (Vec3& t : tasks) t = cells[pick(rng)];
  std::size_t reachable = 0;
  double graph_s = 0.0;  // wall clock, all iterations
  for (auto _ : state) {
    const auto t_graph = std::chrono::steady_clock::now();
    const auto m = graph.distance_matrix(robots, tasks);
    graph_s += seconds_since(t_graph);
    reachable = 0;
    for (const auto& row : m)
      reachable += static_cast<std::size_t>(
          std::count_if(row.begin(), row.end(), [](const auto& d) { return d.has_value(); }));
    benchmark::DoNotOptimize(m);
  }
  // Naive: one OMPL query per pair, timed on a sample and extrapolated.
  const PathPlanner planner(checker, PlannerOptions{});
  constexpr int kSample = 20;
  const auto t0 = std::chrono::steady_clock::now();
  int solved = 0;
  for (int k = 0; k < kSample; ++k) {
    solved += planner
                  .plan(robots[static_cast<std::size_t>(k) % robots.size()],
                        tasks[static_cast<std::size_t>(k)])
                  .ok();
  }
  const double per_pair = seconds_since(t0) / kSample;
  const double naive = per_pair * static_cast<double>(robots.size() * tasks.size());
  state.counters["reachable_pairs"] = static_cast<double>(reachable);
  state.counters["naive_s"] = naive;
  state.counters["naive_solved_of_20"] = solved;
  state.counters["graph_nodes"] = static_cast<double>(graph.node_count());
  state.counters["graph_ms"] = 1e3 * graph_s / static_cast<double>(state.iterations());
  state.counters["ratio"] = naive / (graph_s / static_cast<double>(state.iterations()));
}
BENCHMARK(BM_Ranking20x2000)->Unit(benchmark::kMillisecond)->MinTime(0.5);

void BM_OmplTunnel(benchmark::State& state) {
  static const OccupancyMap map =
      map_from_points(test::surface_cloud(test::tunnel_with_door(), 0.1), 0.2);
  const CollisionChecker checker(map, PlatformLimits::quadruped());
  const test::FineGrid grid(checker);
  const PathPlanner planner(checker, PlannerOptions{});
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> y(-1.4, 1.4);
  std::vector<double> times;
  std::vector<double> ratios;
  std::vector<double> iterations;
  for (auto _ : state) {
    // One side of the dividing wall to the other.
    const Vec3 start(std::uniform_real_distribution<double>(1.0, 13.0)(rng), y(rng), 0.2);
    const Vec3 goal(std::uniform_real_distribution<double>(17.0, 29.0)(rng), y(rng), 0.2);
    const PlanResult r = planner.plan(start, goal);
    times.push_back(r.planning_time_s);
    iterations.push_back(static_cast<double>(r.iterations));
    state.PauseTiming();
    const auto s = grid.node_at(Vec3((std::floor(start.x() / 0.2) + 0.5) * 0.2,
                                     (std::floor(start.y() / 0.2) + 0.5) * 0.2, 0.2));
    const auto g = grid.node_at(Vec3((std::floor(goal.x() / 0.2) + 0.5) * 0.2,
                                     (std::floor(goal.y() / 0.2) + 0.5) * 0.2, 0.2));
    if (r.ok() && s && g) {
      // Fine-grid optimum between the voxels of start and goal, plus the offsets to them.
      const double optimum = grid.distances_from(*s)[*g] + (grid.nodes()[*s] - start).norm() +
                             (grid.nodes()[*g] - goal).norm();
      ratios.push_back(r.length_m / optimum);
    }
    state.ResumeTiming();
  }
  const auto median = [](std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  state.counters["median_ms"] = 1e3 * median(times);
  state.counters["length_ratio"] = median(ratios);
  state.counters["solved"] = static_cast<double>(ratios.size());
  state.counters["median_iterations"] = median(iterations);
}
BENCHMARK(BM_OmplTunnel)->Unit(benchmark::kMillisecond)->Iterations(30);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
