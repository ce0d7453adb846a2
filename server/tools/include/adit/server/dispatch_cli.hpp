#pragma once

#include <ostream>
#include <span>
#include <string>

namespace adit::server {

/// The `adit-dispatch` command line (`args` without the program name; CLI11, `--help`):
///
///     adit-dispatch run --scenario DIR --out DIR [--label L] [--domain N] [--task NAME|K]
///                       [--robot NAME] [--robot-id ID] [--timeout S]
///     adit-dispatch compare SUMMARY.json... [--markdown FILE] [--json FILE] [--svg FILE]
///                           [--title TEXT] [--accept-within S]
///
/// `run` stands in for the server over Fast DDS (localhost-only profile). Before anything is
/// sent it refuses (status 2) an unknown robot or task, a task for another platform than the
/// robot's, and output files it cannot create in `<out>` (made when its parent exists). It
/// publishes the scenario's historical map, waits for the robot's agent (its RobotInfo; a
/// line after 5 s says none is there yet; another platform than the task's: status 1), assigns
/// the task (its global view plan over M_H), refreshes it every second and waits (at most S
/// seconds of host time in all) for the result and every progress sample; then writes
/// `<out>/<label>.csv` (per-tick measures), `<out>/<label>.json` (summary) and
/// `<out>/<label>-observed.bt` and prints the summary. SIGINT / SIGTERM end the waits: what
/// arrived is written all the same (status "interrupted") and the status is 128 + the signal.
/// Exit status 0 when the result arrived and no progress sample is missing, 1 otherwise, 2 on
/// a usage error. `compare` prints the summaries side by side, optionally writes them as
/// Markdown and JSON and the figure (comparison_svg, from the `<label>.csv` beside each
/// summary) as SVG, and with `--accept-within S` checks the acceptance (check_acceptance;
/// status 1 when not met). Errors go to `err`; never throws.
int run_dispatch_cli(std::span<const std::string> args, std::ostream& out, std::ostream& err);

}  // namespace adit::server
