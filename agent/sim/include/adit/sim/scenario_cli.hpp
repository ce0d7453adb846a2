#pragma once

#include <ostream>
#include <span>
#include <string>

namespace adit::sim {

/// The `adit-scenario` command line: `list`, `generate <name> <out-dir> [--seed N]`,
/// `check <dir>`. `args` excludes the program name. Returns the exit status (0 ok, 1 failed,
/// 2 usage error) after printing results to `out` and errors to `err`; never throws.
int run_scenario_cli(std::span<const std::string> args, std::ostream& out, std::ostream& err);

}  // namespace adit::sim
