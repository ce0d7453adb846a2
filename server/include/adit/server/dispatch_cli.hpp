#pragma once

#include <ostream>
#include <span>
#include <string>

namespace adit::server {

/// The `adit-dispatch` command line (`args` without the program name):
///
///     adit-dispatch run --scenario DIR --out DIR [--label L] [--domain N] [--task K]
///                       [--robot NAME] [--robot-id ID] [--timeout S]
///     adit-dispatch compare SUMMARY.json...
///
/// `run` stands in for the server over Fast DDS (localhost-only profile): publishes the
/// scenario's historical map and an assignment for task K (its global view plan over M_H)
/// to the robot, refreshes it every second, and waits (at most S seconds of host time) for
/// the result and every progress sample; then writes `<out>/<label>.csv` (per-tick measures)
/// and `<out>/<label>.json` (summary) and prints the summary. Exit status 0 when the result
/// arrived and no progress sample is missing, 1 otherwise, 2 on a usage error.
/// `compare` prints the summaries side by side. Errors go to `err`; never throws.
int run_dispatch_cli(std::span<const std::string> args, std::ostream& out, std::ostream& err);

}  // namespace adit::server
