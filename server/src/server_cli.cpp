#include "adit/server/server_cli.hpp"

#include "adit/cli/options.hpp"
#include "adit/server/logging.hpp"
#include "adit/server/server_app.hpp"
#include "adit/server/server_config.hpp"

#include <exception>
#include <filesystem>
#include <string>
#include <vector>

namespace adit::server {

namespace {

// The flags that override keys of the configuration file (run and check-config).
struct Overrides {
  std::string db;
  int domain{0};
  std::string log_level;
  int port{0};
  std::string port_file;
  CLI::Option* db_option{nullptr};
  CLI::Option* port_option{nullptr};
  CLI::Option* port_file_option{nullptr};
  CLI::Option* domain_option{nullptr};
  CLI::Option* level_option{nullptr};

  void add_to(CLI::App& app) {
    db_option =
        app.add_option("--db", db, "SQLite database; overrides [database] path")->type_name("PATH");
    domain_option = app.add_option("--domain", domain, "DDS domain id; overrides [dds] domain")
                        ->check(cli::integer_in(0, wire::ParticipantConfig::kMaxDomainId))
                        ->default_str("")
                        ->type_name("N");
    level_option =
        app.add_option("--log-level", log_level, "lowest level logged; overrides [log] level")
            ->check(cli::one_of({"trace", "debug", "info", "warn", "error"}))
            ->type_name("LEVEL");
    port_option =
        app.add_option("--port", port, "HTTP API port (0: any free one); overrides [api] port")
            ->check(cli::integer_in(0, 65535))
            ->default_str("")
            ->type_name("N");
    port_file_option = app.add_option("--port-file", port_file,
                                      "write the HTTP API's port to this file once it listens")
                           ->type_name("PATH");
  }

  void apply(ServerConfig& c) const {
    if (db_option->count() > 0) {
      if (db.empty()) throw std::invalid_argument("--db: accepted: a file path (not empty)");
      c.database = db;
    }
    if (domain_option->count() > 0) c.dds.domain_id = domain;
    if (level_option->count() > 0) c.log.level = log_level_from_string(log_level);
    if (port_option->count() > 0) c.api.port = port;
    if (port_file_option->count() > 0) {
      if (port_file.empty()) throw std::invalid_argument("--port-file: accepted: a file path");
      c.api.port_file = port_file;
    }
  }
};

// The configuration of `file` (the defaults when empty) with the flags applied and every
// path made absolute (relative flags and defaults: from the working directory).
// Throws cli::UsageError naming what is wrong.
ServerConfig resolve(const std::string& file, const Overrides& overrides) {
  ServerConfig c;
  try {
    if (!file.empty()) c = load_server_config(file);
    overrides.apply(c);
    c.validate();
  } catch (const std::invalid_argument& e) {
    throw cli::UsageError(e.what());
  }
  c.database = std::filesystem::absolute(c.database);
  if (!c.log.file.empty()) c.log.file = std::filesystem::absolute(c.log.file);
  if (!c.api.port_file.empty()) c.api.port_file = std::filesystem::absolute(c.api.port_file);
  if (!c.dds.profile_file.empty()) {
    c.dds.profile_file = std::filesystem::absolute(c.dds.profile_file).string();
  }
  return c;
}

}  // namespace

int run_server_cli(std::span<const std::string> args, std::ostream& out, std::ostream& err) {
  try {
    const auto app = cli::make_app(
        "The Adit site server: keeps the maps, tasks and mission history in SQLite, allocates "
        "tasks to robots by traversable distance and dispatches them over Fast DDS "
        "(localhost-only profile by default) until SIGINT or SIGTERM.",
        "adit-server");
    app->footer(config_keys_help());

    std::string config_file;
    Overrides run_flags;
    CLI::App* run = app->add_subcommand("run", "run the server (the default command)");
    run->add_option("--config", config_file,
                    "site configuration (TOML, keys below); unset: the defaults")
        ->type_name("FILE");
    run_flags.add_to(*run);

    std::string check_file;
    Overrides check_flags;
    CLI::App* check = app->add_subcommand(
        "check-config", "print the resolved configuration of FILE (with the flags) as TOML");
    check->add_option("file", check_file, "site configuration (TOML)")
        ->required()
        ->type_name("FILE");
    check_flags.add_to(*check);
    std::string site_dir;
    std::string import_config;
    Overrides import_flags;
    CLI::App* import = app->add_subcommand(
        "import-site",
        "import DIR/site.json (its maps as new versions, then its tasks with their view plans) "
        "into the database; `adit-scenario generate` writes one for a simulated site");
    import->add_option("dir", site_dir, "folder holding site.json")->required()->type_name("DIR");
    import->add_option("--config", import_config, "site configuration (for its database)")
        ->type_name("FILE");
    import_flags.add_to(*import);
    app->require_subcommand(0, 1);

    // `adit-server --config x` is `adit-server run --config x`.
    std::vector<std::string> full(args.begin(), args.end());
    if (full.empty() ||
        (full.front().rfind('-', 0) == 0 && full.front() != "--help" && full.front() != "-h")) {
      full.insert(full.begin(), "run");
    }
    if (const auto rc = cli::parse(*app, full, out, err)) return *rc;

    if (check->parsed()) {
      out << to_toml(resolve(check_file, check_flags));
      return 0;
    }
    if (import->parsed()) {
      const ServerConfig c = resolve(import_config, import_flags);
      setup_logging(c.log);
      return import_site_into(c, site_dir, out);
    }
    const ServerConfig config = resolve(config_file, run_flags);
    const wire::ShutdownSignal shutdown;  // before the bus: SIGINT / SIGTERM end the loop
    return run_server(config, shutdown);
  } catch (const cli::UsageError& e) {
    err << "adit-server: " << e.what() << '\n';
    return cli::kUsageError;
  } catch (const std::exception& e) {
    err << "adit-server: " << e.what() << '\n';
    return cli::kRunError;
  }
}

}  // namespace adit::server
