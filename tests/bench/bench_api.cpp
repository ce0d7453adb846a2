// REST API benchmark (issue 13): history queries over loopback HTTP on the 2 M-row history
// of bench_storage (history_db.hpp: 1,000 missions x 20 tasks x 100 progress samples), from
// 1 and from 20 concurrent clients. Bar: p99 <= 10 ms at 20 clients for both queries.
//
//   ADIT_BENCH_DB=/tmp/adit-history.db build/tests/bench/bench_api
//
// (ADIT_BENCH_DB keeps the database in that file and reuses it in later runs; without it
// the database is built in a temporary folder, about a minute. ADIT_BENCH_READERS sets the
// store's read connections, default StoreOptions' 4.)
//
// - TaskRuns: `GET /api/v1/history/tasks/{id}/runs?limit=100` of a random task (one page,
//   all 100 runs of the task).
// - ViewsNear: `GET /api/v1/history/views?near=x,3,1&radius=2&limit=100` at a random x on
//   the inspected line (one full page of the ~4,000 samples within 2 m).
// Each in two forms: *_Http through an HttpApi (add_history_routes) on 127.0.0.1, each client
// its own thread with its own keep-alive connection (LeanClient: a minimal client, as wrk
// is, so that the clients take little of the two cores the server runs on); *_Direct the same query
// on the SqliteStore (no HTTP), the baseline. Arg: the number of clients. Every client draws its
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
#include "adit/server/api_json.hpp"
#include "adit/server/http_api.hpp"
#include "adit/storage/sqlite_store.hpp"
#include "history_db.hpp"

#include <benchmark/benchmark.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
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
  static HistoryDb db(
      std::getenv("ADIT_BENCH_READERS") ? std::stoul(std::getenv("ADIT_BENCH_READERS")) : 4);
  return db;
}

// A minimal HTTP/1.1 client on one keep-alive loopback connection, as load generators such
// as wrk are: one send of the request line, then reads of up to 64 KiB until the body's
// Content-Length arrived; only what a benchmark needs (no chunked bodies, no redirects). The
// measuring clients share the two cores with the server, so the less they take of them the
// more the latencies are the server's. (httplib's client reads in 4 KiB steps, each after a
// poll: 0.3 ms of CPU per page of 55 KiB.)
class LeanClient {
 public:
  explicit LeanClient(int port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (fd_ < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      const std::string e = std::strerror(errno);
      ::close(fd_);
      throw std::runtime_error("connect to 127.0.0.1:" + std::to_string(port) + ": " + e);
    }
    const int one = 1;
    ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    buf_.resize(1 << 16);
  }
  ~LeanClient() { ::close(fd_); }
  LeanClient(const LeanClient&) = delete;
  LeanClient& operator=(const LeanClient&) = delete;

  struct Response {
    int status{0};
    std::string body;
  };
  /// GET `path`; std::nullopt with `error` set when the connection failed.
  std::optional<Response> get(const std::string& path, std::string& error) {
    const std::string request = "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
    if (::send(fd_, request.data(), request.size(), MSG_NOSIGNAL) !=
        static_cast<ssize_t>(request.size())) {
      error = std::string("send: ") + std::strerror(errno);
      return std::nullopt;
    }
    std::string in;  // what arrived of this response
    std::size_t header_end = std::string::npos;
    std::size_t length = 0;
    Response r;
    for (;;) {
      const ssize_t n = ::recv(fd_, buf_.data(), buf_.size(), 0);
      if (n <= 0) {
        error = n == 0 ? "the server closed the connection"
                       : std::string("recv: ") + std::strerror(errno);
        return std::nullopt;
      }
      in.append(buf_.data(), static_cast<std::size_t>(n));
      if (header_end == std::string::npos) {
        header_end = in.find("\r\n\r\n");
        if (header_end == std::string::npos) continue;
        if (in.compare(0, 9, "HTTP/1.1 ") != 0) {
          error = "not an HTTP/1.1 response: " + in.substr(0, 40);
          return std::nullopt;
        }
        r.status = std::atoi(in.c_str() + 9);
        const std::size_t at = in.find("Content-Length: ");
        if (at == std::string::npos || at > header_end) {
          error = "a response without Content-Length";
          return std::nullopt;
        }
        length = std::strtoull(in.c_str() + at + 16, nullptr, 10);
        in.reserve(header_end + 4 + length);
      }
      if (in.size() >= header_end + 4 + length) break;
    }
    r.body = in.substr(header_end + 4, length);
    return r;
  }

 private:
  int fd_{-1};
  std::vector<char> buf_;
};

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
        std::optional<LeanClient> client;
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
          std::string failed;
          auto r = client->get(path, failed);
          if (!r) {
            error.set("GET " + path + ": " + failed);
            return std::nullopt;
          }
          if (r->status != 200) {
            error.set("GET " + path + ": HTTP " + std::to_string(r->status) + " " + r->body);
            return std::nullopt;
          }
          return std::move(r->body);
        };
        if (http) {
          try {
            client.emplace(port);
          } catch (const std::exception& e) {
            error.set(e.what());
            ready.count_down();
            return;
          }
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

// The JSON of one page (what a route does after its query): the same page, again and again.
void json_of_page(benchmark::State& state, Query query) {
  const HistoryDb& db = history();
  std::mt19937 rng(7);
  const Draw d = draw(query, db, rng);
  std::size_t bytes = 0;
  if (query == Query::kTaskRuns) {
    const auto page = db.store().task_runs(d.task, {0, kLimit});
    for (auto _ : state) {
      bytes = page_json(page, [](JsonWriter& w, const storage::TaskRun& r) {
                write_json(w, r);
              }).size();
    }
  } else {
    const auto page =
        db.store().views_in(storage::SpatialQuery::near({d.x, 3, 1}, 2.0, 0, 1e18), {0, kLimit});
    for (auto _ : state) {
      bytes = page_json(page, [](JsonWriter& w, const storage::ViewHit& v) {
                write_json(w, v);
              }).size();
    }
  }
  state.counters["body_KiB"] = static_cast<double>(bytes) / 1024.0;
}
void BM_TaskRuns_Json(benchmark::State& state) { json_of_page(state, Query::kTaskRuns); }
void BM_ViewsNear_Json(benchmark::State& state) { json_of_page(state, Query::kViewsNear); }
BENCHMARK(BM_TaskRuns_Json)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ViewsNear_Json)->Unit(benchmark::kMicrosecond);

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
