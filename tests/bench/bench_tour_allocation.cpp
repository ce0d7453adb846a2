// Visiting tour and fleet allocation benchmarks.
// Run: ADIT_DATA_DIR=<shared/data> build/tests/bench/bench_tour_allocation
//
// Tour: each TSPLIB instance (closed tour, TSPLIB EUC_2D metric) solved with the default
// options, one seed per iteration; counters give the mean and worst gap to the published
// optimum. Baseline: a nearest-neighbour tour, in the same run.
// Allocation (open routes, makespan): 50 robots x 2,000 tasks with a precomputed cost matrix,
// counters give the makespan and its ratio to a lower bound; small missions against the exact
// optimum; 6 x 30 against the best of 20 long runs. Baselines in the same run: the heuristic
// before issue 16 (construction + relocate / swap moves), the construction alone, and "the
// robot free first takes its nearest unassigned task" (greedy dispatch).
#include "adit/core/allocation.hpp"
#include "adit/core/tour.hpp"

#include "test_support.hpp"
#include "tsplib.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <initializer_list>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace {

using adit::core::TourCostMatrix;

struct Instance {
  adit::test::TsplibInstance tsp;
  double optimum{0.0};
};

// Loads an instance, or reports why not; nullopt skips the benchmark.
std::optional<Instance> load(benchmark::State& state, const std::string& name) {
  const auto tsp = adit::test::data_file("tsplib/" + name + ".tsp");
  const auto table = adit::test::data_file("tsplib/bestSolutions.txt");
  if (!tsp || !table) {
    state.SkipWithError("TSPLIB data not found (set ADIT_DATA_DIR)");
    return std::nullopt;
  }
  Instance inst{adit::test::read_tsplib(*tsp), 0.0};
  inst.optimum = adit::test::best_known_length(*table, name).value_or(0.0);
  return inst;
}

TourCostMatrix costs_of(const adit::test::TsplibInstance& tsp) {
  return TourCostMatrix(tsp.x.size(),
                        [&](std::size_t i, std::size_t j) { return tsp.distance(i, j); });
}

void report_gaps(benchmark::State& state, const std::vector<double>& gaps) {
  double sum = 0.0;
  for (const double g : gaps) sum += g;
  state.counters["gap_mean_pct"] = gaps.empty() ? 0.0 : sum / static_cast<double>(gaps.size());
  state.counters["gap_worst_pct"] =
      gaps.empty() ? 0.0 : *std::max_element(gaps.begin(), gaps.end());
}

void BM_TspAnnealing(benchmark::State& state, const std::string& name) {
  const auto inst = load(state, name);
  if (!inst) return;
  const TourCostMatrix costs = costs_of(inst->tsp);
  std::vector<double> gaps;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    adit::core::TourOptions options;
    options.seed = seed++;
    const auto tour = adit::core::solve_closed_tour(costs, options);
    benchmark::DoNotOptimize(tour.cost);
    gaps.push_back(100.0 * (tour.cost - inst->optimum) / inst->optimum);
  }
  report_gaps(state, gaps);
}

// Baseline: nearest neighbour from node 0.
void BM_TspNearestNeighbour(benchmark::State& state, const std::string& name) {
  const auto inst = load(state, name);
  if (!inst) return;
  const TourCostMatrix costs = costs_of(inst->tsp);
  const std::size_t n = costs.size();
  std::vector<double> gaps;
  for (auto _ : state) {
    std::vector<bool> used(n, false);
    std::size_t at = 0;
    used[0] = true;
    double length = 0.0;
    for (std::size_t k = 1; k < n; ++k) {
      std::size_t next = n;
      for (std::size_t b = 0; b < n; ++b) {
        if (!used[b] && (next == n || costs(at, b) < costs(at, next))) next = b;
      }
      used[next] = true;
      length += costs(at, next);
      at = next;
    }
    length += costs(at, 0);
    benchmark::DoNotOptimize(used);
    gaps.push_back(100.0 * (length - inst->optimum) / inst->optimum);
  }
  report_gaps(state, gaps);
}

const char* const kInstances[] = {"eil51", "berlin52", "st70", "kroA100", "ch150", "a280"};

// ---------------------------------------------------------------------------------------------

// Random Euclidean fleets: robots and tasks uniform in a `side` square, costs = distances.
struct Fleet {
  std::vector<adit::core::AllocationRobot> robots;
  std::vector<adit::core::AllocationTask> tasks;
  Eigen::MatrixXd entry;
  Eigen::MatrixXd between;
};

Fleet make_fleet(std::uint32_t seed, int n_robots, int n_tasks, double side, double min_duration,
                 double max_duration) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, side);
  std::uniform_real_distribution<double> duration(min_duration, max_duration);
  Fleet out;
  std::vector<Eigen::Vector2d> robot_at;
  std::vector<Eigen::Vector2d> task_at;
  for (int r = 0; r < n_robots; ++r) {
    std::string id = "robot-";
    id += std::to_string(r);
    out.robots.push_back({id});
    robot_at.emplace_back(u(rng), u(rng));
  }
  for (int t = 0; t < n_tasks; ++t) {
    adit::core::AllocationTask task;
    task.id = t;
    task.duration = duration(rng);
    out.tasks.push_back(task);
    task_at.emplace_back(u(rng), u(rng));
  }
  out.entry.resize(n_robots, n_tasks);
  out.between.resize(n_tasks, n_tasks);
  for (int r = 0; r < n_robots; ++r) {
    for (int t = 0; t < n_tasks; ++t) out.entry(r, t) = (robot_at[r] - task_at[t]).norm();
  }
  for (int a = 0; a < n_tasks; ++a) {
    for (int b = 0; b < n_tasks; ++b) out.between(a, b) = (task_at[a] - task_at[b]).norm();
  }
  return out;
}

// 50 robots and 2,000 tasks in a 1 km square; costs in seconds at 1 m/s. "long": tasks of
// 1-10 min (durations dominate: balancing is what counts); "short": tasks of 0-30 s (travel
// dominates).
const Fleet& large_fleet(bool long_tasks) {
  static const Fleet long_fleet = make_fleet(2024, 50, 2000, 1000.0, 60.0, 600.0);
  static const Fleet short_fleet = make_fleet(2025, 50, 2000, 1000.0, 0.0, 30.0);
  return long_tasks ? long_fleet : short_fleet;
}

// A lower bound on the open-route makespan: the routes with a root joined to every robot start
// span the tasks, so (minimum spanning tree over root + tasks + durations) / robots; and no
// route is shorter than its farthest single task.
double makespan_lower_bound(const Fleet& f) {
  const auto n = static_cast<std::size_t>(f.entry.cols());
  const double robots = static_cast<double>(f.entry.rows());
  std::vector<double> link(n);  // Prim: cheapest edge into the tree, the root first
  std::vector<bool> in(n, false);
  double single = 0.0;
  double durations = 0.0;
  for (std::size_t t = 0; t < n; ++t) {
    link[t] = f.entry.col(static_cast<Eigen::Index>(t)).minCoeff();
    single = std::max(single, link[t] + f.tasks[t].duration);
    durations += f.tasks[t].duration;
  }
  double tree = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    std::size_t next = n;
    for (std::size_t t = 0; t < n; ++t) {
      if (!in[t] && (next == n || link[t] < link[next])) next = t;
    }
    in[next] = true;
    tree += link[next];
    for (std::size_t t = 0; t < n; ++t) {
      const double d = f.between(static_cast<Eigen::Index>(next), static_cast<Eigen::Index>(t));
      if (!in[t] && d < link[t]) link[t] = d;
    }
  }
  return std::max(single, (tree + durations) / robots);
}

// Today's heuristic before issue 16: construction + relocate / swap moves, no search.
adit::core::AllocationOptions heuristic_before() {
  adit::core::AllocationOptions options;
  options.search_iterations = 0;
  options.exact_work_limit = 0;
  return options;
}

// variant: 0 the default options, 1 construction + moves (before), 2 construction alone.
void BM_Allocate50x2000(benchmark::State& state, bool long_tasks, int variant) {
  const Fleet& f = large_fleet(long_tasks);
  const adit::core::MatrixTravelCost costs(f.entry, f.between);
  adit::core::AllocationOptions options;
  if (variant >= 1) options = heuristic_before();
  if (variant == 2) options.max_improvement_moves = 0;
  double makespan = 0.0;
  for (auto _ : state) {
    const auto a = adit::core::allocate(f.robots, f.tasks, costs, options);
    benchmark::DoNotOptimize(a);
    makespan = a.makespan;
  }
  const double bound = makespan_lower_bound(f);
  state.counters["makespan_s"] = makespan;
  state.counters["lower_bound_s"] = bound;
  state.counters["ratio_to_bound"] = makespan / bound;
}

// Baseline: whenever a robot is free (earliest first), it takes its nearest unassigned task.
void BM_GreedyDispatch50x2000(benchmark::State& state, bool long_tasks) {
  const Fleet& f = large_fleet(long_tasks);
  const auto n_robots = static_cast<std::size_t>(f.entry.rows());
  const auto n_tasks = static_cast<std::size_t>(f.entry.cols());
  double makespan = 0.0;
  for (auto _ : state) {
    std::vector<double> free_at(n_robots, 0.0);
    std::vector<std::size_t> at(n_robots, n_tasks);  // n_tasks: still at the start
    std::vector<bool> taken(n_tasks, false);
    for (std::size_t k = 0; k < n_tasks; ++k) {
      const auto r = static_cast<std::size_t>(std::min_element(free_at.begin(), free_at.end()) -
                                              free_at.begin());
      std::size_t best = n_tasks;
      double best_cost = std::numeric_limits<double>::infinity();
      for (std::size_t t = 0; t < n_tasks; ++t) {
        if (taken[t]) continue;
        const auto ti = static_cast<Eigen::Index>(t);
        const double c = at[r] == n_tasks ? f.entry(static_cast<Eigen::Index>(r), ti)
                                          : f.between(static_cast<Eigen::Index>(at[r]), ti);
        if (c < best_cost) {
          best_cost = c;
          best = t;
        }
      }
      taken[best] = true;
      free_at[r] += best_cost + f.tasks[best].duration;
      at[r] = best;
    }
    benchmark::DoNotOptimize(free_at);
    makespan = *std::max_element(free_at.begin(), free_at.end());
  }
  const double bound = makespan_lower_bound(f);
  state.counters["makespan_s"] = makespan;
  state.counters["ratio_to_bound"] = makespan / bound;
}

// Small missions (robots x tasks in a 100 m square, tasks of 0-10): every iteration allocates
// kSmallInstances instances; counters give the mean and worst gap to the exact optimum (the
// default options use the exact solver here) and the time per call. Baseline: the heuristic
// before issue 16 (and, with `exact = false`, today's search), in the same run.
constexpr int kSmallInstances = 50;

void BM_AllocateSmall(benchmark::State& state, int robots, int tasks, int variant) {
  std::vector<Fleet> fleets;
  std::vector<double> optimum;
  adit::core::AllocationOptions exact;
  exact.exact_work_limit = std::numeric_limits<std::size_t>::max();
  for (int i = 0; i < kSmallInstances; ++i) {
    fleets.push_back(make_fleet(static_cast<std::uint32_t>(1000 * robots + 10 * tasks + i), robots,
                                tasks, 100.0, 0.0, 10.0));
    const Fleet& f = fleets.back();
    optimum.push_back(adit::core::allocate(f.robots, f.tasks,
                                           adit::core::MatrixTravelCost(f.entry, f.between), exact)
                          .makespan);
  }
  adit::core::AllocationOptions options;           // variant 0: the defaults
  if (variant == 1) options.exact_work_limit = 0;  // the search alone
  if (variant == 2) options = heuristic_before();
  std::vector<double> gaps;
  double seconds = 0.0;
  std::clock_t cpu = 0;
  for (auto _ : state) {
    gaps.clear();
    const auto start = std::chrono::steady_clock::now();
    const std::clock_t cpu_start = std::clock();
    for (int i = 0; i < kSmallInstances; ++i) {
      const Fleet& f = fleets[static_cast<std::size_t>(i)];
      const auto a = adit::core::allocate(
          f.robots, f.tasks, adit::core::MatrixTravelCost(f.entry, f.between), options);
      benchmark::DoNotOptimize(a);
      gaps.push_back(100.0 * (a.makespan - optimum[static_cast<std::size_t>(i)]) /
                     optimum[static_cast<std::size_t>(i)]);
    }
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    cpu += std::clock() - cpu_start;
  }
  report_gaps(state, gaps);
  const auto calls = static_cast<double>(state.iterations() * kSmallInstances);
  state.counters["ms_per_call"] = 1e3 * seconds / calls;
  state.counters["cpu_ms_per_call"] =
      1e3 * static_cast<double>(cpu) / static_cast<double>(CLOCKS_PER_SEC) / calls;
}

// Medium missions (6 x 30, out of the exact solver's reach): gap of one default call to the
// best of 20 long seeded runs (4x the default iterations), over 10 instances; baseline the
// heuristic before issue 16.
void BM_AllocateMedium(benchmark::State& state, int variant) {
  constexpr int kInstances = 10;
  constexpr int kLongRuns = 20;
  std::vector<Fleet> fleets;
  std::vector<double> best;
  for (int i = 0; i < kInstances; ++i) {
    fleets.push_back(make_fleet(static_cast<std::uint32_t>(7000 + i), 6, 30, 100.0, 0.0, 10.0));
    const Fleet& f = fleets.back();
    double b = std::numeric_limits<double>::infinity();
    for (int seed = 1; seed <= kLongRuns; ++seed) {
      adit::core::AllocationOptions options;
      options.search_iterations *= 4;
      options.seed = static_cast<std::uint64_t>(1000 + seed);
      b = std::min(b,
                   adit::core::allocate(f.robots, f.tasks,
                                        adit::core::MatrixTravelCost(f.entry, f.between), options)
                       .makespan);
    }
    best.push_back(b);
  }
  const adit::core::AllocationOptions options =
      variant == 0 ? adit::core::AllocationOptions{} : heuristic_before();
  std::vector<double> gaps;
  for (auto _ : state) {
    gaps.clear();
    for (int i = 0; i < kInstances; ++i) {
      const Fleet& f = fleets[static_cast<std::size_t>(i)];
      const auto a = adit::core::allocate(
          f.robots, f.tasks, adit::core::MatrixTravelCost(f.entry, f.between), options);
      benchmark::DoNotOptimize(a);
      gaps.push_back(100.0 * (a.makespan - best[static_cast<std::size_t>(i)]) /
                     best[static_cast<std::size_t>(i)]);
    }
  }
  report_gaps(state, gaps);
}

// Concatenation by appending (GCC 12 warns falsely on "literal" + std::string).
std::string join(std::initializer_list<std::string> parts) {
  std::string out;
  for (const auto& p : parts) out += p;
  return out;
}

void register_all() {
  for (const char* name : kInstances) {
    benchmark::RegisterBenchmark((std::string("BM_TspAnnealing/") + name).c_str(), BM_TspAnnealing,
                                 std::string(name))
        ->Unit(benchmark::kMillisecond)
        ->Iterations(5);
    benchmark::RegisterBenchmark((std::string("BM_TspNearestNeighbour/") + name).c_str(),
                                 BM_TspNearestNeighbour, std::string(name))
        ->Unit(benchmark::kMillisecond);
  }
  for (const bool long_tasks : {true, false}) {
    const std::string tag = long_tasks ? "/long_tasks" : "/short_tasks";
    const char* const names[] = {"/default", "/before_issue16", "/construction_only"};
    for (int variant = 0; variant < 3; ++variant) {
      benchmark::RegisterBenchmark(join({"BM_Allocate50x2000", tag, names[variant]}).c_str(),
                                   BM_Allocate50x2000, long_tasks, variant)
          ->Unit(benchmark::kMillisecond)
          ->Iterations(3);
    }
    benchmark::RegisterBenchmark(join({"BM_GreedyDispatch50x2000", tag}).c_str(),
                                 BM_GreedyDispatch50x2000, long_tasks)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(3);
  }
  const std::pair<int, int> small[] = {{2, 6}, {3, 8}, {3, 10}, {4, 12}};
  for (const auto& [robots, tasks] : small) {
    const std::string size = join({"/", std::to_string(robots), "x", std::to_string(tasks)});
    const char* const names[] = {"/default", "/search_only", "/before_issue16"};
    for (int variant = 0; variant < 3; ++variant) {
      benchmark::RegisterBenchmark(join({"BM_AllocateSmall", size, names[variant]}).c_str(),
                                   BM_AllocateSmall, robots, tasks, variant)
          ->Unit(benchmark::kMillisecond)
          ->Iterations(3);
    }
  }
  benchmark::RegisterBenchmark("BM_AllocateMedium/6x30/default", BM_AllocateMedium, 0)
      ->Unit(benchmark::kMillisecond)
      ->Iterations(1);
  benchmark::RegisterBenchmark("BM_AllocateMedium/6x30/before_issue16", BM_AllocateMedium, 1)
      ->Unit(benchmark::kMillisecond)
      ->Iterations(1);
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
