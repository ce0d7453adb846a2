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
// - Ranking/jinchuan: 20 robots x 2,000 tasks on the real map at 0.2 m (see BM_RankingReal):
//   over the map version's TaskAnchorCache (bar: <= 20 ms CPU) against anchoring every call.
// - MissionStart: 50 robots x 2,000 tasks to the first dispatch: GraphTravelCost + plan_mission
//   (affordability, core::allocate over closed routes, the battery cuts). First arg 0:
//   construction only (search_iterations 0, max_improvement_moves 0, exact_work_limit 0); 1:
//   the default search budgets. Second arg: what is kept from before (see BM_MissionStart).
//   Bar: <= 1 s. Baseline: MissionStartEuclidean, core::allocate over straight-line costs with
//   the same options.
//
// Progress ingest (issue 12: 50 agents x 10 Hz into the server), on a file database in a temp
// dir (WAL, synchronous=FULL, as SqliteStore opens it). Run with --benchmark_filter=Ingest.
// - ProgressIngest/coordinator: 50 fake agents on an InMemoryBus network, each holding its own
//   open assignment of one mission over 50 tasks on a 52 m drift (reached the real way:
//   RobotInfo/RobotState, start_mission, allocation, dispatch). One iteration is one 100 ms
//   period of the fleet: every agent publishes one ProgressSample (seq increasing per
//   assignment), half of them a RobotState (the agent's default 5 Hz heartbeat, which keeps
//   the leases), and the Coordinator steps twice (adit-server's 50 ms cadence), each step
//   after what was published before it has been queued. First arg 0: all 50 samples before
//   the first step, none before the second; 1: 25 before each step. Second arg 1: each
//   agent's state right after its sample (interleaved in the server's queue, as arrivals
//   are); 0: the states after all the samples of the half.
//   Time is the wall time of a period (bar: far below 100 ms, i.e. no backlog); CPU is the
//   whole process's (50 agents' buses and delivery threads included). Counters: rows stored
//   per second of the server's CPU (the stepping thread plus the server bus's delivery thread)
//   and of the process's CPU, the worst period and step, and the backlog (samples published
//   minus rows stored) at the end of the run and after a final drain (must be 0). After the
//   run every assignment's stored seqs must be 0..n-1 without gaps, no assignment revoked, no
//   report refused.
// - Baseline ProgressIngest/store: the same 50 samples of one period straight into
//   SqliteStore::append_progress, in transactions of arg rows (50: one batch, 25: two, 1: 50
//   single-row transactions); ProgressIngest/store_one_assignment: 50 rows of one assignment
//   in one transaction (the R*Tree segment of a batch then covers 50 rows, not one).

#include "adit/mapping/map_import.hpp"
#include "adit/server/coordinator.hpp"
#include "adit/server/event_log.hpp"
#include "adit/server/mission_planner.hpp"
#include "adit/server/site.hpp"
#include "adit/server/view_planning.hpp"
#include "adit/storage/sqlite_store.hpp"
#include "adit/wire/in_memory_bus.hpp"
#include "planner_maps.hpp"
#include "storage_fixture.hpp"
#include "synthetic_maps.hpp"
#include "test_support.hpp"

#include <benchmark/benchmark.h>
#include <pthread.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <ctime>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <span>
#include <stdexcept>
#include <string>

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
// the idle robots and first_picks, each robot's nearest affordable task, dispatched before the
// whole plan: the time to the first dispatch. Arg 0: the tasks anchored in the same call
// (nothing kept); arg 1: over a TaskAnchorCache warmed beforehand, as the Site warms its map
// version's cache when it plans each task (LoadedMap::task_anchors).
void BM_MissionStartFirstPicks(benchmark::State& state) {
  const Mission m = mission(50, 2000);
  const test::SiteGraphs& site = network();
  const TaskAnchorCache warmed(site.graph_for());
  for (const PlanningTask& t : m.tasks) {
    for (const PlatformKind kind : {PlatformKind::kGround, PlatformKind::kAerial}) {
      if (const TaskGeometry* g = t.for_platform(kind)) warmed.warm(t.id, kind, g->entry, g->exit);
    }
  }
  std::size_t picked = 0;
  for (auto _ : state) {
    const GraphTravelCost costs = state.range(0) == 1
                                      ? GraphTravelCost(m.robots, m.tasks, warmed)
                                      : GraphTravelCost(m.robots, m.tasks, site.graph_for());
    const auto picks = first_picks(costs);
    picked = picks.size();
    benchmark::DoNotOptimize(picks);
  }
  state.counters["picked"] = static_cast<double>(picked);
  state.SetLabel(state.range(0) == 1 ? "task anchors warmed (Site)"
                                     : "anchoring + one search per robot + first picks");
}
BENCHMARK(BM_MissionStartFirstPicks)
    ->Name("MissionStart/first_dispatch")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

// ---- ranking on the real map (issue 15 item 3) -----------------------------------------------

// The Jinchuan merge (../shared/data) imported at `resolution` (mapping::import_map, default
// options) and the ground pathway graph over it as a Site with graph_resolution_m at that
// resolution builds it (the map kept as imported, server::reference_limits, SiteOptions::graph):
// about 5 s at 0.2 m, so it is built in each run. `piece`: the nodes of the graph's largest
// connected piece (the graph is in pieces, issue 15 item 2: at 0.2 m the largest holds 12
// nodes; robots and tasks drawn there reach each other, so every search covers the piece).
struct RealGround {
  std::unique_ptr<adit::mapping::OccupancyMap> map;
  std::unique_ptr<adit::mapping::CollisionChecker> checker;
  std::unique_ptr<adit::mapping::PathwayGraph> graph;
  std::vector<Vec3> piece;
  std::size_t pieces{0};          ///< connected pieces of the graph's anchored nodes
  std::size_t anchored_nodes{0};  ///< nodes whose position anchors on the graph
  double build_s{0.0};            ///< import and build wall time
};

std::unique_ptr<RealGround> build_real_ground(double resolution) {
  const auto file = adit::test::data_file("maps/jinchuan_mine/21_all_25_all_downsampled.pcd");
  if (!file) return nullptr;
  const auto started = std::chrono::steady_clock::now();
  auto g = std::make_unique<RealGround>();
  g->map =
      std::make_unique<adit::mapping::OccupancyMap>(adit::mapping::import_map(*file, resolution));
  g->checker = std::make_unique<adit::mapping::CollisionChecker>(
      *g->map, reference_limits(PlatformKind::kGround));
  g->graph = std::make_unique<adit::mapping::PathwayGraph>(
      adit::mapping::PathwayGraph::build(*g->checker, SiteOptions{}.graph));
  g->build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  // Pieces: one search from a node not yet in a piece, until every node is in one.
  const std::vector<Vec3>& nodes = g->graph->nodes();
  std::vector<std::optional<adit::mapping::Anchor>> anchors;
  for (const Vec3& n : nodes) {
    anchors.push_back(g->graph->anchor(n));
    g->anchored_nodes += anchors.back() ? 1 : 0;
  }
  std::vector<char> seen(nodes.size(), 0);
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (seen[i] != 0 || !anchors[i]) continue;
    const auto d = g->graph->distances_from(*anchors[i], anchors);
    std::vector<Vec3> piece;
    for (std::size_t j = 0; j < nodes.size(); ++j) {
      if (!d[j] || seen[j] != 0) continue;
      seen[j] = 1;
      piece.push_back(nodes[j]);
    }
    ++g->pieces;
    if (piece.size() > g->piece.size()) g->piece = std::move(piece);
  }
  return g;
}

// Built once per resolution (0.2 m or 0.5 m); null without the real data.
const RealGround* real_ground(double resolution) {
  if (resolution > 0.2) {
    static const std::unique_ptr<RealGround> coarse = build_real_ground(0.5);
    return coarse.get();
  }
  static const std::unique_ptr<RealGround> fine = build_real_ground(0.2);
  return fine.get();
}

// 20 quadrupeds and 2,000 ground tasks at a seeded draw of `nodes` (standable positions of
// the map): each robot at a node with its home at one of 4 docks (nodes), each task a plan from
// its node to another node drawn within 3 m (or the same node), 60 s.
Mission real_mission(const std::vector<Vec3>& nodes) {
  std::mt19937 rng(15);
  std::uniform_int_distribution<std::size_t> pick(0, nodes.size() - 1);
  Mission m;
  const PlatformLimits limits = PlatformLimits::quadruped();
  const std::array<Vec3, 4> docks{nodes[pick(rng)], nodes[pick(rng)], nodes[pick(rng)],
                                  nodes[pick(rng)]};
  for (std::size_t k = 0; k < 20; ++k) {
    std::string id = std::to_string(k);
    id.insert(0, 1, 'r');  // not "r" + ...: GCC 12's -Wrestrict false positive
    m.robots.push_back(PlanningRobot{std::move(id), PlatformKind::kGround, limits.max_speed,
                                     nodes[pick(rng)], docks[k % 4], 1.0,
                                     EnergyModel::for_platform(PlatformKind::kGround)});
  }
  for (std::size_t k = 0; k < 2000; ++k) {
    PlanningTask t;
    t.id = static_cast<std::int64_t>(k) + 1;
    t.platform = PlatformKind::kGround;
    const Vec3 p = nodes[pick(rng)];
    Vec3 q = p;
    for (int tries = 0; tries < 8; ++tries) {
      const Vec3& c = nodes[pick(rng)];
      if ((c - p).norm() <= 3.0) {
        q = c;
        break;
      }
    }
    t.geometry[0] = TaskGeometry{p, q, (q - p).norm(), 60.0};
    m.tasks.push_back(std::move(t));
  }
  return m;
}

// Ranking/jinchuan: 20 robots x 2,000 tasks on the real map, GraphTravelCost construction and
// every robot-to-task distance read. Arg 0: over the map version's TaskAnchorCache, warmed as
// the Site warms it, the docks' rows kept there from the run's first ranking (the server path,
// issue 15 item 3: one search per robot; bar <= 20 ms CPU); arg 1: anchoring every task in the
// call (the uncached baseline: a search per robot and per robot's home); arg 2: over one
// TaskAnchors kept from before (the path before the cache: its homes searched per call). Second
// arg, where robots and tasks are drawn: 0: every node of the 0.2 m graph (the figure; most
// pairs in different pieces), 1: the 0.2 m graph's largest piece (12 nodes: every target within a
// straight connection of every robot, so each search also tests 4,000 straight segments), 2: the
// largest piece of the 0.5 m graph (thousands of nodes: searches over a connected piece).
void BM_RankingReal(benchmark::State& state) {
  const int draw = static_cast<int>(state.range(1));
  const RealGround* g = real_ground(draw == 2 ? 0.5 : 0.2);
  if (g == nullptr) {
    state.SkipWithError("real data not found (ADIT_DATA_DIR or ../shared/data)");
    return;
  }
  const Mission m = real_mission(draw == 0 ? g->graph->nodes() : g->piece);
  const GraphFor graphs = [g](PlatformKind kind) -> const adit::mapping::PathwayGraph* {
    return kind == PlatformKind::kGround ? g->graph.get() : nullptr;
  };
  const TaskAnchorCache cache(graphs);
  for (const PlanningTask& t : m.tasks) {
    const TaskGeometry& geo = *t.geometry[0];
    cache.warm(t.id, PlatformKind::kGround, geo.entry, geo.exit);
  }
  const auto kept = std::make_shared<const TaskAnchors>(m.tasks, graphs);
  std::size_t reachable = 0;
  std::size_t searches = 0;
  for (auto _ : state) {
    const GraphTravelCost costs = state.range(0) == 0   ? GraphTravelCost(m.robots, m.tasks, cache)
                                  : state.range(0) == 1 ? GraphTravelCost(m.robots, m.tasks, graphs)
                                                        : GraphTravelCost(m.robots, kept);
    searches = costs.searches();
    reachable = 0;
    for (std::size_t r = 0; r < m.robots.size(); ++r) {
      for (std::size_t t = 0; t < m.tasks.size(); ++t) reachable += costs.distance_m(r, t) ? 1 : 0;
    }
  }
  std::size_t anchored = 0;
  for (const auto& a : kept->entry(PlatformKind::kGround)) anchored += a ? 1 : 0;
  state.counters["searches"] = static_cast<double>(searches);
  state.counters["reachable_pairs"] = static_cast<double>(reachable);
  state.counters["anchored_tasks"] = static_cast<double>(anchored);
  state.counters["ground_nodes"] = static_cast<double>(g->graph->node_count());
  state.counters["piece_nodes"] = static_cast<double>(g->piece.size());
  state.counters["pieces"] = static_cast<double>(g->pieces);
  state.counters["anchored_nodes"] = static_cast<double>(g->anchored_nodes);
  state.counters["build_s"] = g->build_s;
  const char* what[] = {"TaskAnchorCache warm", "anchoring every call", "TaskAnchors kept"};
  const char* where[] = {"0.2 m, all nodes", "0.2 m, largest piece", "0.5 m, largest piece"};
  state.SetLabel(std::string(where[draw]) + ", " + what[state.range(0)]);
}
BENCHMARK(BM_RankingReal)
    ->Name("Ranking/jinchuan")
    ->ArgsProduct({{0, 1, 2}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond);

// ---- progress ingest ------------------------------------------------------------------------

using adit::storage::test::make_sample;

constexpr std::size_t kAgents = 50;
constexpr double kProgressPeriodS = 0.1;  // agents' progress rate: 10 Hz
constexpr double kStepPeriodS = 0.05;     // adit-server's step cadence
constexpr std::int64_t kPeriods = 300;    // one run: 30 s of fleet time
constexpr double kSampleT0 = 1.7e9;       // first sample's stamp, s
constexpr auto kDeliveryTimeout = std::chrono::seconds(30);

double cpu_s(clockid_t clock) {
  timespec ts{};
  if (clock_gettime(clock, &ts) != 0) throw std::runtime_error("clock_gettime failed");
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

double wall_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The q-quantile (0..1, nearest rank) of `v`; 0 when empty.
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, std::size_t(q * double(v.size())))];
}

// A count bumped by bus handlers (on a delivery thread) and waited on by the benchmark.
class Tally {
 public:
  void add() {
    {
      const std::lock_guard lock(mutex_);
      ++count_;
    }
    cv_.notify_all();
  }
  /// True once the count reaches `n`; false after `timeout`.
  bool wait_for(std::size_t n, std::chrono::milliseconds timeout = kDeliveryTimeout) {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return count_ >= n; });
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::size_t count_{0};
};

// One robot's agent: announces itself, keeps the assignment the server gives it, and reports
// progress on it (seq from 0 per assignment) and states.
class IngestAgent {
 public:
  IngestAgent(adit::wire::InMemoryNetwork& net, std::string id, const Vec3& at, double x0,
              Tally& holding)
      : bus_(net, bus_named(id)), id_(std::move(id)), x0_(x0) {
    pose_.position = at;
    subs_.push_back(bus_.subscribe_assignment([this, &holding](const adit::core::Assignment& a) {
      if (a.robot_id != id_) return;
      bool first = false;
      {
        const std::lock_guard lock(mutex_);
        if (a.revoked) {
          ++revokes_;
          if (current_ && current_->assignment_id == a.assignment_id) current_.reset();
          return;
        }
        first = !current_ && !ever_;
        ever_ = true;
        if (!current_ || current_->assignment_id != a.assignment_id) seq_ = 0;
        current_ = a;  // a refresh keeps the seq
      }
      if (first) holding.add();
    }));
    bus_.publish(adit::core::RobotInfo{id_, PlatformLimits::quadruped(), "fake", "bench"});
  }

  void state(double stamp_s) {
    adit::core::RobotState s;
    s.robot_id = id_;
    s.pose = pose_;
    s.battery = 1.0;
    s.stamp_s = stamp_s;
    {
      const std::lock_guard lock(mutex_);
      if (current_) {
        s.assignment_id = current_->assignment_id;
        s.epoch = current_->epoch;
        s.phase = adit::core::TaskPhase::kInspecting;
      }
    }
    bus_.publish(s);
  }

  /// Publishes the next sample of the current assignment; false when it holds none.
  bool progress() {
    adit::core::ProgressSample p;
    {
      const std::lock_guard lock(mutex_);
      if (!current_) return false;
      p = make_sample(id_, current_->assignment_id, current_->epoch, seq_++, kSampleT0, x0_);
    }
    bus_.publish(p);
    return true;
  }

  [[nodiscard]] std::optional<adit::core::Assignment> current() const {
    const std::lock_guard lock(mutex_);
    return current_;
  }
  /// Samples published on the current assignment.
  [[nodiscard]] std::uint64_t published() const {
    const std::lock_guard lock(mutex_);
    return seq_;
  }
  [[nodiscard]] std::size_t revokes() const {
    const std::lock_guard lock(mutex_);
    return revokes_;
  }

 private:
  static adit::wire::BusOptions bus_named(const std::string& name) {
    adit::wire::BusOptions o;
    o.name = name;
    return o;
  }

  adit::wire::InMemoryBus bus_;
  std::string id_;
  double x0_;
  adit::core::ViewPose pose_;
  mutable std::mutex mutex_;
  std::optional<adit::core::Assignment> current_;
  bool ever_{false};
  std::uint64_t seq_{0};
  std::size_t revokes_{0};
  std::vector<adit::wire::Subscription> subs_;  // last: reset before the bus goes
};

// A 1.5 x 1.4 m ROI on the wall y = `y` of the drift, facing into it.
std::vector<Vec3> drift_wall_roi(double x, double y) {
  const double z0 = 0.6;
  const double z1 = 2.0;
  if (y == 0.0) {
    return {Vec3(x, y, z0), Vec3(x + 1.5, y, z0), Vec3(x + 1.5, y, z1), Vec3(x, y, z1)};
  }
  return {Vec3(x + 1.5, y, z0), Vec3(x, y, z0), Vec3(x, y, z1), Vec3(x + 1.5, y, z1)};
}

// A site on one 52 m x 4 m x 3 m drift (imported from a .pcd of its surface) with 50 wall
// tasks 2 m apart on both walls, its file database, a Coordinator on an InMemoryBus and 50
// quadruped agents, each standing at the first view pose of its own task and holding an
// assignment of one mission. Built once, shared by the runs (seqs carry on).
struct IngestSite {
  adit::test::TempDir dir;
  adit::wire::InMemoryNetwork net;
  Tally progress_in;  // progress samples queued by the coordinator's bus
  Tally states_in;    // robot states queued
  Tally holding;      // agents that got their first assignment
  std::unique_ptr<adit::storage::SqliteStore> store;
  std::unique_ptr<Site> site;
  std::unique_ptr<EventLog> log;
  std::unique_ptr<adit::wire::InMemoryBus> server_bus;
  std::unique_ptr<Coordinator> coordinator;
  std::atomic<bool> delivery_clock_set{false};
  clockid_t delivery_clock{};  // CPU clock of the server bus's delivery thread
  std::vector<adit::wire::Subscription> probes;
  std::vector<std::unique_ptr<IngestAgent>> agents;
  std::size_t progress_out{0};
  std::size_t states_out{0};
  std::int64_t periods{0};  // run so far
  double t{1000.0};         // server time, s
  double setup_s{0.0};

  IngestSite() {
    const double t0 = wall_s();
    spdlog::set_level(spdlog::level::warn);  // 50 dispatch lines; the events are stored anyway
    store = std::make_unique<adit::storage::SqliteStore>(dir / "site.db");
    const auto cloud = adit::mapping::test::surface_cloud(
        {adit::mapping::Box{Vec3(0, 0, 0), Vec3(52, 4, 3)}}, 0.1);
    const auto pcd = adit::mapping::write_pcd(cloud, adit::mapping::PcdEncoding::kBinary);
    const auto file = dir / "drift.pcd";
    std::ofstream(file, std::ios::binary)
        .write(reinterpret_cast<const char*>(pcd.data()), std::streamsize(pcd.size()));
    SiteOptions options;
    options.import_resolution_m = 0.25;
    site = std::make_unique<Site>(*store, options);
    const auto imported = site->import_map(file, "drift", "bench");
    if (!imported.ok()) throw std::runtime_error("map import: " + imported.reason);
    log = std::make_unique<EventLog>(*store);
    adit::wire::BusOptions bus_options;
    bus_options.name = "server";
    server_bus = std::make_unique<adit::wire::InMemoryBus>(net, bus_options);
    std::vector<std::int64_t> tasks;
    for (std::size_t k = 0; k < kAgents; ++k) {
      TaskDefinition task;
      task.map_id = "drift";
      task.name = "wall " + std::to_string(k);
      task.roi = drift_wall_roi(1.0 + 2.0 * double(k / 2), k % 2 == 0 ? 0.0 : 4.0);
      task.camera = adit::core::CameraModel(60, 45, 1.2, 0.2, 0.2);
      task.platform = PlatformKind::kGround;
      const auto added = site->add_task(task, "bench");
      if (!added.ok()) throw std::runtime_error(task.name + ": " + added.reason);
      tasks.push_back(added.value);
    }
    coordinator =
        std::make_unique<Coordinator>(*store, *server_bus, *site, *log, CoordinatorOptions{});
    // Subscribed after the coordinator: the bus calls a topic's handlers in subscription
    // order, so a sample counted here has been queued by the coordinator.
    probes.push_back(server_bus->subscribe_progress(
        [this](const adit::core::ProgressSample&) { progress_in.add(); }));
    probes.push_back(server_bus->subscribe_robot_state([this](const adit::core::RobotState&) {
      if (!delivery_clock_set.load(std::memory_order_acquire) &&
          pthread_getcpuclockid(pthread_self(), &delivery_clock) == 0) {
        delivery_clock_set.store(true, std::memory_order_release);
      }
      states_in.add();
    }));
    for (std::size_t k = 0; k < kAgents; ++k) {
      const auto plan = site->view_plan(tasks[k], PlatformKind::kGround);
      if (!plan || plan->empty()) {
        throw std::runtime_error("task " + std::to_string(k) + ": no view plan");
      }
      std::string id(1, 'r');
      if (k < 10) id.push_back('0');
      id.append(std::to_string(k));
      agents.push_back(std::make_unique<IngestAgent>(net, id, plan->front().position,
                                                     plan->front().position.x(), holding));
    }
    const auto mission = coordinator->start_mission({"ingest", "drift", {}, "bench"});
    if (!mission.ok()) throw std::runtime_error("mission: " + mission.reason);
    // States every 0.5 s of server time until every agent holds an assignment (allocation
    // waits one lease after the coordinator's first step).
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (!holding.wait_for(kAgents, std::chrono::milliseconds(0))) {
      if (std::chrono::steady_clock::now() > deadline) {
        throw std::runtime_error("setup: not every agent got an assignment within 60 s");
      }
      heartbeat();
      t += 0.5;
      coordinator->step(t);
      holding.wait_for(kAgents, std::chrono::milliseconds(20));
    }
    std::set<std::string> ids;
    for (const auto& a : agents) ids.insert(a->current()->assignment_id);
    if (ids.size() != kAgents) throw std::runtime_error("setup: two agents share an assignment");
    setup_s = wall_s() - t0;
  }

  /// Every agent sends a state; returns once the coordinator has queued them.
  void heartbeat() {
    for (const auto& a : agents) a->state(t);
    states_out += agents.size();
    if (!states_in.wait_for(states_out)) throw std::runtime_error("states not delivered");
  }

  /// Rows stored for every agent's assignment; throws unless each holds seqs 0..n-1.
  std::size_t stored_rows_checked() const {
    std::size_t total = 0;
    for (const auto& a : agents) {
      const auto held = a->current();
      if (!held) throw std::runtime_error("an agent lost its assignment");
      const std::string aid = held->assignment_id;
      adit::storage::Page page{0, adit::storage::Page::kMaxLimit};
      std::uint64_t expect = 0;
      for (;;) {
        const auto p = store->assignment_progress(aid, page);
        for (const auto& s : p.items) {
          if (s.seq != expect++) {
            throw std::runtime_error(aid + ": seq " + std::to_string(s.seq) + " stored where " +
                                     std::to_string(expect - 1) + " was due (a gap)");
          }
        }
        if (!p.more) break;
        page.offset += p.items.size();
      }
      total += static_cast<std::size_t>(expect);
    }
    return total;
  }
};

IngestSite& ingest_site() {
  static IngestSite site;  // throws on a failed setup (tried again by the next run)
  return site;
}

// Args: samples per step (0: 50 then none, 1: 25 and 25); states interleaved (1) or not (0).
void BM_ProgressIngest(benchmark::State& state) {
  IngestSite* s = nullptr;
  try {
    s = &ingest_site();
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  const bool staggered = state.range(0) == 1;
  const bool interleaved = state.range(1) == 1;
  const std::size_t rows_before = s->progress_out;
  double step_wall = 0.0;
  double step_cpu = 0.0;
  std::vector<double> period_s;  // wall time of each period
  std::vector<double> steps_s;   // of each step
  period_s.reserve(std::size_t(state.max_iterations));
  steps_s.reserve(2 * std::size_t(state.max_iterations));
  const double delivery0 = s->delivery_clock_set ? cpu_s(s->delivery_clock) : 0.0;
  const double process0 = cpu_s(CLOCK_PROCESS_CPUTIME_ID);
  std::string error;
  for (auto _ : state) {
    const double period0 = wall_s();
    for (std::size_t half = 0; half < 2 && error.empty(); ++half) {
      const std::size_t from = staggered ? half * kAgents / 2 : (half == 0 ? 0 : kAgents);
      const std::size_t to = staggered ? (half + 1) * kAgents / 2 : kAgents;
      // The 5 Hz heartbeat: half the fleet each period.
      const auto beats = [&](std::size_t k) { return (std::size_t(s->periods) + k) % 2 == 0; };
      for (std::size_t k = from; k < to; ++k) {
        IngestAgent& a = *s->agents[k];
        if (!a.progress()) error = "an agent lost its assignment";
        ++s->progress_out;
        if (interleaved && beats(k)) {
          a.state(s->t);
          ++s->states_out;
        }
      }
      for (std::size_t k = from; k < to && !interleaved; ++k) {
        if (!beats(k)) continue;
        s->agents[k]->state(s->t);
        ++s->states_out;
      }
      if (!s->progress_in.wait_for(s->progress_out) || !s->states_in.wait_for(s->states_out)) {
        error = "published samples were not delivered within 30 s";
        break;
      }
      const double w0 = wall_s();
      const double c0 = cpu_s(CLOCK_THREAD_CPUTIME_ID);
      s->coordinator->step(s->t + kStepPeriodS * double(half + 1));
      const double dw = wall_s() - w0;
      step_cpu += cpu_s(CLOCK_THREAD_CPUTIME_ID) - c0;
      step_wall += dw;
      steps_s.push_back(dw);
    }
    s->t += kProgressPeriodS;
    ++s->periods;
    period_s.push_back(wall_s() - period0);
    if (!error.empty()) break;
  }
  const double process_cpu = cpu_s(CLOCK_PROCESS_CPUTIME_ID) - process0;
  const double delivery_cpu = s->delivery_clock_set ? cpu_s(s->delivery_clock) - delivery0 : 0.0;
  if (!error.empty()) {
    state.SkipWithError(error.c_str());
    return;
  }
  const auto periods = double(state.iterations());
  std::size_t stored_total = 0;
  std::size_t after_drain = 0;
  try {
    stored_total = s->stored_rows_checked();
    const std::size_t backlog = s->progress_out - stored_total;
    s->coordinator->step(s->t);  // the final drain (nothing should be left)
    after_drain = s->progress_out - s->stored_rows_checked();
    state.counters["backlog_end"] = double(backlog);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  const std::size_t rows = stored_total - rows_before;
  std::size_t revokes = 0;
  for (const auto& a : s->agents) revokes += a->revokes();
  const auto events = s->store->events(0, 1e12, {0, adit::storage::Page::kMaxLimit});
  const auto refused = std::count_if(events.items.begin(), events.items.end(),
                                     [](const auto& e) { return e.action == "report.refused"; });
  if (after_drain != 0 || revokes != 0 || refused != 0) {
    state.SkipWithError(("backlog after the drain " + std::to_string(after_drain) + ", " +
                         std::to_string(revokes) + " revoke(s), " + std::to_string(refused) +
                         " refused report(s)")
                            .c_str());
    return;
  }
  state.counters["rows"] = double(rows);
  state.counters["backlog_drained"] = double(after_drain);
  state.counters["rows_per_server_cpu_s"] = double(rows) / (step_cpu + delivery_cpu);
  state.counters["rows_per_process_cpu_s"] = double(rows) / process_cpu;
  state.counters["step_ms"] = 1e3 * step_wall / periods;
  state.counters["step_cpu_ms"] = 1e3 * step_cpu / periods;
  state.counters["delivery_cpu_ms"] = 1e3 * delivery_cpu / periods;
  state.counters["p50_period_ms"] = 1e3 * quantile(period_s, 0.5);
  state.counters["p99_period_ms"] = 1e3 * quantile(period_s, 0.99);
  state.counters["max_period_ms"] = 1e3 * quantile(period_s, 1.0);
  state.counters["p50_step_ms"] = 1e3 * quantile(steps_s, 0.5);
  state.counters["max_step_ms"] = 1e3 * quantile(steps_s, 1.0);
  state.counters["setup_s"] = s->setup_s;
  state.SetLabel(std::string(staggered ? "25 samples before each step" : "50 samples, then none") +
                 (interleaved ? ", states interleaved" : ", states after the samples"));
}
BENCHMARK(BM_ProgressIngest)
    ->Name("ProgressIngest/coordinator")
    ->Args({0, 1})
    ->Args({1, 1})
    ->Args({0, 0})
    ->Args({1, 0})
    ->Iterations(kPeriods)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);

// A store with 50 robots each holding one assignment of one mission, in a temp dir.
struct IngestStore {
  adit::test::TempDir dir;
  std::unique_ptr<adit::storage::SqliteStore> store;
  std::vector<std::string> robots;
  std::vector<std::string> assignments;
  std::vector<std::uint64_t> seq;

  IngestStore() {
    namespace st = adit::storage;
    store = std::make_unique<st::SqliteStore>(dir / "ingest.db");
    const auto tasks = st::test::seed(*store, int(kAgents));
    const auto mission =
        st::test::expect_ok(store->create_mission({"m", "mine", 1, tasks, "b"}, "b"), "mission");
    for (std::size_t k = 0; k < kAgents; ++k) {
      adit::core::RobotInfo robot;
      robot.robot_id = std::to_string(k);
      robot.robot_id.insert(0, 1, 'r');
      st::test::expect_ok(store->upsert_robot(robot), "robot");
      robots.push_back(robot.robot_id);
      assignments.push_back(std::to_string(k));
      assignments.back().insert(0, 1, 'a');
      st::test::expect_ok(
          store->create_assignment(
              {assignments.back(), mission, tasks[k], robot.robot_id, 1, int(k), 10.0}, "b"),
          assignments.back());
    }
    seq.assign(kAgents, 0);
  }
};

// Arg: rows per transaction (50: the period in one batch, 25: two batches, 1: 50 transactions).
void BM_ProgressIngestStore(benchmark::State& state) {
  IngestStore db;
  const auto per_tx = static_cast<std::size_t>(state.range(0));
  std::vector<adit::core::ProgressSample> period(kAgents);
  std::size_t rows = 0;
  const double process0 = cpu_s(CLOCK_PROCESS_CPUTIME_ID);
  for (auto _ : state) {
    for (std::size_t k = 0; k < kAgents; ++k) {
      period[k] =
          make_sample(db.robots[k], db.assignments[k], 1, db.seq[k]++, kSampleT0, 2.0 * double(k));
    }
    for (std::size_t i = 0; i < kAgents; i += per_tx) {
      const auto n = std::min(per_tx, kAgents - i);
      rows += db.store->append_progress(std::span(period).subspan(i, n)).stored;
    }
  }
  const double process_cpu = cpu_s(CLOCK_PROCESS_CPUTIME_ID) - process0;
  if (rows != kAgents * std::size_t(state.iterations()))
    state.SkipWithError("rows were not stored");
  state.counters["rows_per_process_cpu_s"] = double(rows) / process_cpu;
  state.SetLabel(std::to_string(kAgents / per_tx) + " transaction(s) of " + std::to_string(per_tx) +
                 " row(s) per period");
}
BENCHMARK(BM_ProgressIngestStore)
    ->Name("ProgressIngest/store")
    ->Arg(50)
    ->Arg(25)
    ->Arg(1)
    ->Iterations(kPeriods)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);

void BM_ProgressIngestOneAssignment(benchmark::State& state) {
  IngestStore db;
  std::vector<adit::core::ProgressSample> period(kAgents);
  std::size_t rows = 0;
  const double process0 = cpu_s(CLOCK_PROCESS_CPUTIME_ID);
  for (auto _ : state) {
    for (auto& p : period)
      p = make_sample(db.robots[0], db.assignments[0], 1, db.seq[0]++, kSampleT0, 0.0);
    rows += db.store->append_progress(period).stored;
  }
  const double process_cpu = cpu_s(CLOCK_PROCESS_CPUTIME_ID) - process0;
  if (rows != kAgents * std::size_t(state.iterations()))
    state.SkipWithError("rows were not stored");
  state.counters["rows_per_process_cpu_s"] = double(rows) / process_cpu;
  state.SetLabel("1 transaction of 50 rows of one assignment per period");
}
BENCHMARK(BM_ProgressIngestOneAssignment)
    ->Name("ProgressIngest/store_one_assignment")
    ->Iterations(kPeriods)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
