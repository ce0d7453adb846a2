#pragma once

// adit-server's configuration: a TOML file (toml++) whose every key is optional; the defaults
// run out of the box on loopback (localhost-only DDS profile, domain 0, ./adit.db).
//
//   [database]   path
//   [dds]        profile, domain, interface, discovery_servers, shm, profile_file,
//                profile_name, announce_ms, lease_ms, heartbeat_ms
//   [fleet]      lease_s, refresh_s
//   [allocation] objective, route_end, priority_weight, search_iterations, seed
//   [log]        level, file
//   [[schedules]] name, every, map, tasks        (one table per recurring mission)
//
// config_keys_help() says what each key means, accepts and defaults to. Relative paths in a
// file are taken from the file's folder. Unknown sections and keys are refused.

#include "adit/core/allocation.hpp"
#include "adit/wire/participant_config.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace adit::server {

/// Lowest level of the messages logged.
enum class LogLevel { kTrace, kDebug, kInfo, kWarn, kError };

/// "trace", "debug", "info", "warn", "error".
[[nodiscard]] std::string_view to_string(LogLevel level);
/// Parses a level name; throws std::invalid_argument listing the accepted names.
[[nodiscard]] LogLevel log_level_from_string(std::string_view name);

/// How the server treats its robots, in seconds.
struct FleetConfig {
  double lease_s{3.0};    ///< silence after which a robot loses its task; > refresh_s
  double refresh_s{1.0};  ///< period of re-publishing the open assignments; > 0
};

/// Where the log goes.
struct LogConfig {
  LogLevel level{LogLevel::kInfo};
  std::filesystem::path file;  ///< appended to besides stderr; empty: stderr only
};

/// A recurring mission. `every` is kept as written: server/schedule.hpp parses it.
struct ScheduleConfig {
  std::string name;                    ///< unique among the schedules; not empty
  std::string every;                   ///< the recurrence spec, e.g. "every 8 h"; not empty
  std::string map_id;                  ///< the map whose tasks are inspected; not empty
  std::vector<std::int64_t> task_ids;  ///< > 0, distinct; empty: every active task of the map
};

/// Everything adit-server reads at start. Plain value; `validate()` checks it.
struct ServerConfig {
  ServerConfig();

  std::filesystem::path database{"adit.db"};  ///< SQLite file, created when absent
  wire::ParticipantConfig dds;                ///< local profile, domain 0, name "adit-server"
  FleetConfig fleet;
  /// The policy keys of core::allocate: objective, route_end, priority_weight,
  /// search_iterations, seed (the other fields keep their defaults).
  core::AllocationOptions allocation;
  LogConfig log;
  std::vector<ScheduleConfig> schedules;

  /// Throws std::invalid_argument naming the key (as `[section] key`), the value and what is
  /// accepted, for the first bad value found.
  void validate() const;
};

/// Reads a configuration from TOML `text`; `source` names it in messages ("site.toml:12: ...")
/// and relative paths are taken from `base_dir`. Throws std::invalid_argument for a TOML
/// syntax error, an unknown section or key (listing the accepted ones) or a bad value (naming
/// the key, the value and what is accepted), each with its line.
[[nodiscard]] ServerConfig parse_server_config(std::string_view text, const std::string& source,
                                               const std::filesystem::path& base_dir);

/// Reads the TOML file `file` (relative paths in it taken from its folder). Throws
/// std::invalid_argument like parse_server_config, or when the file cannot be read.
[[nodiscard]] ServerConfig load_server_config(const std::filesystem::path& file);

/// The configuration as TOML, every key set (parse_server_config reads it back the same).
[[nodiscard]] std::string to_toml(const ServerConfig& config);

/// One line for the log: database, DDS profile and domain, fleet timings, allocation policy,
/// log level, number of schedules.
[[nodiscard]] std::string summary(const ServerConfig& config);

/// Every section and key: what it means, what it accepts and its default (for --help).
[[nodiscard]] std::string config_keys_help();

}  // namespace adit::server
