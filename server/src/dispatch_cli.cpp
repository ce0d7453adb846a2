#include "adit/server/dispatch_cli.hpp"

#include "adit/mapping/occupancy_map.hpp"
#include "adit/server/dispatcher.hpp"
#include "adit/server/run_report.hpp"
#include "adit/sim/scenario.hpp"
#include "adit/wire/dds_bus.hpp"

#include <algorithm>
#include <chrono>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <stdexcept>
#include <thread>
#include <vector>

namespace adit::server {
namespace {

constexpr const char* kUsage =
    "usage: adit-dispatch run --scenario DIR --out DIR [--label L] [--domain N] [--task K]\n"
    "                         [--robot NAME] [--robot-id ID] [--timeout S]\n"
    "       adit-dispatch compare SUMMARY.json...\n";

std::vector<std::uint8_t> read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

int run(const std::map<std::string, std::string>& opts, std::ostream& out, std::ostream& err) {
  for (const char* required : {"scenario", "out"}) {
    if (!opts.count(required)) {
      err << "adit-dispatch: --" << required << " is required\n" << kUsage;
      return 2;
    }
  }
  const auto get = [&](const char* key, const std::string& fallback) {
    return opts.count(key) ? opts.at(key) : fallback;
  };
  const sim::Scenario scenario = sim::load_scenario(opts.at("scenario"));
  const std::size_t task_index = std::stoul(get("task", "0"));
  if (task_index >= scenario.tasks.size()) {
    throw std::invalid_argument("--task: the scenario has " +
                                std::to_string(scenario.tasks.size()) + " task(s)");
  }
  if (scenario.robots.empty()) throw std::invalid_argument("the scenario has no robot");
  const sim::ScenarioRobot* robot = &scenario.robots.front();
  for (const auto& r : scenario.robots) {
    if (r.name == get("robot", robot->name)) robot = &r;
  }
  const sim::ScenarioTask& task = scenario.tasks[task_index];
  const auto historical = mapping::OccupancyMap::from_bytes(read_file(scenario.historical_map_path),
                                                            mapping::MapFormat::kBt);
  const core::MapBlob map = historical.to_blob(scenario.name, 1);

  core::Assignment a = plan_assignment(historical, task.roi, task.camera, robot->limits);
  a.robot_id = get("robot-id", robot->name);
  a.assignment_id = scenario.name + "-" + task.name + "-" + a.robot_id;
  a.epoch = 1;
  a.task_id = static_cast<std::int64_t>(task_index) + 1;
  a.task_name = task.name;
  a.map_id = map.map_id;
  a.map_version = map.version;

  wire::ParticipantConfig participant;
  participant.domain_id = std::stoi(get("domain", "0"));
  participant.name = "adit-dispatch";
  wire::BusOptions bus_options;
  bus_options.name = participant.name;
  wire::DdsBus bus(participant, bus_options);
  Dispatcher dispatcher(bus);
  dispatcher.publish_map(map);
  dispatcher.assign(a);
  out << "adit-dispatch: assigned '" << a.assignment_id << "' (" << a.view_plan.size()
      << " view poses) to " << a.robot_id << " on domain " << participant.domain_id << std::endl;

  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::seconds(std::stoi(get("timeout", "600")));
  bool done = false;
  while (!done && std::chrono::steady_clock::now() < deadline) {
    done = dispatcher.wait_for_all_progress(a.assignment_id, std::chrono::seconds(1));
    if (!done) dispatcher.refresh();  // the agent's link lease, about once a second
  }
  // The observed map follows the result (it is larger); bounded wait.
  if (done) (void)dispatcher.wait_for_observed_map(a.assignment_id, std::chrono::seconds(10));
  const AssignmentRecord record = dispatcher.record(a.assignment_id);
  const SequenceCheck check = dispatcher.check(a.assignment_id);
  const std::string label = get("label", a.assignment_id);
  const std::filesystem::path dir = opts.at("out");
  std::filesystem::create_directories(dir);
  if (record.observed_map) {
    const core::MapBlob& m = *record.observed_map;
    const std::filesystem::path file = dir / (label + "-observed." + m.format);
    std::ofstream bt(file, std::ios::binary);
    bt.write(reinterpret_cast<const char*>(m.bytes.data()),
             static_cast<std::streamsize>(m.bytes.size()));
    bt.flush();
    if (!bt) throw std::runtime_error("cannot write " + file.string());
    out << "observed map: " << m.map_id << " v" << m.version << ", " << m.bytes.size()
        << " bytes -> " << file.string() << "\n";
  } else {
    out << "observed map: not received\n";
  }
  write_progress_csv(dir / (label + ".csv"), record);
  const RunSummary summary = summarize(label, record);
  write_summary_json(dir / (label + ".json"), summary);
  out << comparison_table({summary});
  out << "progress: " << check.received << " samples, " << check.missing << " missing, "
      << check.duplicates << " duplicates, " << check.seq_jumps << " seq jumps, final sample "
      << (check.final_received ? "received" : "MISSING") << "\n";
  out << "wire: " << wire::describe_rejections(bus.stats()) << "\n";
  if (!record.result) {
    err << "adit-dispatch: no result within the timeout\n";
    return 1;
  }
  if (!record.result->reason.empty()) out << "reason: " << record.result->reason << "\n";
  return check.complete() ? 0 : 1;
}

}  // namespace

int run_dispatch_cli(std::span<const std::string> args, std::ostream& out, std::ostream& err) {
  if (args.empty()) {
    err << kUsage;
    return 2;
  }
  try {
    if (args[0] == "compare") {
      std::vector<RunSummary> runs;
      for (std::size_t i = 1; i < args.size(); ++i) runs.push_back(read_summary_json(args[i]));
      if (runs.empty()) {
        err << "adit-dispatch compare: no summary given\n" << kUsage;
        return 2;
      }
      out << comparison_table(runs);
      return 0;
    }
    if (args[0] != "run") {
      err << "adit-dispatch: unknown command '" << args[0] << "'\n" << kUsage;
      return 2;
    }
    std::map<std::string, std::string> opts;
    static const char* const kKnown[] = {"scenario", "out",   "label",    "domain",
                                         "task",     "robot", "robot-id", "timeout"};
    for (std::size_t i = 1; i < args.size(); i += 2) {
      const std::string key = args[i].rfind("--", 0) == 0 ? args[i].substr(2) : std::string{};
      if (key.empty() || i + 1 >= args.size() ||
          std::find(std::begin(kKnown), std::end(kKnown), key) == std::end(kKnown)) {
        err << "adit-dispatch: bad argument '" << args[i] << "'\n" << kUsage;
        return 2;
      }
      opts[key] = args[i + 1];
    }
    return run(opts, out, err);
  } catch (const std::exception& e) {
    err << "adit-dispatch: " << e.what() << '\n';
    return 1;
  }
}

}  // namespace adit::server
