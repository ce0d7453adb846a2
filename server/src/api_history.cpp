#include "adit/server/api_history.hpp"

#include "adit/server/api_json.hpp"
#include "adit/storage/sqlite_store.hpp"

#include <charconv>
#include <cmath>
#include <limits>

namespace adit::server {

namespace {

constexpr double kAllTimeFrom = 0.0;
constexpr double kAllTimeTo = std::numeric_limits<double>::max();

// Comma-separated finite numbers, exactly `n` of them.
std::vector<double> numbers(const std::string& text, std::size_t n, const std::string& name,
                            const std::string& expected) {
  std::vector<double> out;
  std::size_t i = 0;
  while (i <= text.size()) {
    const std::size_t j = std::min(text.find(',', i), text.size());
    double v = 0.0;
    const auto [p, ec] = std::from_chars(text.data() + i, text.data() + j, v);
    if (ec != std::errc() || p != text.data() + j || !std::isfinite(v)) {
      throw ApiError::bad_request(name + ": '" + text + "' is not accepted; expected " + expected,
                                  name);
    }
    out.push_back(v);
    i = j + 1;
  }
  if (out.size() != n) {
    throw ApiError::bad_request(name + ": '" + text + "' is not accepted; expected " + expected,
                                name);
  }
  return out;
}

std::pair<double, double> time_range(const ApiRequest& req) {
  const double from = req.time_query("since").value_or(kAllTimeFrom);
  const double to = req.time_query("until").value_or(kAllTimeTo);
  if (from > to) throw ApiError::bad_request("since: is after until", "since");
  return {from, to};
}

// A page of a task's history; 404 when the task does not exist. Every item references its
// task, so only an empty page needs the look-up.
template <typename T>
const storage::PageOf<T>& of_existing_task(const storage::SqliteStore& store, std::int64_t id,
                                           const storage::PageOf<T>& page) {
  if (page.items.empty() && !store.task(id)) {
    throw ApiError::not_found("no task " + std::to_string(id), "id");
  }
  return page;
}

ApiResponse listed(std::string page) {
  ApiResponse r;
  r.text = std::move(page);
  return r;
}

// Writes one item of a page (write_json of api_json.hpp).
constexpr auto written = [](JsonWriter& w, const auto& item) { write_json(w, item); };

}  // namespace

storage::SpatialQuery spatial_query_of(const ApiRequest& req) {
  const auto near = req.query_value("near");
  const auto box = req.query_value("box");
  if (near.has_value() == box.has_value()) {
    throw ApiError::bad_request(
        "give one region: near=x,y,z with radius=R (m), or box=x0,y0,z0,x1,y1,z1 (m)",
        near ? "box" : "near");
  }
  const auto [from, to] = time_range(req);
  if (near) {
    const auto c = numbers(*near, 3, "near", "x,y,z in metres");
    const auto radius = req.number_query("radius");
    if (!radius || *radius <= 0.0) {
      throw ApiError::bad_request("radius: a radius in metres > 0 goes with near", "radius");
    }
    return storage::SpatialQuery::near(core::Vec3(c[0], c[1], c[2]), *radius, from, to);
  }
  const auto b = numbers(*box, 6, "box", "x0,y0,z0,x1,y1,z1 in metres");
  storage::Box region;
  region.min = core::Vec3(b[0], b[1], b[2]);
  region.max = core::Vec3(b[3], b[4], b[5]);
  if (!(region.min.array() <= region.max.array()).all()) {
    throw ApiError::bad_request("box: each minimum must be <= its maximum", "box");
  }
  return storage::SpatialQuery::in_box(region, from, to);
}

void add_history_routes(HttpApi& api, const storage::SqliteStore& store) {
  const storage::SqliteStore* s = &store;
  api.route("GET", "/api/v1/history/tasks/{id}/runs", [s](const ApiRequest& req) {
    const std::int64_t id = req.id_param("id");
    return listed(page_json(of_existing_task(*s, id, s->task_runs(id, req.page())), written));
  });
  api.route("GET", "/api/v1/history/tasks/{id}/series", [s](const ApiRequest& req) {
    const std::int64_t id = req.id_param("id");
    const auto [from, to] = time_range(req);
    return listed(
        page_json(of_existing_task(*s, id, s->task_series(id, from, to, req.page())), written));
  });
  api.route("GET", "/api/v1/history/tasks/{id}/dropped", [s](const ApiRequest& req) {
    const std::int64_t id = req.id_param("id");
    return listed(
        page_json(of_existing_task(*s, id, s->task_dropped_views(id, req.page())), written));
  });
  api.route("GET", "/api/v1/history/robots/{id}/runs", [s](const ApiRequest& req) {
    const std::string& id = req.param("id");
    if (!s->robot(id)) throw ApiError::not_found("no robot '" + id + "'", "id");
    return listed(page_json(s->robot_runs(id, req.flag_query("failures"), req.page()), written));
  });
  api.route("GET", "/api/v1/history/assignments/{id}/progress", [s](const ApiRequest& req) {
    const std::string& id = req.param("id");
    if (!s->assignment(id)) throw ApiError::not_found("no assignment '" + id + "'", "id");
    return listed(page_json(s->assignment_progress(id, req.page()), written));
  });
  api.route("GET", "/api/v1/history/views", [s](const ApiRequest& req) {
    return listed(page_json(s->views_in(spatial_query_of(req), req.page()), written));
  });
  api.route("GET", "/api/v1/history/runs", [s](const ApiRequest& req) {
    return listed(page_json(s->runs_in(spatial_query_of(req), req.page()), written));
  });
}

}  // namespace adit::server
