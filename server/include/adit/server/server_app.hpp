#pragma once

// The adit-server process around the library: configuration in, database and DDS bus opened,
// the site coordinated until SIGINT / SIGTERM.

#include "adit/server/coordinator.hpp"
#include "adit/server/server_config.hpp"
#include "adit/wire/shutdown_signal.hpp"

#include <filesystem>
#include <ostream>

namespace adit::server {

/// Runs the server with `config` (validated here) until `shutdown` is requested: installs the
/// log (setup_logging), opens the SQLite database and the DDS bus, logs "adit-server ready"
/// with the resolved configuration and stores a "server.start" event; on the signal stores
/// "server.stop", closes the bus (deleting its participant) and the database, and returns 0.
/// Throws std::invalid_argument for a bad configuration, storage::StorageError when the
/// database cannot be used and std::runtime_error when Fast DDS refuses the participant.
int run_server(const ServerConfig& config, const wire::ShutdownSignal& shutdown);

/// Imports `dir`/site.json into the configuration's database (Site::import_site) and prints
/// what was imported to `out`; returns 0, or 1 with the reason on `out` when the import was
/// refused (nothing stored). Throws std::invalid_argument for a bad site folder or file.
int import_site_into(const ServerConfig& config, const std::filesystem::path& dir,
                     std::ostream& out);

/// The Coordinator's options from the configuration: [fleet] lease_s and refresh_s, and the
/// [allocation] policy.
[[nodiscard]] CoordinatorOptions coordinator_options(const ServerConfig& config);

}  // namespace adit::server
