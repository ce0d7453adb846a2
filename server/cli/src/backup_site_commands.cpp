#include "adit/cli/options.hpp"
#include "adit/cli_client/table.hpp"
#include "commands.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>

namespace adit::cli_client::internal {

using nlohmann::json;

namespace {

constexpr std::string_view kSqliteHeader{"SQLite format 3\0", 16};

// A file descriptor closed on scope exit.
struct Fd {
  int fd{-1};
  ~Fd() {
    if (fd >= 0) close(fd);
  }
};

// POST /backup into FILE.partial, then FILE (never replacing one).
int backup(Context& c, const std::filesystem::path& file) {
  if (std::filesystem::exists(file)) {
    throw cli::UsageError("FILE: " + file.string() +
                          " exists; give a new file name (a backup never replaces a file)");
  }
  const std::filesystem::path partial = file.string() + ".partial";
  Fd out;
  out.fd = open(partial.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (out.fd < 0) {
    const int e = errno;
    throw cli::UsageError(
        "FILE: " + partial.string() + " cannot be created (" + std::strerror(e) + ")" +
        (e == EEXIST ? "; another backup is writing it, or one was cut short: remove it" : ""));
  }
  bool written = false;
  const auto remove_partial = [&] {
    if (!written) std::filesystem::remove(partial);
  };
  std::string head;
  std::uint64_t bytes = 0;
  try {
    bytes = c.api.post_download("/backup", [&](const char* data, std::size_t n) {
      if (head.size() < kSqliteHeader.size()) {
        head.append(data, std::min(n, kSqliteHeader.size() - head.size()));
      }
      for (std::size_t done = 0; done < n;) {
        const auto w = write(out.fd, data + done, n - done);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) {
          throw std::runtime_error(partial.string() + ": write failed (" + std::strerror(errno) +
                                   ")");
        }
        done += static_cast<std::size_t>(w);
      }
      return true;
    });
    if (head != kSqliteHeader) {
      throw BadAnswerError("the server's backup is not an SQLite database (" +
                           std::to_string(bytes) + " bytes); nothing written to " + file.string());
    }
    if (fsync(out.fd) != 0) {
      throw std::runtime_error(partial.string() + ": fsync failed (" + std::strerror(errno) + ")");
    }
    close(out.fd);
    out.fd = -1;
    // A hard link never replaces a file: a FILE made meanwhile makes this fail.
    std::error_code ec;
    std::filesystem::create_hard_link(partial, file, ec);
    if (ec) {
      throw std::runtime_error("cannot name the backup " + file.string() + " (" + ec.message() +
                               "); it was not kept");
    }
    written = true;
    std::filesystem::remove(partial);
  } catch (...) {
    remove_partial();
    throw;
  }
  if (c.json) {
    c.out << json{{"file", file.string()}, {"size_bytes", bytes}}.dump(2) << '\n';
  } else {
    c.out << "backup written to " << file.string() << " (" << format_bytes(bytes) << ")\n";
  }
  return kExitOk;
}

// ---- site import ------------------------------------------------------------------------

struct SiteMap {
  std::string id;
  std::filesystem::path file;
  std::string format;
  std::vector<json> tasks;  // as in site.json
};

[[noreturn]] void bad_site(const std::filesystem::path& file, const std::string& path,
                           const std::string& why) {
  throw cli::UsageError(file.string() + ": " + path + ": " + why);
}

// DIR/site.json checked whole (its shape; the tasks' values are the server's to check) before
// anything is sent (format in server/README.md).
std::vector<SiteMap> read_site(const std::filesystem::path& dir) {
  const std::filesystem::path file = dir / "site.json";
  std::ifstream in(file);
  if (!in) bad_site(file, "$", "cannot be read (a site folder holds site.json)");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::parse_error& e) {
    bad_site(file, "$", std::string("malformed JSON: ") + e.what());
  }
  if (!j.is_object()) bad_site(file, "$", "expected an object");
  if (j.value("format", json()) != "adit-site")
    bad_site(file, "$.format", "expected \"adit-site\"");
  if (j.value("version", json()) != 1) bad_site(file, "$.version", "unsupported; accepted: 1");
  const auto maps = j.find("maps");
  if (maps == j.end() || !maps->is_array()) bad_site(file, "$.maps", "expected an array");
  std::vector<SiteMap> out;
  std::set<std::string> ids;
  for (std::size_t i = 0; i < maps->size(); ++i) {
    const json& m = (*maps)[i];
    const std::string path = "$.maps[" + std::to_string(i) + "]";
    if (!m.is_object()) bad_site(file, path, "expected an object");
    SiteMap s;
    if (!m.contains("id") || !m["id"].is_string() || m["id"].get<std::string>().empty()) {
      bad_site(file, path + ".id", "expected a map id (a string, not empty)");
    }
    s.id = m["id"].get<std::string>();
    if (!ids.insert(s.id).second) bad_site(file, path + ".id", "'" + s.id + "' appears twice");
    if (!m.contains("file") || !m["file"].is_string()) {
      bad_site(file, path + ".file", "expected a file name relative to " + dir.string());
    }
    const std::filesystem::path relative(m["file"].get<std::string>());
    if (relative.empty() || relative.is_absolute()) {
      bad_site(file, path + ".file", "expected a file name relative to " + dir.string());
    }
    s.file = dir / relative;
    if (!std::filesystem::is_regular_file(s.file)) {
      bad_site(file, path + ".file", s.file.string() + " is not a file");
    }
    try {
      s.format = map_format(s.file, "");
    } catch (const cli::UsageError& e) {
      bad_site(file, path + ".file", e.what());
    }
    if (const auto t = m.find("tasks"); t != m.end() && !t->is_null()) {
      if (!t->is_array()) bad_site(file, path + ".tasks", "expected an array");
      for (std::size_t k = 0; k < t->size(); ++k) {
        const json& task = (*t)[k];
        const std::string tp = path + ".tasks[" + std::to_string(k) + "]";
        if (!task.is_object()) bad_site(file, tp, "expected an object");
        if (!task.contains("name") || !task["name"].is_string()) {
          bad_site(file, tp + ".name", "expected a string");
        }
        if (!task.contains("roi") || !task["roi"].is_array()) {
          bad_site(file, tp + ".roi", "expected an array of [x, y, z]");
        }
        s.tasks.push_back(task);
      }
    }
    out.push_back(std::move(s));
  }
  return out;
}

// The body of POST /tasks for a site.json task on map `map_id`: its fields as given (the
// server checks them as it checks site.json's), and the map.
json task_definition(const json& task, const std::string& map_id) {
  json body = {{"map", map_id}};
  for (const char* key :
       {"name", "roi", "camera", "priority", "platform", "deviation_threshold", "horizon"}) {
    if (const auto it = task.find(key); it != task.end()) body[key] = *it;
  }
  return body;
}

int site_import(Context& c, const std::filesystem::path& dir) {
  const auto maps = read_site(dir);
  json stored = {{"maps", json::array()}, {"tasks", json::array()}};
  const auto refused = [&](const std::string& entry, const ApiError& e) {
    std::string message = "site.json " + entry + ": " + e.message();
    return ApiError(e.status(), e.code(), message, e.field());
  };
  for (std::size_t i = 0; i < maps.size(); ++i) {
    const SiteMap& m = maps[i];
    json v;
    try {
      v = upload_map(c, m.file, m.id, m.format);
    } catch (const ApiError& e) {
      throw refused("$.maps[" + std::to_string(i) + "] ('" + m.id + "')", e);
    }
    if (!c.json) {
      c.out << "map '" << text(v, "map_id", m.id) << "' version " << text(v, "version")
            << " stored from " << m.file.filename().string() << '\n';
    }
    stored["maps"].push_back(std::move(v));
  }
  for (std::size_t i = 0; i < maps.size(); ++i) {
    for (std::size_t k = 0; k < maps[i].tasks.size(); ++k) {
      const json& task = maps[i].tasks[k];
      json t;
      try {
        t = c.api.post("/tasks", task_definition(task, maps[i].id));
      } catch (const ApiError& e) {
        throw refused("$.maps[" + std::to_string(i) + "].tasks[" + std::to_string(k) + "] ('" +
                          task.value("name", "") + "')",
                      e);
      }
      if (!c.json) {
        c.out << "task " << text(t, "id") << " '" << text(t, "name") << "' on map '" << maps[i].id
              << "' (platform " << text(t, "platform", "any") << ")\n";
      }
      stored["tasks"].push_back(std::move(t));
    }
  }
  if (c.json) c.out << stored.dump(2) << '\n';
  return kExitOk;
}

}  // namespace

void add_backup_site_commands(CLI::App& app, Action& chosen) {
  auto file = std::make_shared<std::string>();
  CLI::App* b =
      app.add_subcommand("backup",
                         "write a consistent copy of the server's database to FILE (written to "
                         "FILE.partial, then renamed; an existing FILE is never replaced)");
  b->add_option("file", *file, "the backup file to create")->required()->type_name("FILE");
  on_parsed(b, chosen, [file](Context& c) {
    if (file->empty()) throw cli::UsageError("FILE: expected a file name (not empty)");
    return backup(c, *file);
  });

  CLI::App* site = app.add_subcommand("site", "sites: load a site folder through the API");
  site->require_subcommand(0, 1);
  auto dir = std::make_shared<std::string>();
  CLI::App* imp = site->add_subcommand(
      "import",
      "read DIR/site.json (its maps and their tasks; `adit-scenario generate` writes "
      "one) and load it: every map uploaded as a new version, then every task added; "
      "the first refusal stops the import, naming the entry");
  imp->add_option("dir", *dir, "site folder holding site.json")->required()->type_name("DIR");
  on_parsed(imp, chosen, [dir](Context& c) { return site_import(c, *dir); });
}

}  // namespace adit::cli_client::internal
