#include "adit/cli_client/run_cli.hpp"
#include "adit/cli_client/sse.hpp"
#include "adit/cli_client/table.hpp"
#include "commands.hpp"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

namespace adit::cli_client {

namespace {

// The write end of the interrupt pipe (-1 before the first watch): interrupt() writes a byte.
std::atomic<int> g_interrupt_write{-1};
std::atomic<int> g_interrupt_read{-1};
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void on_stop_signal(int) { interrupt(); }

void ensure_interrupt_pipe() {
  static std::once_flag once;
  std::call_once(once, [] {
    int fds[2];
    if (pipe2(fds, O_CLOEXEC | O_NONBLOCK) != 0) {
      throw std::runtime_error(std::string("cannot create a pipe: ") + std::strerror(errno));
    }
    g_interrupt_read = fds[0];
    g_interrupt_write = fds[1];
  });
}

void drain(int fd) {
  char buf[64];
  while (read(fd, buf, sizeof buf) > 0) {
  }
}

}  // namespace

void interrupt() {
  const int fd = g_interrupt_write.load();
  if (fd >= 0) {
    const char b = 1;
    [[maybe_unused]] const auto n = write(fd, &b, 1);
  }
}

namespace internal {

using nlohmann::json;

namespace {

constexpr double kDefaultRetryS = 1.0;     // before reconnecting, unless the server says (retry:)
constexpr double kMinIdleTimeoutS = 60.0;  // the server sends keep-alive comments well within

// While alive: SIGINT / SIGTERM (or interrupt()) set stop and abort the request in flight.
class StopOnSignal {
 public:
  explicit StopOnSignal(ApiClient& api) : api_(api) {
    ensure_interrupt_pipe();
    drain(g_interrupt_read);
    if (pipe2(done_, O_CLOEXEC) != 0) {
      throw std::runtime_error(std::string("cannot create a pipe: ") + std::strerror(errno));
    }
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
    watcher_ = std::thread([this] { watch(); });
  }
  ~StopOnSignal() {
    const char b = 1;
    [[maybe_unused]] const auto n = write(done_[1], &b, 1);
    watcher_.join();
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
    close(done_[0]);
    close(done_[1]);
  }
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;

  [[nodiscard]] bool stopped() const { return stop_; }
  /// Waits `seconds` or until stopped; whether stopped.
  bool wait(double seconds) {
    std::unique_lock lock(mutex_);
    return wake_.wait_for(lock, std::chrono::duration<double>(seconds),
                          [this] { return stop_.load(); });
  }

 private:
  void watch() {
    pollfd fds[2] = {{g_interrupt_read, POLLIN, 0}, {done_[0], POLLIN, 0}};
    for (;;) {
      // Once stopped, abort the request in flight again every 100 ms: one may have begun
      // just after the first stop().
      const int n = poll(fds, 2, stop_ ? 100 : -1);
      if (n < 0 && errno != EINTR) return;
      if (fds[1].revents != 0) return;
      if (fds[0].revents != 0) {
        drain(g_interrupt_read);
        {
          const std::lock_guard lock(mutex_);
          stop_ = true;
        }
        wake_.notify_all();
      }
      if (stop_) api_.stop();
    }
  }

  ApiClient& api_;
  int done_[2]{-1, -1};
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::condition_variable wake_;
  std::thread watcher_;
};

// What `status` shows: robots and the tasks of running missions, updated by live events.
class StatusModel {
 public:
  void load(const json& robots, const std::vector<json>& missions) {
    for (const auto& r : robots) robots_[text(r, "robot_id")] = r;
    for (const auto& m : missions) {
      Mission& mission = missions_[find(m, "id") ? id_of(m, "id") : id_of(m, "mission_id")];
      mission.name = text(m, "name");
      mission.map = text(m, "map_id");
      if (const json* tasks = find_any(m, {"tasks", "state.tasks"});
          tasks != nullptr && tasks->is_array()) {
        for (const auto& t : *tasks) {
          TaskRow& row = mission.tasks[id_of(t, "task_id")];
          row.robot = text(t, "robot_id", "");
          row.phase = text(t, "phase", "");
          row.assignment = text(t, "assignment_id", "");
          row.visited = number(t, "views_visited");
          row.total = number_any(t, {"views_total", "views_planned"});
        }
      }
    }
  }

  // Applies one live event; returns its one-line summary.
  std::string apply(const SseEvent& e) {
    json d;
    try {
      d = json::parse(e.data);
    } catch (const json::parse_error&) {
      return e.type + " (data not JSON)";
    }
    const std::string robot = text(d, "robot_id", "");
    if (e.type == "robot.state") {
      json& r = robots_[robot];
      for (auto it = d.begin(); it != d.end(); ++it) r[it.key()] = it.value();
      return "robot " + robot + ": " + text(d, "availability") + ", battery " +
             format_percent(number(d, "battery")) + ", " + text(d, "phase") +
             (find(d, "assignment_id") && !text(d, "assignment_id", "").empty()
                  ? ", " + text(d, "assignment_id")
                  : std::string());
    }
    if (e.type == "robot.lost") {
      robots_[robot]["robot_id"] = robot;
      robots_[robot]["availability"] = "lost";
      robots_[robot]["present"] = false;
      return "robot " + robot + " lost";
    }
    if (e.type == "progress") {
      TaskRow& row = missions_[id_of(d, "mission_id")].tasks[id_of(d, "task_id")];
      row.robot = robot;
      row.assignment = text(d, "assignment_id", "");
      row.phase = text(d, "phase", row.phase);
      row.visited = number(d, "views_visited");
      row.total = number_any(d, {"views_total", "views_planned"});
      return "task " + text(d, "task_id") + " (" + robot + "): " + row.phase + ", views " +
             format_number(row.visited) + "/" + format_number(row.total);
    }
    if (e.type == "task.finished") {
      TaskRow& row = missions_[id_of(d, "mission_id")].tasks[id_of(d, "task_id")];
      row.robot = robot;
      row.phase = text(d, "status");
      const std::string reason = text(d, "reason", "");
      return "task " + text(d, "task_id") + " (" + robot + ") finished: " + text(d, "status") +
             (reason.empty() ? "" : " (" + reason + ")");
    }
    if (e.type == "mission.ended") {
      missions_.erase(id_of(d, "mission_id"));
      return "mission " + text(d, "mission_id") + " ended: " + text(d, "status") + ", " +
             text(d, "completed", "0") + " completed, " + text(d, "given_up", "0") + " given up";
    }
    if (e.type == "decision") {
      return text(d, "level", "info") + " " + text(d, "action") + " " + text(d, "subject", "") +
             ": " + text(d, "detail", "");
    }
    if (e.type == "map.changed") {
      return "map " + text(d, "map_id") + " changed: version " + text(d, "from_version") + " -> " +
             text(d, "to_version") + ", " + text(d, "added", "0") + " voxels added, " +
             text(d, "removed", "0") + " removed";
    }
    return e.data;
  }

  void print(std::ostream& out) const {
    Table robots({"ROBOT", "PLATFORM", "AVAILABILITY", ">BATTERY", "TASK", "PHASE"});
    for (const auto& [id, r] : robots_) {
      robots.add({id, text_any(r, {"platform", "info.limits.kind"}), text(r, "availability"),
                  format_percent(number_any(r, {"battery", "state.battery"})), task_of(id),
                  text_any(r, {"phase", "state.phase"})});
    }
    out << "robots\n";
    robots.print(out, "  none");
    Table tasks({">MISSION", ">TASK", "ROBOT", "PHASE", ">VIEWS", ">PROGRESS"});
    for (const auto& [mid, m] : missions_) {
      for (const auto& [tid, t] : m.tasks) {
        const bool counted = t.visited && t.total && *t.total > 0;
        tasks.add(
            {std::to_string(mid), std::to_string(tid), t.robot.empty() ? "-" : t.robot,
             t.phase.empty() ? "-" : t.phase,
             t.visited && t.total ? format_number(t.visited) + "/" + format_number(t.total) : "-",
             counted ? format_percent(*t.visited / *t.total) : "-"});
      }
    }
    out << "running missions' tasks\n";
    tasks.print(out, "  none");
  }

 private:
  struct TaskRow {
    std::string robot;
    std::string phase;
    std::string assignment;
    std::optional<double> visited;
    std::optional<double> total;
  };
  struct Mission {
    std::string name;
    std::string map;
    std::map<std::int64_t, TaskRow> tasks;
  };

  static std::int64_t id_of(const json& j, std::string_view key) {
    const auto v = number(j, key);
    return v ? static_cast<std::int64_t>(*v) : 0;
  }
  // "task 3 (a-12)" of the robot's row in a running mission, else its assignment id.
  std::string task_of(const std::string& robot) const {
    for (const auto& [mid, m] : missions_) {
      for (const auto& [tid, t] : m.tasks) {
        if (t.robot == robot && t.phase != "done" && t.phase != "completed") {
          return "task " + std::to_string(tid) +
                 (t.assignment.empty() ? "" : " (" + t.assignment + ")");
        }
      }
    }
    const auto it = robots_.find(robot);
    return it == robots_.end()
               ? "-"
               : text_any(it->second, {"assignment_id", "state.assignment_id"}, "-");
  }

  std::map<std::string, json> robots_;
  std::map<std::int64_t, Mission> missions_;
};

// The robots and each running mission (with its tasks), as the API gives them.
json snapshot(ApiClient& api) {
  json robots = items_of(api.get_all("/robots", {}, 100000));
  json missions = json::array();
  const json running = api.get_all("/missions", {{"status", "running"}}, 100000);
  for (const auto& m : items_of(running)) {
    missions.push_back(api.get("/missions/" + text(m, "id")));
  }
  return json{{"robots", std::move(robots)}, {"missions", std::move(missions)}};
}

int watch(Context& c, StatusModel& model) {
  StopOnSignal stop(c.api);
  SseParser parser;
  const auto redraw = [&] {
    c.out << "\x1b[H\x1b[2J";
    model.print(c.out);
    c.out << "(live; Ctrl-C to stop)" << std::flush;
  };
  if (c.out_tty) redraw();
  bool lost = false;
  while (!stop.stopped()) {
    parser.reset();
    std::vector<std::pair<std::string, std::string>> headers;
    if (!parser.last_event_id().empty())
      headers.emplace_back("Last-Event-ID", parser.last_event_id());
    try {
      c.api.stream(
          "/events", {}, headers,
          [&](std::string_view chunk) {
            if (lost) {
              c.err << "adit: event stream back\n";
              lost = false;
            }
            for (const SseEvent& e : parser.feed(chunk)) {
              const std::string line = model.apply(e);
              if (c.json) {
                json data;
                try {
                  data = json::parse(e.data);
                } catch (const json::parse_error&) {
                  data = e.data;
                }
                c.out << json{{"id", e.id}, {"event", e.type}, {"data", data}}.dump() << std::endl;
              } else if (c.out_tty) {
                redraw();
              } else {
                c.out << '[' << e.id << "] " << e.type << ": " << line << std::endl;
              }
            }
            return !stop.stopped();
          },
          std::max(kMinIdleTimeoutS, c.timeout_s));
    } catch (const UnreachableError& e) {
      if (stop.stopped()) break;
      if (!lost) c.err << "adit: " << e.what() << "; reconnecting\n";
      lost = true;
    }
    if (stop.stopped()) break;
    const double retry =
        parser.retry_ms() ? static_cast<double>(*parser.retry_ms()) / 1000.0 : kDefaultRetryS;
    stop.wait(retry);
  }
  if (c.out_tty) c.out << '\n';
  return kExitOk;
}

}  // namespace

void add_status_command(CLI::App& app, Action& chosen) {
  auto live = std::make_shared<bool>(false);
  CLI::App* status = app.add_subcommand(
      "status",
      "robots (platform, availability, battery, task, phase) and the tasks of running "
      "missions (robot, phase, views visited/total)");
  status->add_flag("--watch", *live,
                   "keep it live from the event stream (GET /api/v1/events) until Ctrl-C: "
                   "redrawn on a terminal, one line per event otherwise (--json: one JSON "
                   "object per event)");
  on_parsed(status, chosen, [live](Context& c) {
    const json snap = snapshot(c.api);
    StatusModel model;
    const json& listed = snap.at("missions");
    model.load(snap.at("robots"), std::vector<json>(listed.begin(), listed.end()));
    if (!*live) {
      if (!print_json(c, snap)) model.print(c.out);
      return kExitOk;
    }
    if (!c.out_tty && !c.json) model.print(c.out);
    return watch(c, model);
  });
}

}  // namespace internal
}  // namespace adit::cli_client
