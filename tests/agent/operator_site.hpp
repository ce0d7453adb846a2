#pragma once

// A site as an operator meets it, for the tests that run the real processes: adit-server and
// adit-agents (simulated robots) of one scenario over Fast DDS on loopback (their own domain,
// the localhost-only profile), driven through the `adit` CLI in process. Every process is
// stopped by its own pid.

#include "adit/cli_client/run_cli.hpp"
#include "adit/sim/scenario.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace adit::test {

/// What one `adit` command gave.
struct CliResult {
  int code{0};
  std::string out;
  std::string err;
};

/// The scenario `name` (seed 1) in a temporary folder (`dir() / name`) with a site.toml: its
/// database, its DDS domain, a lease of 15 s (agents starved of CPU on a loaded machine are
/// not lost), the API on any free port, then `extra_config`.
class OperatorSite {
 public:
  explicit OperatorSite(std::string scenario, const std::string& extra_config = "")
      : scenario_(std::move(scenario)) {
    auto generated = sim::generate_scenario(scenario_, 1);
    sim::write_scenario(generated, dir_ / scenario_);
    std::ofstream(dir_ / "site.toml")
        << "[database]\npath = \"site.db\"\n[dds]\ndomain = " << domain_.id()
        << "\n[fleet]\nlease_s = 15\n[api]\nport = 0\n"
        << extra_config;
  }
  ~OperatorSite() {
    if (server_ > 0) stop_process(server_);
    for (const pid_t a : agents_) stop_process(a);
  }
  OperatorSite(const OperatorSite&) = delete;
  OperatorSite& operator=(const OperatorSite&) = delete;

  /// Starts adit-server and waits for its port file; false when it does not come up.
  bool start_server() {
    server_ = spawn({ADIT_SERVER_EXE, "run", "--config", (dir_ / "site.toml").string(),
                     "--port-file", (dir_ / "port").string()},
                    dir_ / "server.log");
    const auto port_file = dir_ / "port";
    if (!wait_until(
            [&] {
              return std::filesystem::exists(port_file) &&
                     std::filesystem::file_size(port_file) > 0;
            },
            std::chrono::seconds(120))) {
      return false;
    }
    std::ifstream in(port_file);
    int port = 0;
    in >> port;
    url_ = "http://127.0.0.1:" + std::to_string(port);
    return port > 0;
  }
  /// Starts the adit-agent of the scenario's robot `robot` (simulated clock 25x).
  void start_agent(const std::string& robot) {
    agents_.push_back(spawn({ADIT_AGENT_EXE, "--scenario", (dir_ / scenario_).string(), "--robot",
                             robot, "--domain", std::to_string(domain_.id()), "--speed", "25"},
                            dir_ / (robot + ".log")));
    robots_.push_back(robot);
  }
  /// Runs `adit --server URL ARGS...` in process.
  CliResult adit(std::vector<std::string> args) const {
    args.insert(args.begin(), {"--server", url_});
    std::ostringstream out;
    std::ostringstream err;
    const int code = cli_client::run_cli(args, out, err);
    return {code, out.str(), err.str()};
  }
  /// `adit --json ARGS...` parsed; a failure is recorded and gives null.
  nlohmann::json adit_json(std::vector<std::string> args) const {
    args.insert(args.begin(), "--json");
    const CliResult r = adit(args);
    EXPECT_EQ(r.code, 0) << r.err << r.out;
    return r.code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json();
  }
  /// Polls (host time, bounded) until `done`: another process's progress.
  static bool wait_until(const std::function<bool()>& done, std::chrono::seconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (done()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    return done();
  }
  /// The server's log and every agent's, for a failure message.
  std::string logs() const {
    std::string all;
    std::vector<std::string> files{"server.log"};
    for (const std::string& r : robots_) files.push_back(r + ".log");
    for (const std::string& f : files) {
      if (std::filesystem::exists(dir_ / f)) all += "--- " + f + "\n" + slurp(dir_ / f);
    }
    return all;
  }
  std::filesystem::path dir() const { return dir_.path(); }
  /// Stops the server (SIGTERM, by its pid); its exit status.
  int stop_server() {
    const int status = stop_process(server_);
    server_ = -1;
    return status;
  }

 private:
  std::string scenario_;
  TempDir dir_;
  DdsDomain domain_;
  pid_t server_{-1};
  std::vector<pid_t> agents_;
  std::vector<std::string> robots_;
  std::string url_;
};

/// An ROI as `adit task add --polygon` takes it: "x,y,z;x,y,z;...".
inline std::string polygon_of(const nlohmann::json& roi) {
  std::string out;
  for (const nlohmann::json& p : roi) {
    if (!out.empty()) out += ";";
    out += std::to_string(p[0].get<double>()) + "," + std::to_string(p[1].get<double>()) + "," +
           std::to_string(p[2].get<double>());
  }
  return out;
}

}  // namespace adit::test
