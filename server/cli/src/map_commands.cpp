#include "adit/cli_client/args.hpp"
#include "adit/cli_client/table.hpp"
#include "commands.hpp"
#include "progress.hpp"

#include "adit/cli/options.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <memory>

namespace adit::cli_client::internal {

using nlohmann::json;

namespace {

const std::vector<std::string> kMapFormats = {"bt", "ot", "pcd", "ply", "obj"};

// "1.2 MiB" from a size_bytes field; "-" when absent.
std::string size_text(const json& v, std::string_view path) {
  const auto n = number(v, path);
  return n && *n >= 0 ? format_bytes(static_cast<std::uint64_t>(*n)) : "-";
}

std::string source_text(const json& v) {
  if (const json* m = find(v, "provenance.mission")) return "mission " + text(*m, "");
  return text(v, "provenance.imported_file", "-");
}

void print_version(Context& c, const json& v) {
  c.out << "map '" << text(v, "map_id") << "' version " << text(v, "version") << ": "
        << text(v, "format") << ", resolution " << format_metres(number(v, "resolution"), 2) << ", "
        << size_text(v, "size_bytes") << ", stored " << format_time(number(v, "created_s")) << '\n';
}

}  // namespace

std::string map_format(const std::filesystem::path& file, const std::string& format) {
  std::string f = format;
  if (f.empty()) {
    f = file.extension().string();
    if (!f.empty()) f.erase(0, 1);
    std::transform(f.begin(), f.end(), f.begin(),
                   [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
    if (f.empty()) {
      throw cli::UsageError("--format: " + file.string() +
                            " has no extension; give --format, one of " + cli::join(kMapFormats));
    }
  }
  if (std::find(kMapFormats.begin(), kMapFormats.end(), f) == kMapFormats.end()) {
    throw cli::UsageError(
        (format.empty() ? std::string("FILE: ") + file.string() + ": the extension '" + f + "'"
                        : "--format: '" + f + "'") +
        " is not a map format; accepted: " + cli::join(kMapFormats));
  }
  return f;
}

json upload_map(Context& c, const std::filesystem::path& file, const std::string& name,
                const std::string& format, const std::string& up, const std::string& scale) {
  UploadIndicator indicator(c.err, c.err_tty, name);
  Query query{{"name", name}, {"format", format}};
  if (!up.empty()) query.emplace_back("up", up);
  if (!scale.empty()) query.emplace_back("scale", scale);
  return c.api.upload("/maps", query, file, [&](std::uint64_t sent, std::uint64_t total) {
    indicator.sent(sent, total);
  });
}

void add_map_commands(CLI::App& app, Action& chosen) {
  CLI::App* map = app.add_subcommand("map",
                                     "maps: import a file as a new version, list, show "
                                     "the versions of one, the change between two");
  map->require_subcommand(0, 1);

  struct Import {
    std::string file;
    std::string name;
    std::string format;
    std::string up;
    std::string scale;
  };
  auto imp = std::make_shared<Import>();
  CLI::App* import = map->add_subcommand(
      "import",
      "upload FILE as the next version of map NAME (the server builds its pathway graphs and the "
      "change from the version before before it answers)");
  import->add_option("file", imp->file, "map file: .bt .ot .pcd .ply .obj")
      ->required()
      ->type_name("FILE");
  import->add_option("--name", imp->name, "map id (new, or the map to add a version to)")
      ->required()
      ->type_name("NAME");
  import->add_option("--format", imp->format, "file format; default: FILE's extension")
      ->check(cli::one_of(kMapFormats))
      ->type_name("FORMAT");
  import->add_option("--up", imp->up, "the file's up axis: z (default) or y (e.g. SubT meshes)")
      ->check(cli::one_of({"z", "y"}))
      ->type_name("AXIS");
  import
      ->add_option("--scale", imp->scale,
                   "metres per file unit: m (default), cm, mm or a number (the server checks it)")
      ->type_name("mm|cm|m|F");
  on_parsed(import, chosen, [imp](Context& c) {
    if (imp->name.empty()) throw cli::UsageError("--name: expected a map id (not empty)");
    const std::filesystem::path file(imp->file);
    if (!std::filesystem::is_regular_file(file)) {
      throw cli::UsageError("FILE: " + imp->file + " is not a readable file");
    }
    const std::string format = map_format(file, imp->format);
    const json v = upload_map(c, file, imp->name, format, imp->up, imp->scale);
    if (!print_json(c, v)) {
      print_version(c, v);
      if (const json* r = find(v, "import.summary")) c.out << "  read: " << text(*r, "") << '\n';
    }
    return kExitOk;
  });

  CLI::App* list = map->add_subcommand("list", "every map with its latest version");
  on_parsed(list, chosen, [](Context& c) {
    const json maps = c.api.get_all("/maps", {}, 100000);
    if (print_json(c, maps)) return kExitOk;
    Table t({"MAP", ">VERSION", "FORMAT", ">RESOLUTION", ">SIZE", "STORED"});
    for (const auto& m : items_of(maps)) {
      t.add({text(m, "map_id"), text(m, "latest.version"), text(m, "latest.format"),
             format_metres(number(m, "latest.resolution"), 2), size_text(m, "latest.size_bytes"),
             format_time(number(m, "latest.created_s"))});
    }
    t.print(c.out, "no maps");
    return kExitOk;
  });

  auto show_name = std::make_shared<std::string>();
  CLI::App* show = map->add_subcommand("show", "the versions of map NAME");
  show->add_option("name", *show_name, "map id")->required()->type_name("NAME");
  on_parsed(show, chosen, [show_name](Context& c) {
    const json versions =
        c.api.get_all("/maps/" + path_segment(*show_name) + "/versions", {}, 100000);
    if (print_json(c, versions)) return kExitOk;
    Table t({">VERSION", "FORMAT", ">RESOLUTION", ">SIZE", "SOURCE", "STORED"});
    for (const auto& v : items_of(versions)) {
      t.add({text(v, "version"), text(v, "format"), format_metres(number(v, "resolution"), 2),
             size_text(v, "size_bytes"), source_text(v), format_time(number(v, "created_s"))});
    }
    c.out << "map '" << *show_name << "'\n";
    t.print(c.out, "no versions");
    return kExitOk;
  });

  struct Diff {
    std::string name;
    std::string from;
    std::string to;
  };
  auto diff = std::make_shared<Diff>();
  CLI::App* d = map->add_subcommand(
      "diff",
      "the change of map NAME between two versions: voxels added, removed, changed and "
      "the regions where they lie");
  d->add_option("name", diff->name, "map id")->required()->type_name("NAME");
  d->add_option("--from", diff->from, "the older version")->required()->type_name("VERSION");
  d->add_option("--to", diff->to, "the newer version")->required()->type_name("VERSION");
  on_parsed(d, chosen, [diff](Context& c) {
    const auto from = parse_id(diff->from, "--from");
    const auto to = parse_id(diff->to, "--to");
    const json ch = c.api.get("/maps/" + path_segment(diff->name) + "/changes",
                              {{"from", std::to_string(from)}, {"to", std::to_string(to)}});
    if (print_json(c, ch)) return kExitOk;
    c.out << "map '" << text(ch, "map_id", diff->name) << "' version " << text(ch, "from_version")
          << " -> " << text(ch, "to_version") << ": " << text(ch, "added", "0") << " voxels added, "
          << text(ch, "removed", "0") << " removed, " << text(ch, "changed", "0") << " changed\n";
    Table t({">REGION", "MIN (m)", "MAX (m)"});
    std::size_t i = 0;
    if (const json* regions = find(ch, "regions"); regions != nullptr && regions->is_array()) {
      for (const auto& r : *regions) {
        t.add({std::to_string(++i), position_text(find(r, "min")), position_text(find(r, "max"))});
      }
    }
    t.print(c.out, "no changed region");
    return kExitOk;
  });
}

}  // namespace adit::cli_client::internal
