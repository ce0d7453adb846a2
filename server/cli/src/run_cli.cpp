#include "adit/cli_client/run_cli.hpp"

#include "adit/cli/options.hpp"
#include "adit/cli_client/api_client.hpp"
#include "adit/cli_client/args.hpp"
#include "commands.hpp"

#include <unistd.h>

#include <cstdlib>
#include <exception>
#include <iostream>
#include <vector>

namespace adit::cli_client {

namespace {

constexpr const char* kFooter = R"(Environment:
  ADIT_SERVER  the server URL when --server is not given (else http://127.0.0.1:8470)
  ADIT_TOKEN   the bearer token when --token is not given

Exit status:
  0  done
  1  the server refused the request (4xx: its code, message and the field it names are
     printed), or a local failure the message names
  2  usage error: a bad command, option or value (the message names it)
  3  the server cannot be reached (no connection, or no answer within --timeout)
  4  unauthorized (401): no token, or a wrong one
  5  server error (5xx), or an answer that is not the API's)";

std::string env_or(const char* name, std::string fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? std::string(v) : fallback;
}

void print_api_error(const ApiError& e, std::ostream& err) {
  const int status = e.status();
  const char* what = status == 401  ? "unauthorized"
                     : status < 500 ? "the server refused the request"
                                    : "server error";
  err << "adit: " << what << " (" << status << " " << e.code() << "): " << e.message() << '\n';
  if (!e.field().empty()) err << "  field: " << e.field() << '\n';
  if (status == 401) err << "  give the site's token with --token or ADIT_TOKEN\n";
}

// "adit map: expected a command: import, list, show, diff" for a group given alone.
int missing_command(const CLI::App& app, std::ostream& err) {
  const CLI::App* at = &app;
  std::string command = app.get_name();
  while (!at->get_subcommands().empty()) {
    at = at->get_subcommands().front();
    command += " " + at->get_name();
  }
  std::vector<std::string> names;
  for (const CLI::App* sub : at->get_subcommands({})) names.push_back(sub->get_name());
  err << command << ": expected a command: " << cli::join(names) << "\n"
      << "run '" << command << " --help' for the commands\n";
  return kExitUsage;
}

}  // namespace

int run_cli(std::span<const std::string> args, std::ostream& out, std::ostream& err) {
  try {
    const auto app = cli::make_app(
        "The Adit operator command: maps, tasks, robots, missions, live status, mission "
        "history, mission reports and backups of an adit-server, over its REST API (/api/v1).",
        "adit");
    app->footer(kFooter);
    app->fallthrough();  // the global options may follow the command too

    ApiOptions api;
    api.server = env_or("ADIT_SERVER", api.server);
    api.token = env_or("ADIT_TOKEN", "");
    std::string timeout = "60";
    bool json = false;
    app->add_option("--server", api.server,
                    "adit-server's URL (http://HOST[:PORT]); default: $ADIT_SERVER, else "
                    "http://127.0.0.1:8470")
        ->type_name("URL")
        ->default_str("");
    app->add_option("--token", api.token, "bearer token; default: $ADIT_TOKEN")
        ->type_name("TOKEN")
        ->default_str("");
    app->add_flag("--json", json, "print the server's JSON as is (for scripts)");
    app->add_option("--timeout", timeout,
                    "seconds to wait for a connection and for each answer (> 0)")
        ->type_name("S");
    app->require_subcommand(0, 1);

    internal::Action chosen;
    internal::add_map_commands(*app, chosen);
    internal::add_task_commands(*app, chosen);
    internal::add_fleet_commands(*app, chosen);
    internal::add_status_command(*app, chosen);
    internal::add_history_commands(*app, chosen);
    internal::add_backup_site_commands(*app, chosen);
    internal::add_report_command(*app, chosen);

    if (const auto rc = cli::parse(*app, args, out, err)) return *rc;
    if (!chosen) return missing_command(*app, err);
    api.timeout_s = parse_number(timeout, "--timeout", "seconds > 0",
                                 [](double v) { return v > 0.0 && v <= 86400.0; });
    ApiClient client = [&] {
      try {
        return ApiClient(api);
      } catch (const std::invalid_argument& e) {
        throw cli::UsageError(e.what());
      }
    }();
    internal::Context context{client,
                              out,
                              err,
                              json,
                              &out == &std::cout && isatty(STDOUT_FILENO) == 1,
                              &err == &std::cerr && isatty(STDERR_FILENO) == 1,
                              api.timeout_s};
    return chosen(context);
  } catch (const ApiError& e) {
    print_api_error(e, err);
    return e.exit_status();
  } catch (const UnreachableError& e) {
    err << "adit: " << e.what() << '\n';
    return kExitUnreachable;
  } catch (const BadAnswerError& e) {
    err << "adit: " << e.what() << '\n';
    return kExitServerError;
  } catch (const std::invalid_argument& e) {  // cli::UsageError among them
    err << "adit: " << e.what() << '\n';
    return kExitUsage;
  } catch (const std::exception& e) {
    err << "adit: " << e.what() << '\n';
    return kExitRefused;
  }
}

}  // namespace adit::cli_client
