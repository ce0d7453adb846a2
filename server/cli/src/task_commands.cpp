#include "adit/cli/options.hpp"
#include "adit/cli_client/args.hpp"
#include "adit/cli_client/table.hpp"
#include "commands.hpp"

#include <limits>
#include <memory>

namespace adit::cli_client::internal {

using nlohmann::json;

namespace {

constexpr int kMaxInt = std::numeric_limits<int>::max();

// Two numbers "a,b" for a camera option.
std::array<double, 2> pair_of(const std::string& text, const std::string& name,
                              const std::string& expected, bool (*ok)(double)) {
  const auto comma = text.find(',');
  if (comma == std::string::npos || text.find(',', comma + 1) != std::string::npos) {
    throw cli::UsageError(name + ": '" + text + "' is not two numbers; expected " + expected);
  }
  return {parse_number(text.substr(0, comma), name, expected, ok),
          parse_number(text.substr(comma + 1), name, expected, ok)};
}

json roi_json(const std::vector<Point>& roi) {
  json a = json::array();
  for (const auto& p : roi) a.push_back({p[0], p[1], p[2]});
  return a;
}

std::string platform_text(const json& t) { return text(t, "platform", "any"); }

void print_task(Context& c, const json& t) {
  c.out << "task " << text(t, "id") << " '" << text(t, "name") << "' on map '" << text(t, "map_id")
        << "'\n";
  Table kv({"FIELD", "VALUE"});
  kv.add({"status", text(t, "status")});
  kv.add({"platform", platform_text(t)});
  kv.add({"priority", text(t, "priority")});
  kv.add({"deviation threshold", text(t, "deviation_threshold")});
  kv.add({"horizon", text(t, "horizon") + " views"});
  if (find(t, "camera") != nullptr) {
    kv.add({"camera", text(t, "camera.alpha_deg") + " x " + text(t, "camera.beta_deg") +
                          " deg, viewing distance " + format_metres(number(t, "camera.d_view"), 2) +
                          ", overlaps " + format_percent(number(t, "camera.gamma_h")) + " / " +
                          format_percent(number(t, "camera.gamma_v"))});
  }
  kv.add({"created", format_time(number(t, "created_s"))});
  kv.add({"updated", format_time(number(t, "updated_s"))});
  if (find(t, "deleted_s") != nullptr) kv.add({"deleted", format_time(number(t, "deleted_s"))});
  kv.print(c.out);
  Table roi({">VERTEX", "POSITION (m)"});
  if (const json* r = find(t, "roi"); r != nullptr && r->is_array()) {
    for (std::size_t i = 0; i < r->size(); ++i) {
      roi.add({std::to_string(i + 1), position_text(&(*r)[i])});
    }
  }
  roi.print(c.out);
}

}  // namespace

void add_task_commands(CLI::App& app, Action& chosen) {
  CLI::App* task = app.add_subcommand("task",
                                      "inspection tasks: an ROI polygon on a map and how "
                                      "to inspect it");
  task->require_subcommand(0, 1);

  struct Add {
    std::string map;
    std::string polygon;
    std::string name;
    std::string platform;
    std::string priority{"0"};
    std::string threshold{"0.5"};
    std::string horizon{"8"};
    std::string fov{"69.5,45"};
    std::string distance{"2"};
    std::string overlap{"0.6,0.6"};
  };
  auto add = std::make_shared<Add>();
  CLI::App* a = task->add_subcommand(
      "add", "define a task (the server plans its views on the map's current version)");
  a->add_option("--map", add->map, "map id")->required()->type_name("MAP");
  a->add_option("--polygon", add->polygon,
                "ROI vertices on the map, metres: \"x,y,z;x,y,z;x,y,z[;...]\" (planar, >= 3)")
      ->required()
      ->type_name("XYZ;...");
  a->add_option("--name", add->name, "label; default: \"task on MAP\"")->type_name("TEXT");
  a->add_option("--platform", add->platform, "platform required; default: either")
      ->check(cli::one_of({"ground", "aerial"}))
      ->type_name("KIND");
  a->add_option("--priority", add->priority, "larger first (integer)")->type_name("P");
  a->add_option("--threshold", add->threshold, "deviation threshold Gamma_t, in (0, 1)")
      ->type_name("G");
  a->add_option("--horizon", add->horizon, "local horizon N, views (>= 1)")->type_name("H");
  a->add_option("--fov", add->fov, "camera fields of view, degrees in (0, 180): H,V")
      ->type_name("H,V");
  a->add_option("--distance", add->distance, "desired viewing distance, m (> 0)")->type_name("M");
  a->add_option("--overlap", add->overlap, "image overlaps in [0, 1): H,V")->type_name("H,V");
  on_parsed(a, chosen, [add](Context& c) {
    if (add->map.empty()) throw cli::UsageError("--map: expected a map id (not empty)");
    const auto roi = parse_polygon(add->polygon, "--polygon");
    const auto fov = pair_of(add->fov, "--fov", "degrees in (0, 180) as H,V",
                             [](double v) { return v > 0.0 && v < 180.0; });
    const auto overlap = pair_of(add->overlap, "--overlap", "fractions in [0, 1) as H,V",
                                 [](double v) { return v >= 0.0 && v < 1.0; });
    json body = {
        {"map", add->map},
        {"name", add->name.empty() ? "task on " + add->map : add->name},
        {"roi", roi_json(roi)},
        {"camera",
         {{"alpha_deg", fov[0]},
          {"beta_deg", fov[1]},
          {"d_view", parse_number(add->distance, "--distance", "metres > 0",
                                  [](double v) { return v > 0.0; })},
          {"gamma_h", overlap[0]},
          {"gamma_v", overlap[1]}}},
        {"priority", parse_integer(add->priority, "--priority", -1'000'000'000, 1'000'000'000)},
        {"platform", add->platform.empty() ? json(nullptr) : json(add->platform)},
        {"deviation_threshold", parse_number(add->threshold, "--threshold", "a number in (0, 1)",
                                             [](double v) { return v > 0.0 && v < 1.0; })},
        {"horizon", parse_integer(add->horizon, "--horizon", 1, kMaxInt)},
    };
    const json t = c.api.post("/tasks", body);
    if (print_json(c, t)) return kExitOk;
    c.out << "task " << text(t, "id") << " '" << text(t, "name") << "' added on map '"
          << text(t, "map_id") << "' (platform " << platform_text(t) << ")\n";
    return kExitOk;
  });

  struct List {
    std::string map;
    bool deleted{false};
  };
  auto list = std::make_shared<List>();
  CLI::App* l = task->add_subcommand("list", "tasks, of every map or of one");
  l->add_option("--map", list->map, "only the tasks of this map")->type_name("MAP");
  l->add_flag("--deleted", list->deleted, "include deleted tasks");
  on_parsed(l, chosen, [list](Context& c) {
    Query q;
    if (!list->map.empty()) q.emplace_back("map", list->map);
    if (list->deleted) q.emplace_back("include_deleted", "1");
    const json tasks = c.api.get_all("/tasks", q, 100000);
    if (print_json(c, tasks)) return kExitOk;
    Table t({">ID", "NAME", "MAP", "PLATFORM", ">PRIORITY", "STATUS", ">VERTICES", "UPDATED"});
    for (const auto& task : items_of(tasks)) {
      const json* roi = find(task, "roi");
      t.add({text(task, "id"), text(task, "name"), text(task, "map_id"), platform_text(task),
             text(task, "priority"), find(task, "deleted_s") ? "deleted" : text(task, "status"),
             roi && roi->is_array() ? std::to_string(roi->size()) : "-",
             format_time(number(task, "updated_s"))});
    }
    t.print(c.out, "no tasks");
    return kExitOk;
  });

  auto show_id = std::make_shared<std::string>();
  CLI::App* s = task->add_subcommand("show", "one task: its definition and state");
  s->add_option("id", *show_id, "task id")->required()->type_name("ID");
  on_parsed(s, chosen, [show_id](Context& c) {
    const json t = c.api.get("/tasks/" + std::to_string(parse_id(*show_id, "ID")));
    if (!print_json(c, t)) print_task(c, t);
    return kExitOk;
  });

  auto rm_id = std::make_shared<std::string>();
  CLI::App* r = task->add_subcommand("rm", "delete a task (no longer offered; its history stays)");
  r->add_option("id", *rm_id, "task id")->required()->type_name("ID");
  on_parsed(r, chosen, [rm_id](Context& c) {
    const auto id = parse_id(*rm_id, "ID");
    const json answer = c.api.del("/tasks/" + std::to_string(id));
    if (c.json) {  // 204: nothing to print
      if (!answer.is_null()) print_json(c, answer);
      return kExitOk;
    }
    c.out << "task " << id << " deleted\n";
    return kExitOk;
  });
}

}  // namespace adit::cli_client::internal
