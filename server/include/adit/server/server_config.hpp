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
//   [api]        bind, port, token, token_env, max_body_bytes, max_upload_bytes, threads
//   [[webhooks]] url, secret, secret_env, events, max_attempts, backoff_s, timeout_s
//
// config_keys_help() says what each key means, accepts and defaults to. Relative paths in a
// file are taken from the file's folder. Unknown sections and keys are refused.

#include "adit/core/allocation.hpp"
#include "adit/wire/participant_config.hpp"

#include <cstddef>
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

/// The HTTP API's listener and limits. A bind beyond loopback needs a token.
struct ApiConfig {
  std::string bind{"127.0.0.1"};  ///< an IPv4 or IPv6 address, or "localhost"
  int port{8470};                 ///< 0..65535; 0: any free port
  std::string token;              ///< the bearer token every request needs; empty: none
  std::string token_env;          ///< the environment variable `token` was read from, if any
  std::size_t max_body_bytes{std::size_t{1} << 20U};      ///< largest JSON body; >= 1
  std::size_t max_upload_bytes{std::size_t{512} << 20U};  ///< largest map upload; >= 1
  int threads{
      32};  ///< request threads, 1..256 (a live event stream or a kept-alive client holds one)
  /// Where the port is written once the API listens (adit-server --port-file; not a TOML
  /// key): how a script that asked for port 0 learns the one given.
  std::filesystem::path port_file;
};

/// The event types a webhook gets when its configuration names none.
[[nodiscard]] const std::vector<std::string>& default_webhook_events();

/// A webhook: the events of `events` POSTed to `url`, signed with `secret` (webhooks.hpp).
struct WebhookConfig {
  std::string url;                                            ///< http://host[:port]/path
  std::string secret;                                         ///< HMAC-SHA256 key; not empty
  std::string secret_env;                                     ///< the variable `secret` came from
  std::vector<std::string> events{default_webhook_events()};  ///< event types; not empty
  int max_attempts{5};                                        ///< tries per event, 1..100
  double backoff_s{0.5};  ///< wait after the first failed try, doubled after each; >= 0
  double timeout_s{2.0};  ///< connect and read timeout of each try, s; > 0

  /// Throws std::invalid_argument naming the key (`[[webhooks]] url`, ...), the value and
  /// what is accepted: url (webhooks.hpp parse_http_url), a secret, known distinct event
  /// types, max_attempts 1..100, backoff_s 0..3600, timeout_s in (0, 600].
  void validate() const;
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
  ApiConfig api;
  std::vector<WebhookConfig> webhooks;

  /// Throws std::invalid_argument naming the key (as `[section] key`), the value and what is
  /// accepted, for the first bad value found; also for an `api.bind` beyond loopback with no
  /// token.
  void validate() const;
};

/// Reads a configuration from TOML `text`; `source` names it in messages ("site.toml:12: ...")
/// and relative paths are taken from `base_dir`. `token_env` and `secret_env` are read from
/// the environment now (unset or empty: refused). Throws std::invalid_argument for a TOML
/// syntax error, an unknown section or key (listing the accepted ones) or a bad value (naming
/// the key, the value and what is accepted), each with its line.
[[nodiscard]] ServerConfig parse_server_config(std::string_view text, const std::string& source,
                                               const std::filesystem::path& base_dir);

/// Reads the TOML file `file` (relative paths in it taken from its folder). Throws
/// std::invalid_argument like parse_server_config, or when the file cannot be read.
[[nodiscard]] ServerConfig load_server_config(const std::filesystem::path& file);

/// The configuration as TOML, every key set (parse_server_config reads it back the same). A
/// token or secret read from the environment is written as its variable's name; one given in
/// the file is written as it is.
[[nodiscard]] std::string to_toml(const ServerConfig& config);

/// One line for the log: database, DDS profile and domain, fleet timings, allocation policy,
/// log level, number of schedules, API address and limits, webhook URLs and events. Never a
/// token or secret (only whether one is set).
[[nodiscard]] std::string summary(const ServerConfig& config);

/// Every section and key: what it means, what it accepts and its default (for --help).
[[nodiscard]] std::string config_keys_help();

}  // namespace adit::server
