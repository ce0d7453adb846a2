// `adit report mission ID --out DIR`: the server's mission report (GET
// /api/v1/missions/{id}/report, one self-contained HTML page) written to DIR/mission-ID.html.

#include "adit/cli/options.hpp"
#include "adit/cli_client/args.hpp"
#include "commands.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <system_error>

namespace adit::cli_client::internal {

using nlohmann::json;

namespace {

struct MissionReport {
  std::string id;
  std::string out;
};

// Writes `page` to `file` via FILE.partial renamed when complete (a cut-short write leaves
// no half report under the final name).
void write_file(const std::filesystem::path& file, const std::string& page) {
  const std::filesystem::path partial = file.string() + ".partial";
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    if (!out) {
      throw std::runtime_error(partial.string() + ": cannot be created (" + std::strerror(errno) +
                               ")");
    }
    out.write(page.data(), static_cast<std::streamsize>(page.size()));
    out.close();
    if (!out) {
      std::filesystem::remove(partial);
      throw std::runtime_error(partial.string() + ": write failed");
    }
  }
  std::error_code ec;
  std::filesystem::rename(partial, file, ec);
  if (ec) {
    std::filesystem::remove(partial);
    throw std::runtime_error("cannot name the report " + file.string() + " (" + ec.message() + ")");
  }
}

int report_mission(Context& c, const MissionReport& r) {
  const std::int64_t id = parse_id(r.id, "ID");
  if (r.out.empty()) throw cli::UsageError("--out: expected a folder (not empty)");
  const std::filesystem::path dir(r.out);
  std::error_code ec;
  if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec)) {
    throw cli::UsageError("--out: '" + r.out + "' is not a folder; expected a folder to write " +
                          "mission-" + std::to_string(id) + ".html in (made when absent)");
  }
  // Asked before the folder is made: an unknown mission leaves nothing behind.
  const std::string page =
      c.api.get_text("/missions/" + std::to_string(id) + "/report", "text/html");
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    throw cli::UsageError("--out: '" + r.out + "' cannot be made (" + ec.message() + ")");
  }
  const std::filesystem::path file = dir / ("mission-" + std::to_string(id) + ".html");
  write_file(file, page);
  if (c.json) {
    c.out << json{{"file", file.string()}, {"size_bytes", page.size()}}.dump(2) << '\n';
  } else {
    c.out << file.string() << '\n';
  }
  return kExitOk;
}

}  // namespace

void add_report_command(CLI::App& app, Action& chosen) {
  CLI::App* report = app.add_subcommand("report", "reports made by the server from its database");
  auto mission = std::make_shared<MissionReport>();
  CLI::App* m = report->add_subcommand(
      "mission",
      "the report of mission ID: one self-contained HTML file (map, paths, time series, "
      "tasks, robots, events, trend; opens offline), written to DIR/mission-ID.html; prints "
      "its path");
  m->add_option("id", mission->id, "mission id")->required()->type_name("ID");
  m->add_option("--out", mission->out, "folder to write mission-ID.html in (made when absent)")
      ->required()
      ->type_name("DIR");
  on_parsed(m, chosen, [mission](Context& c) { return report_mission(c, *mission); });
}

}  // namespace adit::cli_client::internal
