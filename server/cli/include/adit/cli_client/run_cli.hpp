#pragma once

#include <ostream>
#include <span>
#include <string>

namespace adit::cli_client {

/// The `adit` operator command over adit-server's REST API (`args` without the program name;
/// CLI11, `adit --help` lists the commands, each has `--help`):
///
///     adit [--server URL] [--token T] [--json] [--timeout S] COMMAND ...
///     map import|list|show|diff, task add|list|show|rm, robot list|pause|resume|abort|home,
///     mission start|list|show|cancel, status [--watch], history task|robot|near|box,
///     backup FILE, site import DIR
///
/// Readable tables on `out` (or the server's JSON with --json), errors on `err`. The exit
/// status (kExit*, api_client.hpp): 0 done, 1 refused (4xx: code, message and field
/// printed), 2 usage error, 3 server unreachable, 4 unauthorized, 5 server error. Progress
/// bars and live redraws only when `err` / `out` is the process's std::cerr / std::cout on a
/// terminal. Never throws.
int run_cli(std::span<const std::string> args, std::ostream& out, std::ostream& err);

/// Ends a running `status --watch` as SIGINT / SIGTERM do (async-signal-safe; for tests).
void interrupt();

}  // namespace adit::cli_client
