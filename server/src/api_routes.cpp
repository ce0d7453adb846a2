#include "adit/server/api_routes.hpp"

#include "adit/server/api_events.hpp"
#include "adit/server/api_history.hpp"

#include "api_routes_internal.hpp"

#include <unistd.h>

#include <atomic>
#include <limits>
#include <stdexcept>
#include <system_error>

#ifndef ADIT_VERSION
#define ADIT_VERSION "unknown"
#endif

namespace adit::server {

namespace api {

json object_body(const ApiRequest& req, std::initializer_list<const char*> keys) {
  json body = req.json_body();
  if (!body.is_object()) {
    throw ApiError::bad_request(
        "body: expected a JSON object, got " + std::string(body.type_name()), "body");
  }
  body_reader().only(body, "$", keys);
  return body;
}

std::string required_text(const json& body, const char* key) {
  const JsonReader& r = body_reader();
  const std::string path = std::string("$.") + key;
  std::string value = r.text(r.field(body, "$", key), path);
  if (value.empty()) r.fail(path, "must not be empty");
  return value;
}

std::vector<std::int64_t> id_array(const json& body, const char* key) {
  const JsonReader& r = body_reader();
  std::vector<std::int64_t> out;
  if (!r.find(body, "$", key)) return out;
  const std::string path = std::string("$.") + key;
  const json& items = r.array(body, "$", key);
  for (std::size_t i = 0; i < items.size(); ++i) {
    out.push_back(r.id(items[i], path + "[" + std::to_string(i) + "]"));
  }
  return out;
}

std::pair<double, double> time_range(const ApiRequest& req) {
  const double since = req.time_query("since").value_or(std::numeric_limits<double>::lowest());
  const double until = req.time_query("until").value_or(std::numeric_limits<double>::max());
  if (until < since) {
    throw ApiError::bad_request("until: lies before since; expected since <= until", "until");
  }
  return {since, until};
}

}  // namespace api

namespace {

using api::Context;

void add_site_routes(HttpApi& api, const Context& ctx) {
  api.route(
      "GET", "/api/v1/health",
      [ctx](const ApiRequest&) {
        ApiResponse r;
        r.body = {{"status", "ok"},
                  {"version", ADIT_VERSION},
                  {"schema_version", ctx->store.schema_version()}};
        return r;
      },
      RouteOptions{.upload = false, .open = true});

  api.route("GET", "/api/v1/events/log", [ctx](const ApiRequest& req) {
    const auto [since, until] = api::time_range(req);
    ApiResponse r;
    r.text = page_json(ctx->store.events(since, until, req.page()),
                       [](const storage::Event& e) { return json_of(e); });
    return r;
  });

  // A backup is written whole to a fresh file of backup_dir, sent, and removed.
  auto counter = std::make_shared<std::atomic<std::uint64_t>>(0);
  api.route("POST", "/api/v1/backup", [ctx, counter](const ApiRequest& req) {
    std::filesystem::path target;
    do {
      target = ctx->backup_dir / ("adit-backup-" + std::to_string(::getpid()) + "-" +
                                  std::to_string(counter->fetch_add(1)) + ".sqlite3");
    } while (std::filesystem::exists(target));
    ctx->store.backup_to(target);
    try {
      ctx->log.record(spdlog::level::info, req.actor, "backup", "database",
                      "a consistent copy was sent to the client");
    } catch (...) {
      std::error_code ec;
      std::filesystem::remove(target, ec);
      throw;
    }
    ApiResponse r;
    r.file = target;
    r.remove_file = true;
    r.content_type = "application/vnd.sqlite3";
    r.headers.emplace_back("Content-Disposition", "attachment; filename=\"adit-backup.sqlite3\"");
    return r;
  });
}

}  // namespace

void add_api_routes(HttpApi& api, ApiContext context) {
  if (!context.clock) throw std::invalid_argument("add_api_routes: the context needs a clock");
  const auto ctx = std::make_shared<const ApiContext>(std::move(context));
  add_site_routes(api, ctx);
  api::add_map_routes(api, ctx);
  api::add_fleet_routes(api, ctx);
  add_history_routes(api, ctx->store);
  if (ctx->events != nullptr) add_event_routes(api, *ctx->events, ctx->max_streams);
}

}  // namespace adit::server
