// `adit mission watch ID`: one mission followed live from the event stream until it ends.
// The mission as the server holds it is read first and the stream is opened with a replay of
// every event the server still holds (Last-Event-ID 0), so nothing between `mission start` and
// the watch is missed; what the read already showed is not shown again (keyed by assignment).

#include "adit/cli_client/args.hpp"
#include "adit/cli_client/sse.hpp"
#include "adit/cli_client/table.hpp"
#include "commands.hpp"

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <set>
#include <thread>
#include <vector>

namespace adit::cli_client::internal {

using nlohmann::json;

namespace {

constexpr double kMinIdleTimeoutS = 60.0;  // the server sends keep-alive comments within 15 s
constexpr double kRetryS = 1.0;            // before reconnecting a lost stream
// A robot still on its way to its first view that has travelled this much more than its
// allocated route took another way (its progress carries no re-plan count: this is inferred).
constexpr double kDetourFactor = 1.5;
constexpr double kDetourSlackM = 20.0;

std::int64_t id_of(const json& j, std::string_view key) {
  const auto v = number(j, key);
  return v ? static_cast<std::int64_t>(*v) : 0;
}

// What the watch knows of one assignment.
struct Run {
  std::int64_t task_id{0};
  std::string robot_id;
  std::optional<double> distance;  // traversable distance allocated, m
  bool ended{false};
  // The latest progress.
  std::uint64_t seq{0};
  bool has_progress{false};
  std::string phase;
  std::string mode;
  double visited{0};
  double planned{0};
  double gamma_s{0};
  double path{0};
  bool told_adaptive{false};
  bool told_detour{false};
};

class MissionWatch {
 public:
  MissionWatch(Context& c, std::int64_t id, double every_s) : c_(c), id_(id), every_s_(every_s) {}

  int run() {
    const json m = c_.api.get("/missions/" + std::to_string(id_));
    map_ = text(m, "map_id");
    load_names();
    if (!c_.json) {
      c_.out << "mission " << id_ << " '" << text(m, "name") << "' on map '" << map_ << "' version "
             << text(m, "map_version") << ": " << text(m, "status") << ", "
             << (find(m, "task_ids") ? find(m, "task_ids")->size() : 0) << " tasks\n";
    }
    absorb(m);
    if (!running(m)) return finish(m);
    std::string last_id = "0";  // replays what the server still holds: nothing is missed
    auto lost_since = std::chrono::steady_clock::now();
    bool lost = false;
    while (!ended_) {
      SseParser parser;
      try {
        c_.api.stream(
            "/events", {{"types", "decision,progress,task.finished,robot.lost,mission.ended"}},
            {{"Last-Event-ID", last_id}},
            [&](std::string_view chunk) {
              if (lost) c_.err << "adit: event stream back\n";
              lost = false;
              for (const SseEvent& e : parser.feed(chunk)) {
                on_event(e);
                if (ended_) return false;
              }
              tick();
              return true;
            },
            std::max(kMinIdleTimeoutS, c_.timeout_s));
      } catch (const UnreachableError& e) {
        if (!lost) {
          c_.err << "adit: " << e.what() << "; reconnecting\n";
          lost_since = std::chrono::steady_clock::now();
        }
        lost = true;
        if (std::chrono::duration<double>(std::chrono::steady_clock::now() - lost_since).count() >
            c_.timeout_s) {
          throw;
        }
      }
      if (!parser.last_event_id().empty()) last_id = parser.last_event_id();
      if (ended_) break;
      // Between streams: the mission as stored (it may have ended while the stream was away).
      try {
        const json now = c_.api.get("/missions/" + std::to_string(id_));
        absorb(now);
        if (!running(now)) break;
      } catch (const UnreachableError&) {
        // waits and reconnects below
      }
      std::this_thread::sleep_for(std::chrono::duration<double>(kRetryS));
    }
    return finish(c_.api.get("/missions/" + std::to_string(id_)));
  }

 private:
  static bool running(const json& m) {
    const std::string s = text(m, "status");
    return s == "running" || s == "planned";
  }

  void load_names() {
    Query q;
    if (!map_.empty() && map_ != "-") q.emplace_back("map", map_);
    const json tasks = c_.api.get_all("/tasks", q, 100000);
    for (const auto& t : items_of(tasks)) {
      names_[id_of(t, "id")] = text(t, "name", "");
    }
  }

  std::string task_label(std::int64_t task) const {
    const auto it = names_.find(task);
    return "task " + std::to_string(task) +
           (it == names_.end() || it->second.empty() ? "" : " '" + it->second + "'");
  }

  void line(const std::string& what) {
    if (!c_.json) c_.out << what << std::endl;
  }

  // The assignments the server holds now (made before the watch began, or while the stream
  // was away): each told once, as the live events would have told it.
  void absorb(const json& m) {
    const json* as = find(m, "assignments");
    if (as == nullptr || !as->is_array()) return;
    for (const auto& a : *as) {
      const std::string aid = text(a, "assignment_id", "");
      if (aid.empty()) continue;
      Run& r = runs_[aid];
      if (r.task_id == 0) {
        r.task_id = id_of(a, "task_id");
        r.robot_id = text(a, "robot_id");
        r.distance = number(a, "traversable_distance");
        tell_allocation(aid, r, "");
      }
      const std::string status = text(a, "status");
      if (!r.ended && status != "pending" && status != "active" && status != "-") {
        r.ended = true;
        line("  end        " + task_label(r.task_id) + " on " + r.robot_id + ": " + status +
             (text(a, "reason", "").empty() ? "" : " (" + text(a, "reason") + ")"));
      }
    }
  }

  void tell_allocation(const std::string& aid, const Run& r, const std::string& why) {
    std::string s = "  allocate   " + task_label(r.task_id) + " -> " + r.robot_id +
                    ": traversable distance " + format_metres(r.distance) + " from its position (" +
                    aid + ")";
    const auto prior = reoffered_.find(r.task_id);
    if (!why.empty()) {
      s += "; " + why;
    } else if (prior != reoffered_.end()) {
      s += "; re-offered after " + prior->second;
    }
    line(s);
  }

  bool ours(const json& d) const { return find(d, "mission_id") && id_of(d, "mission_id") == id_; }

  void on_event(const SseEvent& e) {
    json d;
    try {
      d = json::parse(e.data);
    } catch (const json::parse_error&) {
      return;
    }
    bool show = false;
    if (e.type == "decision") {
      show = ours(d) && on_decision(d);
    } else if (e.type == "progress") {
      if (ours(d)) on_progress(d);
      show = false;
    } else if (e.type == "task.finished") {
      show = ours(d) && on_finished(d);
    } else if (e.type == "robot.lost") {
      show = robots_.count(text(d, "robot_id")) > 0;
      if (show) {
        line("  lost       robot " + text(d, "robot_id") + ": no state for " +
             format_number(number(d, "lease_s"), 1) + " s (its lease)");
      }
    } else if (e.type == "mission.ended") {
      if (ours(d)) {
        ended_ = true;
        ended_event_ = d;
        show = true;
      }
    }
    if (show && c_.json) {
      c_.out << json{{"id", e.id}, {"event", e.type}, {"data", d}}.dump() << std::endl;
    }
  }

  // Returns whether the decision was news (not already told from the mission's read).
  bool on_decision(const json& d) {
    const std::string action = text(d, "action");
    const std::string aid = text(d, "assignment_id", "");
    const std::int64_t task = id_of(d, "task_id");
    if (action == "assignment.dispatch") {
      Run& r = runs_[aid];
      if (r.task_id != 0) return false;  // told already
      r.task_id = task;
      r.robot_id = text(d, "robot_id");
      r.distance = number(d, "traversable_distance");
      robots_.insert(r.robot_id);
      tell_allocation(aid, r, "");
      return true;
    }
    if (action == "assignment.revoke") {
      const std::string key = action + aid;
      if (!told_.insert(key).second) return false;
      runs_[aid].ended = true;
      reoffered_[task] =
          "it was taken from " + text(d, "robot_id") + " (" + text(d, "reason") + ")";
      line("  reallocate " + task_label(task) + " taken from " + text(d, "robot_id") + ": " +
           text(d, "reason") + "; offered again");
      return true;
    }
    if (action == "task.reoffer") {
      const std::string key = action + aid;
      if (!told_.insert(key).second) return false;
      reoffered_[task] = text(d, "reason");
      line("  re-offer   " + task_label(task) + " back to the pool, not to " + text(d, "robot_id") +
           " again: " + text(d, "reason"));
      return true;
    }
    if (action == "task.given_up") {
      if (!told_.insert(action + std::to_string(task)).second) return false;
      std::string why = text(d, "detail");
      if (const auto colon = why.find(": ");
          why.rfind("mission ", 0) == 0 && colon != std::string::npos) {
        why = why.substr(colon + 2);
      }
      given_up_[task] = why;
      line("  give up    " + task_label(task) + ": no robot left that can do it (" + why + ")");
      return true;
    }
    return action == "mission.start" || action == "mission.end";
  }

  void on_progress(const json& d) {
    const std::string aid = text(d, "assignment_id", "");
    Run& r = runs_[aid];
    const auto seq = static_cast<std::uint64_t>(number(d, "seq").value_or(0));
    if (r.has_progress && seq <= r.seq) return;  // a replayed or re-sent sample
    if (r.task_id == 0) r.task_id = id_of(d, "task_id");
    if (r.robot_id.empty()) r.robot_id = text(d, "robot_id");
    robots_.insert(r.robot_id);
    r.has_progress = true;
    r.seq = seq;
    r.phase = text(d, "phase");
    r.mode = text(d, "mode");
    r.visited = number(d, "views_visited").value_or(0);
    r.planned = number(d, "views_planned").value_or(0);
    r.gamma_s = number(d, "gamma_s").value_or(0);
    r.path = number(d, "path_length").value_or(0);
    if (r.ended) return;
    if (r.mode == "adaptive" && !r.told_adaptive) {
      r.told_adaptive = true;
      line("  adaptive   " + r.robot_id + " on " + task_label(r.task_id) +
           ": adaptive tracking, the local path deviates from the global plan (Gamma_s " +
           format_number(r.gamma_s, 2) + ", viewing distance " +
           format_metres(number(d, "viewing_distance"), 2) + ")");
    }
    if (!r.told_detour && r.distance && r.visited == 0 && r.phase == "navigating" &&
        r.path > kDetourFactor * *r.distance + kDetourSlackM) {
      r.told_detour = true;
      line("  re-route   " + r.robot_id + " on " + task_label(r.task_id) + ": " +
           format_metres(r.path) + " travelled, its allocated route was " +
           format_metres(r.distance) +
           ": it went another way (blocked where the map showed a way)");
    }
  }

  bool on_finished(const json& d) {
    const std::string aid = text(d, "assignment_id", "");
    Run& r = runs_[aid];
    if (!told_.insert("finished" + aid).second) return false;
    r.ended = true;
    const std::string status = text(d, "status");
    std::string s = "  result     " + task_label(id_of(d, "task_id")) + " " + status + " by " +
                    text(d, "robot_id") + ": " + views(d) + " views, " +
                    format_duration(number(d, "duration_s")) + ", path " +
                    format_metres(number(d, "path_length")) + ", adaptive " +
                    format_percent(number(d, "adaptive_share"));
    if (const auto dropped = number(d, "views_dropped"); dropped && *dropped > 0) {
      s += ", " + format_number(dropped) + " views dropped";
    }
    if (!text(d, "reason", "").empty()) s += " (" + text(d, "reason") + ")";
    line(s);
    return true;
  }

  static std::string views(const json& j) {
    const auto v = number(j, "views_visited");
    const auto p = number(j, "views_planned");
    return v && p ? format_number(v) + "/" + format_number(p) : "-";
  }

  // Every `every_s_`: one line per robot at work on the mission.
  void tick() {
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_tick_).count() < every_s_) return;
    last_tick_ = now;
    if (c_.json) return;
    for (const auto& [aid, r] : runs_) {
      if (r.ended || !r.has_progress) continue;
      c_.out << "  progress   " << r.robot_id << " " << task_label(r.task_id) << ": " << r.phase
             << ", views " << format_number(r.visited) << "/" << format_number(r.planned) << ", "
             << r.mode << " tracking, path " << format_metres(r.path) << '\n';
    }
    c_.out << std::flush;
  }

  int finish(const json& m) {
    const std::string status = text(m, "status");
    // Per task: its runs in this mission (newest first), the one that completed it or the last.
    Table t({">TASK", "NAME", "ROBOT", "RESULT", ">VIEWS", ">DISTANCE", ">PATH", ">DURATION",
             ">ADAPTIVE", "REASON"});
    json rows = json::array();
    bool all_final = status == "completed" || status == "failed";
    std::size_t completed = 0;
    std::size_t given_up = 0;
    const json* ids = find(m, "task_ids");
    for (const auto& tid : ids != nullptr && ids->is_array() ? *ids : json::array()) {
      const std::int64_t task = tid.get<std::int64_t>();
      const json runs =
          c_.api.get_all("/history/tasks/" + std::to_string(task) + "/runs", {}, 1000);
      const json* chosen = nullptr;
      std::vector<std::string> tried;
      for (const auto& run : items_of(runs)) {
        const json* a = find(run, "assignment");
        if (a == nullptr || id_of(*a, "mission_id") != id_) continue;
        const std::string robot = text(*a, "robot_id");
        if (std::find(tried.begin(), tried.end(), robot) == tried.end())
          tried.insert(tried.begin(), robot);
        if (chosen == nullptr || text(*a, "status") == "completed") {
          if (chosen == nullptr || text(*find(*chosen, "assignment"), "status") != "completed") {
            chosen = &run;
          }
        }
      }
      const json none = json::object();
      const json& a = chosen != nullptr ? *find(*chosen, "assignment") : none;
      const json* rp = chosen != nullptr ? find(*chosen, "result") : nullptr;
      const json& res = rp != nullptr ? *rp : none;
      std::string result = text(a, "status", "not allocated");
      std::string reason = text(res, "reason", "");
      if (reason.empty()) reason = text(a, "reason", "");
      if (result == "completed") {
        ++completed;
      } else if (all_final) {
        ++given_up;
        result = "given up (" + result + ")";
        if (reason.empty()) reason = given_up_.count(task) ? given_up_.at(task) : "given up";
      }
      std::string robots;
      for (const auto& r : tried) robots += (robots.empty() ? "" : ",") + r;
      const std::string name = names_.count(task) ? names_.at(task) : "";
      t.add({std::to_string(task), name.empty() ? "-" : name, robots.empty() ? "-" : robots, result,
             views(res), format_metres(number(a, "traversable_distance")),
             format_metres(number(res, "path_length")), format_duration(number(res, "duration_s")),
             format_percent(number(res, "adaptive_share")), reason});
      rows.push_back({{"task_id", task},
                      {"name", name},
                      {"robots", tried},
                      {"result", result},
                      {"reason", reason},
                      {"assignment", a},
                      {"outcome", res}});
    }
    const bool every_final = all_final && completed + given_up == rows.size();
    const std::string summary = "mission " + std::to_string(id_) + " " + status + ": " +
                                std::to_string(completed) + " completed, " +
                                std::to_string(given_up) + " given up" +
                                (every_final ? "; every task reached a final state"
                                             : "; not every task reached a final state");
    if (c_.json) {
      c_.out << json{{"event", "mission"},
                     {"data", {{"mission", m}, {"tasks", rows}, {"every_task_final", every_final}}}}
                    .dump()
             << std::endl;
    } else {
      c_.out << '\n';
      t.print(c_.out, "  no tasks");
      c_.out << summary << std::endl;
    }
    return status == "completed" ? kExitOk : kExitRefused;
  }

  Context& c_;
  std::int64_t id_;
  double every_s_;
  std::string map_;
  std::map<std::int64_t, std::string> names_;
  std::map<std::string, Run> runs_;
  std::set<std::string> robots_;
  std::set<std::string> told_;
  std::map<std::int64_t, std::string> reoffered_;
  std::map<std::int64_t, std::string> given_up_;
  bool ended_{false};
  json ended_event_;
  std::chrono::steady_clock::time_point last_tick_{std::chrono::steady_clock::now()};
};

}  // namespace

void add_mission_watch(CLI::App& mission, Action& chosen) {
  struct Options {
    std::string id;
    std::string every{"5"};
  };
  auto o = std::make_shared<Options>();
  CLI::App* w = mission.add_subcommand(
      "watch",
      "follow mission ID live until it ends: each allocation (robot, task, traversable "
      "distance), re-allocation and re-offer with its reason, each result, a progress line "
      "per robot every --every seconds, then a table of the tasks (--json: the events as "
      "JSON lines, then the tasks); exit 0 when the mission completed, 1 when it failed or "
      "was cancelled");
  w->add_option("id", o->id, "mission id")->required()->type_name("ID");
  w->add_option("--every", o->every, "seconds between progress lines (0.5..3600)")->type_name("S");
  on_parsed(w, chosen, [o](Context& c) {
    const auto id = parse_id(o->id, "ID");
    const double every = parse_number(o->every, "--every", "seconds in 0.5..3600",
                                      [](double v) { return v >= 0.5 && v <= 3600.0; });
    MissionWatch watch(c, id, every);
    return watch.run();
  });
}

}  // namespace adit::cli_client::internal
