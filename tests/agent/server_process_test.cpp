// adit-server and three real adit-agents (simulated robots) as separate processes over Fast
// DDS on loopback (localhost-only profile, this test's own domain), on the `mine` scenario
// imported as a site: the mission a schedule starts completes with every progress sample in
// the database, also when the server is SIGKILLed mid-mission and restarted on the same
// database. Every process is stopped by its own pid.

#include "adit/sim/scenario.hpp"
#include "adit/storage/sqlite_store.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <thread>
#include <vector>

namespace {

using adit::test::slurp;
using adit::test::spawn;
using adit::test::stop_process;
using adit::test::wait_exit;
using namespace std::chrono_literals;

// Ids the import gives the scenario's tasks (site.json order, a fresh database): C20-east,
// C20-west, C20-face (quadrupeds) and M-north-high (the drone).
const std::vector<int> kMissionTasks = {1, 2, 9, 11};

class ServerFleet {
 public:
  ServerFleet() {
    auto scenario = adit::sim::generate_scenario("mine", 1);
    adit::sim::write_scenario(scenario, dir_ / "mine");
    std::ofstream toml(dir_ / "site.toml");
    toml << "[database]\npath = \"site.db\"\n[dds]\ndomain = " << domain_.id()
         << "\n[fleet]\nlease_s = 3\n[log]\nlevel = \"info\"\n[api]\nport = 0\n"
         << "[[schedules]]\nname = \"routine\"\nevery = \"every 24 h\"\nmap = \"mine\"\ntasks = [";
    for (std::size_t i = 0; i < kMissionTasks.size(); ++i) {
      toml << (i ? ", " : "") << kMissionTasks[i];
    }
    toml << "]\n";
  }
  ~ServerFleet() {
    if (server_ > 0) stop_process(server_);
    for (const pid_t a : agents_) stop_process(a);
  }

  bool import_site() {
    const pid_t p = spawn({ADIT_SERVER_EXE, "import-site", (dir_ / "mine").string(), "--config",
                           (dir_ / "site.toml").string()},
                          dir_ / "import.log");
    return p > 0 && wait_exit(p, 120s) == 0;
  }
  void start_agents() {
    for (const char* robot : {"quadruped-1", "quadruped-2", "drone-1"}) {
      agents_.push_back(spawn({ADIT_AGENT_EXE, "--scenario", (dir_ / "mine").string(), "--robot",
                               robot, "--domain", std::to_string(domain_.id()), "--speed", "25"},
                              dir_ / (std::string(robot) + ".log")));
    }
  }
  void start_server(const std::string& log) {
    server_ =
        spawn({ADIT_SERVER_EXE, "run", "--config", (dir_ / "site.toml").string()}, dir_ / log);
  }
  /// SIGKILL: no clean stop, nothing flushed that was not committed.
  void kill_server() {
    kill(server_, SIGKILL);
    (void)wait_exit(server_, 10s);
    server_ = -1;
  }
  /// Stops the server with SIGTERM; its exit status.
  int stop_server() {
    const int status = stop_process(server_);
    server_ = -1;
    return status;
  }
  adit::storage::SqliteStore& store() {
    if (!store_) store_ = std::make_unique<adit::storage::SqliteStore>(dir_ / "site.db");
    return *store_;
  }
  /// Polls the database (host time, bounded) until `done`.
  bool wait_until(const std::function<bool()>& done, std::chrono::seconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (done()) return true;
      std::this_thread::sleep_for(200ms);  // polling another process's database
    }
    return done();
  }
  std::string logs() const {
    std::string all;
    for (const char* f : {"import.log", "server.log", "server-2.log", "quadruped-1.log",
                          "quadruped-2.log", "drone-1.log"}) {
      if (std::filesystem::exists(dir_ / f))
        all += std::string("--- ") + f + "\n" + slurp(dir_ / f);
    }
    return all;
  }
  std::optional<adit::storage::MissionStatus> mission_status() {
    const auto m = store().mission(1);
    return m ? std::optional(m->status) : std::nullopt;
  }
  bool any_progress() {
    for (const auto& a : store().mission_assignments(1, {}).items) {
      if (a.status == adit::storage::AssignmentStatus::kActive) return true;
    }
    return false;
  }

 private:
  adit::test::TempDir dir_;
  adit::test::DdsDomain domain_;
  pid_t server_{-1};
  std::vector<pid_t> agents_;
  std::unique_ptr<adit::storage::SqliteStore> store_;
};

// Every task of the mission completed once, by a robot of its platform, with all its
// progress samples (seq 0.. without gaps, the last one final) stored.
void expect_complete_with_all_progress(adit::storage::SqliteStore& store, const std::string& logs) {
  const auto mission = store.mission(1);
  ASSERT_TRUE(mission);
  EXPECT_EQ(mission->status, adit::storage::MissionStatus::kCompleted) << logs;
  std::map<std::int64_t, int> completed;
  for (const auto& a : store.mission_assignments(1, {}).items) {
    if (a.status != adit::storage::AssignmentStatus::kCompleted) continue;
    ++completed[a.assignment.task_id];
    const auto samples = store.assignment_progress(a.assignment.assignment_id, {0, 10000}).items;
    ASSERT_FALSE(samples.empty()) << a.assignment.assignment_id;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      EXPECT_EQ(samples[i].seq, i) << a.assignment.assignment_id;
    }
    EXPECT_EQ(samples.back().phase, adit::core::TaskPhase::kDone) << a.assignment.assignment_id;
    const bool aerial = a.assignment.task_id == 11;
    EXPECT_EQ(a.assignment.robot_id == "drone-1", aerial) << a.assignment.assignment_id;
  }
  for (const int t : kMissionTasks) EXPECT_EQ(completed[t], 1) << "task " << t << "\n" << logs;
}

TEST(ServerProcess, ThreeAgentsCompleteTheScheduledMineMissionOverDds) {
  ServerFleet f;
  ASSERT_TRUE(f.import_site()) << f.logs();
  f.start_agents();
  f.start_server("server.log");
  const bool ended = f.wait_until(
      [&] {
        const auto s = f.mission_status();
        return s && *s != adit::storage::MissionStatus::kRunning &&
               *s != adit::storage::MissionStatus::kPlanned;
      },
      240s);
  ASSERT_TRUE(ended) << f.logs();
  expect_complete_with_all_progress(f.store(), f.logs());
  // The map each robot observed comes back and is stored as a version of its mission.
  const auto observed_all = [&] {
    for (const auto& a : f.store().mission_assignments(1, {}).items) {
      const auto id =
          adit::core::observed_map_id({"mine", a.assignment.robot_id, a.assignment.assignment_id});
      const auto v = f.store().latest_map_version(id);
      if (!v || v->provenance.mission != std::optional<std::int64_t>(1)) return false;
    }
    return true;
  };
  EXPECT_TRUE(f.wait_until(observed_all, 60s)) << f.logs();
  EXPECT_EQ(f.stop_server(), 0) << f.logs();
}

TEST(ServerProcess, ASigkilledServerRestartsOnItsDatabaseAndTheMissionCompletes) {
  ServerFleet f;
  ASSERT_TRUE(f.import_site()) << f.logs();
  f.start_agents();
  f.start_server("server.log");
  ASSERT_TRUE(f.wait_until([&] { return f.any_progress(); }, 240s)) << f.logs();
  f.kill_server();
  f.start_server("server-2.log");
  const bool ended = f.wait_until(
      [&] {
        const auto s = f.mission_status();
        return s && *s != adit::storage::MissionStatus::kRunning;
      },
      240s);
  ASSERT_TRUE(ended) << f.logs();
  expect_complete_with_all_progress(f.store(), f.logs());
  // The schedule ran once: the restart did not start a second mission.
  EXPECT_FALSE(f.store().mission(2).has_value());
  EXPECT_EQ(f.stop_server(), 0) << f.logs();
}

}  // namespace
