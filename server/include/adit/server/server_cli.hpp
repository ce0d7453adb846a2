#pragma once

#include <ostream>
#include <span>
#include <string>

namespace adit::server {

/// The `adit-server` command line (`args` without the program name; CLI11, `--help` explains
/// every option and every key of the configuration file):
///
///     adit-server [run] [--config FILE] [--db PATH] [--domain N] [--log-level LEVEL]
///     adit-server check-config FILE [--db PATH] [--domain N] [--log-level LEVEL]
///
/// `run` (the default) reads the configuration (the defaults without --config), lets the
/// flags override its keys and runs the server (run_server) until SIGINT / SIGTERM: status 0
/// after a clean stop, 1 when the database or DDS cannot be used. `check-config` prints the
/// resolved configuration as TOML: status 0. A bad flag or configuration (naming the key, its
/// line, the value and what is accepted) prints the error to `err`: status 2. Never throws.
int run_server_cli(std::span<const std::string> args, std::ostream& out, std::ostream& err);

}  // namespace adit::server
