// Routes of the fleet and its work: /api/v1/robots, /api/v1/missions, /api/v1/schedules.

#include "adit/server/mission_report.hpp"
#include "adit/server/schedule.hpp"

#include "api_routes_internal.hpp"

#include <map>
#include <set>

namespace adit::server::api {

namespace {

constexpr std::initializer_list<storage::MissionStatus> kMissionStatuses{
    storage::MissionStatus::kPlanned, storage::MissionStatus::kRunning,
    storage::MissionStatus::kCompleted, storage::MissionStatus::kAborted,
    storage::MissionStatus::kFailed};

constexpr std::initializer_list<core::CommandKind> kCommandKinds{
    core::CommandKind::kPause, core::CommandKind::kResume, core::CommandKind::kAbort,
    core::CommandKind::kReturnHome};

std::map<std::string, FleetRobot> fleet_by_id(const ApiContext& ctx) {
  std::map<std::string, FleetRobot> out;
  for (FleetRobot& r : ctx.coordinator.fleet_snapshot()) {
    std::string id = r.robot_id;
    out.emplace(std::move(id), std::move(r));
  }
  return out;
}

storage::MissionRecord mission_or_404(const ApiContext& ctx, std::int64_t id) {
  auto mission = ctx.store.mission(id);
  if (!mission) throw ApiError::not_found("mission " + std::to_string(id) + " is not known", "id");
  return std::move(*mission);
}

storage::ScheduleRecord schedule_or_404(const ApiContext& ctx, std::int64_t id) {
  auto schedule = ctx.store.schedule(id);
  if (!schedule) {
    throw ApiError::not_found("schedule " + std::to_string(id) + " is not known", "id");
  }
  return std::move(*schedule);
}

// A map a request names: 404 naming `map` when it has no version.
void require_map(const ApiContext& ctx, const std::string& map_id) {
  if (!ctx.store.latest_map_version(map_id)) {
    throw ApiError::not_found("map '" + map_id + "' is not known", "map");
  }
}

void add_robots(HttpApi& api, const Context& ctx) {
  // Stored robots page by page, each with what the fleet knows now; robots heard of but not
  // stored yet (no announcement) follow on the last page.
  api.route("GET", "/api/v1/robots", [ctx](const ApiRequest& req) {
    const auto stored = ctx->store.robots(req.page());
    auto live = fleet_by_id(*ctx);
    ApiResponse r;
    r.body = json::parse(page_json(stored, [&](const storage::RobotRecord& s) {
      const auto it = live.find(s.info.robot_id);
      return json_of_robot(&s, it == live.end() ? nullptr : &it->second);
    }));  // a tree: the fleet's robots not stored yet are added to it
    if (!stored.more) {
      for (const auto& [id, robot] : live) {
        if (!ctx->store.robot(id)) r.body["items"].push_back(json_of_robot(nullptr, &robot));
      }
    }
    return r;
  });

  api.route("GET", "/api/v1/robots/{id}", [ctx](const ApiRequest& req) {
    const std::string& id = req.param("id");
    const auto stored = ctx->store.robot(id);
    const auto live = fleet_by_id(*ctx);
    const auto it = live.find(id);
    if (!stored && it == live.end()) {
      throw ApiError::not_found("robot '" + id + "' was never heard of", "id");
    }
    ApiResponse r;
    r.body = json_of_robot(stored ? &*stored : nullptr, it == live.end() ? nullptr : &it->second);
    return r;
  });

  api.route("POST", "/api/v1/robots/{id}/commands", [ctx](const ApiRequest& req) {
    const json body = object_body(req, {"kind"});
    const std::string name = required_text(body, "kind");
    std::optional<core::CommandKind> kind;
    std::string accepted;
    for (const core::CommandKind k : kCommandKinds) {
      if (core::to_string(k) == name) kind = k;
      accepted += (accepted.empty() ? "" : ", ") + std::string(core::to_string(k));
    }
    if (!kind) {
      throw ApiError::bad_request("kind: '" + name + "' is not accepted; expected " + accepted,
                                  "kind");
    }
    const std::uint64_t command_id =
        take(ctx->coordinator.command_robot(req.param("id"), *kind, req.actor), "id");
    ApiResponse r;
    r.status = 202;
    r.body = {{"command_id", command_id}};
    return r;
  });
}

void add_missions(HttpApi& api, const Context& ctx) {
  api.route("GET", "/api/v1/missions", [ctx](const ApiRequest& req) {
    const auto [since, until] = time_range(req);
    storage::MissionQuery query;
    query.from_s = since;
    query.to_s = until;
    query.status = enum_query(req, "status", kMissionStatuses);
    ApiResponse r;
    r.text = page_json(ctx->store.missions(query, req.page()),
                       [](const storage::MissionRecord& m) { return json_of(m); });
    return r;
  });

  api.route("POST", "/api/v1/missions", [ctx](const ApiRequest& req) {
    const json body = object_body(req, {"name", "map", "tasks"});
    MissionRequest request;
    if (const json* name = body_reader().find(body, "$", "name")) {
      request.name = body_reader().text(*name, "$.name");
    }
    request.map_id = required_text(body, "map");
    request.task_ids = id_array(body, "tasks");
    request.requested_by = req.actor;
    require_map(*ctx, request.map_id);
    const std::int64_t id = take(ctx->coordinator.start_mission(request), "tasks");
    return ApiResponse::created(json_of(mission_or_404(*ctx, id)));
  });

  api.route("GET", "/api/v1/missions/{id}", [ctx](const ApiRequest& req) {
    const std::int64_t id = req.id_param("id");
    const storage::MissionRecord mission = mission_or_404(*ctx, id);
    json out = json_of(mission);
    json assignments = json::array();
    for (const auto& a : all_of<storage::AssignmentRecord>(
             [&](storage::Page p) { return ctx->store.mission_assignments(id, p); })) {
      assignments.push_back(json_of(a));
    }
    out["assignments"] = std::move(assignments);
    out["live"] = nullptr;
    for (const MissionState& state : ctx->coordinator.missions()) {
      if (state.mission_id == id) out["live"] = json_of(state);
    }
    ApiResponse r;
    r.body = std::move(out);
    return r;
  });

  // The mission report (issue 14): one self-contained HTML page from the database.
  api.route("GET", "/api/v1/missions/{id}/report", [ctx](const ApiRequest& req) {
    const std::int64_t id = req.id_param("id");
    auto page = render_mission_report(ctx->store, id);
    if (!page) throw ApiError::not_found("mission " + std::to_string(id) + " is not known", "id");
    ApiResponse r;
    r.text = std::move(*page);
    r.content_type = "text/html; charset=utf-8";
    return r;
  });

  api.route("POST", "/api/v1/missions/{id}/cancel", [ctx](const ApiRequest& req) {
    const std::int64_t id = req.id_param("id");
    const storage::MissionRecord before = mission_or_404(*ctx, id);
    const auto cancelled = ctx->coordinator.cancel_mission(id, req.actor);
    if (!cancelled.ok() && cancelled.outcome == storage::Outcome::kNotFound) {
      throw ApiError::conflict("mission " + std::to_string(id) + " is " +
                                   std::string(storage::to_string(before.status)) +
                                   ", not running: " + cancelled.reason,
                               "id");
    }
    take(cancelled, "id");
    ApiResponse r;
    r.body = json_of(mission_or_404(*ctx, id));
    return r;
  });
}

void add_schedules(HttpApi& api, const Context& ctx) {
  api.route("GET", "/api/v1/schedules", [ctx](const ApiRequest& req) {
    ApiResponse r;
    r.text = page_json(ctx->store.schedules(req.page(), req.flag_query("include_deleted")),
                       [](const storage::ScheduleRecord& s) { return json_of(s); });
    return r;
  });

  api.route("POST", "/api/v1/schedules", [ctx](const ApiRequest& req) {
    const json body = object_body(req, {"name", "every", "map", "tasks"});
    storage::NewSchedule schedule;
    schedule.name = required_text(body, "name");
    const std::string every = required_text(body, "every");
    const Recurrence recurrence =
        body_reader().checked("$.every", [&] { return Recurrence::parse(every); });
    schedule.spec = recurrence.to_string();
    schedule.map_id = required_text(body, "map");
    schedule.task_ids = id_array(body, "tasks");
    schedule.created_by = req.actor;
    schedule.next_due_s = recurrence.first_due(ctx->clock());
    require_map(*ctx, schedule.map_id);
    const std::int64_t id = take(ctx->store.add_schedule(schedule, req.actor), "tasks");
    return ApiResponse::created(json_of(schedule_or_404(*ctx, id)));
  });

  api.route("GET", "/api/v1/schedules/{id}", [ctx](const ApiRequest& req) {
    ApiResponse r;
    r.body = json_of(schedule_or_404(*ctx, req.id_param("id")));
    return r;
  });

  api.route("PATCH", "/api/v1/schedules/{id}", [ctx](const ApiRequest& req) {
    const std::int64_t id = req.id_param("id");
    const json body = object_body(req, {"enabled"});
    const bool enabled =
        body_reader().boolean(body_reader().field(body, "$", "enabled"), "$.enabled");
    take(ctx->store.set_schedule_enabled(id, enabled, req.actor), "id");
    ApiResponse r;
    r.body = json_of(schedule_or_404(*ctx, id));
    return r;
  });

  api.route("DELETE", "/api/v1/schedules/{id}", [ctx](const ApiRequest& req) {
    take(ctx->store.delete_schedule(req.id_param("id"), req.actor), "id");
    return ApiResponse::no_content();
  });
}

}  // namespace

void add_fleet_routes(HttpApi& api, const Context& ctx) {
  add_robots(api, ctx);
  add_missions(api, ctx);
  add_schedules(api, ctx);
}

}  // namespace adit::server::api
