// Mission planner benchmarks (issue 12). Run: build/tests/bench/bench_server
//
// On a synthetic 1 km tunnel network (a ladder of three 4 m x 3 m drifts joined by cross-cuts
// every 40 m, 0.5 m voxels, carved into an OccupancyMap directly), with both platforms' pathway
// graphs built before any timing:
// - Ranking/graph: 20 robots x 2,000 tasks, GraphTravelCost construction (robot anchors, one
//   search per robot and per home; arg 0 over task anchors kept from before, arg 1 anchoring
//   the tasks too). Bar: <= 100 ms of CPU (the CPU column). Baselines in
//   the same run: Ranking/distance_matrix (PathwayGraph::distance_matrix, robots to entries
//   only) and Ranking/euclidean (straight-line seconds).
// - Ranking/task_anchors: TaskAnchors construction alone, per platform (kept per map version).
// - MissionStart: 50 robots x 2,000 tasks to the first dispatch: GraphTravelCost + plan_mission
//   (affordability, core::allocate over closed routes, the battery cuts). First arg 0:
//   construction only (search_iterations 0, max_improvement_moves 0, exact_work_limit 0); 1:
//   the default search budgets. Second arg: what is kept from before (see BM_MissionStart).
//   Bar: <= 1 s. Baseline: MissionStartEuclidean, core::allocate over straight-line costs with
//   the same options.

#include "adit/server/mission_planner.hpp"
#include "planner_maps.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>
#include <string>
#include <random>

namespace {

using adit::core::PlatformKind;
using adit::core::PlatformLimits;
using adit::core::Vec3;
using namespace adit::server;

constexpr double kRes = 0.5;

const test::SiteGraphs& network() {
  static const test::OccupancyMap map =
      test::openings_map(test::ladder_network(1000.0, 4.0, 3.0, 40.0, 3), kRes);
  static const test::SiteGraphs site(map);
  return site;
}

// Seeded robots (every fifth a drone) and tasks (60 % either platform, 30 % ground, 10 %
// aerial) on the network's floor; plans 1 m long (entry and exit 1 m apart where the floor
// allows), 60 s.
struct Mission {
  std::vector<PlanningRobot> robots;
  std::vector<PlanningTask> tasks;
};

Mission mission(std::size_t n_robots, std::size_t n_tasks) {
  const test::SiteGraphs& site = network();
  const auto& ground = site.checker(PlatformKind::kGround);
  const std::vector<Vec3> floor = ground.valid_positions();
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::size_t> pick(0, floor.size() - 1);
  Mission m;
  for (std::size_t k = 0; k < n_robots; ++k) {
    const PlatformKind kind = k % 5 == 4 ? PlatformKind::kAerial : PlatformKind::kGround;
    const PlatformLimits limits =
        kind == PlatformKind::kAerial ? PlatformLimits::aerial() : PlatformLimits::quadruped();
    const Vec3 at = floor[pick(rng)] + Vec3(0, 0, kind == PlatformKind::kAerial ? 1.5 : 0.0);
    std::string id = std::to_string(k);
    id.insert(0, 1, 'r');
    m.robots.push_back(
        PlanningRobot{id, kind, limits.max_speed, at, at, 1.0, EnergyModel::for_platform(kind)});
  }
  std::uniform_int_distribution<int> share(0, 9);
  for (std::size_t k = 0; k < n_tasks; ++k) {
    PlanningTask t;
    t.id = static_cast<std::int64_t>(k) + 1;
    const int s = share(rng);
    if (s >= 6) t.platform = s == 9 ? PlatformKind::kAerial : PlatformKind::kGround;
    const Vec3 p = floor[pick(rng)];
    const Vec3 q = ground.is_free(p + Vec3(1, 0, 0)) ? Vec3(p + Vec3(1, 0, 0)) : p;
    t.geometry[0] = TaskGeometry{p + Vec3(0, 0, 1.0), q + Vec3(0, 0, 1.0), 1.0, 60.0};
    t.geometry[1] = TaskGeometry{p + Vec3(0, 0, 1.5), q + Vec3(0, 0, 1.5), 1.0, 60.0};
    m.tasks.push_back(std::move(t));
  }
  return m;
}

adit::core::AllocationOptions server_options(bool search) {
  adit::core::AllocationOptions o;
  o.route_end = adit::core::RouteEnd::kClosed;
  if (!search) {
    o.search_iterations = 0;
    o.max_improvement_moves = 0;
    o.exact_work_limit = 0;
  }
  return o;
}

// Straight-line seconds (entry, between and home matrices) of a mission.
adit::core::MatrixTravelCost euclidean(const Mission& m) {
  const auto r = static_cast<Eigen::Index>(m.robots.size());
  const auto n = static_cast<Eigen::Index>(m.tasks.size());
  Eigen::MatrixXd entry(r, n);
  Eigen::MatrixXd home(r, n);
  Eigen::MatrixXd between(n, n);
  for (Eigen::Index t = 0; t < n; ++t) {
    const TaskGeometry& g = *m.tasks[static_cast<std::size_t>(t)].geometry[0];
    for (Eigen::Index k = 0; k < r; ++k) {
      const PlanningRobot& rb = m.robots[static_cast<std::size_t>(k)];
      entry(k, t) = (g.entry - rb.position).norm() / rb.speed_mps;
      home(k, t) = (rb.home - g.exit).norm() / rb.speed_mps;
    }
    for (Eigen::Index u = 0; u < n; ++u) {
      between(t, u) = (m.tasks[static_cast<std::size_t>(u)].geometry[0]->entry - g.exit).norm();
    }
  }
  return adit::core::MatrixTravelCost(entry, between, home);
}

// The tasks anchored on the platforms of `m`'s robots (what a caller keeps per map version).
std::shared_ptr<const TaskAnchors> anchors_of(const Mission& m) {
  const GraphFor graphs = network().graph_for();
  const bool aerial = std::any_of(m.robots.begin(), m.robots.end(), [](const PlanningRobot& r) {
    return r.platform == PlatformKind::kAerial;
  });
  return std::make_shared<const TaskAnchors>(
      m.tasks, [&](PlatformKind k) -> const adit::mapping::PathwayGraph* {
        return k == PlatformKind::kAerial && !aerial ? nullptr : graphs(k);
      });
}

// Arg 0: over task anchors kept from before (the searches: robot anchors, one search per robot
// and per home); arg 1: anchoring the tasks too.
void BM_RankingGraph(benchmark::State& state) {
  const Mission m = mission(20, 2000);
  const bool kept = state.range(0) == 0;
  const std::shared_ptr<const TaskAnchors> anchors = anchors_of(m);
  const GraphFor graphs = network().graph_for();
  std::size_t reachable = 0;
  std::size_t searches = 0;
  for (auto _ : state) {
    const GraphTravelCost costs =
        kept ? GraphTravelCost(m.robots, anchors) : GraphTravelCost(m.robots, m.tasks, graphs);
    searches = costs.searches();
    reachable = 0;
    for (std::size_t r = 0; r < m.robots.size(); ++r) {
      for (std::size_t t = 0; t < m.tasks.size(); ++t) reachable += costs.distance_m(r, t) ? 1 : 0;
    }
  }
  state.counters["searches"] = static_cast<double>(searches);
  state.counters["reachable_pairs"] = static_cast<double>(reachable);
  state.counters["ground_nodes"] =
      static_cast<double>(network().graph(PlatformKind::kGround).node_count());
  state.counters["aerial_nodes"] =
      static_cast<double>(network().graph(PlatformKind::kAerial).node_count());
  state.SetLabel(kept ? "task anchors kept" : "task anchors included");
}
BENCHMARK(BM_RankingGraph)
    ->Name("Ranking/graph")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);

void BM_RankingAnchors(benchmark::State& state) {
  const Mission m = mission(20, 2000);
  const PlatformKind kind = state.range(0) == 0 ? PlatformKind::kGround : PlatformKind::kAerial;
  const GraphFor graphs = network().graph_for();
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        TaskAnchors(m.tasks, [&](PlatformKind k) { return k == kind ? graphs(k) : nullptr; }));
  }
  state.SetLabel(std::string(adit::core::to_string(kind)));
}
BENCHMARK(BM_RankingAnchors)
    ->Name("Ranking/task_anchors")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);

void BM_RankingDistanceMatrix(benchmark::State& state) {
  const Mission m = mission(20, 2000);
  std::vector<Vec3> from;
  std::vector<Vec3> to;
  for (const PlanningRobot& r : m.robots) {
    if (r.platform == PlatformKind::kGround) from.push_back(r.position);
  }
  for (const PlanningTask& t : m.tasks) to.push_back(t.geometry[0]->entry);
  for (auto _ : state) {
    benchmark::DoNotOptimize(network().graph(PlatformKind::kGround).distance_matrix(from, to));
  }
  state.SetLabel(std::to_string(from.size()) + " ground robots, entries only");
}
BENCHMARK(BM_RankingDistanceMatrix)
    ->Name("Ranking/distance_matrix")
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);

void BM_RankingEuclidean(benchmark::State& state) {
  const Mission m = mission(20, 2000);
  for (auto _ : state) {
    Eigen::MatrixXd entry(m.robots.size(), m.tasks.size());
    for (std::size_t r = 0; r < m.robots.size(); ++r) {
      for (std::size_t t = 0; t < m.tasks.size(); ++t) {
        entry(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(t)) =
            (m.tasks[t].geometry[0]->entry - m.robots[r].position).norm() / m.robots[r].speed_mps;
      }
    }
    benchmark::DoNotOptimize(entry);
  }
}
BENCHMARK(BM_RankingEuclidean)->Name("Ranking/euclidean")->Unit(benchmark::kMillisecond);

// Args: search (0: construction only, 1: default budgets); what is kept from before (0: the
// task anchors, 1: nothing, 2: the anchors and the task rows of an earlier construction-only
// plan of the same tasks, as for the next mission on one map version).
void BM_MissionStart(benchmark::State& state) {
  const Mission m = mission(50, 2000);
  const GraphFor graphs = network().graph_for();
  const auto options = server_options(state.range(0) == 1);
  const std::int64_t keep = state.range(1);
  const std::shared_ptr<const TaskAnchors> anchors = anchors_of(m);
  if (keep == 2) {
    static_cast<void>(plan_mission(GraphTravelCost(m.robots, anchors), server_options(false)));
  }
  const std::size_t rows_before = anchors->rows_computed();
  MissionPlan plan;
  std::size_t searches = 0;
  std::size_t rows = 0;
  for (auto _ : state) {
    const GraphTravelCost costs =
        keep == 1 ? GraphTravelCost(m.robots, m.tasks, graphs) : GraphTravelCost(m.robots, anchors);
    plan = plan_mission(costs, options);
    searches = costs.searches();
    rows = costs.anchors()->rows_computed() - (keep == 1 ? 0 : rows_before);
  }
  std::size_t assigned = 0;
  for (const PlannedRoute& r : plan.routes) assigned += r.task_ids.size();
  state.counters["assigned"] = static_cast<double>(assigned);
  state.counters["battery_limited"] = static_cast<double>(plan.battery_limited.size());
  state.counters["unassigned"] = static_cast<double>(plan.unassigned.size());
  state.counters["makespan_s"] = plan.makespan_s;
  state.counters["robot_searches"] = static_cast<double>(searches);
  state.counters["row_searches"] = static_cast<double>(rows);
  const char* kept[] = {"task anchors kept", "nothing kept", "task anchors and rows kept"};
  state.SetLabel(std::string(state.range(0) == 1 ? "default search, " : "construction only, ") +
                 kept[keep]);
}
BENCHMARK(BM_MissionStart)
    ->Name("MissionStart")
    ->Args({0, 1})
    ->Args({0, 0})
    ->Args({0, 2})
    ->Args({1, 2})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

void BM_MissionStartEuclidean(benchmark::State& state) {
  const Mission m = mission(50, 2000);
  const adit::core::MatrixTravelCost costs = euclidean(m);
  std::vector<adit::core::AllocationRobot> fleet;
  for (const PlanningRobot& r : m.robots) fleet.push_back({r.id, r.platform, 0});
  std::vector<adit::core::AllocationTask> work;
  for (const PlanningTask& t : m.tasks) {
    work.push_back({t.id, t.priority, t.platform, 0, t.base_duration_s()});
  }
  const auto options = server_options(state.range(0) == 1);
  for (auto _ : state) benchmark::DoNotOptimize(adit::core::allocate(fleet, work, costs, options));
  state.SetLabel(state.range(0) == 1 ? "default search" : "construction only");
}
BENCHMARK(BM_MissionStartEuclidean)
    ->Name("MissionStartEuclidean")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// What the Coordinator does first for a mission this large (quick_start): GraphTravelCost over
// the idle robots (anchoring the tasks included: nothing kept) and first_picks, each robot's
// nearest affordable task, dispatched before the whole plan. The time to the first dispatch.
void BM_MissionStartFirstPicks(benchmark::State& state) {
  const Mission m = mission(50, 2000);
  const test::SiteGraphs& site = network();
  std::size_t picked = 0;
  for (auto _ : state) {
    const GraphTravelCost costs(m.robots, m.tasks, site.graph_for());
    const auto picks = first_picks(costs);
    picked = picks.size();
    benchmark::DoNotOptimize(picks);
  }
  state.counters["picked"] = static_cast<double>(picked);
  state.SetLabel("anchoring + one search per robot + first picks, nothing kept");
}
BENCHMARK(BM_MissionStartFirstPicks)
    ->Name("MissionStart/first_dispatch")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
