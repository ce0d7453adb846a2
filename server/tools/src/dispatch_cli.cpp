#include "adit/server/dispatch_cli.hpp"

#include "adit/cli/options.hpp"
#include "adit/mapping/occupancy_map.hpp"
#include "adit/server/comparison_figure.hpp"
#include "adit/server/dispatcher.hpp"
#include "adit/server/run_report.hpp"
#include "adit/server/view_planning.hpp"
#include "adit/sim/scenario.hpp"
#include "adit/wire/dds_bus.hpp"
#include "adit/wire/shutdown_signal.hpp"

#include <octomap/OcTree.h>

#include <cerrno>
#include <charconv>
#include <chrono>
#include <csignal>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace adit::server {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// After this long without the robot's agent, the dispatcher says so (and keeps waiting).
constexpr auto kAgentNotice = std::chrono::seconds(5);
/// Slice of every wait: SIGINT / SIGTERM are noticed within it.
constexpr auto kSlice = std::chrono::milliseconds(200);
/// Bounded wait for the observed map, which follows the result (it is larger).
constexpr auto kObservedMapWait = std::chrono::seconds(10);

struct RunOptions {
  std::string scenario;
  std::string out;
  std::string label;
  int domain{0};
  std::string task;
  std::string robot;
  std::string robot_id;
  int timeout_s{600};
};

struct CompareOptions {
  std::string markdown;
  std::string json;
  std::string svg;
  std::string title{"Adaptive vs baseline over the inspection"};
  double accept_within_s{0.0};
  bool accept{false};  // --accept-within given
};

std::string signal_name(int sig) { return sig == SIGINT ? "SIGINT" : "SIGTERM"; }

// The task named (or numbered) by --task; the first one when empty.
const sim::ScenarioTask& find_task(const sim::Scenario& s, const std::string& key) {
  if (key.empty()) return s.tasks.front();  // load_scenario: at least one
  std::vector<std::string> names;
  for (const auto& t : s.tasks) {
    if (t.name == key) return t;
    names.push_back(t.name);
  }
  std::size_t index = 0;
  const char* end = key.data() + key.size();
  if (const auto [ptr, ec] = std::from_chars(key.data(), end, index);
      ec == std::errc{} && ptr == end && index < s.tasks.size()) {
    return s.tasks[index];
  }
  throw cli::UsageError("--task: no task '" + key + "' in scenario '" + s.name +
                        "'; accepted: " + cli::join(names) + " (or an index 0.." +
                        std::to_string(s.tasks.size() - 1) + ")");
}

// The robot named by --robot; when empty, the first robot of the task's platform. A robot
// of another platform than the task's is refused.
const sim::ScenarioRobot& find_robot(const sim::Scenario& s, const sim::ScenarioTask& task,
                                     const std::string& name) {
  std::vector<std::string> names;
  std::vector<std::string> fitting;
  const sim::ScenarioRobot* found = nullptr;
  for (const auto& r : s.robots) {
    names.push_back(r.name);
    if (r.limits.kind == task.platform) fitting.push_back(r.name);
    if (r.name == name || (name.empty() && found == nullptr && r.limits.kind == task.platform)) {
      found = &r;
    }
  }
  const std::string platform(core::to_string(task.platform));
  if (found == nullptr && !name.empty()) {
    throw cli::UsageError("--robot: no robot '" + name + "' in scenario '" + s.name +
                          "'; accepted: " + cli::join(names));
  }
  const std::string fit = fitting.empty() ? "the scenario has no robot of that platform"
                                          : "its robots of that platform: " + cli::join(fitting);
  if (found == nullptr) {
    throw cli::UsageError("task '" + task.name + "' is for platform '" + platform + "'; " + fit);
  }
  if (found->limits.kind != task.platform) {
    throw cli::UsageError("--robot: task '" + task.name + "' is for platform '" + platform +
                          "', robot '" + found->name + "' is '" +
                          std::string(core::to_string(found->limits.kind)) + "'; " + fit);
  }
  return *found;
}

// Creates (truncates) every output file now, so that a bad --out or --label fails before
// the run rather than after it. The folder itself is created when its parent exists.
void prepare_outputs(const fs::path& dir, const std::vector<fs::path>& files) {
  std::error_code ec;
  if (!fs::is_directory(dir)) {
    fs::create_directory(dir, ec);
    if (ec) {
      throw cli::UsageError("--out: cannot create folder " + dir.string() + ": " + ec.message() +
                            " (its parent folder must exist)");
    }
  }
  for (const auto& f : files) {
    const std::ofstream probe(f, std::ios::binary | std::ios::trunc);
    if (!probe) {
      throw cli::UsageError("--out: cannot write " + f.string() + ": " + std::strerror(errno));
    }
  }
}

int run(const RunOptions& o, std::ostream& out, std::ostream& err) {
  const sim::Scenario scenario = sim::load_scenario(o.scenario);
  const sim::ScenarioTask& task = find_task(scenario, o.task);
  const sim::ScenarioRobot& robot = find_robot(scenario, task, o.robot);
  const std::size_t task_index = static_cast<std::size_t>(&task - scenario.tasks.data());
  const std::string robot_id = o.robot_id.empty() ? robot.name : o.robot_id;
  const std::string assignment_id = scenario.name + "-" + task.name + "-" + robot_id;
  const std::string label = o.label.empty() ? assignment_id : o.label;
  const fs::path dir = o.out;
  const fs::path csv = dir / (label + ".csv");
  const fs::path json = dir / (label + ".json");
  const fs::path observed_bt = dir / (label + "-observed.bt");

  const mapping::OccupancyMap historical(sim::read_historical_map(scenario.historical_map_path));
  const core::MapBlob map = historical.to_blob(scenario.name, 1);
  core::Assignment a = plan_assignment(historical, task.roi, task.camera, robot.limits);
  a.robot_id = robot_id;
  a.assignment_id = assignment_id;
  a.epoch = 1;
  a.task_id = static_cast<std::int64_t>(task_index) + 1;
  a.task_name = task.name;
  a.map_id = map.map_id;
  a.map_version = map.version;
  prepare_outputs(dir, {csv, json, observed_bt});

  wire::ParticipantConfig participant;
  participant.domain_id = o.domain;
  participant.name = "adit-dispatch";
  wire::BusOptions bus_options;
  bus_options.name = participant.name;
  const wire::ShutdownSignal shutdown;  // before the bus: SIGINT / SIGTERM end the waits
  wire::DdsBus bus(participant, bus_options);
  Dispatcher dispatcher(bus);
  dispatcher.publish_map(map);

  const auto start = Clock::now();
  const auto deadline = start + std::chrono::seconds(o.timeout_s);
  const auto running = [&] { return !shutdown.requested() && Clock::now() < deadline; };

  // The robot's agent first (its latched RobotInfo): its platform must be the task's.
  std::optional<core::RobotInfo> info;
  bool noticed = false;
  while (!info) {
    info = dispatcher.wait_for_robot(robot_id, kSlice);
    if (info) break;
    if (!noticed && Clock::now() - start >= kAgentNotice) {  // before giving up, whatever the load
      noticed = true;
      out << "adit-dispatch: no agent for robot '" << robot_id << "' seen on domain " << o.domain
          << " after " << kAgentNotice.count() << " s; start it with the same domain: adit-agent"
          << " --scenario " << o.scenario << " --robot " << robot.name
          << (robot_id != robot.name ? " --robot-id " + robot_id : std::string{}) << " --domain "
          << o.domain << " (waiting up to " << o.timeout_s << " s)" << std::endl;
    }
    if (!running()) break;
  }
  bool assigned = false;
  bool done = false;
  std::string refused;  // why the agent got no assignment
  if (info && info->limits.kind != task.platform) {
    refused = "the agent of robot '" + robot_id + "' announces platform '" +
              std::string(core::to_string(info->limits.kind)) + "'; task '" + task.name +
              "' is for platform '" + std::string(core::to_string(task.platform)) +
              "': not assigned";
    err << "adit-dispatch: " << refused << "\n";
  } else if (info) {
    out << "adit-dispatch: agent of " << robot_id << " is here ("
        << core::to_string(info->limits.kind) << ", " << info->software_version << ")" << std::endl;
    dispatcher.assign(a);
    assigned = true;
    out << "adit-dispatch: assigned '" << a.assignment_id << "' (" << a.view_plan.size()
        << " view poses) to " << a.robot_id << " on domain " << participant.domain_id << std::endl;
    auto last_refresh = Clock::now();
    bool progressing = false;
    while (!done && running()) {
      done = dispatcher.wait_for_all_progress(a.assignment_id, kSlice);
      if (!progressing && dispatcher.check(a.assignment_id).received > 0) {
        progressing = true;
        out << "adit-dispatch: progress from " << robot_id << " arriving" << std::endl;
      }
      if (!done && Clock::now() - last_refresh >= std::chrono::seconds(1)) {
        dispatcher.refresh();  // the agent's link lease, about once a second
        last_refresh = Clock::now();
      }
    }
    const auto map_deadline = Clock::now() + kObservedMapWait;
    while (done && !shutdown.requested() && Clock::now() < map_deadline &&
           !dispatcher.wait_for_observed_map(a.assignment_id, kSlice)) {
    }
  } else if (!shutdown.requested()) {
    err << "adit-dispatch: no agent for robot '" << robot_id << "' on domain " << o.domain
        << " within " << o.timeout_s << " s\n";
  }

  AssignmentRecord record;
  record.assignment = a;
  if (assigned) record = dispatcher.record(a.assignment_id);
  const SequenceCheck check = assigned ? dispatcher.check(a.assignment_id) : SequenceCheck{};
  if (record.observed_map && record.observed_map->format == "bt") {
    const core::MapBlob& m = *record.observed_map;
    std::ofstream bt(observed_bt, std::ios::binary);
    bt.write(reinterpret_cast<const char*>(m.bytes.data()),
             static_cast<std::streamsize>(m.bytes.size()));
    bt.flush();
    if (!bt) throw std::runtime_error("cannot write " + observed_bt.string());
    out << "observed map: " << m.map_id << " v" << m.version << ", " << m.bytes.size()
        << " bytes -> " << observed_bt.string() << "\n";
  } else {
    fs::remove(observed_bt);  // created empty by prepare_outputs
    if (record.observed_map) {
      out << "observed map: in format '" << record.observed_map->format
          << "', not saved (accepted: bt)\n";
    } else {
      out << "observed map: not received\n";
    }
  }
  write_progress_csv(csv, record);
  RunSummary summary = summarize(label, record);
  if (shutdown.requested() && !record.result) {
    summary.status = "interrupted";
    summary.reason =
        "interrupted by " + signal_name(shutdown.signal_number()) + " before the result";
  }
  if (!refused.empty()) summary.reason = refused;
  write_summary_json(json, summary);
  out << comparison_table({summary});
  out << "progress: " << check.received << " samples, " << check.missing << " missing, "
      << check.duplicates << " duplicates, " << check.seq_jumps << " seq jumps, final sample "
      << (check.final_received ? "received" : "MISSING") << "\n";
  out << "wire: " << wire::describe_rejections(bus.stats()) << "\n";
  out << "wrote " << csv.string() << " and " << json.string() << "\n";
  if (record.result && !record.result->reason.empty()) {
    out << "reason: " << record.result->reason << "\n";
  }
  if (shutdown.requested()) {
    err << "adit-dispatch: interrupted by " << signal_name(shutdown.signal_number())
        << "; the report holds what arrived until then\n";
    return 128 + shutdown.signal_number();
  }
  if (!info || !refused.empty()) return cli::kRunError;
  if (!record.result) {
    err << "adit-dispatch: no result within the timeout\n";
    return cli::kRunError;
  }
  return check.complete() ? 0 : cli::kRunError;
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file << text;
  file.flush();
  if (!file) throw std::runtime_error("cannot write " + path.string());
}

int run_compare(const std::vector<std::string>& files, const CompareOptions& o, std::ostream& out,
                std::ostream& err) {
  std::vector<RunSummary> runs;
  for (const auto& file : files) runs.push_back(read_summary_json(file));
  std::optional<Acceptance> acceptance;
  if (o.accept) {
    if (runs.size() < 2) {
      throw cli::UsageError("--accept-within: needs two summaries or more (adaptive first); got " +
                            std::to_string(runs.size()));
    }
    if (!(o.accept_within_s > 0.0)) throw cli::UsageError("--accept-within: must be > 0 s");
    acceptance = check_acceptance(runs, o.accept_within_s);
  }
  out << comparison_table(runs);
  if (acceptance) out << "acceptance: " << acceptance->verdict << "\n";
  if (!o.markdown.empty()) write_text(o.markdown, comparison_markdown(runs, acceptance));
  if (!o.json.empty()) write_text(o.json, comparison_json(runs, acceptance));
  if (!o.svg.empty()) {
    std::vector<ComparedRun> compared;
    for (std::size_t i = 0; i < runs.size(); ++i) {
      const fs::path csv = fs::path(files[i]).replace_extension(".csv");
      compared.push_back({runs[i], read_progress_csv(csv)});
    }
    write_text(o.svg, comparison_svg(compared, o.title));
  }
  for (const auto* file : {&o.markdown, &o.json, &o.svg}) {
    if (!file->empty()) out << "wrote " << *file << "\n";
  }
  if (acceptance && !acceptance->met) {
    err << "adit-dispatch: acceptance not met: " << acceptance->verdict << "\n";
    return cli::kRunError;
  }
  return 0;
}

}  // namespace

int run_dispatch_cli(std::span<const std::string> args, std::ostream& out, std::ostream& err) {
  RunOptions o;
  std::vector<std::string> summaries;
  CompareOptions compare;
  try {
    const auto app = cli::make_app(
        "The stand-in for adit-server over Fast DDS (localhost-only profile).", "adit-dispatch");
    app->require_subcommand(1);
    CLI::App* run_cmd = app->add_subcommand(
        "run", "Assign one task of a scenario to a robot's agent and report the run.");
    run_cmd->footer(
        "Publishes the scenario's historical map, waits for the robot's agent (its platform must "
        "be the task's), assigns the task (its global view plan) and waits for the result and "
        "every progress sample; then writes <out>/<label>.csv (per-tick measures), "
        "<out>/<label>.json (summary) and <out>/<label>-observed.bt (the map the robot observed) "
        "and prints the summary. SIGINT / SIGTERM end the wait: the report then holds what "
        "arrived until then.\nExit status: 0 when the result arrived and no progress sample is "
        "missing, 1 otherwise, 2 for a usage error, 128 + the signal number after SIGINT / "
        "SIGTERM.");
    run_cmd->add_option("--scenario", o.scenario, "scenario folder (adit-scenario generate)")
        ->required()
        ->type_name("DIR");
    run_cmd->add_option("--out", o.out, "output folder (created if its parent exists)")
        ->required()
        ->type_name("DIR");
    run_cmd->add_option("--label", o.label, "output file name stem; default: the assignment id")
        ->type_name("L");
    run_cmd->add_option("--domain", o.domain, "DDS domain id (the agent's)")
        ->check(cli::integer_in(0, wire::ParticipantConfig::kMaxDomainId))
        ->type_name("N");
    run_cmd
        ->add_option("--task", o.task,
                     "the scenario's task, by name or index; default: its first task")
        ->type_name("NAME|K");
    run_cmd
        ->add_option("--robot", o.robot,
                     "the scenario's robot to assign it to (its platform must be the task's); "
                     "default: the first robot of the task's platform")
        ->type_name("NAME");
    run_cmd->add_option("--robot-id", o.robot_id, "robot id on the wire; default: the robot's name")
        ->type_name("ID");
    run_cmd
        ->add_option("--timeout", o.timeout_s, "host seconds to wait for the agent and the result")
        ->check(cli::integer_in(1, 86400))
        ->type_name("S");
    CLI::App* compare_cmd = app->add_subcommand(
        "compare", "Print run summaries (adit-dispatch run's JSON) side by side.");
    compare_cmd->footer(
        "Prints the summaries as a table; --markdown and --json write it to a file, --svg the "
        "figure over the inspection (viewing distance vs d_view, Gamma_s vs Gamma_t, utility) "
        "from the progress CSV beside each summary (<label>.csv, as run writes it). With "
        "--accept-within the first run must stay below its error threshold within S s of "
        "inspection and no other run ever (the paper's comparison: adaptive first, then "
        "baseline).\nExit status: 0, or 1 when a file cannot be read or written or the "
        "acceptance is not met, 2 for a usage error.");
    compare_cmd->add_option("summaries", summaries, "summary files")
        ->required()
        ->type_name("SUMMARY.json");
    compare_cmd->add_option("--markdown", compare.markdown, "write the table as Markdown")
        ->type_name("FILE");
    compare_cmd->add_option("--json", compare.json, "write the summaries and verdict as JSON")
        ->type_name("FILE");
    compare_cmd->add_option("--svg", compare.svg, "write the figure as a self-contained SVG")
        ->type_name("FILE");
    compare_cmd->add_option("--title", compare.title, "the figure's title")->type_name("TEXT");
    CLI::Option* accept =
        compare_cmd
            ->add_option("--accept-within", compare.accept_within_s,
                         "check the acceptance: the first run settles within S s, the others never")
            ->check(cli::number_in(0.0, 3600.0))
            ->type_name("S");
    if (const auto rc = cli::parse(*app, args, out, err)) return *rc;
    compare.accept = accept->count() > 0;

    if (compare_cmd->parsed()) return run_compare(summaries, compare, out, err);
    return run(o, out, err);
  } catch (const cli::UsageError& e) {
    err << "adit-dispatch: " << e.what() << '\n';
    return cli::kUsageError;
  } catch (const std::exception& e) {
    err << "adit-dispatch: " << e.what() << '\n';
    return cli::kRunError;
  }
}

}  // namespace adit::server
