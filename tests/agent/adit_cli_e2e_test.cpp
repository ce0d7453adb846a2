// The operator's path end to end (issue 13): adit-server and real adit-agents (simulated
// robots) as separate processes over Fast DDS on loopback, driven only through the `adit` CLI
// over the REST API: the `mine` site imported with `adit site import`, a task added, a mission
// started, `status --json` showing it progress, and `history` listing the runs afterwards;
// the mine's other systems get each finished task and the mission's end as signed webhooks.
// Every process is stopped by its own pid.

#include "operator_site.hpp"

#include <gtest/gtest.h>
#include <httplib.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <fstream>
#include <functional>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

using adit::test::CliResult;
using adit::test::OperatorSite;
using adit::test::polygon_of;
using nlohmann::json;
using namespace std::chrono_literals;

constexpr const char* kHookSecret = "shared-with-the-mine-systems";

// HMAC-SHA256 of `body` under `key`, lower-case hex: computed here with OpenSSL directly, not
// with the server's code.
std::string hmac_hex(const std::string& key, const std::string& body) {
  unsigned char mac[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  HMAC(EVP_sha256(), key.data(), static_cast<int>(key.size()),
       reinterpret_cast<const unsigned char*>(body.data()), body.size(), mac, &n);
  std::string hex;
  char buf[3];
  for (unsigned int i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof buf, "%02x", mac[i]);
    hex += buf;
  }
  return hex;
}

// A receiver of the server's webhooks on loopback: what arrived, with whether it was signed.
class HookReceiver {
 public:
  struct Delivery {
    std::string type;
    json body;
    bool signed_ok{false};
  };
  HookReceiver() {
    server_.Post("/hooks", [this](const httplib::Request& req, httplib::Response& res) {
      const std::lock_guard lock(mutex_);
      deliveries_.push_back({req.get_header_value("X-Adit-Event"), json::parse(req.body),
                             req.get_header_value("X-Adit-Signature") ==
                                 "sha256=" + hmac_hex(kHookSecret, req.body)});
      res.status = 204;
    });
    port_ = server_.bind_to_any_port("127.0.0.1");
    thread_ = std::thread([this] { server_.listen_after_bind(); });
    while (!server_.is_running()) std::this_thread::yield();
  }
  ~HookReceiver() {
    server_.stop();
    thread_.join();
  }
  int port() const { return port_; }
  std::vector<Delivery> deliveries() const {
    const std::lock_guard lock(mutex_);
    return deliveries_;
  }

 private:
  httplib::Server server_;
  int port_{0};
  std::thread thread_;
  mutable std::mutex mutex_;
  std::vector<Delivery> deliveries_;
};

// The webhook receivers of the mine's other systems, in the site's configuration.
std::string hooks_config(const HookReceiver& hooks) {
  return "[[webhooks]]\nurl = \"http://127.0.0.1:" + std::to_string(hooks.port()) +
         "/hooks\"\nsecret = \"" + kHookSecret +
         "\"\nevents = [\"task.finished\", \"mission.ended\"]\n";
}

TEST(AditCli, AnOperatorLoadsTheMineRunsAMissionAndQueriesItsHistoryThroughTheApi) {
  const HookReceiver hooks;
  OperatorSite site("mine", hooks_config(hooks));
  ASSERT_TRUE(site.start_server()) << site.logs();

  const CliResult imported = site.adit({"site", "import", (site.dir() / "mine").string()});
  ASSERT_EQ(imported.code, 0) << imported.err << imported.out << site.logs();
  const json maps = site.adit_json({"map", "list"});
  ASSERT_EQ(maps["items"].size(), 1U);
  EXPECT_EQ(maps["items"][0]["map_id"], "mine");

  // A new task: the ROI of the first wall again, for a quadruped, added through the CLI.
  const json first = site.adit_json({"task", "show", "1"});
  ASSERT_TRUE(first.contains("roi")) << first.dump();
  const json added =
      site.adit_json({"task", "add", "--map", "mine", "--name", "east wall again", "--polygon",
                      polygon_of(first["roi"]), "--platform", "ground"});
  ASSERT_TRUE(added.contains("id")) << added.dump();
  const std::int64_t new_task = added["id"].get<std::int64_t>();
  // Its view plan was made on the server.
  const json plan = site.adit_json({"task", "show", std::to_string(new_task)});
  EXPECT_EQ(plan["platform"], "ground");

  site.start_agent("quadruped-1");
  site.start_agent("drone-1");
  ASSERT_TRUE(OperatorSite::wait_until(
      [&] {
        return site.adit_json({"robot", "list"})["items"].size() == 2U;
      },
      120s))
      << site.logs();

  const json mission = site.adit_json({"mission", "start", "--map", "mine", "--name", "e2e",
                                       "--tasks", "1,11," + std::to_string(new_task)});
  ASSERT_TRUE(mission.contains("id")) << mission.dump();
  const std::string mission_id = std::to_string(mission["id"].get<std::int64_t>());

  // `status --json` shows the mission running with a task making progress.
  const bool progressing = OperatorSite::wait_until(
      [&] {
        const json status = site.adit_json({"status"});
        for (const json& m : status["missions"]) {
          if (!m.contains("live") || m["live"].is_null()) continue;
          for (const json& t : m["live"]["tasks"]) {
            if (t["views_visited"].get<int>() > 0) return true;
          }
        }
        return false;
      },
      240s);
  ASSERT_TRUE(progressing) << site.logs();

  const bool ended = OperatorSite::wait_until(
      [&] {
        return site.adit_json({"mission", "show", mission_id})["status"] != "running";
      },
      300s);
  ASSERT_TRUE(ended) << site.logs();
  const json done = site.adit_json({"mission", "show", mission_id});
  EXPECT_EQ(done["status"], "completed") << done.dump() << site.logs();

  // History: the runs of each task, the robot's runs, what was inspected near the new task.
  for (const std::int64_t task : {std::int64_t{1}, std::int64_t{11}, new_task}) {
    const json runs = site.adit_json({"history", "task", std::to_string(task)});
    ASSERT_FALSE(runs["items"].empty()) << "task " << task << ": " << runs.dump();
    EXPECT_EQ(runs["items"][0]["result"]["status"], "completed") << runs.dump();
  }
  const json drone = site.adit_json({"history", "robot", "drone-1"});
  // One completed run of its task; a machine under load may have made the drone miss its
  // lease before (those runs are revoked, with the reason).
  ASSERT_FALSE(drone["items"].empty()) << drone.dump();
  int completed = 0;
  for (const json& run : drone["items"]) {
    EXPECT_EQ(run["assignment"]["task_id"], 11) << run.dump();
    if (run["assignment"]["status"] == "completed") {
      ++completed;
    } else {
      EXPECT_EQ(run["assignment"]["status"], "revoked") << run.dump();
      EXPECT_TRUE(run["assignment"]["reason"].is_string()) << run.dump();
    }
  }
  EXPECT_EQ(completed, 1) << drone.dump();
  const json c = first["roi"][0];
  const json near = site.adit_json({"history", "near",
                                    std::to_string(c[0].get<double>()) + "," +
                                        std::to_string(c[1].get<double>()) + "," +
                                        std::to_string(c[2].get<double>()),
                                    "--radius", "10"});
  EXPECT_FALSE(near["items"].empty()) << near.dump();
  // The readable table names the runs too.
  const CliResult table = site.adit({"history", "task", std::to_string(new_task)});
  EXPECT_EQ(table.code, 0) << table.err;
  EXPECT_NE(table.out.find("quadruped-1"), std::string::npos) << table.out;

  // The webhooks: each task's end and the mission's, signed with the shared secret.
  const auto delivered = [&](const std::string& type, std::size_t n) {
    std::size_t count = 0;
    for (const auto& d : hooks.deliveries()) count += d.type == type ? 1 : 0;
    return count >= n;
  };
  EXPECT_TRUE(OperatorSite::wait_until(
      [&] { return delivered("task.finished", 3) && delivered("mission.ended", 1); }, 60s))
      << site.logs();
  for (const auto& d : hooks.deliveries()) {
    EXPECT_TRUE(d.signed_ok) << d.type;
    EXPECT_EQ(d.body["type"], d.type);
    if (d.type == "mission.ended") {
      EXPECT_EQ(d.body["data"]["status"], "completed");
      EXPECT_EQ(d.body["data"]["mission_id"], mission["id"]);
    }
  }

  EXPECT_EQ(site.stop_server(), 0) << site.logs();
}

}  // namespace
