#include "adit/agent/agent_cli.hpp"

#include "adit/agent/agent.hpp"
#include "adit/sim/scenario.hpp"
#include "adit/sim/simulated_robot.hpp"
#include "adit/sim/world.hpp"
#include "adit/wire/dds_bus.hpp"
#include "adit/wire/shutdown_signal.hpp"

#include <algorithm>
#include <cstdint>
#include <exception>
#include <map>
#include <memory>
#include <stdexcept>

namespace adit::agent {
namespace {

constexpr const char* kUsage =
    "usage: adit-agent --scenario DIR [--robot NAME] [--robot-id ID] [--domain N]\n"
    "                  [--mode adaptive|baseline] [--speed X] [--on-link-loss finish|hold]\n"
    "                  [--seed N] [--shm]\n";

}  // namespace

int run_agent_cli(std::span<const std::string> args, std::ostream& out, std::ostream& err) {
  std::map<std::string, std::string> opts;
  bool shm = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--shm") {
      shm = true;
    } else if (args[i].rfind("--", 0) == 0 && i + 1 < args.size()) {
      opts[args[i].substr(2)] = args[i + 1];
      ++i;
    } else {
      err << "adit-agent: unexpected argument '" << args[i] << "'\n" << kUsage;
      return 2;
    }
  }
  static const char* const kKnown[] = {"scenario", "robot", "robot-id",     "domain",
                                       "mode",     "speed", "on-link-loss", "seed"};
  for (const auto& [key, value] : opts) {
    if (std::find(std::begin(kKnown), std::end(kKnown), key) == std::end(kKnown)) {
      err << "adit-agent: unknown option '--" << key << "'\n" << kUsage;
      return 2;
    }
  }
  if (!opts.count("scenario")) {
    err << "adit-agent: --scenario is required\n" << kUsage;
    return 2;
  }
  try {
    const sim::Scenario scenario = sim::load_scenario(opts.at("scenario"));
    if (scenario.robots.empty()) throw std::invalid_argument("the scenario has no robot");
    const sim::ScenarioRobot* robot = &scenario.robots.front();
    if (opts.count("robot")) {
      robot = nullptr;
      for (const auto& r : scenario.robots) {
        if (r.name == opts.at("robot")) robot = &r;
      }
      if (robot == nullptr) {
        throw std::invalid_argument("--robot: no robot '" + opts.at("robot") + "' in the scenario");
      }
    }
    AgentConfig config;
    config.robot_id = opts.count("robot-id") ? opts.at("robot-id") : robot->name;
    if (opts.count("mode")) config.mode = agent_mode_from_string(opts.at("mode"));
    if (opts.count("on-link-loss")) {
      config.on_link_loss = link_loss_policy_from_string(opts.at("on-link-loss"));
    }
    if (opts.count("seed")) config.seed = std::stoull(opts.at("seed"));
    sim::SimulationConfig sim_config;
    sim_config.speed = opts.count("speed") ? std::stod(opts.at("speed")) : 1.0;
    sim_config.seed = config.seed;
    wire::ParticipantConfig participant;
    participant.domain_id = opts.count("domain") ? std::stoi(opts.at("domain")) : 0;
    participant.name = "adit-agent-" + config.robot_id;
    participant.shared_memory = shm;

    auto world = std::make_shared<const sim::World>(scenario.truth);
    sim::SimulatedRobot backend(world, robot->limits, robot->start, sim_config);
    wire::BusOptions bus_options;
    bus_options.name = participant.name;
    wire::DdsBus bus(participant, bus_options);
    Agent agent(bus, backend, config);

    const wire::ShutdownSignal shutdown;  // SIGINT / SIGTERM end the loop; DDS is torn down
    out << "adit-agent " << config.robot_id << ": " << to_string(config.mode) << " on '"
        << scenario.name << "', domain " << participant.domain_id << ", speed " << sim_config.speed
        << "x" << std::endl;
    agent.run([&] { return shutdown.requested(); });
    out << "adit-agent " << config.robot_id << ": stopped at t = " << backend.now() << " s"
        << std::endl;
    return 0;
  } catch (const std::exception& e) {
    err << "adit-agent: " << e.what() << '\n';
    return 1;
  }
}

}  // namespace adit::agent
