// The adit-server command line: check-config, --help, usage errors (in process), and the real
// process on a temporary folder and its own DDS domain: ready, SIGTERM / SIGINT -> exit 0 with
// the start and stop events stored; a bad configuration -> exit 2 naming the key.

#include "adit/server/server_cli.hpp"
#include "adit/storage/sqlite_store.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

using adit::test::slurp;
using adit::test::spawn;
using adit::test::wait_exit;
using adit::test::wait_for_text;

struct CliRun {
  int status;
  std::string out;
  std::string err;
};

CliRun cli(const std::vector<std::string>& args) {
  std::ostringstream out;
  std::ostringstream err;
  const int status = adit::server::run_server_cli(args, out, err);
  return {status, out.str(), err.str()};
}

TEST(ServerCli, CheckConfigPrintsTheResolvedConfigurationWithTheFlagsApplied) {
  adit::test::TempDir dir;
  std::ofstream(dir / "site.toml") << "[database]\npath = \"site.db\"\n[fleet]\nlease_s = 7\n";
  const auto r =
      cli({"check-config", (dir / "site.toml").string(), "--domain", "12", "--log-level", "debug"});
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string db = (std::filesystem::absolute(dir.path()) / "site.db").string();
  EXPECT_NE(r.out.find("path = '" + db + "'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("domain = 12"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("lease_s = 7.0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("level = 'debug'"), std::string::npos) << r.out;
  // --db overrides the file's path (relative: from the working directory).
  const auto o = cli({"check-config", (dir / "site.toml").string(), "--db", "/data/other.db"});
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_NE(o.out.find("path = '/data/other.db'"), std::string::npos) << o.out;
}

TEST(ServerCli, ABadConfigurationOrFlagIsAUsageError) {
  adit::test::TempDir dir;
  std::ofstream(dir / "site.toml") << "[dds]\ndomain = 7\n\n[log]\nlevl = \"info\"\n";
  const auto r = cli({"check-config", (dir / "site.toml").string()});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("site.toml:5: [log] levl: unknown key; accepted: level, file"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.out, "");
  const auto missing = cli({"check-config", (dir / "none.toml").string()});
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("none.toml' cannot be read"), std::string::npos) << missing.err;
  const auto domain = cli({"--domain", "233"});
  EXPECT_EQ(domain.status, 2);
  EXPECT_NE(domain.err.find("--domain: '233' is not an integer in 0..232"), std::string::npos)
      << domain.err;
  const auto level = cli({"run", "--log-level", "loud"});
  EXPECT_EQ(level.status, 2);
  EXPECT_NE(level.err.find("'loud' is not one of trace, debug, info, warn, error"),
            std::string::npos)
      << level.err;
  const auto port = cli({"--port", "70000"});
  EXPECT_EQ(port.status, 2);
  EXPECT_NE(port.err.find("--port: '70000' is not an integer in 0..65535"), std::string::npos)
      << port.err;
  const auto unknown = cli({"--listen", "80"});
  EXPECT_EQ(unknown.status, 2);
  EXPECT_NE(unknown.err.find("unknown option '--listen'"), std::string::npos) << unknown.err;
}

TEST(ServerCli, HelpExplainsEveryOptionAndEveryConfigurationKey) {
  const auto r = cli({"--help"});
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* needle :
       {"run", "check-config", "--config FILE", "--db PATH", "--domain N", "accepted: 0..232",
        "--log-level LEVEL", "[database]", "[dds]", "[fleet]", "lease_s:", "[allocation]",
        "objective:", "[log]", "[[schedules]]", "every:"}) {
    EXPECT_NE(r.out.find(needle), std::string::npos) << needle << "\n" << r.out;
  }
}

// The real process: the ready line, then a signal ends it with status 0 and its start and stop
// stored as events.
void expect_clean_stop(int signal, const std::string& signal_name) {
  adit::test::TempDir dir;
  adit::test::DdsDomain domain;
  std::ofstream(dir / "site.toml") << "[database]\npath = \"site.db\"\n[log]\nfile = "
                                      "\"server.log\"\n";
  const pid_t server = spawn({ADIT_SERVER_EXE, "--config", (dir / "site.toml").string(), "--domain",
                              std::to_string(domain.id()), "--port", "0"},
                             dir / "out.log");
  ASSERT_GT(server, 0);
  const bool ready = wait_for_text(dir / "out.log", "adit-server ready", std::chrono::seconds(60));
  EXPECT_TRUE(ready) << slurp(dir / "out.log");
  ASSERT_EQ(kill(server, signal), 0);
  const int status = wait_exit(server, std::chrono::seconds(30));
  if (status < 0) kill(server, SIGKILL), (void)wait_exit(server, std::chrono::seconds(5));
  const std::string out = slurp(dir / "out.log");
  EXPECT_EQ(status, 0) << out;
  EXPECT_NE(out.find("adit-server stopped (" + signal_name + ")"), std::string::npos) << out;
  // The file log has the same lines.
  const std::string file = slurp(dir / "server.log");
  EXPECT_NE(file.find("[info] adit-server ready on DDS domain " + std::to_string(domain.id())),
            std::string::npos)
      << file;
  adit::storage::SqliteStore store(dir / "site.db");
  const auto events = store.events(0.0, 1e18, adit::storage::Page{}).items;
  ASSERT_EQ(events.size(), 2U);
  EXPECT_EQ(events[0].action, "server.start");
  EXPECT_NE(events[0].detail.find("dds local domain " + std::to_string(domain.id())),
            std::string::npos)
      << events[0].detail;
  EXPECT_EQ(events[1].action, "server.stop");
  EXPECT_EQ(events[1].detail, "on " + signal_name);
}

TEST(ServerProcess, StopsCleanlyOnSigterm) { expect_clean_stop(SIGTERM, "SIGTERM"); }

TEST(ServerProcess, StopsCleanlyOnSigint) { expect_clean_stop(SIGINT, "SIGINT"); }

TEST(ServerProcess, ABadConfigurationExits2NamingTheKey) {
  adit::test::TempDir dir;
  std::ofstream(dir / "site.toml") << "[database]\npath = \"site.db\"\n[fleet]\nlease_s = 0\n";
  const pid_t server =
      spawn({ADIT_SERVER_EXE, "--config", (dir / "site.toml").string()}, dir / "out.log");
  ASSERT_GT(server, 0);
  const int status = wait_exit(server, std::chrono::seconds(60));
  if (status < 0) kill(server, SIGKILL), (void)wait_exit(server, std::chrono::seconds(5));
  const std::string out = slurp(dir / "out.log");
  EXPECT_EQ(status, 2) << out;
  EXPECT_NE(out.find("site.toml:4: [fleet] lease_s = 0: accepted: a number > 0"), std::string::npos)
      << out;
  EXPECT_FALSE(std::filesystem::exists(dir / "site.db"));  // refused before anything opened
}

}  // namespace
