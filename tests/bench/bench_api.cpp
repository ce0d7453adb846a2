// REST API benchmark (issue 13): history queries over loopback HTTP on the 2 M-row history
// of bench_storage (history_db.hpp: 1,000 missions x 20 tasks x 100 progress samples), from
// 1 and from 20 concurrent clients. Bar: p99 <= 10 ms at 20 clients for both queries.
//
//   ADIT_BENCH_DB=/tmp/adit-history.db build/tests/bench/bench_api
//
// (ADIT_BENCH_DB keeps the database in that file and reuses it in later runs; without it
// the database is built in a temporary folder, about a minute.)
//
// - TaskRuns: `GET /api/v1/history/tasks/{id}/runs?limit=100` of a random task (one page,
//   all 100 runs of the task).
// - ViewsNear: `GET /api/v1/history/views?near=x,3,1&radius=2&limit=100` at a random x on
//   the inspected line (one full page of the ~4,000 samples within 2 m).
// Each in two forms: *_Http through an HttpApi (add_history_routes) on 127.0.0.1, each client
// its own thread with its own keep-alive httplib::Client; *_Direct the same query on the
// SqliteStore (no HTTP), the baseline. Arg: the number of clients. Every client draws its
// requests from its own seeded generator (the same seeds for both forms) and sends
// kRequestsPerClient of them back to back after one untimed request (connection set up), all
// clients starting together. Counters: p50/p99/max latency over every request of every
// client (ms), requests per second of all clients together, the mean response body (KiB),
// the cores this process kept busy (cpus: clients and server) and other processes meanwhile
// (other_cpus: /proc/stat less this process; the machine's other work shows in the tails),
// and CPU time per request (cpu_ms: this process; server_cpu_ms: less the client threads). Every
// response must be 200 with a full page (100 items), checked after the timed requests (the JSON is
// parsed then, off the clock); else the benchmark fails with the first error.

#include "adit/server/api_history.hpp"
#include "adit/server/http_api.hpp"
#include "adit/storage/sqlite_store.hpp"
#include "history_db.hpp"

#include <benchmark/benchmark.h>
#include <httplib.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <latch>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace adit::server {
namespace {

using Clock = std::chrono::steady_clock;
using storage::bench::HistoryDb;

constexpr int kClients = 20;
constexpr int kRequestsPerClient = 200;  // per client and iteration
constexpr std::size_t kLimit = 100;

HistoryDb& history() {
  static HistoryDb db;
  return db;
}

// The history routes over the history database on a free loopback port, for every client.
struct Server {
  HttpApi api;
  int port{0};
  explicit Server(const storage::SqliteStore& store) : api(options()) {
    add_history_routes(api, store);
    port = api.start();
  }
  static HttpOptions options() {
    HttpOptions o;
    o.port = 0;
    o.threads = kClients + 4;
    return o;
  }
};

Server& server() {
  static Server s(history().store());
  return s;
}

// One request of a query: a task and a point on the inspected line, drawn per request.
struct Draw {
  std::int64_t task{0};
  double x{0.0};
};

enum class Query { kTaskRuns, kViewsNear };

Draw draw(Query query, const HistoryDb& db, std::mt19937& rng) {
  Draw d;
  if (query == Query::kTaskRuns) {
    d.task = db.tasks()[std::uniform_int_distribution<std::size_t>(0, db.tasks().size() - 1)(rng)];
  } else {
    d.x = std::uniform_real_distribution<double>(0, storage::bench::kLineLength_m)(rng);
  }
  return d;
}

std::string target(Query query, const Draw& d) {
  if (query == Query::kTaskRuns) {
    return "/api/v1/history/tasks/" + std::to_string(d.task) +
           "/runs?limit=" + std::to_string(kLimit);
  }
  return "/api/v1/history/views?near=" + std::to_string(d.x) +
         ",3,1&radius=2&limit=" + std::to_string(kLimit);
}

// The items of the same query on the store (what the route reads).
std::size_t direct(Query query, const HistoryDb& db, const Draw& d) {
  if (query == Query::kTaskRuns) return db.store().task_runs(d.task, {0, kLimit}).items.size();
  return db.store()
      .views_in(storage::SpatialQuery::near({d.x, 3, 1}, 2.0, 0, 1e18), {0, kLimit})
      .items.size();
}

// What went wrong first, from any client thread.
class FirstError {
 public:
  void set(std::string what) {
    std::lock_guard lock(mutex_);
    if (!error_) error_ = std::move(what);
  }
  [[nodiscard]] std::optional<std::string> get() const {
    std::lock_guard lock(mutex_);
    return error_;
  }

 private:
  mutable std::mutex mutex_;
  std::optional<std::string> error_;
};

// Empty when `body` is a page of kLimit items, else what is wrong with it.
std::string check_page(const std::string& body) {
  const auto page = nlohmann::json::parse(body, nullptr, false);
  if (page.is_discarded() || !page.is_object() || !page.contains("items") ||
      !page["items"].is_array()) {
    return "the body is not a page {items, next}: " + body.substr(0, 200);
  }
  if (page["items"].size() != kLimit) {
    return std::to_string(page["items"].size()) + " items, expected " + std::to_string(kLimit);
  }
  return "";
}

// CPU time used so far, s: by the whole machine (every core, /proc/stat) and by this process.
struct CpuTimes {
  double machine_s{0.0};
  double self_s{0.0};
  static CpuTimes now() {
    CpuTimes t;
    if (std::FILE* f = std::fopen("/proc/stat", "r")) {
      unsigned long long v[8] = {};  // user nice system idle iowait irq softirq steal
      if (std::fscanf(f, "cpu %llu %llu %llu %llu %llu %llu %llu %llu", &v[0], &v[1], &v[2], &v[3],
                      &v[4], &v[5], &v[6], &v[7]) == 8) {
        t.machine_s = static_cast<double>(v[0] + v[1] + v[2] + v[5] + v[6] + v[7]) /
                      static_cast<double>(sysconf(_SC_CLK_TCK));
      }
      std::fclose(f);
    }
    rusage self{};
    getrusage(RUSAGE_SELF, &self);
    t.self_s = static_cast<double>(self.ru_utime.tv_sec + self.ru_stime.tv_sec) +
               1e-6 * static_cast<double>(self.ru_utime.tv_usec + self.ru_stime.tv_usec);
    return t;
  }
};

// CPU time of the calling thread, s.
double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// `clients` threads (range(0)) each send kRequestsPerClient draws of `query` back to back,
// through HTTP (`http`) or on the store; p50/p99 over every request of every client.
void measure(benchmark::State& state, Query query, bool http) {
  const HistoryDb& db = history();
  const int port = http ? server().port : 0;
  const auto clients = static_cast<std::size_t>(state.range(0));
  std::vector<double> ms;
  double wall_s = 0.0;
  double body_bytes = 0.0;
  double self_s = 0.0;     // CPU time of this process (clients and server) while they ran
  double others_s = 0.0;   // and of other processes
  double clients_s = 0.0;  // of the client threads
  FirstError error;
  for (auto _ : state) {
    std::vector<std::vector<double>> per_client(clients);
    std::vector<std::vector<std::string>> bodies(clients);
    std::vector<double> client_cpu_s(clients, 0.0);
    std::latch ready(static_cast<std::ptrdiff_t>(clients) + 1);
    std::latch go(1);
    std::vector<std::thread> threads;
    for (std::size_t k = 0; k < clients; ++k) {
      threads.emplace_back([&, k] {
        std::mt19937 rng(1000 + static_cast<unsigned>(k) +
                         static_cast<unsigned>(state.iterations()) * 100);
        std::optional<httplib::Client> client;
        // One request: its items (direct) or its body (HTTP); nullopt on an error.
        const auto ask = [&](const Draw& d) -> std::optional<std::string> {
          if (!client) {
            const std::size_t n = direct(query, db, d);
            if (n != kLimit) {
              error.set(std::to_string(n) + " items, expected " + std::to_string(kLimit));
              return std::nullopt;
            }
            return std::string();
          }
          const std::string path = target(query, d);
          auto r = client->Get(path);
          if (!r) {
            error.set("GET " + path + ": " + httplib::to_string(r.error()));
            return std::nullopt;
          }
          if (r->status != 200) {
            error.set("GET " + path + ": HTTP " + std::to_string(r->status) + " " + r->body);
            return std::nullopt;
          }
          return std::move(r->body);
        };
        if (http) {
          client.emplace("127.0.0.1", port);
          client->set_keep_alive(true);
        }
        const bool warm = ask(draw(query, db, rng)).has_value();
        ready.count_down();
        go.wait();
        if (!warm) return;
        auto& out = per_client[k];
        const double cpu_start = thread_cpu_s();
        const auto done = [&] { client_cpu_s[k] = thread_cpu_s() - cpu_start; };
        for (int i = 0; i < kRequestsPerClient; ++i) {
          const Draw d = draw(query, db, rng);
          const auto t0 = Clock::now();
          auto body = ask(d);
          out.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
          if (!body) return done();
          if (http) bodies[k].push_back(std::move(*body));
        }
        done();
      });
    }
    ready.arrive_and_wait();
    const auto t0 = Clock::now();
    const CpuTimes cpu0 = CpuTimes::now();
    go.count_down();
    for (auto& t : threads) t.join();
    const CpuTimes cpu1 = CpuTimes::now();
    wall_s += std::chrono::duration<double>(Clock::now() - t0).count();
    self_s += cpu1.self_s - cpu0.self_s;
    others_s += (cpu1.machine_s - cpu0.machine_s) - (cpu1.self_s - cpu0.self_s);
    for (std::size_t k = 0; k < clients; ++k) {
      clients_s += client_cpu_s[k];
      ms.insert(ms.end(), per_client[k].begin(), per_client[k].end());
      for (const std::string& body : bodies[k]) {
        body_bytes += static_cast<double>(body.size());
        if (const std::string wrong = check_page(body); !wrong.empty()) error.set(wrong);
      }
    }
    if (error.get()) break;
  }
  if (const auto e = error.get()) {
    state.SkipWithError(e->c_str());
    return;
  }
  std::sort(ms.begin(), ms.end());
  state.counters["clients"] = static_cast<double>(clients);
  state.counters["p50_ms"] = ms[ms.size() / 2];
  state.counters["p99_ms"] = ms[std::min(ms.size() - 1, ms.size() * 99 / 100)];
  state.counters["max_ms"] = ms.back();
  state.counters["cpus"] = self_s / wall_s;
  state.counters["cpu_ms"] = 1e3 * self_s / static_cast<double>(ms.size());
  if (http) {
    state.counters["server_cpu_ms"] = 1e3 * (self_s - clients_s) / static_cast<double>(ms.size());
  }
  state.counters["other_cpus"] = std::max(0.0, others_s / wall_s);
  state.counters["requests_per_s"] = static_cast<double>(ms.size()) / wall_s;
  if (http) state.counters["body_KiB"] = body_bytes / static_cast<double>(ms.size()) / 1024.0;
}

void BM_TaskRuns_Direct(benchmark::State& state) { measure(state, Query::kTaskRuns, false); }
void BM_TaskRuns_Http(benchmark::State& state) { measure(state, Query::kTaskRuns, true); }
void BM_ViewsNear_Direct(benchmark::State& state) { measure(state, Query::kViewsNear, false); }
void BM_ViewsNear_Http(benchmark::State& state) { measure(state, Query::kViewsNear, true); }

BENCHMARK(BM_TaskRuns_Direct)
    ->ArgName("clients")
    ->Arg(1)
    ->Arg(kClients)
    ->Iterations(2)
    ->UseRealTime();
BENCHMARK(BM_TaskRuns_Http)
    ->ArgName("clients")
    ->Arg(1)
    ->Arg(kClients)
    ->Iterations(2)
    ->UseRealTime();
BENCHMARK(BM_ViewsNear_Direct)
    ->ArgName("clients")
    ->Arg(1)
    ->Arg(kClients)
    ->Iterations(2)
    ->UseRealTime();
BENCHMARK(BM_ViewsNear_Http)
    ->ArgName("clients")
    ->Arg(1)
    ->Arg(kClients)
    ->Iterations(2)
    ->UseRealTime();

}  // namespace
}  // namespace adit::server

BENCHMARK_MAIN();
