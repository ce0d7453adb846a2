// Routes of the site's maps and tasks: /api/v1/maps, /api/v1/sites, /api/v1/tasks.

#include "api_routes_internal.hpp"

#include <algorithm>
#include <array>
#include <filesystem>
#include <system_error>

namespace adit::server::api {

namespace {

// Formats Site::import_map recognises by a file's extension.
constexpr std::array<const char*, 5> kMapFormats{"pcd", "ply", "obj", "bt", "ot"};

// Removes a file when it goes out of scope.
struct RemoveOnExit {
  std::filesystem::path path;
  ~RemoveOnExit() {
    std::error_code ec;
    std::filesystem::remove(path, ec);
  }
};

storage::MapVersionInfo latest_or_404(const ApiContext& ctx, const std::string& map_id,
                                      const std::string& field) {
  auto latest = ctx.store.latest_map_version(map_id);
  if (!latest) throw ApiError::not_found("map '" + map_id + "' is not known", field);
  return std::move(*latest);
}

// The import report of a map upload (mapping::ImportReport) as its JSON.
json report_json(const mapping::ImportReport& r) {
  json dropped = json::array();
  for (const mapping::DroppedPoints& d : r.dropped) {
    dropped.push_back({{"reason", d.reason}, {"count", d.count}});
  }
  json extent = nullptr;
  if (r.extent) {
    extent = {{"min", {r.extent->min.x(), r.extent->min.y(), r.extent->min.z()}},
              {"max", {r.extent->max.x(), r.extent->max.y(), r.extent->max.z()}}};
  }
  return {{"format", r.format},
          {"up", std::string(mapping::to_string(r.options.up))},
          {"scale", r.options.scale},
          {"points_read", r.points_read},
          {"triangles_read", r.triangles_read},
          {"points_used", r.points_used},
          {"dropped", dropped},
          {"extent", extent},
          {"summary", r.summary()}};
}

// An optional query parameter parsed by `parse`; 400 naming it when `parse` refuses it.
template <typename Parse>
auto query_option(const ApiRequest& req, const char* name, Parse parse,
                  decltype(parse(std::string_view{})) fallback) {
  const auto value = req.query_value(name);
  if (!value) return fallback;
  try {
    return parse(*value);
  } catch (const std::invalid_argument& e) {
    throw ApiError::bad_request(std::string(name) + ": " + e.what(), name);
  }
}

json map_summary(const ApiContext& ctx, const std::string& map_id) {
  const auto latest = ctx.store.latest_map_version(map_id);
  return {{"map_id", map_id}, {"latest", latest ? json_of(*latest) : json(nullptr)}};
}

// The field of a task body a TaskDefinition::validate message names ("TaskDefinition.roi:
// ..." -> "roi"); empty when none.
std::string task_field_of(const std::string& message) {
  const std::string prefix = "TaskDefinition.";
  const auto at = message.find(prefix);
  if (at == std::string::npos) return "";
  const auto begin = at + prefix.size();
  auto end = begin;
  while (end < message.size() &&
         (std::islower(static_cast<unsigned char>(message[end])) || message[end] == '_')) {
    ++end;
  }
  const std::string member = message.substr(begin, end - begin);
  return member == "map_id" ? "map" : member;
}

// A task body (TaskDefinition with its `map`), checked whole.
TaskDefinition task_body(const ApiRequest& req) {
  const json body = req.json_body();
  try {
    return task_definition_of(body_reader(), body, "$", "");
  } catch (const JsonFieldError& e) {
    if (e.path() != "$") throw;
    throw ApiError::bad_request(e.what(), task_field_of(e.what()));
  }
}

// A task's stored record; 404 naming `id` when absent (or deleted, unless `deleted_too`).
storage::TaskRecord task_or_404(const ApiContext& ctx, std::int64_t id, bool deleted_too) {
  auto task = ctx.store.task(id);
  if (!task || (!deleted_too && task->deleted_s)) {
    throw ApiError::not_found(
        "task " + std::to_string(id) + (task ? " is deleted" : " is not known"), "id");
  }
  return std::move(*task);
}

// Site results for a task body: kNotFound names the map (the task was looked up before),
// kConflict the ROI (no allowed platform gets a view pose on it).
template <typename T>
T take_task_result(storage::Result<T> result) {
  const std::string field = result.outcome == storage::Outcome::kNotFound ? "map" : "roi";
  return take(std::move(result), field);
}

void add_maps(HttpApi& api, const Context& ctx) {
  api.route("GET", "/api/v1/maps", [ctx](const ApiRequest& req) {
    ApiResponse r;
    r.text = page_json(ctx->store.maps(req.page()),
                       [&](const std::string& id) { return map_summary(*ctx, id); });
    return r;
  });

  api.route(
      "POST", "/api/v1/maps",
      [ctx](const ApiRequest& req) {
        const auto name = req.query_value("name");
        if (!name || name->empty()) {
          throw ApiError::bad_request("name: the map id is required (?name=MAP)", "name");
        }
        if (core::parse_observed_map_id(*name)) {
          throw ApiError::bad_request(
              "name: '" + *name + "' is an observed map's id (robots store those)", "name");
        }
        const auto format = req.query_value("format");
        std::string accepted;
        for (const char* f : kMapFormats)
          accepted += (accepted.empty() ? "" : ", ") + std::string(f);
        if (!format || std::none_of(kMapFormats.begin(), kMapFormats.end(),
                                    [&](const char* f) { return *format == f; })) {
          throw ApiError::bad_request(
              "format: " +
                  (format ? "'" + *format + "' is not accepted" : std::string("required")) +
                  "; expected the file's extension: " + accepted,
              "format");
        }
        mapping::ImportOptions options;
        options.up = query_option(req, "up", mapping::parse_up_axis, mapping::UpAxis::kZ);
        options.scale = query_option(req, "scale", mapping::parse_scale, 1.0);
        // The upload's file renamed with its extension, by which import_map reads it.
        RemoveOnExit file{req.body_file.string() + "." + *format};
        std::filesystem::rename(req.body_file, file.path);
        storage::Result<storage::MapVersionInfo> imported;
        mapping::ImportReport report;
        try {
          imported = ctx->site.import_map(file.path, *name, req.actor, options, &report);
        } catch (const std::invalid_argument& e) {
          throw ApiError::bad_request(
              "body: the uploaded ." + *format + " file was not imported: " + e.what(), "body");
        }
        json body = json_of(take(std::move(imported), "name"));
        body["import"] = report_json(report);
        return ApiResponse::created(std::move(body));
      },
      RouteOptions{.upload = true, .open = false});

  api.route("GET", "/api/v1/maps/{map}", [ctx](const ApiRequest& req) {
    const std::string& map_id = req.param("map");
    const auto latest = latest_or_404(*ctx, map_id, "map");
    const auto versions = all_of<storage::MapVersionInfo>(
        [&](storage::Page p) { return ctx->store.map_versions(map_id, p); });
    ApiResponse r;
    r.body = {{"map_id", map_id}, {"latest", json_of(latest)}, {"versions_count", versions.size()}};
    return r;
  });

  api.route("GET", "/api/v1/maps/{map}/versions", [ctx](const ApiRequest& req) {
    const std::string& map_id = req.param("map");
    static_cast<void>(latest_or_404(*ctx, map_id, "map"));
    ApiResponse r;
    r.text = page_json(ctx->store.map_versions(map_id, req.page()),
                       [](const storage::MapVersionInfo& v) { return json_of(v); });
    return r;
  });

  api.route("GET", "/api/v1/maps/{map}/versions/{v}", [ctx](const ApiRequest& req) {
    const std::string& map_id = req.param("map");
    const std::int64_t version = req.id_param("v");
    const auto latest = latest_or_404(*ctx, map_id, "map");
    if (static_cast<std::uint64_t>(version) <= latest.version) {
      const auto versions = all_of<storage::MapVersionInfo>(
          [&](storage::Page p) { return ctx->store.map_versions(map_id, p); });
      for (const auto& v : versions) {
        if (v.version == static_cast<std::uint64_t>(version)) {
          ApiResponse r;
          r.body = json_of(v);
          return r;
        }
      }
    }
    throw ApiError::not_found("map '" + map_id + "' has no version " + std::to_string(version),
                              "v");
  });

  api.route("GET", "/api/v1/maps/{map}/changes", [ctx](const ApiRequest& req) {
    const std::string& map_id = req.param("map");
    const auto from = req.id_query("from");
    const auto to = req.id_query("to");
    if (!from) throw ApiError::bad_request("from: the older version is required", "from");
    if (!to) throw ApiError::bad_request("to: the newer version is required", "to");
    if (*from >= *to) {
      throw ApiError::bad_request("to: must be above from (" + std::to_string(*from) + ")", "to");
    }
    static_cast<void>(latest_or_404(*ctx, map_id, "map"));
    const auto change = ctx->store.map_change(map_id, static_cast<std::uint64_t>(*from),
                                              static_cast<std::uint64_t>(*to));
    if (!change) {
      throw ApiError::not_found("no change of map '" + map_id + "' from version " +
                                std::to_string(*from) + " to " + std::to_string(*to) +
                                " is stored (versions of different resolution, or absent)");
    }
    ApiResponse r;
    r.body = json_of(*change);
    return r;
  });

  api.route("POST", "/api/v1/sites", [ctx](const ApiRequest& req) {
    const json body = object_body(req, {"dir"});
    const std::filesystem::path dir = required_text(body, "dir");
    if (!dir.is_absolute()) {
      throw ApiError::bad_request(
          "dir: '" + dir.string() + "' is not an absolute path (a folder on the server's machine)",
          "dir");
    }
    if (!std::filesystem::is_directory(dir)) {
      throw ApiError::bad_request("dir: '" + dir.string() + "' is not a folder", "dir");
    }
    storage::Result<SiteImport> imported;
    try {
      imported = ctx->site.import_site(dir, req.actor);
    } catch (const std::invalid_argument& e) {
      throw ApiError::bad_request(std::string("dir: ") + e.what(), "dir");
    }
    const SiteImport site = take(std::move(imported), "dir");
    json maps = json::array();
    for (const auto& m : site.maps) maps.push_back(json_of(m));
    return ApiResponse::created({{"maps", maps}, {"task_ids", site.task_ids}});
  });
}

void add_tasks(HttpApi& api, const Context& ctx) {
  api.route("GET", "/api/v1/tasks", [ctx](const ApiRequest& req) {
    const bool deleted = req.flag_query("include_deleted");
    const auto fetch = [&](storage::Page p) { return ctx->store.tasks(p, deleted); };
    storage::PageOf<storage::TaskRecord> page;
    if (const auto map_id = req.query_value("map")) {
      static_cast<void>(latest_or_404(*ctx, *map_id, "map"));
      page = filtered_page<storage::TaskRecord>(
          req.page(), fetch,
          [&](const storage::TaskRecord& t) { return t.task.map_id == *map_id; });
    } else {
      page = fetch(req.page());
    }
    ApiResponse r;
    r.text = page_json(page, [](const storage::TaskRecord& t) { return json_of(t); });
    return r;
  });

  api.route("POST", "/api/v1/tasks", [ctx](const ApiRequest& req) {
    const TaskDefinition task = task_body(req);
    const std::int64_t id = take_task_result(ctx->site.add_task(task, req.actor));
    return ApiResponse::created(json_of(task_or_404(*ctx, id, true)));
  });

  api.route("GET", "/api/v1/tasks/{id}", [ctx](const ApiRequest& req) {
    ApiResponse r;
    r.body = json_of(task_or_404(*ctx, req.id_param("id"), true));
    return r;
  });

  api.route("PUT", "/api/v1/tasks/{id}", [ctx](const ApiRequest& req) {
    const std::int64_t id = req.id_param("id");
    const TaskDefinition task = task_body(req);
    static_cast<void>(task_or_404(*ctx, id, false));
    take_task_result(ctx->site.edit_task(id, task, req.actor));
    ApiResponse r;
    r.body = json_of(task_or_404(*ctx, id, true));
    return r;
  });

  api.route("DELETE", "/api/v1/tasks/{id}", [ctx](const ApiRequest& req) {
    const std::int64_t id = req.id_param("id");
    static_cast<void>(task_or_404(*ctx, id, false));
    take(ctx->site.delete_task(id, req.actor), "id");
    return ApiResponse::no_content();
  });

  api.route("GET", "/api/v1/tasks/{id}/plan", [ctx](const ApiRequest& req) {
    const std::int64_t id = req.id_param("id");
    const storage::TaskRecord task = task_or_404(*ctx, id, false);
    const core::PlatformKind platform =
        enum_query(req, "platform", {core::PlatformKind::kGround, core::PlatformKind::kAerial})
            .value_or(task.task.platform.value_or(core::PlatformKind::kGround));
    const auto map = ctx->site.current_map(task.task.map_id);
    const auto plan = map ? ctx->store.view_plan(id, map->info().version, platform) : std::nullopt;
    if (!plan) {
      throw ApiError::not_found(
          "task " + std::to_string(id) + " has no " + std::string(core::to_string(platform)) +
              " view plan on the current version of map '" + task.task.map_id + "'",
          "platform");
    }
    ApiResponse r;
    r.body = json_of(*plan);
    return r;
  });
}

}  // namespace

void add_map_routes(HttpApi& api, const Context& ctx) {
  add_maps(api, ctx);
  add_tasks(api, ctx);
}

}  // namespace adit::server::api
