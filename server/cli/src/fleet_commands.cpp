#include "adit/cli/options.hpp"
#include "adit/cli_client/args.hpp"
#include "adit/cli_client/table.hpp"
#include "commands.hpp"

#include <memory>

namespace adit::cli_client::internal {

using nlohmann::json;

std::vector<std::string> robot_columns() {
  return {"ROBOT", "PLATFORM",   "AVAILABILITY", ">BATTERY",
          "PHASE", "ASSIGNMENT", "POSITION (m)", "LAST SEEN"};
}

std::vector<std::string> robot_cells(const json& r) {
  return {text(r, "robot_id"),
          text_any(r, {"platform", "info.limits.kind"}),
          text(r, "availability"),
          format_percent(number_any(r, {"battery", "state.battery"})),
          text_any(r, {"phase", "state.phase"}),
          text_any(r, {"assignment_id", "state.assignment_id"}, "-"),
          pose_text(find_any(r, {"pose", "state.pose"})),
          format_time(number_any(r, {"last_seen_s", "last_heard_s"}))};
}

std::string task_ids_text(const json& ids) {
  if (!ids.is_array()) return "-";
  std::string s;
  for (const auto& id : ids) s += (s.empty() ? "" : ",") + text(id, "");
  return s.empty() ? "-" : s;
}

namespace {

const std::vector<std::string> kMissionStatuses = {"planned", "running", "completed", "aborted",
                                                   "failed"};

void print_mission(Context& c, const json& m) {
  c.out << "mission " << text_any(m, {"id", "mission_id"}) << " '" << text(m, "name")
        << "': " << text(m, "status") << ", map '" << text(m, "map_id") << "' version "
        << text(m, "map_version") << '\n';
  c.out << "  requested by " << text(m, "requested_by") << "; created "
        << format_time(number(m, "created_s")) << ", started "
        << format_time(number(m, "started_s")) << ", ended " << format_time(number(m, "ended_s"))
        << '\n';
  if (const json* tasks = find_any(m, {"tasks", "state.tasks"});
      tasks != nullptr && tasks->is_array()) {
    Table t({">TASK", "PHASE", "ROBOT", "ASSIGNMENT", ">VIEWS", "REASON"});
    for (const auto& s : *tasks) {
      const auto visited = number(s, "views_visited");
      const auto total = number_any(s, {"views_total", "views_planned"});
      t.add({text(s, "task_id"), text(s, "phase"), text(s, "robot_id", "-"),
             text(s, "assignment_id", "-"),
             visited && total ? format_number(*visited) + "/" + format_number(*total) : "-",
             text(s, "reason", "")});
    }
    c.out << "tasks now:\n";
    t.print(c.out, "  none");
  }
  if (const json* as = find(m, "assignments"); as != nullptr && as->is_array()) {
    Table t({"ASSIGNMENT", ">TASK", "ROBOT", "STATUS", ">EPOCH", ">DISTANCE", "STARTED", "ENDED",
             "REASON"});
    for (const auto& a : *as) {
      t.add({text(a, "assignment_id"), text(a, "task_id"), text(a, "robot_id"), text(a, "status"),
             text(a, "epoch"), format_metres(number(a, "traversable_distance")),
             format_time(number(a, "started_s")), format_time(number(a, "ended_s")),
             text(a, "reason", "")});
    }
    c.out << "assignments:\n";
    t.print(c.out, "  none");
  }
}

}  // namespace

void add_fleet_commands(CLI::App& app, Action& chosen) {
  CLI::App* robot = app.add_subcommand("robot", "robots: the fleet, and commands to one robot");
  robot->require_subcommand(0, 1);
  CLI::App* list = robot->add_subcommand("list", "every robot the server knows, as it is now");
  on_parsed(list, chosen, [](Context& c) {
    const json robots = c.api.get_all("/robots", {}, 100000);
    if (print_json(c, robots)) return kExitOk;
    Table t(robot_columns());
    for (const auto& r : items_of(robots)) t.add(robot_cells(r));
    t.print(c.out, "no robots");
    return kExitOk;
  });
  struct Command {
    const char* name;
    const char* kind;
    const char* help;
  };
  for (const Command cmd : {Command{"pause", "pause", "pause the robot's task (it holds still)"},
                            Command{"resume", "resume", "resume a paused task"},
                            Command{"abort", "abort", "abort the robot's task"},
                            Command{"home", "return_home", "send the robot back to its home"}}) {
    auto id = std::make_shared<std::string>();
    CLI::App* sub = robot->add_subcommand(cmd.name, cmd.help);
    sub->add_option("id", *id, "robot id")->required()->type_name("ROBOT");
    on_parsed(sub, chosen, [id, cmd](Context& c) {
      if (id->empty()) throw cli::UsageError("ROBOT: expected a robot id (not empty)");
      const json ack =
          c.api.post("/robots/" + path_segment(*id) + "/commands", json{{"kind", cmd.kind}});
      if (print_json(c, ack)) return kExitOk;
      c.out << "sent " << cmd.kind << " to robot " << *id << " (command " << text(ack, "command_id")
            << ")\n";
      return kExitOk;
    });
  }

  CLI::App* mission = app.add_subcommand("mission",
                                         "missions: start one (or a schedule), list, "
                                         "show, cancel, watch");
  mission->require_subcommand(0, 1);
  struct Start {
    std::string map;
    std::string tasks;
    std::string name;
    std::string every;
  };
  auto start = std::make_shared<Start>();
  CLI::App* s = mission->add_subcommand(
      "start",
      "start a mission over tasks of a map now, or with --every a schedule that starts "
      "one each time it is due");
  s->add_option("--map", start->map, "map id")->required()->type_name("MAP");
  s->add_option("--tasks", start->tasks, "task ids \"1,2,3\"; default: every active task of MAP")
      ->type_name("IDS");
  s->add_option("--name", start->name, "label; default: the server's (\"mission on MAP\")")
      ->type_name("TEXT");
  s->add_option("--every", start->every,
                "recurrence instead of now: \"every N min\", \"every N h\", \"every day at "
                "HH:MM\", \"every monday at HH:MM\" (UTC)")
      ->type_name("SPEC");
  on_parsed(s, chosen, [start](Context& c) {
    if (start->map.empty()) throw cli::UsageError("--map: expected a map id (not empty)");
    json body = {{"map", start->map}};
    if (!start->tasks.empty()) body["tasks"] = parse_id_list(start->tasks, "--tasks");
    if (start->every.empty()) {
      if (!start->name.empty()) body["name"] = start->name;
      const json m = c.api.post("/missions", body);
      if (print_json(c, m)) return kExitOk;
      const json* ids = find(m, "task_ids");
      c.out << "mission " << text_any(m, {"id", "mission_id"}) << " '" << text(m, "name")
            << "' started on map '" << text(m, "map_id") << "' version " << text(m, "map_version")
            << ": " << (ids && ids->is_array() ? std::to_string(ids->size()) : std::string("-"))
            << " tasks\n";
      return kExitOk;
    }
    body["every"] = start->every;
    body["name"] = start->name.empty() ? start->every + " on " + start->map : start->name;
    const json sch = c.api.post("/schedules", body);
    if (print_json(c, sch)) return kExitOk;
    c.out << "schedule " << text(sch, "id") << " '" << text(sch, "name") << "' ("
          << text(sch, "spec") << ") on map '" << text(sch, "map_id") << "', tasks "
          << task_ids_text(find(sch, "task_ids") ? *find(sch, "task_ids") : json()) << "; next run "
          << format_time(number(sch, "next_due_s")) << '\n';
    return kExitOk;
  });

  struct List {
    std::string since;
    std::string until;
    std::string status;
    std::string limit{"100"};
  };
  auto ml = std::make_shared<List>();
  CLI::App* l = mission->add_subcommand("list", "missions by the time they were created");
  l->add_option("--since", ml->since, "created at or after (ISO 8601 or Unix seconds)")
      ->type_name("DATE");
  l->add_option("--until", ml->until, "created at or before (ISO 8601 or Unix seconds)")
      ->type_name("DATE");
  l->add_option("--status", ml->status, "only missions in this state")
      ->check(cli::one_of(kMissionStatuses))
      ->type_name("STATUS");
  l->add_option("--limit", ml->limit, "at most this many missions (1..100000)")->type_name("N");
  on_parsed(l, chosen, [ml](Context& c) {
    Query q;
    if (!ml->since.empty())
      q.emplace_back("since", format_number(parse_date(ml->since, "--since"), 3));
    if (!ml->until.empty())
      q.emplace_back("until", format_number(parse_date(ml->until, "--until"), 3));
    if (!ml->status.empty()) q.emplace_back("status", ml->status);
    const auto limit = static_cast<std::size_t>(parse_integer(ml->limit, "--limit", 1, 100000));
    const json missions = c.api.get_all("/missions", q, limit);
    if (print_json(c, missions)) return kExitOk;
    Table t({">ID", "NAME", "MAP", ">VERSION", "STATUS", "TASKS", "CREATED", "STARTED", "ENDED"});
    for (const auto& m : items_of(missions)) {
      t.add({text(m, "id"), text(m, "name"), text(m, "map_id"), text(m, "map_version"),
             text(m, "status"), task_ids_text(find(m, "task_ids") ? *find(m, "task_ids") : json()),
             format_time(number(m, "created_s")), format_time(number(m, "started_s")),
             format_time(number(m, "ended_s"))});
    }
    t.print(c.out, "no missions");
    if (!missions.at("next").is_null()) c.out << "(more after these: raise --limit)\n";
    return kExitOk;
  });

  auto show_id = std::make_shared<std::string>();
  CLI::App* sh = mission->add_subcommand("show", "one mission: its tasks now and its assignments");
  sh->add_option("id", *show_id, "mission id")->required()->type_name("ID");
  on_parsed(sh, chosen, [show_id](Context& c) {
    const json m = c.api.get("/missions/" + std::to_string(parse_id(*show_id, "ID")));
    if (!print_json(c, m)) print_mission(c, m);
    return kExitOk;
  });

  auto cancel_id = std::make_shared<std::string>();
  CLI::App* ca = mission->add_subcommand(
      "cancel", "cancel a running mission (its robots' tasks are revoked; it ends aborted)");
  ca->add_option("id", *cancel_id, "mission id")->required()->type_name("ID");
  on_parsed(ca, chosen, [cancel_id](Context& c) {
    const auto id = parse_id(*cancel_id, "ID");
    const json m = c.api.post("/missions/" + std::to_string(id) + "/cancel", json::object());
    if (print_json(c, m)) return kExitOk;
    c.out << "mission " << id << " cancelled: " << text(m, "status") << '\n';
    return kExitOk;
  });
  add_mission_watch(*mission, chosen);
}

}  // namespace adit::cli_client::internal
