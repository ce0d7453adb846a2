// The `adit` operator CLI (issue 13, items 2 and 3): argument parsing, tables, SSE frames,
// exit statuses, and its requests against a fake adit-server (an httplib::Server on
// 127.0.0.1 that records what it was sent).

#include "adit/cli_client/api_client.hpp"
#include "adit/cli_client/args.hpp"
#include "adit/cli_client/run_cli.hpp"
#include "adit/cli_client/sse.hpp"
#include "adit/cli_client/table.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <functional>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

using adit::test::TempDir;
using nlohmann::json;
namespace cc = adit::cli_client;
using namespace std::chrono_literals;

// ---- helpers ------------------------------------------------------------------------------

struct CliRun {
  int status{-1};
  std::string out;
  std::string err;
};

CliRun adit(const std::vector<std::string>& args) {
  std::ostringstream out;
  std::ostringstream err;
  CliRun r;
  r.status = cc::run_cli(args, out, err);
  r.out = out.str();
  r.err = err.str();
  return r;
}

bool contains(const std::string& text, const std::string& needle) {
  return text.find(needle) != std::string::npos;
}

// What a usage-error call of `f` said (empty when it did not throw one).
template <typename F>
std::string usage_error(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// Local time is UTC while alive (format_time, dates without a zone).
class UtcZone {
 public:
  UtcZone() {
    if (const char* tz = std::getenv("TZ")) old_ = tz;
    setenv("TZ", "UTC", 1);
    tzset();
  }
  ~UtcZone() {
    if (old_) {
      setenv("TZ", old_->c_str(), 1);
    } else {
      unsetenv("TZ");
    }
    tzset();
  }

 private:
  std::optional<std::string> old_;
};

/// One request the fake server received.
struct Recorded {
  std::string method;
  std::string path;
  httplib::Params params;
  httplib::Headers headers;
  std::string body;

  [[nodiscard]] std::string param(const std::string& key) const {
    const auto it = params.find(key);
    return it == params.end() ? "<none>" : it->second;
  }
  [[nodiscard]] std::string header(const std::string& key) const {
    const auto it = headers.find(key);
    return it == headers.end() ? "<none>" : it->second;
  }
};

/// A fake adit-server on 127.0.0.1 (a free port): handlers set by the test, every request
/// recorded. Routes are registered before start().
class FakeServer {
 public:
  using Handler = std::function<void(const httplib::Request&, httplib::Response&)>;

  ~FakeServer() { stop(); }

  void get(const std::string& pattern, Handler h) { server_.Get(pattern, recorded(std::move(h))); }
  void post(const std::string& pattern, Handler h) {
    server_.Post(pattern, recorded(std::move(h)));
  }
  void del(const std::string& pattern, Handler h) {
    server_.Delete(pattern, recorded(std::move(h)));
  }

  /// Binds (connections queue from here on) and serves on a thread.
  void start() {
    port_ = server_.bind_to_any_port("127.0.0.1");
    ASSERT_GT(port_, 0);
    thread_ = std::thread([this] {
      server_.listen_after_bind();
      listening_done_ = true;
    });
  }
  void stop() {
    if (!thread_.joinable()) return;
    // stop() before the accept loop runs would be lost: wait until it runs (or failed).
    const auto deadline = std::chrono::steady_clock::now() + 60s;
    while (!server_.is_running() && !listening_done_ &&
           std::chrono::steady_clock::now() < deadline) {
      std::this_thread::yield();
    }
    server_.stop();
    thread_.join();
  }
  [[nodiscard]] std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }

  [[nodiscard]] std::vector<Recorded> requests() const {
    const std::lock_guard lock(mutex_);
    return requests_;
  }
  /// Waits (generously) until `n` requests arrived; whether they did.
  bool wait_requests(std::size_t n) {
    std::unique_lock lock(mutex_);
    return arrived_.wait_for(lock, 60s, [&] { return requests_.size() >= n; });
  }

 private:
  Handler recorded(Handler h) {
    return [this, h = std::move(h)](const httplib::Request& req, httplib::Response& res) {
      {
        const std::lock_guard lock(mutex_);
        requests_.push_back({req.method, req.path, req.params, req.headers, req.body});
      }
      arrived_.notify_all();
      h(req, res);
    };
  }

  httplib::Server server_;
  std::atomic<bool> listening_done_{false};
  int port_{-1};
  std::thread thread_;
  mutable std::mutex mutex_;
  std::condition_variable arrived_;
  std::vector<Recorded> requests_;
};

// A loopback port that was free a moment ago and where nothing listens (bound, then closed).
int closed_port() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  EXPECT_GE(fd, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  EXPECT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  EXPECT_EQ(getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len), 0);
  close(fd);
  return ntohs(a.sin_port);
}

// The Task the server answers for a TaskDefinition body (api_json: `map` becomes `map_id`).
json stored_task(json body, int id) {
  body["map_id"] = body["map"];
  body.erase("map");
  body["id"] = id;
  body["status"] = "active";
  return body;
}

void reply(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump(), "application/json; charset=utf-8");
}

json error_body(const std::string& code, const std::string& message, const json& field) {
  return {{"code", code}, {"message", message}, {"field", field}};
}

// ---- argument values ----------------------------------------------------------------------

TEST(AditArgs, NumbersAreParsedWholeAndErrorsNameTheOption) {
  const auto positive = [](double v) { return v > 0.0; };
  EXPECT_DOUBLE_EQ(cc::parse_number("2.5", "--radius", "metres > 0", positive), 2.5);
  EXPECT_DOUBLE_EQ(cc::parse_number(" -1e-3 ", "--x", "a number"), -0.001);
  EXPECT_EQ(usage_error([&] { cc::parse_number("x", "--radius", "metres > 0", positive); }),
            "--radius: 'x' is not a number; expected metres > 0");
  EXPECT_EQ(usage_error([&] { cc::parse_number("2m", "--radius", "metres > 0", positive); }),
            "--radius: '2m' is not a number; expected metres > 0");
  EXPECT_EQ(usage_error([&] { cc::parse_number("-1", "--radius", "metres > 0", positive); }),
            "--radius: '-1' is out of range; expected metres > 0");
  EXPECT_EQ(usage_error([&] { cc::parse_number("nan", "--radius", "metres > 0"); }),
            "--radius: 'nan' is not a number; expected metres > 0");
  EXPECT_EQ(cc::parse_integer("12", "--horizon", 1, 64), 12);
  EXPECT_EQ(usage_error([&] { cc::parse_integer("1.5", "--horizon", 1, 64); }),
            "--horizon: '1.5' is not an integer in 1..64");
  EXPECT_EQ(usage_error([&] { cc::parse_integer("99999999999999999999", "--horizon", 1, 64); }),
            "--horizon: '99999999999999999999' is not an integer in 1..64");
  EXPECT_EQ(cc::parse_id("42", "ID"), 42);
  EXPECT_EQ(usage_error([&] { cc::parse_id("0", "ID"); }),
            "ID: '0' is not an id; expected an integer >= 1");
  EXPECT_EQ(cc::parse_id_list("1, 2,3", "--tasks"), (std::vector<std::int64_t>{1, 2, 3}));
  EXPECT_EQ(usage_error([&] { cc::parse_id_list("1,2,1", "--tasks"); }),
            "--tasks: id 1 appears twice");
  EXPECT_EQ(usage_error([&] { cc::parse_id_list("1,,2", "--tasks"); }),
            "--tasks: '' is not an id; expected ids >= 1 as \"1,2,3\"");
}

TEST(AditArgs, PointsPolygonsAndBoxes) {
  EXPECT_EQ(cc::parse_point("1, -2.5,3", "X,Y,Z"), (cc::Point{1, -2.5, 3}));
  EXPECT_EQ(usage_error([] { cc::parse_point("1,2", "X,Y,Z"); }),
            "X,Y,Z: '1,2' has 2 coordinates; expected x,y,z (metres)");
  EXPECT_EQ(usage_error([] { cc::parse_point("1,a,2", "X,Y,Z"); }),
            "X,Y,Z: '1,a,2': 'a' is not a number; expected x,y,z (metres)");

  const auto roi = cc::parse_polygon("21.9,-10,0.3;21.9,-6,0.3;21.9,-6,2.3;", "--polygon");
  ASSERT_EQ(roi.size(), 3u);  // a trailing ';' is allowed
  EXPECT_EQ(roi[2], (cc::Point{21.9, -6, 2.3}));
  EXPECT_EQ(usage_error([] { cc::parse_polygon("0,0,0;1,0,0", "--polygon"); }),
            "--polygon: '0,0,0;1,0,0' has 2 vertices; expected at least 3 as "
            "\"x,y,z;x,y,z;x,y,z\" (metres)");
  EXPECT_EQ(usage_error([] { cc::parse_polygon("0,0,0;1,0;1,1,0", "--polygon"); }),
            "--polygon vertex 2: '1,0' has 2 coordinates; expected x,y,z (metres)");

  const auto box = cc::parse_box("0,0,0,1,2,3", "BOX");
  EXPECT_EQ(box[1], (cc::Point{1, 2, 3}));
  EXPECT_TRUE(contains(usage_error([] { cc::parse_box("0,0,5,1,1,1", "BOX"); }),
                       "BOX: '0,0,5,1,1,1': the min corner's z exceeds the max corner's"));
  EXPECT_TRUE(contains(usage_error([] { cc::parse_box("0,0,0,1,1", "BOX"); }),
                       "BOX: '0,0,0,1,1' has 5 numbers; expected x0,y0,z0,x1,y1,z1"));
}

TEST(AditArgs, DatesAreIso8601OrUnixSeconds) {
  const UtcZone utc;
  const double t = 1797487200.0;  // 2026-12-17T06:00:00Z
  EXPECT_DOUBLE_EQ(cc::parse_date("2026-12-17T06:00:00Z", "--since"), t);
  EXPECT_DOUBLE_EQ(cc::parse_date("2026-12-17T07:00:00+01:00", "--since"), t);
  EXPECT_DOUBLE_EQ(cc::parse_date("2026-12-17T01:30-0430", "--since"), t);
  EXPECT_DOUBLE_EQ(cc::parse_date("2026-12-17 06:00:00.25Z", "--since"), t + 0.25);
  EXPECT_DOUBLE_EQ(cc::parse_date("2026-12-17", "--since"), t - 6 * 3600.0);  // local = UTC
  EXPECT_DOUBLE_EQ(cc::parse_date("2026-12-17T06:00", "--since"), t);
  EXPECT_DOUBLE_EQ(cc::parse_date("1797487200", "--since"), t);
  EXPECT_DOUBLE_EQ(cc::parse_date("1797487200.5", "--since"), t + 0.5);
  EXPECT_DOUBLE_EQ(cc::parse_date("2024-02-29T00:00:00Z", "--since"), 1709164800.0);
  for (const char* bad : {"2026-02-29", "2026-13-01", "2026-12-17T24:00Z", "2026-12-17T06:00:00X",
                          "yesterday", "", "2026-12-17T6:00Z", "-5"}) {
    const std::string e = usage_error([&] { cc::parse_date(bad, "--since"); });
    EXPECT_TRUE(contains(e, std::string("--since: '") + bad + "' is not a date; expected ISO 8601"))
        << bad << ": " << e;
  }
}

// ---- tables -------------------------------------------------------------------------------

TEST(AditTable, ColumnsAlignAndNumbersCarryUnits) {
  cc::Table t({"ROBOT", ">BATTERY", "PHASE"});
  t.add({"quadruped-1", "85%", "inspecting"});
  t.add({"drone-1", "100%"});  // a missing cell is blank
  std::ostringstream out;
  t.print(out);
  EXPECT_EQ(out.str(),
            "ROBOT        BATTERY  PHASE\n"
            "quadruped-1      85%  inspecting\n"
            "drone-1         100%\n");
  std::ostringstream none;
  cc::Table({"A"}).print(none, "no robots");
  EXPECT_EQ(none.str(), "no robots\n");

  EXPECT_EQ(cc::format_percent(0.854), "85%");
  EXPECT_EQ(cc::format_percent(std::nullopt), "-");
  EXPECT_EQ(cc::format_metres(12.345), "12.3 m");
  EXPECT_EQ(cc::format_metres(0.1, 2), "0.10 m");
  EXPECT_EQ(cc::format_duration(4.25), "4.2 s");
  EXPECT_EQ(cc::format_duration(725), "12 min 5 s");
  EXPECT_EQ(cc::format_duration(7390), "2 h 3 min");
  EXPECT_EQ(cc::format_bytes(512), "512 B");
  EXPECT_EQ(cc::format_bytes(3 * 1024 * 1024 + 512 * 1024), "3.5 MiB");
  EXPECT_EQ(cc::format_number(0.250), "0.25");
  EXPECT_EQ(cc::format_number(2.0), "2");
  const UtcZone utc;
  EXPECT_EQ(cc::format_time(1797487200.7), "2026-12-17 06:00:00");
  EXPECT_EQ(cc::format_time(std::nullopt), "-");
}

// ---- SSE ----------------------------------------------------------------------------------

TEST(AditSse, FramesSplitAnywhereParseTheSame) {
  const std::string stream =
      ": keep-alive\n\n"
      "retry: 250\n"
      "id: 1\nevent: robot.state\ndata: {\"robot_id\":\"q-1\"}\n\n"
      "id: 2\r\nevent: progress\r\ndata: line one\r\ndata:line two\r\n\r\n"
      "event: decision\rdata: {}\r\r"  // no id: keeps 2
      "id: 3\nevent: ignored-no-data\n\n"
      "data: plain\n\n";
  const std::vector<cc::SseEvent> expected = {{"1", "robot.state", "{\"robot_id\":\"q-1\"}"},
                                              {"2", "progress", "line one\nline two"},
                                              {"2", "decision", "{}"},
                                              {"3", "message", "plain"}};
  const auto same = [&](const std::vector<cc::SseEvent>& got) {
    if (got.size() != expected.size()) return false;
    for (std::size_t i = 0; i < got.size(); ++i) {
      if (got[i].id != expected[i].id || got[i].type != expected[i].type ||
          got[i].data != expected[i].data) {
        return false;
      }
    }
    return true;
  };
  for (std::size_t cut = 0; cut <= stream.size(); ++cut) {  // two chunks, cut everywhere
    cc::SseParser p;
    auto got = p.feed(std::string_view(stream).substr(0, cut));
    const auto rest = p.feed(std::string_view(stream).substr(cut));
    got.insert(got.end(), rest.begin(), rest.end());
    EXPECT_TRUE(same(got)) << "cut at " << cut;
    EXPECT_EQ(p.last_event_id(), "3");
    EXPECT_EQ(p.retry_ms(), 250);
  }
  cc::SseParser bytes;  // one byte at a time
  std::vector<cc::SseEvent> got;
  for (const char c : stream) {
    const auto e = bytes.feed(std::string_view(&c, 1));
    got.insert(got.end(), e.begin(), e.end());
  }
  EXPECT_TRUE(same(got));
}

TEST(AditSse, ResetDropsAPartialFrameAndKeepsTheId) {
  cc::SseParser p;
  EXPECT_TRUE(p.feed("id: 7\nevent: a\ndata: x\n\nid: 8\ndata: cut").size() == 1);
  p.reset();  // the connection broke mid-frame
  const auto e = p.feed("data: y\n\n");
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].data, "y");
  EXPECT_EQ(e[0].type, "message");
  EXPECT_EQ(p.last_event_id(), "8");  // the id line was complete
}

// ---- exit statuses ------------------------------------------------------------------------

TEST(AditExit, HttpStatusesMapToDocumentedExitCodes) {
  EXPECT_EQ(cc::exit_status_of_http(200), 0);
  EXPECT_EQ(cc::exit_status_of_http(204), 0);
  EXPECT_EQ(cc::exit_status_of_http(400), 1);
  EXPECT_EQ(cc::exit_status_of_http(404), 1);
  EXPECT_EQ(cc::exit_status_of_http(409), 1);
  EXPECT_EQ(cc::exit_status_of_http(401), 4);
  EXPECT_EQ(cc::exit_status_of_http(500), 5);
  EXPECT_EQ(cc::exit_status_of_http(503), 5);
  EXPECT_EQ(cc::exit_status_of_http(302), 5);
}

TEST(AditCli, HelpListsCommandsAndExitCodes) {
  const CliRun r = adit({"--help"});
  EXPECT_EQ(r.status, 0);
  for (const char* word : {"map", "task", "robot", "mission", "status", "history", "backup", "site",
                           "report", "ADIT_SERVER", "ADIT_TOKEN", "4  unauthorized"}) {
    EXPECT_TRUE(contains(r.out, word)) << word;
  }
  const CliRun sub = adit({"history", "near", "--help"});
  EXPECT_EQ(sub.status, 0);
  EXPECT_TRUE(contains(sub.out, "--radius"));
}

TEST(AditCli, UsageErrorsNameTheArgumentAndExit2) {
  // Nothing listens on port 9 of loopback; none of these gets as far as a request.
  const std::string server = "--server=http://127.0.0.1:9";
  const auto expect_usage = [&](std::vector<std::string> args, const std::string& needle) {
    args.insert(args.begin(), server);
    const CliRun r = adit(args);
    EXPECT_EQ(r.status, 2) << args[1] << ": " << r.err;
    EXPECT_TRUE(contains(r.err, needle)) << r.err;
    EXPECT_FALSE(contains(r.err, "stoi")) << r.err;
  };
  expect_usage({"history", "near", "1,2,3", "--radius", "x"},
               "--radius: 'x' is not a number; expected metres > 0");
  expect_usage({"history", "near", "1,2", "--radius", "1"}, "X,Y,Z: '1,2' has 2 coordinates");
  expect_usage({"history", "task", "3", "--since", "last week"},
               "--since: 'last week' is not a date");
  expect_usage({"history", "task", "3", "--limit", "0"},
               "--limit: '0' is not an integer in 1..100000");
  expect_usage({"history", "task", "3", "--since", "2026-12-18", "--until", "2026-12-17"},
               "--until: '2026-12-17' is before --since");
  expect_usage({"task", "add", "--polygon", "0,0,0;1,0,0;1,1,0"}, "--map");
  expect_usage({"task", "add", "--map", "m", "--polygon", "0,0,0;1,0,0;1,1,0", "--threshold", "1"},
               "--threshold: '1' is out of range; expected a number in (0, 1)");
  expect_usage({"task", "add", "--map", "m", "--polygon", "0,0,0;1,0,0;1,1,0", "--platform", "sub"},
               "--platform");
  expect_usage({"task", "add", "--map", "m", "--polygon", "0,0,0;1,0,0;1,1,0", "--fov", "70"},
               "--fov: '70' is not two numbers");
  expect_usage({"task", "show", "abc"}, "ID: 'abc' is not an id");
  expect_usage({"mission", "start", "--map", "m", "--tasks", "1,x"}, "--tasks: 'x' is not an id");
  expect_usage({"mission", "list", "--status", "lost"}, "--status");
  expect_usage({"map", "import", "/nonexistent/file.pcd", "--name", "m"},
               "FILE: /nonexistent/file.pcd is not a readable file");
  expect_usage({"report", "mission", "x", "--out", "r"}, "ID: 'x' is not an id");
  expect_usage({"report", "mission", "3"}, "--out");
  expect_usage({"report"}, "report: expected a command: mission");
  expect_usage({"map"}, "map");  // a group needs its command
  expect_usage({"frobnicate"}, "frobnicate");
  expect_usage({"map", "list", "--timeout", "0"},
               "--timeout: '0' is out of range; expected seconds > 0");
  const CliRun bad_server = adit({"--server", "localhost:8470", "map", "list"});
  EXPECT_EQ(bad_server.status, 2);
  EXPECT_TRUE(contains(bad_server.err, "--server: 'localhost:8470' is not a server URL"));
}

// ---- against a fake server ----------------------------------------------------------------

TEST(AditCliServer, TaskAddSendsTheTaskDefinitionWithTheToken) {
  FakeServer fake;
  fake.post("/api/v1/tasks", [](const httplib::Request& req, httplib::Response& res) {
    reply(res, 201, stored_task(json::parse(req.body), 7));
  });
  fake.start();
  const CliRun r = adit(
      {"--server", fake.url(),    "--token",    "s3cret",    "task",
       "add",      "--map",       "mine",       "--polygon", "21.9,-10,0.3;21.9,-6,0.3;21.9,-6,2.3",
       "--name",   "north wall",  "--platform", "ground",    "--priority",
       "3",        "--threshold", "0.4",        "--horizon", "6",
       "--fov",    "60,40",       "--distance", "1.5",       "--overlap",
       "0.5,0.7"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "task 7 'north wall' added on map 'mine' (platform ground)"))
      << r.out;
  const auto requests = fake.requests();
  ASSERT_EQ(requests.size(), 1u);
  EXPECT_EQ(requests[0].header("Authorization"), "Bearer s3cret");
  EXPECT_NE(requests[0].header("X-Adit-Actor"), "<none>");  // writes name who asked
  EXPECT_TRUE(contains(requests[0].header("Content-Type"), "application/json"));
  const json expected = {
      {"map", "mine"},
      {"name", "north wall"},
      {"roi", {{21.9, -10, 0.3}, {21.9, -6, 0.3}, {21.9, -6, 2.3}}},
      {"camera",
       {{"alpha_deg", 60}, {"beta_deg", 40}, {"d_view", 1.5}, {"gamma_h", 0.5}, {"gamma_v", 0.7}}},
      {"priority", 3},
      {"platform", "ground"},
      {"deviation_threshold", 0.4},
      {"horizon", 6}};
  EXPECT_EQ(json::parse(requests[0].body), expected);

  // Defaults: any platform (null), the paper's camera, a name from the map.
  const CliRun d = adit({"--server", fake.url(), "task", "add", "--map", "mine", "--polygon",
                         "0,0,0;1,0,0;1,1,0", "--json"});
  ASSERT_EQ(d.status, 0) << d.err;
  const json sent = json::parse(fake.requests().at(1).body);
  EXPECT_TRUE(sent["platform"].is_null());
  EXPECT_EQ(sent["name"], "task on mine");
  EXPECT_EQ(sent["camera"]["alpha_deg"], 69.5);
  EXPECT_EQ(sent["horizon"], 8);
  EXPECT_EQ(json::parse(d.out)["id"], 7);  // --json: the server's answer
  EXPECT_EQ(fake.requests().at(1).header("Authorization"), "<none>");
}

TEST(AditCliServer, MapImportSendsTheFileBytesWithNameAndFormat) {
  TempDir dir;
  std::string bytes = "# .PCD v0.7\nFIELDS x y z\n";
  for (int i = 0; i < 200000; ++i) bytes += static_cast<char>(i * 7 % 256);  // binary, NULs
  {
    std::ofstream f(dir / "scan.PCD", std::ios::binary);
    f << bytes;
  }
  FakeServer fake;
  fake.post("/api/v1/maps", [](const httplib::Request& req, httplib::Response& res) {
    reply(res, 201,
          {{"map_id", req.get_param_value("name")},
           {"version", 2},
           {"format", "bt"},
           {"resolution", 0.1},
           {"size_bytes", 4096},
           {"created_s", 1797487200.0}});
  });
  fake.start();
  const CliRun r = adit(
      {"--server", fake.url(), "map", "import", (dir / "scan.PCD").string(), "--name", "drift 7"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "map 'drift 7' version 2: bt, resolution 0.10 m, 4.0 KiB")) << r.out;
  EXPECT_TRUE(r.err.empty()) << r.err;  // no progress bar: err is not a terminal
  auto requests = fake.requests();
  ASSERT_EQ(requests.size(), 1u);
  EXPECT_EQ(requests[0].param("name"), "drift 7");
  EXPECT_EQ(requests[0].param("format"), "pcd");  // the extension, lower case
  EXPECT_EQ(requests[0].header("Content-Type"), "application/octet-stream");
  EXPECT_EQ(requests[0].body, bytes);

  const CliRun f = adit({"--server", fake.url(), "map", "import", (dir / "scan.PCD").string(),
                         "--name", "m", "--format", "ply"});
  ASSERT_EQ(f.status, 0) << f.err;
  EXPECT_EQ(fake.requests().at(1).param("format"), "ply");

  std::ofstream(dir / "noext") << "x";
  const CliRun n =
      adit({"--server", fake.url(), "map", "import", (dir / "noext").string(), "--name", "m"});
  EXPECT_EQ(n.status, 2);
  EXPECT_TRUE(contains(n.err, "--format: " + (dir / "noext").string() + " has no extension"));
  EXPECT_EQ(fake.requests().size(), 2u);
}

TEST(AditCliServer, HistoryNearFollowsTheNextCursorUpToTheLimit) {
  FakeServer fake;
  fake.get("/api/v1/history/runs", [](const httplib::Request& req, httplib::Response& res) {
    const auto hit = [](int n) {
      return json{{"mission_id", 1},
                  {"task_id", n},
                  {"assignment_id", "a-" + std::to_string(n)},
                  {"robot_id", "quadruped-1"},
                  {"samples", 10 * n},
                  {"first_s", 1797487200.0},
                  {"last_s", 1797487260.0}};
    };
    if (!req.has_param("after")) {
      reply(res, 200, {{"items", {hit(1), hit(2)}}, {"next", "c1"}});
    } else if (req.get_param_value("after") == "c1") {
      reply(res, 200, {{"items", {hit(3)}}, {"next", nullptr}});
    } else {
      reply(res, 400, error_body("bad_request", "unknown cursor", "after"));
    }
  });
  fake.start();
  const UtcZone utc;
  const CliRun r = adit({"--server", fake.url(), "history", "near", "1.5,-2,0.25", "--radius",
                         "2.5", "--since", "2026-12-17T00:00:00Z", "--until", "1797573600"});
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* a : {"a-1", "a-2", "a-3"}) EXPECT_TRUE(contains(r.out, a)) << r.out;
  EXPECT_TRUE(contains(r.out, "2026-12-17 06:00:00"));
  EXPECT_FALSE(contains(r.out, "more after these"));
  auto requests = fake.requests();
  ASSERT_EQ(requests.size(), 2u);
  EXPECT_EQ(requests[0].param("near"), "1.5,-2.0,0.25");
  EXPECT_EQ(requests[0].param("radius"), "2.5");
  EXPECT_EQ(requests[0].param("since"), "1797465600.0");
  EXPECT_EQ(requests[0].param("until"), "1797573600.0");
  EXPECT_EQ(requests[0].param("after"), "<none>");
  EXPECT_EQ(requests[1].param("after"), "c1");
  EXPECT_EQ(requests[1].param("near"), "1.5,-2.0,0.25");

  // --limit 2: one page of 2, the rest announced.
  const CliRun l = adit({"--server", fake.url(), "history", "near", "1.5,-2,0.25", "--radius",
                         "2.5", "--limit", "2", "--json"});
  ASSERT_EQ(l.status, 0) << l.err;
  requests = fake.requests();
  ASSERT_EQ(requests.size(), 3u);
  EXPECT_EQ(requests[2].param("limit"), "2");
  const json out = json::parse(l.out);
  EXPECT_EQ(out["items"].size(), 2u);
  EXPECT_EQ(out["next"], "c1");
}

TEST(AditCliServer, UnauthorizedExits4) {
  FakeServer fake;
  fake.get("/api/v1/robots", [](const httplib::Request& req, httplib::Response& res) {
    if (req.get_header_value("Authorization") == "Bearer right") {
      reply(res, 200, {{"items", json::array()}, {"next", nullptr}});
    } else {
      reply(res, 401, error_body("unauthorized", "a bearer token is required", nullptr));
    }
  });
  fake.start();
  const CliRun r = adit({"--server", fake.url(), "--token", "wrong", "robot", "list"});
  EXPECT_EQ(r.status, 4);
  EXPECT_TRUE(contains(r.err, "unauthorized (401 unauthorized): a bearer token is required"))
      << r.err;
  setenv("ADIT_TOKEN", "right", 1);  // the environment's token
  const CliRun ok = adit({"--server", fake.url(), "robot", "list"});
  unsetenv("ADIT_TOKEN");
  EXPECT_EQ(ok.status, 0) << ok.err;
  EXPECT_TRUE(contains(ok.out, "no robots"));
}

TEST(AditCliServer, UnreachableServerExits3) {
  const std::string url = "http://127.0.0.1:" + std::to_string(closed_port());
  const CliRun r = adit({"--server", url, "--timeout", "5", "map", "list"});
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_TRUE(contains(r.err, "cannot reach the server at " + url)) << r.err;
  setenv("ADIT_SERVER", url.c_str(), 1);  // the environment's server
  const CliRun e = adit({"map", "list"});
  unsetenv("ADIT_SERVER");
  EXPECT_EQ(e.status, 3);
  EXPECT_TRUE(contains(e.err, url)) << e.err;
}

TEST(AditCliServer, RefusalPrintsCodeMessageAndFieldAndExits1) {
  FakeServer fake;
  fake.post("/api/v1/missions", [](const httplib::Request&, httplib::Response& res) {
    reply(res, 409, error_body("conflict", "task 4 is deleted", "tasks"));
  });
  fake.get("/api/v1/maps", [](const httplib::Request&, httplib::Response& res) {
    reply(res, 500, error_body("internal", "storage: disk I/O error", nullptr));
  });
  fake.get("/api/v1/robots", [](const httplib::Request&, httplib::Response& res) {
    res.status = 200;
    res.set_content("<html>not the API</html>", "text/html");
  });
  fake.start();
  const CliRun r =
      adit({"--server", fake.url(), "mission", "start", "--map", "mine", "--tasks", "4"});
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(contains(r.err, "the server refused the request (409 conflict): task 4 is deleted"))
      << r.err;
  EXPECT_TRUE(contains(r.err, "field: tasks")) << r.err;
  EXPECT_EQ(json::parse(fake.requests().at(0).body), (json{{"map", "mine"}, {"tasks", {4}}}));

  const CliRun five = adit({"--server", fake.url(), "map", "list"});
  EXPECT_EQ(five.status, 5);
  EXPECT_TRUE(contains(five.err, "server error (500 internal): storage: disk I/O error"));
  const CliRun bad = adit({"--server", fake.url(), "robot", "list"});
  EXPECT_EQ(bad.status, 5);
  EXPECT_TRUE(contains(bad.err, "is not JSON")) << bad.err;
}

TEST(AditCliServer, MissionStartWithEveryCreatesASchedule) {
  FakeServer fake;
  fake.post("/api/v1/schedules", [](const httplib::Request& req, httplib::Response& res) {
    const json b = json::parse(req.body);
    reply(res, 201,
          {{"id", 2},
           {"name", b["name"]},
           {"spec", "every 8 h"},
           {"map_id", b["map"]},
           {"task_ids", b["tasks"]},
           {"next_due_s", 1797487200.0}});
  });
  fake.start();
  const CliRun r = adit({"--server", fake.url(), "mission", "start", "--map", "mine", "--tasks",
                         "1,2", "--every", "every 8 h"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(
      contains(r.out, "schedule 2 'every 8 h on mine' (every 8 h) on map 'mine', tasks 1,2"))
      << r.out;
  EXPECT_EQ(json::parse(fake.requests().at(0).body), (json{{"map", "mine"},
                                                           {"tasks", {1, 2}},
                                                           {"every", "every 8 h"},
                                                           {"name", "every 8 h on mine"}}));
}

TEST(AditCliServer, BackupWritesTheFileAndNeverOverwrites) {
  std::string db("SQLite format 3\0", 16);
  for (int i = 0; i < 100000; ++i) db += static_cast<char>(i % 251);
  FakeServer fake;
  fake.post("/api/v1/backup", [&](const httplib::Request&, httplib::Response& res) {
    res.status = 200;
    res.set_content(db, "application/vnd.sqlite3");
  });
  fake.start();
  TempDir dir;
  const auto file = dir / "site.db";
  const CliRun r = adit({"--server", fake.url(), "--token", "t0k", "backup", file.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(fake.requests().at(0).header("Authorization"), "Bearer t0k");
  EXPECT_TRUE(contains(r.out, "backup written to " + file.string())) << r.out;
  std::ifstream in(file, std::ios::binary);
  const std::string written((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(written, db);
  EXPECT_FALSE(std::filesystem::exists(file.string() + ".partial"));

  const CliRun again = adit({"--server", fake.url(), "backup", file.string()});
  EXPECT_EQ(again.status, 2);
  EXPECT_TRUE(contains(again.err, "FILE: " + file.string() + " exists")) << again.err;
  EXPECT_EQ(fake.requests().size(), 1u);  // refused before asking the server
  EXPECT_EQ(std::filesystem::file_size(file), db.size());
}

TEST(AditCliServer, BackupThatIsNotADatabaseLeavesNoFile) {
  FakeServer fake;
  fake.post("/api/v1/backup", [](const httplib::Request&, httplib::Response& res) {
    res.status = 200;
    res.set_content("hello", "application/octet-stream");
  });
  fake.post("/api/v1/nothing", [](const httplib::Request&, httplib::Response&) {});
  fake.start();
  TempDir dir;
  const CliRun r = adit({"--server", fake.url(), "backup", (dir / "b.db").string()});
  EXPECT_EQ(r.status, 5);
  EXPECT_TRUE(contains(r.err, "not an SQLite database")) << r.err;
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(AditCliServer, ReportMissionWritesTheServersPageIntoTheFolder) {
  const std::string page = "<!DOCTYPE html>\n<html><body>mission 7</body></html>\n";
  FakeServer fake;
  fake.get("/api/v1/missions/7/report", [&](const httplib::Request&, httplib::Response& res) {
    res.status = 200;
    res.set_content(page, "text/html; charset=utf-8");
  });
  fake.get("/api/v1/missions/8/report", [](const httplib::Request&, httplib::Response& res) {
    reply(res, 404, error_body("not_found", "mission 8 is not known", "id"));
  });
  fake.get("/api/v1/missions/9/report", [](const httplib::Request&, httplib::Response& res) {
    reply(res, 200, json{{"not", "a page"}});
  });
  fake.start();
  TempDir dir;
  const auto out = dir / "report" / "sub";  // made when absent
  const CliRun r = adit({"--server", fake.url(), "report", "mission", "7", "--out", out.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto file = out / "mission-7.html";
  EXPECT_EQ(r.out, file.string() + "\n");
  std::ifstream in(file, std::ios::binary);
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(in)), {}), page);
  EXPECT_FALSE(std::filesystem::exists(file.string() + ".partial"));
  const CliRun js =
      adit({"--server", fake.url(), "--json", "report", "mission", "7", "--out", out.string()});
  ASSERT_EQ(js.status, 0) << js.err;
  EXPECT_EQ(json::parse(js.out)["size_bytes"], page.size());

  // An unknown mission: the server's refusal, exit 1, no folder made.
  const auto other = dir / "other";
  const CliRun unknown =
      adit({"--server", fake.url(), "report", "mission", "8", "--out", other.string()});
  EXPECT_EQ(unknown.status, 1);
  EXPECT_TRUE(contains(unknown.err, "mission 8 is not known")) << unknown.err;
  EXPECT_FALSE(std::filesystem::exists(other));
  // An answer that is not a page: exit 5, nothing written.
  const CliRun bad =
      adit({"--server", fake.url(), "report", "mission", "9", "--out", other.string()});
  EXPECT_EQ(bad.status, 5);
  EXPECT_TRUE(contains(bad.err, "not text/html")) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(other));
  // --out naming a file: refused, naming --out.
  const CliRun onto =
      adit({"--server", fake.url(), "report", "mission", "7", "--out", file.string()});
  EXPECT_EQ(onto.status, 2);
  EXPECT_TRUE(contains(onto.err, "--out: '" + file.string() + "' is not a folder")) << onto.err;
}

TEST(AditCliServer, StatusJsonIsOneObjectOfRobotsAndRunningMissions) {
  FakeServer fake;
  fake.get("/api/v1/robots", [](const httplib::Request&, httplib::Response& res) {
    reply(res, 200,
          {{"items", json::array({{{"robot_id", "quadruped-1"},
                                   {"availability", "available"},
                                   {"battery", 0.85},
                                   {"phase", "inspecting"}}})},
           {"next", nullptr}});
  });
  fake.get("/api/v1/missions", [](const httplib::Request& req, httplib::Response& res) {
    EXPECT_EQ(req.get_param_value("status"), "running");
    reply(res, 200,
          {{"items", json::array({{{"id", 5}, {"status", "running"}}})}, {"next", nullptr}});
  });
  fake.get("/api/v1/missions/5", [](const httplib::Request&, httplib::Response& res) {
    reply(res, 200,
          {{"id", 5},
           {"status", "running"},
           {"tasks", json::array({{{"task_id", 3},
                                   {"phase", "assigned"},
                                   {"robot_id", "quadruped-1"},
                                   {"assignment_id", "a-1"},
                                   {"views_visited", 4},
                                   {"views_total", 10}}})}});
  });
  fake.start();
  const CliRun j = adit({"--server", fake.url(), "status", "--json"});
  ASSERT_EQ(j.status, 0) << j.err;
  const json s = json::parse(j.out);
  ASSERT_EQ(s.size(), 2u) << j.out;
  EXPECT_EQ(s.at("robots").at(0).at("robot_id"), "quadruped-1");
  EXPECT_EQ(s.at("missions").at(0).at("tasks").at(0).at("views_visited"), 4);

  const CliRun t = adit({"--server", fake.url(), "status"});
  ASSERT_EQ(t.status, 0) << t.err;
  EXPECT_TRUE(
      contains(t.out, "quadruped-1  -         available         85%  task 3 (a-1)  inspecting\n"))
      << t.out;
  EXPECT_TRUE(contains(t.out, "      5     3  quadruped-1  assigned   4/10       40%\n")) << t.out;
}

TEST(AditCliServer, StatusWatchPrintsEventsAndReconnectsWithLastEventId) {
  FakeServer fake;
  std::mutex m;
  std::condition_variable cv;
  bool release = false;
  int connections = 0;
  fake.get("/api/v1/robots", [](const httplib::Request&, httplib::Response& res) {
    reply(res, 200, {{"items", json::array()}, {"next", nullptr}});
  });
  fake.get("/api/v1/missions", [](const httplib::Request&, httplib::Response& res) {
    reply(res, 200, {{"items", json::array()}, {"next", nullptr}});
  });
  fake.get("/api/v1/events", [&](const httplib::Request&, httplib::Response& res) {
    int n = 0;
    {
      const std::lock_guard lock(m);
      n = ++connections;
    }
    if (n == 1) {  // two events, split mid-frame, then the stream ends
      res.set_chunked_content_provider(
          "text/event-stream", [](std::size_t, httplib::DataSink& sink) {
            const std::string a =
                "retry: 10\n\nid: 1\nevent: robot.state\ndata: {\"robot_id\":\"drone-1\","
                "\"availability\":\"available\",\"battery\":0.5,\"phase\":\"idle\"}\n\nid: 2\nev";
            const std::string b =
                "ent: progress\ndata: {\"robot_id\":\"drone-1\",\"mission_id\":5,\"task_id\":11,"
                "\"assignment_id\":\"a-9\",\"phase\":\"inspecting\",\"views_visited\":3,"
                "\"views_total\":12}\n\n";
            sink.write(a.data(), a.size());
            sink.write(b.data(), b.size());
            sink.done();
            return true;
          });
    } else {  // held open until the test ends
      res.set_chunked_content_provider("text/event-stream",
                                       [&](std::size_t, httplib::DataSink& sink) {
                                         const std::string c = ": hello\n\n";
                                         sink.write(c.data(), c.size());
                                         std::unique_lock lock(m);
                                         cv.wait_for(lock, 60s, [&] { return release; });
                                         return false;
                                       });
    }
  });
  fake.start();
  CliRun r;
  std::thread watcher([&] { r = adit({"--server", fake.url(), "status", "--watch"}); });
  // robots, missions, events (1st), events (2nd)
  const bool reconnected = fake.wait_requests(4);
  cc::interrupt();
  watcher.join();
  {
    const std::lock_guard lock(m);
    release = true;
  }
  cv.notify_all();
  ASSERT_TRUE(reconnected);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "[1] robot.state: robot drone-1: available, battery 50%, idle"))
      << r.out;
  EXPECT_TRUE(contains(r.out, "[2] progress: task 11 (drone-1): inspecting, views 3/12")) << r.out;
  const auto requests = fake.requests();
  ASSERT_GE(requests.size(), 4u);
  EXPECT_EQ(requests[2].header("Last-Event-ID"), "<none>");
  EXPECT_EQ(requests[3].path, "/api/v1/events");
  EXPECT_EQ(requests[3].header("Last-Event-ID"), "2");
}

TEST(AditCliServer, SiteImportUploadsMapsThenTasksAndStopsAtTheFirstRefusal) {
  TempDir dir;
  std::ofstream(dir / "historical.bt", std::ios::binary) << std::string("octomap bytes\0x", 15);
  const json site = {
      {"format", "adit-site"},
      {"version", 1},
      {"maps",
       {{{"id", "mine"},
         {"file", "historical.bt"},
         {"tasks",
          {{{"name", "north wall"},
            {"roi", {{21.9, -10, 0.3}, {21.9, -6, 0.3}, {21.9, -6, 2.3}}},
            {"platform", "ground"},
            {"priority", 2}},
           {{"name", "roof"}, {"roi", {{0, 0, 3}, {1, 0, 3}, {1, 1, 3}}}},
           {{"name", "never sent"}, {"roi", {{0, 0, 3}, {1, 0, 3}, {1, 1, 3}}}}}}}}}};
  std::ofstream(dir / "site.json") << site.dump(2);
  FakeServer fake;
  fake.post("/api/v1/maps", [](const httplib::Request& req, httplib::Response& res) {
    reply(res, 201, {{"map_id", req.get_param_value("name")}, {"version", 1}});
  });
  int next_id = 1;
  fake.post("/api/v1/tasks", [&](const httplib::Request& req, httplib::Response& res) {
    json t = json::parse(req.body);
    if (t["name"] == "roof") {
      reply(res, 409, error_body("conflict", "no platform gets a view pose of the ROI", "roi"));
      return;
    }
    reply(res, 201, stored_task(t, next_id++));
  });
  fake.start();
  const CliRun r = adit({"--server", fake.url(), "site", "import", dir.path().string()});
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(contains(r.out, "map 'mine' version 1 stored from historical.bt")) << r.out;
  EXPECT_TRUE(contains(r.out, "task 1 'north wall' on map 'mine' (platform ground)")) << r.out;
  EXPECT_TRUE(contains(r.err,
                       "site.json $.maps[0].tasks[1] ('roof'): no platform gets a view "
                       "pose of the ROI"))
      << r.err;
  EXPECT_TRUE(contains(r.err, "field: roi"));
  const auto requests = fake.requests();
  ASSERT_EQ(requests.size(), 3u);  // the map, north wall, roof: nothing after the refusal
  EXPECT_EQ(requests[0].path, "/api/v1/maps");
  EXPECT_EQ(requests[0].param("name"), "mine");
  EXPECT_EQ(requests[0].param("format"), "bt");
  EXPECT_EQ(requests[0].body, std::string("octomap bytes\0x", 15));
  EXPECT_EQ(json::parse(requests[1].body),
            (json{{"map", "mine"},
                  {"name", "north wall"},
                  {"roi", {{21.9, -10, 0.3}, {21.9, -6, 0.3}, {21.9, -6, 2.3}}},
                  {"platform", "ground"},
                  {"priority", 2}}));

  // A malformed site.json is refused whole: nothing sent.
  std::ofstream(dir / "site.json")
      << R"({"format": "adit-site", "version": 1, "maps": [{"id": "x", "file": "missing.bt"}]})";
  const CliRun bad = adit({"--server", fake.url(), "site", "import", dir.path().string()});
  EXPECT_EQ(bad.status, 2);
  EXPECT_TRUE(contains(bad.err, "site.json: $.maps[0].file: ")) << bad.err;
  EXPECT_EQ(fake.requests().size(), 3u);
}

}  // namespace
