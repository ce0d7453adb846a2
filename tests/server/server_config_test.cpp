// adit-server's TOML configuration: defaults, every key read, and each bad input refused with
// its line, the key, the value and what is accepted.

#include "adit/server/server_app.hpp"
#include "adit/server/server_config.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>

namespace {

using adit::server::LogLevel;
using adit::server::parse_server_config;
using adit::server::ServerConfig;
using adit::server::WebhookConfig;
using adit::test::expect_invalid;

ServerConfig parse(const std::string& text) {
  return parse_server_config(text, "site.toml", "/srv/adit");
}

TEST(ServerConfig, AnEmptyFileGivesTheLoopbackDefaults) {
  const ServerConfig c = parse("");
  EXPECT_EQ(c.database, "adit.db");
  EXPECT_EQ(c.dds.profile, adit::wire::NetworkProfile::kLocal);
  EXPECT_EQ(c.dds.domain_id, 0);
  EXPECT_EQ(c.dds.name, "adit-server");
  EXPECT_FALSE(c.dds.shared_memory);
  EXPECT_DOUBLE_EQ(c.fleet.lease_s, 3.0);
  EXPECT_DOUBLE_EQ(c.fleet.refresh_s, 1.0);
  EXPECT_EQ(c.allocation.objective, adit::core::AllocationObjective::kMakespan);
  EXPECT_EQ(c.allocation.route_end, adit::core::RouteEnd::kOpen);
  EXPECT_EQ(c.log.level, LogLevel::kInfo);
  EXPECT_TRUE(c.log.file.empty());
  EXPECT_TRUE(c.schedules.empty());
  EXPECT_NO_THROW(c.validate());
}

constexpr const char* kFull = R"(
[database]
path = "db/site.db"

[dds]
profile = "discovery-server"
domain = 17
discovery_servers = ["127.0.0.1:11811", "127.0.0.1:11812"]
shm = true
announce_ms = 250
lease_ms = 2000
heartbeat_ms = 100

[fleet]
lease_s = 5
refresh_s = 0.5

[allocation]
objective = "total"
route_end = "closed"
priority_weight = 0.25
search_iterations = 100
seed = 42

[log]
level = "debug"
file = "/var/log/adit.log"

[[schedules]]
name = "morning"
every = "every day at 06:00"
map = "drift-3"
tasks = [4, 2, 9]

[[schedules]]
name = "shift"
every = "every 8 h"
map = "drift-3"
)";

TEST(ServerConfig, ReadsEveryKeyAndTakesRelativePathsFromTheFilesFolder) {
  const ServerConfig c = parse(kFull);
  EXPECT_EQ(c.database, "/srv/adit/db/site.db");
  EXPECT_EQ(c.dds.profile, adit::wire::NetworkProfile::kDiscoveryServer);
  EXPECT_EQ(c.dds.domain_id, 17);
  EXPECT_EQ(c.dds.discovery_servers,
            (std::vector<std::string>{"127.0.0.1:11811", "127.0.0.1:11812"}));
  EXPECT_TRUE(c.dds.shared_memory);
  EXPECT_EQ(c.dds.announcement_period.count(), 250);
  EXPECT_EQ(c.dds.lease_duration.count(), 2000);
  EXPECT_EQ(c.dds.heartbeat_period.count(), 100);
  EXPECT_DOUBLE_EQ(c.fleet.lease_s, 5.0);
  EXPECT_DOUBLE_EQ(c.fleet.refresh_s, 0.5);
  EXPECT_EQ(c.allocation.objective, adit::core::AllocationObjective::kTotal);
  EXPECT_EQ(c.allocation.route_end, adit::core::RouteEnd::kClosed);
  EXPECT_DOUBLE_EQ(c.allocation.priority_weight, 0.25);
  EXPECT_EQ(c.allocation.search_iterations, 100U);
  EXPECT_EQ(c.allocation.seed, 42U);
  EXPECT_EQ(c.log.level, LogLevel::kDebug);
  EXPECT_EQ(c.log.file, "/var/log/adit.log");
  ASSERT_EQ(c.schedules.size(), 2U);
  EXPECT_EQ(c.schedules[0].name, "morning");
  EXPECT_EQ(c.schedules[0].every, "every day at 06:00");
  EXPECT_EQ(c.schedules[0].map_id, "drift-3");
  EXPECT_EQ(c.schedules[0].task_ids, (std::vector<std::int64_t>{4, 2, 9}));
  EXPECT_EQ(c.schedules[1].name, "shift");
  EXPECT_TRUE(c.schedules[1].task_ids.empty());
}

TEST(ServerConfig, ToTomlReadsBackTheSame) {
  const ServerConfig c = parse(kFull);
  const ServerConfig back = parse_server_config(adit::server::to_toml(c), "printed", "/elsewhere");
  EXPECT_EQ(adit::server::to_toml(back), adit::server::to_toml(c));
  EXPECT_EQ(back.database, c.database);  // absolute already: not moved to the new folder
  EXPECT_EQ(back.dds.discovery_servers, c.dds.discovery_servers);
  EXPECT_EQ(back.schedules[0].task_ids, c.schedules[0].task_ids);
  EXPECT_EQ(back.allocation.seed, 42U);
}

TEST(ServerConfig, TheCoordinatorGetsTheFleetTimingsAndTheAllocationPolicy) {
  const adit::server::CoordinatorOptions o = adit::server::coordinator_options(parse(kFull));
  EXPECT_DOUBLE_EQ(o.lease_s, 5.0);
  EXPECT_DOUBLE_EQ(o.refresh_s, 0.5);
  EXPECT_EQ(o.allocation.objective, adit::core::AllocationObjective::kTotal);
  EXPECT_EQ(o.allocation.route_end, adit::core::RouteEnd::kClosed);
  EXPECT_DOUBLE_EQ(o.allocation.priority_weight, 0.25);
  EXPECT_EQ(o.allocation.search_iterations, 100U);
  EXPECT_EQ(o.allocation.seed, 42U);
}

TEST(ServerConfig, AnUnknownKeyIsRefusedWithItsLineAndTheAcceptedKeys) {
  expect_invalid([] { (void)parse("[fleet]\nlease_s = 4\nleas_s = 3\n"); },
                 "site.toml:3: [fleet] leas_s: unknown key; accepted: lease_s, refresh_s");
  expect_invalid(
      [] {
        (void)parse(
            "[[schedules]]\nname = \"a\"\nevery = \"every 8 h\"\n"
            "map = \"m\"\ntask = [1]\n");
      },
      "site.toml:5: [[schedules]] #1 task: unknown key; accepted: name, every, map, "
      "tasks");
}

TEST(ServerConfig, AnUnknownSectionIsRefusedListingTheSections) {
  expect_invalid([] { (void)parse("\n[flet]\nlease_s = 3\n"); },
                 "site.toml:2: flet: unknown section; accepted: [database], [dds], [fleet], "
                 "[allocation], [log], [[schedules]]");
  expect_invalid([] { (void)parse("verbose = true\n"); }, "site.toml:1: verbose: unknown section");
  expect_invalid([] { (void)parse("fleet = 3\n"); },
                 "site.toml:1: fleet: expected the section [fleet], got an integer");
  expect_invalid([] { (void)parse("[schedules]\nname = \"x\"\n"); },
                 "schedules: expected [[schedules]] tables, got a table");
}

TEST(ServerConfig, ABadValueNamesTheKeyTheValueAndWhatIsAccepted) {
  expect_invalid([] { (void)parse("[dds]\ndomain = 233\n"); },
                 "site.toml:2: [dds] domain = 233: accepted: an integer in 0..232");
  expect_invalid([] { (void)parse("[dds]\ndomain = '7'\n"); },
                 "site.toml:2: [dds] domain = '7': expected an integer, got a string");
  expect_invalid([] { (void)parse("[dds]\nprofile = 'wan'\n"); },
                 "[dds] profile = 'wan': accepted: local, site, discovery-server");
  expect_invalid([] { (void)parse("[dds]\nshm = 'yes'\n"); },
                 "[dds] shm = 'yes': expected true or false, got a string");
  expect_invalid([] { (void)parse("[dds]\nannounce_ms = 0\n"); },
                 "[dds] announce_ms = 0: accepted: an integer > 0 (milliseconds)");
  expect_invalid([] { (void)parse("\n\n[fleet]\nlease_s = -1\n"); },
                 "site.toml:4: [fleet] lease_s = -1: accepted: a number > 0 (seconds)");
  expect_invalid([] { (void)parse("[fleet]\nrefresh_s = \"1\"\n"); },
                 "[fleet] refresh_s = '1': expected a number, got a string");
  expect_invalid([] { (void)parse("[allocation]\nobjective = 'fastest'\n"); },
                 "site.toml:2: [allocation] objective = 'fastest': accepted: makespan, total");
  expect_invalid([] { (void)parse("[allocation]\nroute_end = 'loop'\n"); },
                 "[allocation] route_end = 'loop': accepted: open, closed");
  expect_invalid([] { (void)parse("[allocation]\npriority_weight = -0.5\n"); },
                 "[allocation] priority_weight = -0.5: accepted: a number >= 0");
  expect_invalid(
      [] { (void)parse("[allocation]\nsearch_iterations = 1.5\n"); },
      "[allocation] search_iterations = 1.5: expected an integer, got a floating-point number");
  expect_invalid([] { (void)parse("[allocation]\nseed = -1\n"); },
                 "[allocation] seed = -1: accepted: an integer >= 0");
  expect_invalid([] { (void)parse("[log]\nlevel = \"verbose\"\n"); },
                 "site.toml:2: [log] level = 'verbose': accepted: trace, debug, info, warn, "
                 "error");
  expect_invalid([] { (void)parse("[database]\npath = \"\"\n"); },
                 "[database] path = '': accepted: a file path (not empty)");
}

TEST(ServerConfig, RulesAcrossKeysNameTheKeyAndItsLine) {
  expect_invalid([] { (void)parse("[fleet]\nrefresh_s = 2\nlease_s = 2\n"); },
                 "site.toml:3: [fleet] lease_s = 2: must exceed [fleet] refresh_s (2)");
  // The site profile needs the interface: the DDS rule of wire::ParticipantConfig, at [dds].
  expect_invalid([] { (void)parse("[dds]\nprofile = \"site\"\n"); },
                 "site.toml:1: [dds]: DDS site profile needs interface_address");
  expect_invalid([] { (void)parse("[dds]\nannounce_ms = 3000\nlease_ms = 3000\n"); },
                 "[dds]: DDS lease_duration must exceed announcement_period");
}

TEST(ServerConfig, BadSchedulesAreRefused) {
  const std::string entry = "[[schedules]]\nname = \"a\"\nevery = \"every 8 h\"\nmap = \"m\"\n";
  expect_invalid([] { (void)parse("[[schedules]]\nname = \"a\"\nevery = \"every 8 h\"\n"); },
                 "site.toml:1: [[schedules]] #1: missing key 'map'; required: name, every, map");
  expect_invalid([&] { (void)parse(entry + entry); },
                 "site.toml:6: [[schedules]] #2 name = 'a': another schedule has this name");
  expect_invalid([&] { (void)parse(entry + "tasks = [3, 0]\n"); },
                 "site.toml:5: [[schedules]] #1 tasks = 0: accepted: task ids > 0");
  expect_invalid([&] { (void)parse(entry + "tasks = [3, 3]\n"); },
                 "[[schedules]] #1 tasks = 3: listed twice");
  expect_invalid([&] { (void)parse(entry + "tasks = 3\n"); },
                 "[[schedules]] #1 tasks = 3: expected a list, got an integer");
  expect_invalid([] { (void)parse("[[schedules]]\nname = \"a\"\nevery = \"\"\nmap = \"m\"\n"); },
                 "site.toml:3: [[schedules]] #1 every = '': ");
  expect_invalid(
      [] {
        (void)parse("[[schedules]]\nname = \"a\"\nevery = \"every fortnight\"\nmap = \"m\"\n");
      },
      "site.toml:3: [[schedules]] #1 every = 'every fortnight': schedule spec \"every "
      "fortnight\": \"fortnight\" is neither a count");
}

TEST(ServerConfig, ASyntaxErrorGivesItsLine) {
  expect_invalid([] { (void)parse("[fleet]\nlease_s = \n"); }, "site.toml:2: ");
  expect_invalid([] { (void)parse("[fleet]\nlease_s = 3\nlease_s = 4\n"); }, "site.toml:3: ");
}

TEST(ServerConfig, ValidateChecksValuesSetOutsideAFile) {
  ServerConfig c;
  c.fleet.refresh_s = 0.0;
  expect_invalid([&] { c.validate(); }, "[fleet] refresh_s = 0: accepted: a number > 0");
  c = ServerConfig{};
  c.dds.domain_id = 300;
  expect_invalid([&] { c.validate(); }, "[dds] domain = 300: accepted: an integer in 0..232");
  c = ServerConfig{};
  c.schedules.push_back({"", "every 8 h", "m", {}});
  expect_invalid([&] { c.validate(); }, "[[schedules]] #1 name");
}

TEST(ServerConfig, LoadNamesAMissingFileAndTakesPathsFromItsFolder) {
  adit::test::TempDir dir;
  expect_invalid([&] { (void)adit::server::load_server_config(dir / "none.toml"); },
                 "none.toml' cannot be read");
  std::ofstream(dir / "site.toml") << "[database]\npath = \"x.db\"\n[log]\nlevel = 3\n";
  expect_invalid([&] { (void)adit::server::load_server_config(dir / "site.toml"); },
                 (dir / "site.toml").string() + ":4: [log] level = 3: expected a string");
  std::ofstream(dir / "site.toml") << "[database]\npath = \"x.db\"\n";
  EXPECT_EQ(adit::server::load_server_config(dir / "site.toml").database,
            std::filesystem::absolute(dir.path()) / "x.db");
}

TEST(ServerConfig, TheHelpListsEveryKeyWithItsDefault) {
  const std::string help = adit::server::config_keys_help();
  for (const char* needle : {"[database]",
                             "path: SQLite database",
                             "default: 'adit.db'",
                             "[dds]",
                             "domain: ",
                             "accepted: an integer in 0..232; default: 0",
                             "profile: ",
                             "default: 'local'",
                             "[fleet]",
                             "lease_s: ",
                             "refresh_s: ",
                             "[allocation]",
                             "objective: ",
                             "accepted: makespan, total; default: 'makespan'",
                             "route_end: ",
                             "priority_weight: ",
                             "search_iterations: ",
                             "seed: ",
                             "[log]",
                             "accepted: trace, debug, info, warn, error; default: 'info'",
                             "file: ",
                             "[[schedules]]",
                             "every: ",
                             "map: ",
                             "tasks: "}) {
    EXPECT_NE(help.find(needle), std::string::npos) << needle << "\n" << help;
  }
}

// ---- [api] and [[webhooks]] ------------------------------------------------------------------

/// Sets an environment variable for one test.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) { ::setenv(name, value, 1); }
  ~ScopedEnv() { ::unsetenv(name_); }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
};

constexpr const char* kApi = R"(
[database]
path = "/srv/adit/site.db"

[api]
bind = "0.0.0.0"
port = 9000
token_env = "ADIT_TEST_API_TOKEN"
max_body_bytes = 65536
max_upload_bytes = 1073741824
threads = 4

[[webhooks]]
url = "http://orbit.mine.local:8080/hooks/adit?key=k3y-in-the-query"
secret = "inline-s3cret"

[[webhooks]]
url = "http://10.0.0.7/adit"
secret_env = "ADIT_TEST_HOOK_SECRET"
events = ["robot.lost", "progress"]
max_attempts = 3
backoff_s = 0.25
timeout_s = 5
)";

TEST(ServerConfig, TheApiDefaultsToLoopbackWithoutATokenAndNoWebhooks) {
  const ServerConfig c = parse("");
  EXPECT_EQ(c.api.bind, "127.0.0.1");
  EXPECT_EQ(c.api.port, 8470);
  EXPECT_TRUE(c.api.token.empty());
  EXPECT_TRUE(c.api.token_env.empty());
  EXPECT_EQ(c.api.max_body_bytes, 1024U * 1024U);
  EXPECT_EQ(c.api.max_upload_bytes, 512U * 1024U * 1024U);
  EXPECT_EQ(c.api.threads, 32);
  EXPECT_TRUE(c.webhooks.empty());
  const WebhookConfig w;
  EXPECT_EQ(w.events, (std::vector<std::string>{"task.finished", "map.changed", "robot.lost",
                                                "mission.ended"}));
  EXPECT_EQ(w.max_attempts, 5);
  EXPECT_DOUBLE_EQ(w.backoff_s, 0.5);
  EXPECT_DOUBLE_EQ(w.timeout_s, 2.0);
}

TEST(ServerConfig, ReadsTheApiAndTheWebhooksWithSecretsFromTheEnvironment) {
  const ScopedEnv token("ADIT_TEST_API_TOKEN", "t0ken-from-env");
  const ScopedEnv secret("ADIT_TEST_HOOK_SECRET", "env-s3cret");
  const ServerConfig c = parse(kApi);
  EXPECT_EQ(c.api.bind, "0.0.0.0");
  EXPECT_EQ(c.api.port, 9000);
  EXPECT_EQ(c.api.token, "t0ken-from-env");
  EXPECT_EQ(c.api.token_env, "ADIT_TEST_API_TOKEN");
  EXPECT_EQ(c.api.max_body_bytes, 65536U);
  EXPECT_EQ(c.api.max_upload_bytes, 1073741824U);
  EXPECT_EQ(c.api.threads, 4);
  ASSERT_EQ(c.webhooks.size(), 2U);
  EXPECT_EQ(c.webhooks[0].url, "http://orbit.mine.local:8080/hooks/adit?key=k3y-in-the-query");
  EXPECT_EQ(c.webhooks[0].secret, "inline-s3cret");
  EXPECT_TRUE(c.webhooks[0].secret_env.empty());
  EXPECT_EQ(c.webhooks[0].events, adit::server::default_webhook_events());
  EXPECT_EQ(c.webhooks[0].max_attempts, 5);
  EXPECT_EQ(c.webhooks[1].secret, "env-s3cret");
  EXPECT_EQ(c.webhooks[1].secret_env, "ADIT_TEST_HOOK_SECRET");
  EXPECT_EQ(c.webhooks[1].events, (std::vector<std::string>{"robot.lost", "progress"}));
  EXPECT_EQ(c.webhooks[1].max_attempts, 3);
  EXPECT_DOUBLE_EQ(c.webhooks[1].backoff_s, 0.25);
  EXPECT_DOUBLE_EQ(c.webhooks[1].timeout_s, 5.0);

  // Printed back: the variables' names, not their values; read back the same.
  const std::string toml = adit::server::to_toml(c);
  EXPECT_EQ(toml.find("t0ken-from-env"), std::string::npos) << toml;
  EXPECT_EQ(toml.find("env-s3cret"), std::string::npos) << toml;
  const ServerConfig back = parse_server_config(toml, "printed", "/elsewhere");
  EXPECT_EQ(adit::server::to_toml(back), toml);
  EXPECT_EQ(back.api.token, "t0ken-from-env");
  EXPECT_EQ(back.webhooks[0].secret, "inline-s3cret");
  EXPECT_EQ(back.webhooks[1].events, c.webhooks[1].events);
}

TEST(ServerConfig, TheLoggedSummaryNeverShowsATokenOrASecret) {
  const ScopedEnv token("ADIT_TEST_API_TOKEN", "t0ken-from-env");
  const ScopedEnv secret("ADIT_TEST_HOOK_SECRET", "env-s3cret");
  ServerConfig c = parse(kApi);
  std::string line = adit::server::summary(c);
  for (const char* hidden : {"t0ken-from-env", "env-s3cret", "inline-s3cret", "k3y-in-the-query"}) {
    EXPECT_EQ(line.find(hidden), std::string::npos) << hidden << " in: " << line;
  }
  for (const char* shown : {"api 0.0.0.0:9000 with token", "4 threads", "2 webhook(s)",
                            "http://orbit.mine.local:8080/hooks/adit [task.finished,",
                            "http://10.0.0.7:80/adit [robot.lost,progress]"}) {
    EXPECT_NE(line.find(shown), std::string::npos) << shown << " not in: " << line;
  }
  c.api.token = "inline-t0ken";
  c.api.token_env.clear();
  line = adit::server::summary(c);
  EXPECT_EQ(line.find("inline-t0ken"), std::string::npos) << line;
  EXPECT_NE(adit::server::summary(ServerConfig{}).find("api 127.0.0.1:8470 without token"),
            std::string::npos);
}

TEST(ServerConfig, ABindBeyondLoopbackNeedsAToken) {
  expect_invalid([] { (void)parse("[api]\nbind = \"0.0.0.0\"\n"); },
                 "site.toml:2: [api] bind = '0.0.0.0': 0.0.0.0 is not a loopback address; set "
                 "[api] token (or [api] token_env) to serve beyond this machine");
  for (const char* bind : {"::", "10.0.0.2", "192.168.1.20", "::ffff:10.0.0.2"}) {
    expect_invalid([&] { (void)parse(std::string("[api]\nbind = \"") + bind + "\"\n"); },
                   std::string(bind) + " is not a loopback address");
    EXPECT_EQ(parse(std::string("[api]\nbind = \"") + bind + "\"\ntoken = \"t\"\n").api.bind, bind);
  }
  for (const char* bind : {"127.0.0.1", "127.1.2.3", "::1", "localhost", "::ffff:127.0.0.1"}) {
    EXPECT_EQ(parse(std::string("[api]\nbind = \"") + bind + "\"\n").api.bind, bind);
  }
  ServerConfig c;
  c.api.bind = "0.0.0.0";
  expect_invalid([&] { c.validate(); }, "[api] bind = '0.0.0.0': 0.0.0.0 is not a loopback");
  c.api.token = "t";
  EXPECT_NO_THROW(c.validate());
}

TEST(ServerConfig, BadApiValuesAreRefused) {
  expect_invalid([] { (void)parse("[api]\nbind = \"mine.local\"\n"); },
                 "site.toml:2: [api] bind = 'mine.local': accepted: an IPv4 or IPv6 address, or "
                 "localhost");
  expect_invalid([] { (void)parse("[api]\nport = 65536\n"); },
                 "site.toml:2: [api] port = 65536: accepted: an integer in 0..65535");
  expect_invalid([] { (void)parse("[api]\nthreads = 0\n"); },
                 "[api] threads = 0: accepted: an integer in 1..256");
  expect_invalid([] { (void)parse("[api]\nmax_body_bytes = 0\n"); },
                 "[api] max_body_bytes = 0: accepted: an integer >= 1");
  expect_invalid([] { (void)parse("[api]\nmax_upload_bytes = \"1G\"\n"); },
                 "[api] max_upload_bytes = '1G': expected an integer, got a string");
  expect_invalid([] { (void)parse("[api]\ntoken = \"\"\n"); },
                 "[api] token = '': accepted: a non-empty string");
  expect_invalid([] { (void)parse("[api]\ntoken = \"t0p\"\ntoken_env = \"X\"\n"); },
                 "[api] token = (not shown): set one of [api] token and [api] token_env, not "
                 "both");
  ::unsetenv("ADIT_TEST_UNSET_TOKEN");
  expect_invalid([] { (void)parse("\n[api]\ntoken_env = \"ADIT_TEST_UNSET_TOKEN\"\n"); },
                 "site.toml:3: [api] token_env = 'ADIT_TEST_UNSET_TOKEN': the environment "
                 "variable 'ADIT_TEST_UNSET_TOKEN' is not set (or empty)");
  expect_invalid([] { (void)parse("[api]\nthread = 2\n"); },
                 "site.toml:2: [api] thread: unknown key; accepted: bind, port, token, token_env, "
                 "max_body_bytes, max_upload_bytes, threads");
  ServerConfig c;
  c.api.port = -1;
  expect_invalid([&] { c.validate(); }, "[api] port = -1: accepted: an integer in 0..65535");
}

TEST(ServerConfig, BadWebhooksAreRefusedWithTheirLine) {
  const std::string head = "[[webhooks]]\nurl = \"http://h/x\"\n";
  expect_invalid([] { (void)parse("[[webhooks]]\nsecret = \"s\"\n"); },
                 "site.toml:1: [[webhooks]] #1: missing key 'url'; required: url, and secret or "
                 "secret_env");
  expect_invalid([&] { (void)parse(head); },
                 "site.toml:1: [[webhooks]] #1: missing key 'secret' or 'secret_env'");
  expect_invalid([&] { (void)parse(head + "secret = \"s\"\nsecret_env = \"S\"\n"); },
                 "[[webhooks]] #1 secret = (not shown): set one of secret and secret_env");
  expect_invalid([&] { (void)parse(head + "secret = \"\"\n"); },
                 "site.toml:3: [[webhooks]] #1 secret = '': accepted: a non-empty string");
  expect_invalid(
      [] { (void)parse("[[webhooks]]\nsecret = \"s\"\nurl = \"https://h/x\"\n"); },
      "site.toml:3: [[webhooks]] #1 url = 'https://h/x': webhook URL 'https://h/x': https is "
      "not supported; accepted: http://host[:port]/path (plain HTTP)");
  expect_invalid([&] { (void)parse(head + "secret = \"s\"\nevents = [\"robot.gone\"]\n"); },
                 "site.toml:4: [[webhooks]] #1 events = 'robot.gone': unknown event type; "
                 "accepted: robot.state, progress, decision, task.finished, robot.lost, "
                 "mission.ended, map.changed");
  expect_invalid(
      [&] { (void)parse(head + "secret = \"s\"\nevents = [\"robot.lost\", \"robot.lost\"]\n"); },
      "[[webhooks]] #1 events = 'robot.lost': listed twice");
  expect_invalid([&] { (void)parse(head + "secret = \"s\"\nevents = []\n"); },
                 "[[webhooks]] #1 events = []: accepted: a non-empty list of event types");
  expect_invalid([&] { (void)parse(head + "secret = \"s\"\nevents = \"robot.lost\"\n"); },
                 "[[webhooks]] #1 events = 'robot.lost': expected a list, got a string");
  expect_invalid([&] { (void)parse(head + "secret = \"s\"\nmax_attempts = 0\n"); },
                 "site.toml:4: [[webhooks]] #1 max_attempts = 0: accepted: an integer in 1..100");
  expect_invalid([&] { (void)parse(head + "secret = \"s\"\nbackoff_s = -1\n"); },
                 "site.toml:4: [[webhooks]] #1 backoff_s = -1: accepted: a number in 0..3600");
  expect_invalid([&] { (void)parse(head + "secret = \"s\"\ntimeout_s = 0\n"); },
                 "[[webhooks]] #1 timeout_s = 0: accepted: a number in (0, 600]");
  expect_invalid([&] { (void)parse(head + "secret = \"s\"\nretries = 2\n"); },
                 "site.toml:4: [[webhooks]] #1 retries: unknown key; accepted: url, secret, "
                 "secret_env, events, max_attempts, backoff_s, timeout_s");
  expect_invalid(
      [&] {
        (void)parse(head + "secret = \"s\"\n" + head + "secret = \"s\"\n" +
                    "[[webhooks]]\nurl = \"http://h:0/\"\nsecret = \"s\"\n");
      },
      "site.toml:8: [[webhooks]] #3 url = 'http://h:0/'");
  expect_invalid([] { (void)parse("[webhooks]\nurl = \"http://h/x\"\n"); },
                 "webhooks: expected [[webhooks]] tables, got a table");
  ServerConfig c;
  c.webhooks.push_back(WebhookConfig{});
  c.webhooks[0].url = "http://h/x";
  expect_invalid([&] { c.validate(); }, "[[webhooks]] #1 secret = '': accepted");
}

TEST(ServerConfig, TheHelpListsTheApiAndWebhookKeys) {
  const std::string help = adit::server::config_keys_help();
  for (const char* needle : {"[api]",
                             "bind: ",
                             "default: '127.0.0.1'",
                             "port: ",
                             "default: 8470",
                             "token: ",
                             "token_env: ",
                             "max_body_bytes: ",
                             "default: 1048576",
                             "max_upload_bytes: ",
                             "default: 536870912",
                             "threads: ",
                             "[[webhooks]]",
                             "url: ",
                             "secret: ",
                             "secret_env: ",
                             "events: ",
                             "max_attempts: ",
                             "backoff_s: ",
                             "timeout_s: "}) {
    EXPECT_NE(help.find(needle), std::string::npos) << needle << "\n" << help;
  }
}

}  // namespace
