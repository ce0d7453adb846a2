#pragma once

#include <ostream>
#include <span>
#include <string>

namespace adit::agent {

/// The `adit-agent` command line (`args` without the program name):
///
///     adit-agent --scenario DIR [--robot NAME] [--robot-id ID] [--domain N]
///                [--mode adaptive|baseline] [--speed X] [--on-link-loss finish|hold]
///                [--seed N] [--shm]
///
/// Runs one agent over Fast DDS (localhost-only profile, domain N) on the built-in simulator
/// in the scenario's true world, from the scenario robot's start pose, at X times real time
/// (0: as fast as the CPU allows), until SIGINT or SIGTERM. Returns the exit status (0 after
/// a clean stop, 1 on a failure, 2 on a usage error); errors go to `err`; never throws.
int run_agent_cli(std::span<const std::string> args, std::ostream& out, std::ostream& err);

}  // namespace adit::agent
