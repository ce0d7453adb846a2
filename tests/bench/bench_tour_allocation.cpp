// Visiting tour and fleet allocation benchmarks.
// Run: ADIT_DATA_DIR=<shared/data> build/tests/bench/bench_tour_allocation
//
// Tour: each TSPLIB instance (closed tour, TSPLIB EUC_2D metric) solved with the default
// options, one seed per iteration; counters give the mean and worst gap to the published
// optimum. Baseline: a nearest-neighbour tour, in the same run.
// Allocation: 50 robots x 2,000 tasks with a precomputed cost matrix; counters give the
// makespan. Baselines: the construction alone, and "the robot free first takes its nearest
// unassigned task" (greedy dispatch).
#include "adit/core/allocation.hpp"
#include "adit/core/tour.hpp"

#include "test_support.hpp"
#include "tsplib.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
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

// 50 robots and 2,000 tasks in a 1 km square; costs in seconds at 1 m/s, tasks of 1-10 min.
struct Fleet {
  std::vector<adit::core::AllocationRobot> robots;
  std::vector<adit::core::AllocationTask> tasks;
  Eigen::MatrixXd entry;
  Eigen::MatrixXd between;
};

const Fleet& fleet() {
  static const Fleet f = [] {
    constexpr int kRobots = 50;
    constexpr int kTasks = 2000;
    std::mt19937 rng(2024);
    std::uniform_real_distribution<double> u(0.0, 1000.0);
    std::uniform_real_distribution<double> minutes(60.0, 600.0);
    Fleet out;
    std::vector<Eigen::Vector2d> robot_at;
    std::vector<Eigen::Vector2d> task_at;
    for (int r = 0; r < kRobots; ++r) {
      std::string id = "robot-";
      id += std::to_string(r);
      out.robots.push_back({id});
      robot_at.emplace_back(u(rng), u(rng));
    }
    for (int t = 0; t < kTasks; ++t) {
      adit::core::AllocationTask task;
      task.id = t;
      task.duration = minutes(rng);
      out.tasks.push_back(task);
      task_at.emplace_back(u(rng), u(rng));
    }
    out.entry.resize(kRobots, kTasks);
    out.between.resize(kTasks, kTasks);
    for (int r = 0; r < kRobots; ++r) {
      for (int t = 0; t < kTasks; ++t) out.entry(r, t) = (robot_at[r] - task_at[t]).norm();
    }
    for (int a = 0; a < kTasks; ++a) {
      for (int b = 0; b < kTasks; ++b) out.between(a, b) = (task_at[a] - task_at[b]).norm();
    }
    return out;
  }();
  return f;
}

void BM_Allocate50x2000(benchmark::State& state, std::size_t improvement_moves) {
  const Fleet& f = fleet();
  const adit::core::MatrixTravelCost costs(f.entry, f.between);
  adit::core::AllocationOptions options;
  options.max_improvement_moves = improvement_moves;
  double makespan = 0.0;
  for (auto _ : state) {
    const auto a = adit::core::allocate(f.robots, f.tasks, costs, options);
    benchmark::DoNotOptimize(a);
    makespan = a.makespan;
  }
  state.counters["makespan_s"] = makespan;
}

// Baseline: whenever a robot is free (earliest first), it takes its nearest unassigned task.
void BM_GreedyDispatch50x2000(benchmark::State& state) {
  const Fleet& f = fleet();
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
  state.counters["makespan_s"] = makespan;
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
  benchmark::RegisterBenchmark("BM_Allocate50x2000/improved", BM_Allocate50x2000,
                               adit::core::AllocationOptions{}.max_improvement_moves)
      ->Unit(benchmark::kMillisecond)
      ->Iterations(3);
  benchmark::RegisterBenchmark("BM_Allocate50x2000/construction_only", BM_Allocate50x2000,
                               std::size_t{0})
      ->Unit(benchmark::kMillisecond)
      ->Iterations(3);
  benchmark::RegisterBenchmark("BM_GreedyDispatch50x2000", BM_GreedyDispatch50x2000)
      ->Unit(benchmark::kMillisecond)
      ->Iterations(3);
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
