// Storage benchmarks: progress ingest (batched vs one row per transaction) and history
// queries on a database of 1,000 missions x 20 tasks with 2 million progress rows, from one
// thread and from 20 concurrent clients (p50/p99 latency). ADIT_BENCH_DB=FILE keeps the
// history database in FILE and reuses it in later runs (history_db.hpp).
//
//   build/tests/bench/bench_storage --benchmark_min_time=0.5
//   build/tests/bench/bench_storage --benchmark_filter='TaskRuns|ViewsNearPoint'

#include "adit/storage/sqlite_store.hpp"
#include "history_db.hpp"
#include "storage_fixture.hpp"
#include "test_support.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace adit::storage {
namespace {

using Clock = std::chrono::steady_clock;

// A store with one map, robot, task, mission and an assignment "a" to report progress on.
struct IngestDb {
  adit::test::TempDir dir;
  std::unique_ptr<SqliteStore> store;
  std::uint64_t seq{0};
  IngestDb() {
    store = std::make_unique<SqliteStore>(dir / "ingest.db");
    const auto tasks = test::seed(*store, 1);
    const auto m = test::expect_ok(store->create_mission({"m", "mine", 1, tasks, "b"}, "b"), "m");
    test::expect_ok(store->create_assignment({"a", m, tasks[0], "spot-1", 1, 0, 1}, "b"), "a");
  }
};

void BM_ProgressIngest(benchmark::State& state) {
  IngestDb db;
  const auto batch_size = static_cast<std::size_t>(state.range(0));
  std::vector<core::ProgressSample> batch(batch_size);
  for (auto _ : state) {
    state.PauseTiming();
    for (auto& s : batch) s = test::make_sample("spot-1", "a", 1, db.seq++, 0, 0);
    state.ResumeTiming();
    const auto r = db.store->append_progress(batch);
    if (r.stored != batch_size) state.SkipWithError("rows were not stored");
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * batch_size));
  state.SetLabel(batch_size == 1 ? "unbatched: one row per transaction" : "batched");
}
// 10 Hz x 10 robots for one second is 100 rows; 1000 is the reconnect case.
BENCHMARK(BM_ProgressIngest)->Arg(1)->Arg(100)->Arg(1000)->UseRealTime();

// ---- history ------------------------------------------------------------------------------

using bench::HistoryDb;
using bench::kLineLength_m;
using bench::kMissions;
using bench::kTasks;
using bench::run_start;

HistoryDb& history() {
  static HistoryDb db;
  return db;
}

// Runs `query` once per iteration on a random task and reports p50/p99 latency in ms.
template <typename Query>
void latency(benchmark::State& state, Query&& query) {
  HistoryDb& db = history();
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::size_t> pick(0, db.tasks().size() - 1);
  std::vector<double> ms;
  std::size_t rows = 0;
  for (auto _ : state) {
    const auto task = db.tasks()[pick(rng)];
    const auto t0 = Clock::now();
    rows += query(db, task, rng);
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  state.counters["p50_ms"] = ms[ms.size() / 2];
  state.counters["p99_ms"] = ms[std::min(ms.size() - 1, ms.size() * 99 / 100)];
  state.counters["rows"] = static_cast<double>(rows) / static_cast<double>(ms.size());
  state.counters["db_MiB"] = static_cast<double>(db.size_bytes()) / (1 << 20);
}

// Every run of a task (100 runs, one page) with robot, result and measures.
void BM_TaskRuns(benchmark::State& state) {
  latency(state, [](HistoryDb& db, std::int64_t task, std::mt19937&) {
    return db.store().task_runs(task, {0, 100}).items.size();
  });
}
BENCHMARK(BM_TaskRuns)->UseRealTime();

// A task's measures over its whole history: the first page of 1,000 samples for a plot.
void BM_TaskSeriesPage(benchmark::State& state) {
  latency(state, [](HistoryDb& db, std::int64_t task, std::mt19937&) {
    return db.store().task_series(task, 0, 1e18, {0, 1000}).items.size();
  });
}
BENCHMARK(BM_TaskSeriesPage)->UseRealTime();

// A task's measures in a one-week window: about 17 runs, 1,700 samples, in one request.
void BM_TaskSeriesWeek(benchmark::State& state) {
  latency(state, [](HistoryDb& db, std::int64_t task, std::mt19937& rng) {
    const double from = run_start(std::uniform_int_distribution<int>(0, kMissions - 168)(rng), 0);
    return db.store()
        .task_series(task, from, from + 7 * 24 * 3600.0, {0, Page::kMaxLimit})
        .items.size();
  });
}
BENCHMARK(BM_TaskSeriesWeek)->UseRealTime();

// Samples within 2 m of a point on the inspected line over the whole history (one page).
void BM_ViewsNearPoint(benchmark::State& state) {
  latency(state, [](HistoryDb& db, std::int64_t, std::mt19937& rng) {
    const double x = std::uniform_real_distribution<double>(0, kLineLength_m)(rng);
    return db.store().views_in(SpatialQuery::near({x, 3, 1}, 2.0, 0, 1e18), {0, 1000}).items.size();
  });
}
BENCHMARK(BM_ViewsNearPoint)->UseRealTime();

// ---- concurrent readers ------------------------------------------------------------------

constexpr int kQueriesPerClient = 25;  // per client and iteration

// `clients` threads at once (range(0)), each its own seeded stream of `query(db, rng)` back to
// back, as many API clients: p50/p99 latency over every query of every client, ms, and the
// queries per second they got through together.
template <typename Query>
void concurrent(benchmark::State& state, Query&& query) {
  HistoryDb& db = history();
  const auto clients = static_cast<int>(state.range(0));
  std::vector<double> ms;
  std::size_t rows = 0;
  double wall_s = 0.0;
  for (auto _ : state) {
    std::vector<std::vector<double>> per_client(static_cast<std::size_t>(clients));
    std::vector<std::size_t> per_client_rows(static_cast<std::size_t>(clients), 0);
    const auto t0 = Clock::now();
    std::vector<std::thread> threads;
    for (int k = 0; k < clients; ++k) {
      threads.emplace_back([&, k] {
        std::mt19937 rng(1000 + static_cast<unsigned>(k) +
                         static_cast<unsigned>(state.iterations()) * 100);
        auto& out = per_client[static_cast<std::size_t>(k)];
        for (int i = 0; i < kQueriesPerClient; ++i) {
          const auto q0 = Clock::now();
          per_client_rows[static_cast<std::size_t>(k)] += query(db, rng);
          out.push_back(std::chrono::duration<double, std::milli>(Clock::now() - q0).count());
        }
      });
    }
    for (auto& t : threads) t.join();
    wall_s += std::chrono::duration<double>(Clock::now() - t0).count();
    for (std::size_t k = 0; k < per_client.size(); ++k) {
      ms.insert(ms.end(), per_client[k].begin(), per_client[k].end());
      rows += per_client_rows[k];
    }
  }
  std::sort(ms.begin(), ms.end());
  state.counters["clients"] = clients;
  state.counters["p50_ms"] = ms[ms.size() / 2];
  state.counters["p99_ms"] = ms[std::min(ms.size() - 1, ms.size() * 99 / 100)];
  state.counters["queries_per_s"] = static_cast<double>(ms.size()) / wall_s;
  state.counters["rows"] = static_cast<double>(rows) / static_cast<double>(ms.size());
}

// One page (limit 100, the API's default) of the runs of a random task, newest first.
void BM_ConcurrentTaskRuns(benchmark::State& state) {
  concurrent(state, [](HistoryDb& db, std::mt19937& rng) {
    const auto task = db.tasks()[std::uniform_int_distribution<std::size_t>(0, kTasks - 1)(rng)];
    return db.store().task_runs(task, {0, 100}).items.size();
  });
}
BENCHMARK(BM_ConcurrentTaskRuns)->Arg(1)->Arg(20)->Iterations(2)->UseRealTime();

// One page (limit range(1)) of the samples within 2 m of a random point on the inspected
// line over the whole history, by time.
void BM_ConcurrentViewsNearPoint(benchmark::State& state) {
  const auto limit = static_cast<std::size_t>(state.range(1));
  concurrent(state, [limit](HistoryDb& db, std::mt19937& rng) {
    const double x = std::uniform_real_distribution<double>(0, kLineLength_m)(rng);
    return db.store()
        .views_in(SpatialQuery::near({x, 3, 1}, 2.0, 0, 1e18), {0, limit})
        .items.size();
  });
}
BENCHMARK(BM_ConcurrentViewsNearPoint)
    ->Args({1, 100})
    ->Args({20, 100})
    ->Args({1, 1000})
    ->Args({20, 1000})
    ->Iterations(2)
    ->UseRealTime();

}  // namespace
}  // namespace adit::storage

BENCHMARK_MAIN();
