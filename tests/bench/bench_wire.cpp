// Wire benchmarks over real processes on loopback (not a test; never gates CI):
//   20 MB map from the server to 1 and to 5 agent processes (time until all verified it);
//   assignment round trip server write -> agent callback -> ack back (p50 / p99, an upper
//   bound of the one-way latency);
//   server CPU share with 50 simulated robots' RobotState at 10 Hz, idle server as baseline.
//   the 5-agent map again with the optional SHM transport, for comparison in the same run;
//   the map figures add the CPU seconds the server and each agent spent during the transfer.
// Run: ./build/tests/bench/bench_wire

#include "adit/wire/dds_bus.hpp"
#include "adit/wire/in_memory_bus.hpp"
#include "adit/wire/presence_monitor.hpp"
#include "adit/wire/shutdown_signal.hpp"
#include "test_support.hpp"
#include "../wire/wire_test_util.hpp"

#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

using namespace adit;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

namespace {

wire::ParticipantConfig config(int domain, const std::string& name, bool shm = false) {
  wire::ParticipantConfig c;
  c.domain_id = domain;
  c.name = name;
  c.shared_memory = shm;
  return c;
}

// Agent child: acks every map (message "map") and every assignment (command_id = epoch).
int agent(int domain, const std::string& robot, bool shm) {
  wire::ShutdownSignal stop;
  wire::DdsBus bus(config(domain, robot, shm));
  auto s1 = bus.subscribe_map([&](const core::MapBlob& m) {
    core::CommandAck a;
    a.robot_id = robot;
    a.message = "map " + std::to_string(m.bytes.size());
    bus.publish(a);
  });
  auto s2 = bus.subscribe_assignment([&](const core::Assignment& x) {
    if (x.robot_id != robot) return;
    core::CommandAck a;
    a.robot_id = robot;
    a.command_id = x.epoch;
    bus.publish(a);
  });
  bus.publish(wire::test::sample_info(robot));
  stop.wait();
  return 0;
}

// Simulated fleet child: RobotState of `robots` robots at 10 Hz each, from one bus.
int fleet(int domain, int robots) {
  wire::ShutdownSignal stop;
  wire::DdsBus bus(config(domain, "fleet"));
  double t = 0.0;
  while (!stop.wait_for(100ms)) {
    t += 0.1;
    for (int i = 0; i < robots; ++i) {
      std::string robot = "sim";
      robot += std::to_string(i);
      bus.publish(wire::test::sample_state(robot, t));
    }
  }
  return 0;
}

double cpu_seconds() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// CPU seconds (user + system) a child process has used so far, from /proc/<pid>/stat.
double child_cpu_seconds(pid_t pid) {
  std::FILE* f = std::fopen(("/proc/" + std::to_string(pid) + "/stat").c_str(), "r");
  if (f == nullptr) return 0.0;
  char buf[1024] = {};
  const std::size_t n = std::fread(buf, 1, sizeof buf - 1, f);
  std::fclose(f);
  const char* p = std::strrchr(buf, ')');  // the command name may hold spaces
  if (p == nullptr || n == 0) return 0.0;
  unsigned long utime = 0;
  unsigned long stime = 0;
  // After ")": state, then fields 4..13, then utime (14) and stime (15).
  if (std::sscanf(p + 2, "%*c %*d %*d %*d %*d %*d %*u %*u %*u %*u %*u %lu %lu", &utime, &stime) !=
      2) {
    return 0.0;
  }
  return static_cast<double>(utime + stime) / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

pid_t spawn(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ);
  return pid;
}

void run(int agents, bool shm) {
  adit::test::DdsDomain domain;
  wire::DdsBus server(config(domain.id(), "server", shm));
  wire::test::Inbox<core::RobotInfo> infos;
  wire::test::Inbox<core::CommandAck> acks;
  auto s1 = server.subscribe_robot_info(infos.handler());
  auto s2 = server.subscribe_command_ack(acks.handler());
  const std::string exe = adit::test::self_executable().string();
  std::vector<pid_t> pids;
  for (int i = 0; i < agents; ++i) {
    std::string robot = "r";
    robot += std::to_string(i);  // (+= : GCC 12 warns a false -Wrestrict on "r" + string)
    pids.push_back(
        spawn({exe, "--agent", std::to_string(domain.id()), robot, shm ? "shm" : "udp"}));
  }
  const bool up = infos.wait_count(static_cast<std::size_t>(agents), 30s);
  const auto deadline = Clock::now() + 30s;
  while ((server.matched_readers("adit/map/chunk") < agents ||
          server.matched_readers("adit/task/assignment") < agents) &&
         Clock::now() < deadline) {
    std::this_thread::sleep_for(10ms);
  }
  if (!up || server.matched_readers("adit/map/chunk") < agents) {
    std::printf("only %zu agents announced, %d matched the map topic\n", infos.items().size(),
                server.matched_readers("adit/map/chunk"));
  }
  const auto map = wire::test::make_map("mine", 1, 20 * 1024 * 1024);
  const auto agents_cpu = [&] {
    double sum = 0.0;
    for (const auto pid : pids) sum += child_cpu_seconds(pid);
    return sum;
  };
  const double server_cpu0 = cpu_seconds();
  const double agents_cpu0 = agents_cpu();
  const auto t0 = Clock::now();
  server.publish(map);
  const bool ok = acks.wait_count(static_cast<std::size_t>(agents), 60s);
  const double map_s = std::chrono::duration<double>(Clock::now() - t0).count();
  const double server_cpu = cpu_seconds() - server_cpu0;
  const double agent_cpu = (agents_cpu() - agents_cpu0) / agents;
  std::printf(
      "20 MB map to %d agent process(es) over %s: %.3f s until all verified it%s (CPU: server "
      "%.3f s, each agent %.3f s on average)\n",
      agents, shm ? "UDP loopback + SHM" : "UDP loopback", map_s, ok ? "" : " (INCOMPLETE)",
      server_cpu, agent_cpu);
  if (agents == 1) {
    std::vector<double> ms;
    for (std::uint64_t epoch = 1; epoch <= 200; ++epoch) {
      const std::size_t before = acks.items().size();
      const auto t = Clock::now();
      server.publish(wire::test::sample_assignment("r0", epoch));
      acks.wait_count(before + 1, 5s);
      ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t).count());
    }
    std::sort(ms.begin(), ms.end());
    std::printf(
        "assignment round trip (write -> agent callback -> ack back), 200 samples: "
        "p50 %.2f ms, p99 %.2f ms\n",
        ms[ms.size() / 2], ms[ms.size() * 99 / 100]);
  }
  for (const auto pid : pids) {
    int st = 0;
    if (::waitpid(pid, &st, WNOHANG) == pid) {
      std::printf("agent %d had exited early (status %d)\n", static_cast<int>(pid), st);
      continue;
    }
    ::kill(pid, SIGTERM);
    ::waitpid(pid, &st, 0);
  }
}

// Baseline in the same run: the same 20 MB map and assignments over InMemoryBus (chunking,
// reassembly, checksum and handler threads, no transport).
void in_memory_baseline() {
  wire::InMemoryNetwork network;
  wire::InMemoryBus server(network);
  wire::InMemoryBus agent_bus(network);
  wire::test::Inbox<core::MapBlob> maps;
  wire::test::Inbox<core::Assignment> got;
  auto s1 = agent_bus.subscribe_map(maps.handler());
  auto s2 = agent_bus.subscribe_assignment(got.handler());
  const auto map = wire::test::make_map("mine", 1, 20 * 1024 * 1024);
  const auto t0 = Clock::now();
  server.publish(map);
  maps.wait_count(1, 60s);
  std::printf("baseline InMemoryBus: 20 MB map %.3f s; ",
              std::chrono::duration<double>(Clock::now() - t0).count());
  std::vector<double> ms;
  for (std::uint64_t epoch = 1; epoch <= 200; ++epoch) {
    const auto t = Clock::now();
    server.publish(wire::test::sample_assignment("r0", epoch));
    got.wait_count(epoch, 5s);
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t).count());
  }
  std::sort(ms.begin(), ms.end());
  std::printf("assignment one way p50 %.3f ms, p99 %.3f ms\n", ms[ms.size() / 2],
              ms[ms.size() * 99 / 100]);
}

// Server CPU share while receiving 50 robots' state at 10 Hz (with a PresenceMonitor fed
// by it), against the same server idle in the same run (baseline).
void state_load() {
  adit::test::DdsDomain domain;
  wire::DdsBus server(config(domain.id(), "server"));
  wire::PresenceMonitor monitor;
  auto subs = monitor.attach(server);
  std::atomic<std::uint64_t> received{0};
  auto count = server.subscribe_robot_state([&](const core::RobotState&) { ++received; });
  const auto measure = [&](std::chrono::seconds span) {
    const double c0 = cpu_seconds();
    const auto t0 = Clock::now();
    while (Clock::now() - t0 < span) {
      (void)monitor.poll();
      std::this_thread::sleep_for(100ms);  // the server's poll period
    }
    return (cpu_seconds() - c0) / std::chrono::duration<double>(Clock::now() - t0).count();
  };
  const double idle = measure(5s);
  const std::string exe = adit::test::self_executable().string();
  const pid_t pid = spawn({exe, "--fleet", std::to_string(domain.id()), "50"});
  std::this_thread::sleep_for(2s);  // let discovery settle before measuring
  const std::uint64_t r0 = received.load();
  const double loaded = measure(5s);
  const std::uint64_t got = received.load() - r0;
  ::kill(pid, SIGTERM);
  int st = 0;
  ::waitpid(pid, &st, 0);
  std::printf(
      "RobotState 50 robots x 10 Hz: server CPU %.1f %% of one core (idle baseline "
      "%.1f %%), %.0f states/s received\n",
      100.0 * loaded, 100.0 * idle, static_cast<double>(got) / 5.0);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 5 && std::strcmp(argv[1], "--agent") == 0) {
    return agent(std::stoi(argv[2]), argv[3], std::strcmp(argv[4], "shm") == 0);
  }
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  if (argc == 4 && std::strcmp(argv[1], "--fleet") == 0)
    return fleet(std::stoi(argv[2]), std::stoi(argv[3]));
  in_memory_baseline();
  run(1, false);
  run(5, false);
  run(5, true);  // the optional SHM transport (ParticipantConfig::shared_memory), same run
  state_load();
  return 0;
}
