#include "adit/agent/agent_cli.hpp"

#include "adit/agent/agent.hpp"
#include "adit/cli/options.hpp"
#include "adit/sim/scenario.hpp"
#include "adit/sim/simulated_robot.hpp"
#include "adit/sim/world.hpp"
#include "adit/wire/dds_bus.hpp"
#include "adit/wire/shutdown_signal.hpp"

#include <csignal>
#include <cstdint>
#include <exception>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace adit::agent {

int run_agent_cli(std::span<const std::string> args, std::ostream& out, std::ostream& err) {
  const AgentConfig defaults;
  std::string scenario_dir;
  std::string robot_name;
  std::string robot_id;
  int domain = 0;
  std::string mode(to_string(defaults.mode));
  std::string on_link_loss(to_string(defaults.on_link_loss));
  double speed = 1.0;
  std::uint64_t seed = defaults.seed;
  bool shm = false;
  try {
    const auto app = cli::make_app(
        "One robot's agent over Fast DDS (localhost-only profile) on the built-in simulator, "
        "until SIGINT or SIGTERM.",
        "adit-agent");
    app->add_option("--scenario", scenario_dir, "scenario folder (adit-scenario generate)")
        ->required()
        ->type_name("DIR");
    app->add_option("--robot", robot_name,
                    "the scenario's robot to simulate (its limits and start pose); default: the "
                    "scenario's first robot")
        ->type_name("NAME");
    app->add_option("--robot-id", robot_id, "robot id on the wire; default: the robot's name")
        ->type_name("ID");
    app->add_option("--domain", domain, "DDS domain id (the dispatcher's)")
        ->check(cli::integer_in(0, wire::ParticipantConfig::kMaxDomainId))
        ->type_name("N");
    app->add_option("--mode", mode, "plan tracked while inspecting")
        ->check(cli::one_of({std::string(to_string(AgentMode::kAdaptive)),
                             std::string(to_string(AgentMode::kBaseline))}))
        ->type_name("MODE");
    app->add_option("--speed", speed,
                    "simulated seconds per real second (0: as fast as the CPU allows)")
        ->check(cli::number_in(0.0, std::numeric_limits<double>::infinity()))
        ->type_name("X");
    app->add_option("--on-link-loss", on_link_loss, "what to do mid-task while the link is lost")
        ->check(cli::one_of({std::string(to_string(LinkLossPolicy::kFinish)),
                             std::string(to_string(LinkLossPolicy::kHold))}))
        ->type_name("POLICY");
    app->add_option("--seed", seed, "seeds the tour search, the route planner and the simulator")
        ->check(cli::integer_in(0, std::numeric_limits<std::uint32_t>::max()))
        ->type_name("N");
    app->add_flag("--shm", shm, "add Fast DDS's shared-memory transport");
    if (const auto rc = cli::parse(*app, args, out, err)) return *rc;

    const sim::Scenario scenario = sim::load_scenario(scenario_dir);
    const sim::ScenarioRobot* robot = &scenario.robots.front();  // load_scenario: at least one
    if (!robot_name.empty()) {
      robot = nullptr;
      std::vector<std::string> names;
      for (const auto& r : scenario.robots) {
        if (r.name == robot_name) robot = &r;
        names.push_back(r.name);
      }
      if (robot == nullptr) {
        throw cli::UsageError("--robot: no robot '" + robot_name + "' in scenario '" +
                              scenario.name + "'; accepted: " + cli::join(names));
      }
    }
    AgentConfig config;
    config.robot_id = robot_id.empty() ? robot->name : robot_id;
    config.mode = agent_mode_from_string(mode);
    config.on_link_loss = link_loss_policy_from_string(on_link_loss);
    config.seed = seed;
    sim::SimulationConfig sim_config;
    sim_config.speed = speed;
    sim_config.seed = config.seed;
    scenario.sensors.apply(sim_config.camera);
    wire::ParticipantConfig participant;
    participant.domain_id = domain;
    participant.name = "adit-agent-" + config.robot_id;
    participant.shared_memory = shm;

    auto world = std::make_shared<const sim::World>(scenario.truth);
    sim::SimulatedRobot backend(world, robot->limits, robot->start, sim_config);
    wire::BusOptions bus_options;
    bus_options.name = participant.name;
    const wire::ShutdownSignal shutdown;  // before the bus: SIGINT / SIGTERM end the loop
    wire::DdsBus bus(participant, bus_options);
    Agent agent(bus, backend, config);

    out << "adit-agent " << config.robot_id << ": " << to_string(config.mode) << " on '"
        << scenario.name << "', domain " << participant.domain_id << ", speed " << sim_config.speed
        << "x" << std::endl;
    agent.run([&] { return shutdown.requested(); });
    out << "adit-agent " << config.robot_id << ": stopped at t = " << backend.now() << " s"
        << (shutdown.signal_number() == SIGINT    ? " (SIGINT)"
            : shutdown.signal_number() == SIGTERM ? " (SIGTERM)"
                                                  : "")
        << std::endl;
    return 0;
  } catch (const cli::UsageError& e) {
    err << "adit-agent: " << e.what() << '\n';
    return cli::kUsageError;
  } catch (const std::exception& e) {
    err << "adit-agent: " << e.what() << '\n';
    return cli::kRunError;
  }
}

}  // namespace adit::agent
