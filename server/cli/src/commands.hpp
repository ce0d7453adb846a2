#pragma once

// The `adit` commands (internal): each group adds its subcommands to the CLI11 tree and, when
// one is parsed, sets the action run_cli runs with the Context.

#include "adit/cli_client/api_client.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace adit::cli_client::internal {

/// What a command runs with.
struct Context {
  ApiClient& api;
  std::ostream& out;
  std::ostream& err;
  bool json{false};        ///< --json: the server's JSON as is
  bool out_tty{false};     ///< out is a terminal: live redraws
  bool err_tty{false};     ///< err is a terminal: progress bars
  double timeout_s{60.0};  ///< --timeout, s
};

/// The parsed command, run after parsing; returns the exit status.
using Action = std::function<int(Context&)>;

/// Adds `map import|list|show|diff`.
void add_map_commands(CLI::App& app, Action& chosen);
/// Adds `task add|list|show|rm`.
void add_task_commands(CLI::App& app, Action& chosen);
/// Adds `robot list|pause|resume|abort|home` and `mission start|list|show|cancel|watch`.
void add_fleet_commands(CLI::App& app, Action& chosen);
/// Adds `mission watch ID` to the `mission` group (mission_watch.cpp).
void add_mission_watch(CLI::App& mission, Action& chosen);
/// Adds `status [--watch]`.
void add_status_command(CLI::App& app, Action& chosen);
/// Adds `history task|robot|near|box`.
void add_history_commands(CLI::App& app, Action& chosen);
/// Adds `backup FILE` and `site import DIR`.
void add_backup_site_commands(CLI::App& app, Action& chosen);
/// Adds `report mission ID --out DIR`.
void add_report_command(CLI::App& app, Action& chosen);

/// The format of a map file: `format` when given, else its extension (lower case). Throws
/// cli::UsageError when neither is one of bt, ot, pcd, ply, obj.
std::string map_format(const std::filesystem::path& file, const std::string& format);
/// POST /maps?name=NAME&format=FORMAT[&up=UP][&scale=SCALE] (empty: not sent) with the file's
/// bytes (an indicator when err is a terminal); the stored MapVersion with its `import` report.
nlohmann::json upload_map(Context& c, const std::filesystem::path& file, const std::string& name,
                          const std::string& format, const std::string& up = "",
                          const std::string& scale = "");

/// Columns and cells of a robot in `robot list` and `status`.
std::vector<std::string> robot_columns();
std::vector<std::string> robot_cells(const nlohmann::json& robot);
/// "1,2,3" of an array of task ids; "-" when not one.
std::string task_ids_text(const nlohmann::json& ids);

/// Sets `chosen` to `action` when `sub` is parsed.
void on_parsed(CLI::App* sub, Action& chosen, Action action);

// ---- JSON of the API ------------------------------------------------------------------------

/// The value at a dotted path ("latest.version"); nullptr when absent or null.
const nlohmann::json* find(const nlohmann::json& j, std::string_view path);
/// A string, number or bool at `path` as text; `fallback` when absent or null.
std::string text(const nlohmann::json& j, std::string_view path, std::string fallback = "-");
/// A number at `path`; nullopt when absent, null or not a number.
std::optional<double> number(const nlohmann::json& j, std::string_view path);
/// text() of the first of `paths` present; `fallback` when none is.
std::string text_any(const nlohmann::json& j, std::initializer_list<std::string_view> paths,
                     std::string fallback = "-");
/// number() of the first of `paths` present.
std::optional<double> number_any(const nlohmann::json& j,
                                 std::initializer_list<std::string_view> paths);
/// find() of the first of `paths` present.
const nlohmann::json* find_any(const nlohmann::json& j,
                               std::initializer_list<std::string_view> paths);
/// The items of a list answer {items, next} (throws BadAnswerError when it is not one).
const nlohmann::json& items_of(const nlohmann::json& list);
/// Prints `j` as the server gave it (indented) when --json; returns whether it did.
bool print_json(Context& c, const nlohmann::json& j);
/// "x, y, z" of a position [x, y, z] (m, 2 decimals); "-" when not one.
std::string position_text(const nlohmann::json* p);
/// The position of a pose {x, y, z, yaw} or [x, y, z]; "-" when neither.
std::string pose_text(const nlohmann::json* pose);

}  // namespace adit::cli_client::internal
