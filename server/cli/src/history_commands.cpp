#include "adit/cli/options.hpp"
#include "adit/cli_client/args.hpp"
#include "adit/cli_client/table.hpp"
#include "commands.hpp"

#include <memory>

namespace adit::cli_client::internal {

using nlohmann::json;

namespace {

// The options every history query takes.
struct Window {
  std::string since;
  std::string until;
  std::string limit{"100"};

  void add_to(CLI::App* sub) {
    sub->add_option("--since", since, "from this time (ISO 8601 or Unix seconds)")
        ->type_name("DATE");
    sub->add_option("--until", until, "up to this time (ISO 8601 or Unix seconds)")
        ->type_name("DATE");
    sub->add_option("--limit", limit,
                    "at most this many rows, following the server's pages "
                    "(1..100000)")
        ->type_name("N");
  }
  // since/until as Unix seconds (checked in order), and the limit.
  std::size_t apply(Query& q) const {
    std::optional<double> from;
    if (!since.empty()) {
      from = parse_date(since, "--since");
      q.emplace_back("since", json(*from).dump());
    }
    if (!until.empty()) {
      const double to = parse_date(until, "--until");
      if (from && to < *from) {
        throw cli::UsageError("--until: '" + until + "' is before --since '" + since +
                              "'; expected a time at or after it");
      }
      q.emplace_back("until", json(to).dump());
    }
    return static_cast<std::size_t>(parse_integer(limit, "--limit", 1, 100000));
  }
};

std::string views_text(const json& r) {
  const auto visited = number(r, "views_visited");
  const auto planned = number(r, "views_planned");
  if (!visited || !planned) return "-";
  return format_number(*visited) + "/" + format_number(*planned);
}

void print_runs(Context& c, const json& runs) {
  Table t({"ASSIGNMENT", ">MISSION", ">TASK", "ROBOT", "STATUS", "STARTED", "ENDED", ">DURATION",
           ">VIEWS", ">PATH", ">UTILITY", "REASON"});
  for (const auto& run : items_of(runs)) {
    const json* a = find(run, "assignment");
    const json& as = a != nullptr ? *a : run;
    const json* r = find(run, "result");
    const json none = json::object();
    const json& res = r != nullptr ? *r : none;
    std::string reason = text(as, "reason", "");
    if (reason.empty()) reason = text(res, "reason", "");
    t.add({text(as, "assignment_id"), text(as, "mission_id"), text(as, "task_id"),
           text(as, "robot_id"), text(as, "status"), format_time(number(as, "started_s")),
           format_time(number(as, "ended_s")), format_duration(number(res, "duration_s")),
           views_text(res), format_metres(number(res, "path_length")),
           format_percent(number(res, "mean_utility")), reason});
  }
  t.print(c.out, "no runs");
}

void print_hits(Context& c, const json& hits) {
  Table t({">MISSION", ">TASK", "ASSIGNMENT", "ROBOT", ">SAMPLES", "FIRST", "LAST"});
  for (const auto& h : items_of(hits)) {
    t.add({text(h, "mission_id"), text(h, "task_id"), text(h, "assignment_id"), text(h, "robot_id"),
           text(h, "samples"), format_time(number(h, "first_s")),
           format_time(number(h, "last_s"))});
  }
  t.print(c.out, "no runs there");
}

int show(Context& c, const std::string& path, Query q, std::size_t limit, bool runs) {
  const json list = c.api.get_all(path, std::move(q), limit);
  if (print_json(c, list)) return kExitOk;
  if (runs) {
    print_runs(c, list);
  } else {
    print_hits(c, list);
  }
  if (!list.at("next").is_null()) c.out << "(more after these: raise --limit)\n";
  return kExitOk;
}

std::string coords(const std::vector<double>& v) {
  std::string s;
  for (const double x : v) s += (s.empty() ? "" : ",") + json(x).dump();
  return s;
}

}  // namespace

void add_history_commands(CLI::App& app, Action& chosen) {
  CLI::App* history = app.add_subcommand(
      "history",
      "mission history: runs of a task or a robot, and runs that inspected near a "
      "point or in a box");
  history->require_subcommand(0, 1);

  struct ById {
    std::string id;
    bool failures{false};
    Window window;
  };
  auto task = std::make_shared<ById>();
  CLI::App* t =
      history->add_subcommand("task", "the runs of task ID (its assignments and results)");
  t->add_option("id", task->id, "task id")->required()->type_name("ID");
  task->window.add_to(t);
  on_parsed(t, chosen, [task](Context& c) {
    const auto id = parse_id(task->id, "ID");
    Query q;
    const auto limit = task->window.apply(q);
    return show(c, "/history/tasks/" + std::to_string(id) + "/runs", q, limit, true);
  });

  auto robot = std::make_shared<ById>();
  CLI::App* r = history->add_subcommand("robot", "the runs of robot ROBOT");
  r->add_option("id", robot->id, "robot id")->required()->type_name("ROBOT");
  r->add_flag("--failures", robot->failures, "only runs that did not complete");
  robot->window.add_to(r);
  on_parsed(r, chosen, [robot](Context& c) {
    if (robot->id.empty()) throw cli::UsageError("ROBOT: expected a robot id (not empty)");
    Query q;
    if (robot->failures) q.emplace_back("failures", "1");
    const auto limit = robot->window.apply(q);
    return show(c, "/history/robots/" + path_segment(robot->id) + "/runs", q, limit, true);
  });

  struct Near {
    std::string point;
    std::string radius;
    Window window;
  };
  auto near = std::make_shared<Near>();
  CLI::App* n = history->add_subcommand(
      "near", "runs with progress samples within --radius of the point X,Y,Z");
  n->add_option("point", near->point, "the point, metres: X,Y,Z")->required()->type_name("X,Y,Z");
  n->add_option("--radius", near->radius, "metres around the point (> 0)")
      ->required()
      ->type_name("R");
  near->window.add_to(n);
  on_parsed(n, chosen, [near](Context& c) {
    const Point p = parse_point(near->point, "X,Y,Z");
    const double radius =
        parse_number(near->radius, "--radius", "metres > 0", [](double v) { return v > 0.0; });
    Query q = {{"near", coords({p[0], p[1], p[2]})}, {"radius", json(radius).dump()}};
    const auto limit = near->window.apply(q);
    return show(c, "/history/runs", q, limit, false);
  });

  struct InBox {
    std::string box;
    Window window;
  };
  auto box = std::make_shared<InBox>();
  CLI::App* b =
      history->add_subcommand("box", "runs with progress samples inside the box X0,Y0,Z0,X1,Y1,Z1");
  b->add_option("box", box->box, "min corner then max corner, metres")
      ->required()
      ->type_name("X0,Y0,Z0,X1,Y1,Z1");
  box->window.add_to(b);
  on_parsed(b, chosen, [box](Context& c) {
    const auto corners = parse_box(box->box, "X0,Y0,Z0,X1,Y1,Z1");
    Query q = {{"box", coords({corners[0][0], corners[0][1], corners[0][2], corners[1][0],
                               corners[1][1], corners[1][2]})}};
    const auto limit = box->window.apply(q);
    return show(c, "/history/runs", q, limit, false);
  });
}

}  // namespace adit::cli_client::internal
