#include "adit/server/mission_report.hpp"

#include "adit/mapping/occupancy_map.hpp"
#include "adit/server/markup.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <string_view>
#include <utility>
#include <vector>

namespace adit::server {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kEverything = std::numeric_limits<double>::max();

// Robots' colours, in robot id order (the paths on the map, the runs' headings).
constexpr std::array<const char*, 8> kPalette{"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                                              "#ff7f0e", "#17becf", "#8c564b", "#e377c2"};
constexpr const char* kAdaptive = "#ffc400";  // adaptive tracking: segments and chart bands
constexpr const char* kRoi = "#6a1b9a";       // ROIs and view poses

// Top view and chart sizes, CSS px.
constexpr double kMapWidth = 1100.0;
constexpr double kMapMaxHeight = 760.0;
constexpr double kMapPad = 24.0;
constexpr double kChartWidth = 560.0;
constexpr double kChartHeight = 230.0;

// ---- text -------------------------------------------------------------------------------

// `v` with `digits` decimals; "-" when not finite.
std::string fixed(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// A coordinate in the SVG (0.1 px).
std::string px(double v) { return fixed(v, 1); }

std::string percent(double share) {
  return std::isfinite(share) ? fixed(100.0 * share, 0) + " %" : "-";
}

// "2026-12-17 06:00:00 UTC" of Unix seconds.
std::string utc(double s) {
  if (!std::isfinite(s)) return "-";
  const auto t = static_cast<std::time_t>(std::floor(s));
  std::tm tm{};
  if (gmtime_r(&t, &tm) == nullptr) return fixed(s, 0) + " s";
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return buf;
}

std::string utc(const std::optional<double>& s) { return s ? utc(*s) : "-"; }

// ---- reading ----------------------------------------------------------------------------

// Every item of a paged query.
template <typename T, typename F>
std::vector<T> all_pages(F&& fetch) {
  std::vector<T> out;
  storage::Page page(0, storage::Page::kMaxLimit);
  for (;;) {
    auto got = fetch(page);
    for (auto& item : got.items) out.push_back(std::move(item));
    if (!got.more || got.next.empty()) return out;
    page = storage::Page(0, storage::Page::kMaxLimit, got.next);
  }
}

// One assignment of the mission with what its robot reported.
struct Run {
  storage::AssignmentRecord record;
  std::optional<core::TaskResult> result;
  std::vector<core::ProgressSample> progress;
  core::PlatformKind platform{core::PlatformKind::kGround};
  std::string colour;

  [[nodiscard]] const std::string& id() const { return record.assignment.assignment_id; }
  [[nodiscard]] const std::string& robot() const { return record.assignment.robot_id; }
  [[nodiscard]] std::int64_t task() const { return record.assignment.task_id; }
};

// A task of the mission: its record (absent if the database lost it) and every run of it.
struct TaskData {
  std::int64_t id{0};
  std::optional<storage::TaskRecord> record;
  std::vector<storage::TaskRun> history;                                 // every run, newest first
  std::vector<std::pair<core::PlatformKind, core::PoseSequence>> plans;  // on the mission's map

  [[nodiscard]] std::string name() const {
    return record ? record->task.name : "task " + std::to_string(id) + " (not stored)";
  }
};

struct ReportData {
  storage::MissionRecord mission;
  std::vector<TaskData> tasks;
  std::vector<Run> runs;  // by rank, then id
  std::map<std::string, std::optional<storage::RobotRecord>> robots;
  std::optional<mapping::OccupancyMap> map;
  std::string map_note;  // why there is no map, when there is none
};

ReportData read_report(const storage::SqliteStore& store, storage::MissionRecord mission) {
  ReportData d;
  d.mission = std::move(mission);
  const std::int64_t id = d.mission.id;
  for (auto& a : all_pages<storage::AssignmentRecord>(
           [&](const storage::Page& p) { return store.mission_assignments(id, p); })) {
    Run run;
    run.record = std::move(a);
    run.progress = all_pages<core::ProgressSample>(
        [&](const storage::Page& p) { return store.assignment_progress(run.id(), p); });
    d.robots.emplace(run.robot(), std::nullopt);
    d.runs.push_back(std::move(run));
  }
  std::size_t colour = 0;
  for (auto& [robot_id, record] : d.robots) {
    record = store.robot(robot_id);
    for (Run& run : d.runs) {
      if (run.robot() != robot_id) continue;
      run.colour = kPalette[colour % kPalette.size()];
      if (record) run.platform = record->info.limits.kind;
    }
    ++colour;
  }
  for (const std::int64_t task_id : d.mission.mission.task_ids) {
    TaskData t;
    t.id = task_id;
    t.record = store.task(task_id);
    t.history = all_pages<storage::TaskRun>(
        [&](const storage::Page& p) { return store.task_runs(task_id, p); });
    std::set<core::PlatformKind> kinds;
    for (Run& run : d.runs) {
      if (run.task() != task_id) continue;
      if (!store.robot(run.robot()) && t.record && t.record->task.platform) {
        run.platform = *t.record->task.platform;
      }
      kinds.insert(run.platform);
      for (const storage::TaskRun& h : t.history) {
        if (h.assignment.assignment.assignment_id == run.id()) run.result = h.result;
      }
    }
    if (kinds.empty()) {
      if (t.record && t.record->task.platform) {
        kinds.insert(*t.record->task.platform);
      } else {
        kinds = {core::PlatformKind::kGround, core::PlatformKind::kAerial};
      }
    }
    for (const core::PlatformKind kind : kinds) {
      if (auto plan = store.view_plan(task_id, d.mission.mission.map_version, kind)) {
        t.plans.emplace_back(kind, std::move(plan->poses));
      }
    }
    d.tasks.push_back(std::move(t));
  }
  const auto& m = d.mission.mission;
  if (const auto blob = store.map_blob(m.map_id, m.map_version)) {
    try {
      d.map = mapping::OccupancyMap::from_blob(*blob);
    } catch (const std::invalid_argument& e) {
      d.map_note = std::string("the stored map does not parse: ") + e.what();
    }
  } else {
    d.map_note =
        "map '" + m.map_id + "' version " + std::to_string(m.map_version) + " is not stored";
  }
  return d;
}

// ---- series -----------------------------------------------------------------------------

// Every how many samples one is kept so that `n` fit in `max_points` (the last kept too).
std::size_t stride(std::size_t n, std::size_t max_points) {
  return n <= max_points ? 1 : (n + max_points - 2) / (max_points - 1);
}

// Indices of at most `max_points` of `n` samples: every stride()-th, and the last.
std::vector<std::size_t> thinned(std::size_t n, std::size_t max_points) {
  std::vector<std::size_t> out;
  if (n == 0) return out;
  const std::size_t k = stride(n, max_points);
  for (std::size_t i = 0; i < n; i += k) out.push_back(i);
  if (out.back() != n - 1) out.push_back(n - 1);
  return out;
}

std::string thinning_note(std::size_t n, std::size_t max_points) {
  const std::size_t k = stride(n, max_points);
  if (k == 1) return std::to_string(n) + " samples";
  return std::to_string(n) + " samples, 1 in " + std::to_string(k) + " shown (" +
         std::to_string(thinned(n, max_points).size()) + " points; at most " +
         std::to_string(max_points) + " per line, to keep the file small)";
}

// ---- charts -----------------------------------------------------------------------------

struct Line {
  std::string name;
  std::string colour;
  std::vector<std::pair<double, double>> points;  // (x, y); a NaN y breaks the line
  bool dashed{false};
};

struct Chart {
  std::string title;
  std::string y_label;  // with its unit
  std::vector<Line> lines;
  std::vector<std::pair<double, std::string>> levels;  // horizontal reference lines
  std::vector<std::pair<double, double>> bands;        // x intervals shaded (adaptive)
  std::optional<std::pair<double, double>> y_fixed;    // y range, else from the data
  std::string note;
};

// A "nice" tick step (1, 2 or 5 x 10^k) for about `count` ticks over `range`.
double tick_step(double range, int count) {
  const double raw = range / count;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 5.0}) {
    if (raw <= m * mag) return m * mag;
  }
  return 10.0 * mag;
}

std::string tick_label(double v, double step) {
  const int digits = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  return fixed(std::abs(v) < step * 1e-6 ? 0.0 : v, digits);
}

std::string render_chart(const Chart& c, const std::string& check_id) {
  constexpr double kLeft = 62.0, kRight = 14.0, kTop = 26.0, kBottom = 42.0;
  const double w = kChartWidth - kLeft - kRight;
  const double h = kChartHeight - kTop - kBottom;
  double x0 = kEverything, x1 = -kEverything, y0 = kEverything, y1 = -kEverything;
  for (const Line& l : c.lines) {
    for (const auto& [x, y] : l.points) {
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      if (std::isfinite(y)) {
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
      }
    }
  }
  for (const auto& [y, label] : c.levels) {
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
  }
  const bool has_data = x0 <= x1 && y0 <= y1;
  if (!has_data) {
    x0 = 0.0;
    x1 = 1.0;
    y0 = 0.0;
    y1 = 1.0;
  }
  if (c.y_fixed) {
    y0 = std::min(y0, c.y_fixed->first);
    y1 = std::max(y1, c.y_fixed->second);
  }
  if (x1 - x0 < 1e-9) x1 = x0 + 1.0;
  if (y1 - y0 < 1e-9) {
    y0 -= 0.5;
    y1 += 0.5;
  } else if (!c.y_fixed) {
    const double pad = 0.05 * (y1 - y0);
    y0 -= pad;
    y1 += pad;
  }
  const auto sx = [&](double x) { return kLeft + (x - x0) / (x1 - x0) * w; };
  const auto sy = [&](double y) { return kTop + (y1 - y) / (y1 - y0) * h; };

  std::string s = "<svg class=\"chart\" data-check=\"" + check_id + "\" width=\"" +
                  px(kChartWidth) + "\" height=\"" + px(kChartHeight) + "\" viewBox=\"0 0 " +
                  px(kChartWidth) + " " + px(kChartHeight) + "\" role=\"img\"><title>" +
                  markup_escape(c.title) + "</title>";
  s += "<text x=\"" + px(kLeft) + "\" y=\"16\" class=\"ct\">" + markup_escape(c.title) + "</text>";
  s += "<rect x=\"" + px(kLeft) + "\" y=\"" + px(kTop) + "\" width=\"" + px(w) + "\" height=\"" +
       px(h) + "\" fill=\"#fafafa\" stroke=\"#999\"/>";
  for (const auto& [a, b] : c.bands) {
    s += "<rect x=\"" + px(sx(a)) + "\" y=\"" + px(kTop) + "\" width=\"" +
         px(std::max(1.0, sx(b) - sx(a))) + "\" height=\"" + px(h) + "\" fill=\"" + kAdaptive +
         "\" fill-opacity=\"0.25\"/>";
  }
  // Axes: ticks, grid and labels with units.
  const double xs = tick_step(x1 - x0, 6);
  for (double x = std::ceil(x0 / xs) * xs; x <= x1 + xs * 1e-6; x += xs) {
    s += "<line x1=\"" + px(sx(x)) + "\" y1=\"" + px(kTop) + "\" x2=\"" + px(sx(x)) + "\" y2=\"" +
         px(kTop + h + 4) + "\" class=\"grid\"/><text x=\"" + px(sx(x)) + "\" y=\"" +
         px(kTop + h + 16) + "\" text-anchor=\"middle\">" + tick_label(x, xs) + "</text>";
  }
  const double ys = tick_step(y1 - y0, 5);
  for (double y = std::ceil(y0 / ys) * ys; y <= y1 + ys * 1e-6; y += ys) {
    s += "<line x1=\"" + px(kLeft - 4) + "\" y1=\"" + px(sy(y)) + "\" x2=\"" + px(kLeft + w) +
         "\" y2=\"" + px(sy(y)) + "\" class=\"grid\"/><text x=\"" + px(kLeft - 7) + "\" y=\"" +
         px(sy(y) + 4) + "\" text-anchor=\"end\">" + tick_label(y, ys) + "</text>";
  }
  s += "<text x=\"" + px(kLeft + w / 2) + "\" y=\"" + px(kChartHeight - 6) +
       "\" text-anchor=\"middle\">time since the run's first sample (s)</text>";
  s += "<text transform=\"translate(14 " + px(kTop + h / 2) +
       ") rotate(-90)\" text-anchor=\"middle\">" + markup_escape(c.y_label) + "</text>";
  for (const auto& [y, label] : c.levels) {
    s += "<line x1=\"" + px(kLeft) + "\" y1=\"" + px(sy(y)) + "\" x2=\"" + px(kLeft + w) +
         "\" y2=\"" + px(sy(y)) + "\" stroke=\"#000\" stroke-dasharray=\"6 4\"/><text x=\"" +
         px(kLeft + w - 4) + "\" y=\"" + px(sy(y) - 4) + "\" text-anchor=\"end\">" +
         markup_escape(label) + "</text>";
  }
  for (const Line& l : c.lines) {
    std::string d;
    bool pen = false;
    for (const auto& [x, y] : l.points) {
      if (!std::isfinite(y)) {
        pen = false;
        continue;
      }
      d += (pen ? "L" : "M") + px(sx(x)) + " " + px(sy(y));
      pen = true;
    }
    if (d.empty()) continue;
    s += "<path d=\"" + d + "\" fill=\"none\" stroke=\"" + l.colour + "\" stroke-width=\"1.8\"" +
         (l.dashed ? " stroke-dasharray=\"5 3\"" : "") + "/>";
  }
  if (!has_data) {
    s += "<text x=\"" + px(kLeft + w / 2) + "\" y=\"" + px(kTop + h / 2) +
         "\" text-anchor=\"middle\" class=\"none\">no measurement in this run</text>";
  }
  // Legend, top right.
  double lx = kLeft + w;
  for (auto it = c.lines.rbegin(); it != c.lines.rend(); ++it) {
    const double width = 18.0 + 6.5 * static_cast<double>(it->name.size());
    lx -= width + 10.0;
    s += "<line x1=\"" + px(lx) + "\" y1=\"12\" x2=\"" + px(lx + 14) + "\" y2=\"12\" stroke=\"" +
         it->colour + "\" stroke-width=\"2\"" + (it->dashed ? " stroke-dasharray=\"5 3\"" : "") +
         "/><text x=\"" + px(lx + 18) + "\" y=\"16\">" + markup_escape(it->name) + "</text>";
  }
  s += "</svg>";
  return s;
}

// The paper's series of one run: viewing distance vs d_view, Gamma_s vs the threshold, the
// alignment's RMSE before and after, the viewpoint utility; and the coverage at spec so far;
// the samples of view-taking ticks only (route, detour and return leave gaps).
std::string run_charts(const Run& run, const TaskData& task, const MissionReportOptions& o,
                       std::size_t run_index) {
  const auto& ps = run.progress;
  std::string out;
  if (ps.empty()) {
    return "<p class=\"none\">No progress was stored for this run: nothing to chart.</p>";
  }
  const double t0 = ps.front().stamp_s;
  const auto pick = thinned(ps.size(), o.max_points);
  std::size_t inspecting = 0;
  for (const auto& p : ps) inspecting += p.taking_view ? 1 : 0;
  Chart dist{"Viewing distance", "distance (m)", {}, {}, {}, {}, {}};
  Chart gamma{"Deviation score Gamma_s", "Gamma_s (1)", {}, {}, {}, std::pair{0.0, 1.0}, {}};
  Chart rmse{"Alignment RMSE, GVP vs LVP", "RMSE (m)", {}, {}, {}, {}, {}};
  Chart util{"Viewpoint utility", "utility (1)", {}, {}, {}, std::pair{0.0, 1.0}, {}};
  Chart cover{
      "Coverage at spec so far", "share of the ROI (1)", {}, {}, {}, std::pair{0.0, 1.0}, {}};
  Line r{"r", run.colour, {}, false};
  Line g{"Gamma_s", run.colour, {}, false};
  Line before{"before", "#888888", {}, true};
  Line after{"after", run.colour, {}, false};
  Line u{"utility", run.colour, {}, false};
  Line cv{"coverage", run.colour, {}, false};
  double band_from = kNaN;  // start of the adaptive band open now, s
  double last_x = 0.0;
  for (const std::size_t i : pick) {
    const core::ProgressSample& p = ps[i];
    const double x = p.stamp_s - t0;
    const bool in = p.taking_view;
    const auto v = [&](double y) { return in ? y : kNaN; };
    r.points.emplace_back(x, v(p.viewing_distance));
    g.points.emplace_back(x, v(p.gamma_s));
    before.points.emplace_back(x, v(p.rmse_before));
    after.points.emplace_back(x, v(p.rmse_after));
    u.points.emplace_back(x, v(p.utility));
    cv.points.emplace_back(x, v(p.coverage));
    const bool adaptive = in && p.mode == core::TrackingMode::kAdaptive;
    if (adaptive && std::isnan(band_from)) band_from = x;
    if (!adaptive && !std::isnan(band_from)) {
      for (Chart* c : {&dist, &gamma, &rmse, &util, &cover}) c->bands.emplace_back(band_from, x);
      band_from = kNaN;
    }
    last_x = x;
  }
  if (!std::isnan(band_from)) {
    for (Chart* c : {&dist, &gamma, &rmse, &util, &cover}) {
      c->bands.emplace_back(band_from, last_x);
    }
  }
  if (task.record) {
    dist.levels.emplace_back(task.record->task.camera.d_view(),
                             "d_view " + fixed(task.record->task.camera.d_view(), 2) + " m");
    gamma.levels.emplace_back(task.record->task.deviation_threshold,
                              "threshold " + fixed(task.record->task.deviation_threshold, 2));
  }
  dist.lines.push_back(std::move(r));
  gamma.lines.push_back(std::move(g));
  rmse.lines.push_back(std::move(before));
  rmse.lines.push_back(std::move(after));
  util.lines.push_back(std::move(u));
  cover.lines.push_back(std::move(cv));
  const std::string prefix = "chart-" + std::to_string(run_index) + "-";
  out +=
      "<p class=\"note\">" + markup_escape(thinning_note(ps.size(), o.max_points)) + ", " +
      std::to_string(inspecting) +
      " taking a view (charted; route, detour and return leave gaps). Shaded: adaptive "
      "(local) tracking. Coverage at spec: the share of the ROI seen within d_view +- 0.25 m, "
      "incidence <= 45 deg and GSD <= 1.25 x planned (the agent's estimate): " +
      (run.result ? percent(run.result->coverage_at_spec) : std::string("-")) +
      (run.result && std::isfinite(run.result->settle_time_s)
           ? "; viewing-distance error below 0.25 m after " + fixed(run.result->settle_time_s, 1) +
                 " s, then RMS " + fixed(run.result->steady_rms_error, 3) + " m"
           : std::string("")) +
      ".</p><div class=\"charts\">";
  out += render_chart(dist, prefix + "distance") + render_chart(gamma, prefix + "gamma") +
         render_chart(rmse, prefix + "rmse") + render_chart(util, prefix + "utility") +
         render_chart(cover, prefix + "coverage");
  out += "</div>";
  return out;
}

// ---- top view ---------------------------------------------------------------------------

struct Bounds {
  double x0{kEverything}, y0{kEverything}, x1{-kEverything}, y1{-kEverything};
  void add(double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    x0 = std::min(x0, x);
    y0 = std::min(y0, y);
    x1 = std::max(x1, x);
    y1 = std::max(y1, y);
  }
  [[nodiscard]] bool empty() const { return x0 > x1; }
};

// Occupied height per floor-plan cell: the map's voxels projected along z.
struct FloorPlan {
  double x0{0.0}, y0{0.0}, cell{1.0};
  std::size_t nx{0}, ny{0};
  std::vector<float> occupied_m;  // occupied voxels' total height in the column, m
  std::vector<char> known;        // any known voxel in the column
};

FloorPlan floor_plan(const mapping::OccupancyMap& map, std::size_t max_cells) {
  FloorPlan f;
  const auto box = map.bounds();
  if (!box) return f;
  const double ex = box->max.x() - box->min.x();
  const double ey = box->max.y() - box->min.y();
  f.cell = std::max(map.resolution(), std::max(ex, ey) / static_cast<double>(max_cells));
  f.x0 = box->min.x();
  f.y0 = box->min.y();
  f.nx = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(ex / f.cell)));
  f.ny = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(ey / f.cell)));
  f.occupied_m.assign(f.nx * f.ny, 0.0F);
  f.known.assign(f.nx * f.ny, 0);
  const auto clamp_cell = [](double v, std::size_t n) {
    return static_cast<std::size_t>(std::clamp(v, 0.0, static_cast<double>(n - 1)));
  };
  const octomap::OcTree& tree = map.tree();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const double half = it.getSize() / 2.0;
    const bool occupied = tree.isNodeOccupied(*it);
    const std::size_t i0 = clamp_cell(std::floor((it.getX() - half - f.x0) / f.cell), f.nx);
    const std::size_t i1 = clamp_cell(std::ceil((it.getX() + half - f.x0) / f.cell) - 1.0, f.nx);
    const std::size_t j0 = clamp_cell(std::floor((it.getY() - half - f.y0) / f.cell), f.ny);
    const std::size_t j1 = clamp_cell(std::ceil((it.getY() + half - f.y0) / f.cell) - 1.0, f.ny);
    for (std::size_t j = j0; j <= j1; ++j) {
      for (std::size_t i = i0; i <= i1; ++i) {
        const std::size_t k = j * f.nx + i;
        f.known[k] = 1;
        if (occupied) f.occupied_m[k] += static_cast<float>(it.getSize());
      }
    }
  }
  return f;
}

struct View {
  Bounds b;
  double scale{1.0};
  double width{kMapWidth};
  double height{kMapMaxHeight};
  [[nodiscard]] double x(double wx) const { return kMapPad + (wx - b.x0) * scale; }
  [[nodiscard]] double y(double wy) const { return kMapPad + (b.y1 - wy) * scale; }
};

std::string polyline(const View& v, const std::vector<core::Vec3>& pts) {
  std::string s;
  for (const auto& p : pts) s += px(v.x(p.x())) + "," + px(v.y(p.y())) + " ";
  return s;
}

std::string top_view(const ReportData& d, const MissionReportOptions& o,
                     const std::vector<storage::Box>& changes) {
  View v;
  FloorPlan plan;
  if (d.map) {
    plan = floor_plan(*d.map, o.max_map_cells);
    if (plan.nx > 0) {
      v.b.add(plan.x0, plan.y0);
      v.b.add(plan.x0 + plan.cell * static_cast<double>(plan.nx),
              plan.y0 + plan.cell * static_cast<double>(plan.ny));
    }
  }
  for (const TaskData& t : d.tasks) {
    if (t.record) {
      for (const auto& p : t.record->task.roi) v.b.add(p.x(), p.y());
    }
    for (const auto& [kind, poses] : t.plans) {
      for (const auto& p : poses) v.b.add(p.position.x(), p.position.y());
    }
  }
  for (const Run& run : d.runs) {
    for (const auto& p : run.progress) v.b.add(p.pose.position.x(), p.pose.position.y());
  }
  if (v.b.empty()) {
    return "<p class=\"none\">Nothing to draw: " +
           markup_escape(d.map_note.empty() ? "the map holds no known voxel" : d.map_note) +
           ", and the mission has no ROI, view pose or progress.</p>";
  }
  const double ex = std::max(v.b.x1 - v.b.x0, 1.0);
  const double ey = std::max(v.b.y1 - v.b.y0, 1.0);
  v.scale = std::min((kMapWidth - 2 * kMapPad) / ex, (kMapMaxHeight - 2 * kMapPad) / ey);
  v.width = ex * v.scale + 2 * kMapPad;
  v.height = ey * v.scale + 2 * kMapPad;

  std::string s = "<svg class=\"map\" data-check=\"map\" width=\"" + px(v.width) + "\" height=\"" +
                  px(v.height) + "\" viewBox=\"0 0 " + px(v.width) + " " + px(v.height) +
                  "\" role=\"img\"><title>Top view of "
                  "the map</title><rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>";
  // The floor plan: columns with little occupied height are drift floor (light), columns
  // stacked with occupied voxels are walls (dark); one rect per run of equal shade in a row.
  if (plan.nx > 0) {
    std::vector<float> heights;
    for (const float h : plan.occupied_m) {
      if (h > 0.0F) heights.push_back(h);
    }
    float ref = 1.0F;
    if (!heights.empty()) {
      const auto nth = heights.begin() + static_cast<std::ptrdiff_t>(heights.size() * 9 / 10);
      std::nth_element(heights.begin(), nth, heights.end());
      ref = std::max(*nth, static_cast<float>(d.map->resolution()));
    }
    constexpr std::array<const char*, 6> kShades{"#efe9dc", "#ddd5c6", "#c7beae",
                                                 "#aea495", "#91877a", "#6f665b"};
    const auto shade = [&](std::size_t k) -> int {
      if (!plan.known[k]) return -1;
      const double level = 5.0 * plan.occupied_m[k] / ref;
      return static_cast<int>(std::clamp(std::floor(level), 0.0, 5.0));
    };
    s += "<g shape-rendering=\"crispEdges\">";
    const double c = plan.cell * v.scale;
    for (std::size_t j = 0; j < plan.ny; ++j) {
      std::size_t i = 0;
      while (i < plan.nx) {
        const int level = shade(j * plan.nx + i);
        std::size_t run = i + 1;
        while (run < plan.nx && shade(j * plan.nx + run) == level) ++run;
        if (level >= 0) {
          const double wx = plan.x0 + plan.cell * static_cast<double>(i);
          const double wy = plan.y0 + plan.cell * static_cast<double>(j + 1);
          s += "<rect x=\"" + px(v.x(wx)) + "\" y=\"" + px(v.y(wy)) + "\" width=\"" +
               px(c * static_cast<double>(run - i) + 0.3) + "\" height=\"" + px(c + 0.3) +
               "\" fill=\"" + kShades[static_cast<std::size_t>(level)] + "\"/>";
        }
        i = run;
      }
    }
    s += "</g>";
  } else {
    s += "<text x=\"" + px(kMapPad) + "\" y=\"" + px(kMapPad) + "\" class=\"none\">" +
         markup_escape(d.map_note.empty() ? "the map holds no known voxel" : d.map_note) +
         "</text>";
  }
  for (const storage::Box& b : changes) {
    s += "<rect x=\"" + px(v.x(b.min.x())) + "\" y=\"" + px(v.y(b.max.y())) + "\" width=\"" +
         px(std::max(2.0, (b.max.x() - b.min.x()) * v.scale)) + "\" height=\"" +
         px(std::max(2.0, (b.max.y() - b.min.y()) * v.scale)) +
         "\" fill=\"#ff7043\" fill-opacity=\"0.2\" stroke=\"#e64a19\" stroke-dasharray=\"4 3\"/>";
  }
  // ROIs (a wall's ROI is vertical: its outline projects to a segment) and view poses.
  for (const TaskData& t : d.tasks) {
    for (const auto& [kind, poses] : t.plans) {
      for (const auto& p : poses) {
        const core::Vec3 h = p.position + 0.6 * p.heading();
        s += "<circle cx=\"" + px(v.x(p.position.x())) + "\" cy=\"" + px(v.y(p.position.y())) +
             "\" r=\"2.6\" fill=\"#ffffff\" stroke=\"" + kRoi + "\" stroke-width=\"1.2\"/>" +
             "<line x1=\"" + px(v.x(p.position.x())) + "\" y1=\"" + px(v.y(p.position.y())) +
             "\" x2=\"" + px(v.x(h.x())) + "\" y2=\"" + px(v.y(h.y())) + "\" stroke=\"" + kRoi +
             "\" stroke-width=\"1\"/>";
      }
    }
    if (!t.record || t.record->task.roi.empty()) continue;
    const auto& roi = t.record->task.roi;
    s += "<polygon points=\"" + polyline(v, roi) + "\" fill=\"" + kRoi +
         "\" fill-opacity=\"0.25\" stroke=\"" + kRoi + "\" stroke-width=\"3\"><title>task " +
         std::to_string(t.id) + ": " + markup_escape(t.name()) + "</title></polygon>";
    s += "<text x=\"" + px(v.x(roi.front().x()) + 4) + "\" y=\"" + px(v.y(roi.front().y()) - 5) +
         "\" class=\"roi\">T" + std::to_string(t.id) + "</text>";
  }
  // Each robot's path from its progress poses; adaptive-tracking segments underlaid.
  for (const Run& run : d.runs) {
    if (run.progress.empty()) continue;
    const auto pick = thinned(run.progress.size(), o.max_points);
    std::vector<core::Vec3> path;
    std::vector<core::Vec3> adaptive;
    const auto flush = [&] {
      if (adaptive.size() >= 2) {
        s += "<polyline points=\"" + polyline(v, adaptive) + "\" fill=\"none\" stroke=\"" +
             kAdaptive + "\" stroke-width=\"7\" stroke-linecap=\"round\" stroke-opacity=\"0.8\"/>";
      }
      adaptive.clear();
    };
    for (const std::size_t i : pick) {
      const core::ProgressSample& p = run.progress[i];
      path.push_back(p.pose.position);
      // The segment from an adaptive sample to the next one is adaptive.
      if (p.mode == core::TrackingMode::kAdaptive || !adaptive.empty()) {
        adaptive.push_back(p.pose.position);
      }
      if (p.mode != core::TrackingMode::kAdaptive) flush();
    }
    flush();
    s += "<polyline points=\"" + polyline(v, path) + "\" fill=\"none\" stroke=\"" + run.colour +
         "\" stroke-width=\"2\"><title>" + markup_escape(run.robot()) + ", " +
         markup_escape(run.id()) + "</title></polyline>";
    s += "<circle cx=\"" + px(v.x(path.front().x())) + "\" cy=\"" + px(v.y(path.front().y())) +
         "\" r=\"4\" fill=\"" + run.colour + "\"/><rect x=\"" + px(v.x(path.back().x()) - 4) +
         "\" y=\"" + px(v.y(path.back().y()) - 4) + "\" width=\"8\" height=\"8\" fill=\"" +
         run.colour + "\"/>";
  }
  // Scale bar.
  const double bar = tick_step(ex / 4.0, 1);
  s += "<line x1=\"" + px(kMapPad) + "\" y1=\"" + px(v.height - 8) + "\" x2=\"" +
       px(kMapPad + bar * v.scale) + "\" y2=\"" + px(v.height - 8) +
       "\" stroke=\"#000\" stroke-width=\"2\"/><text x=\"" + px(kMapPad + bar * v.scale + 6) +
       "\" y=\"" + px(v.height - 4) + "\">" + tick_label(bar, bar) + " m</text>";
  s += "</svg>";
  return s;
}

// ---- tables -----------------------------------------------------------------------------

std::string cell(const std::string& text) { return "<td>" + text + "</td>"; }
std::string num_cell(const std::string& text) { return "<td class=\"n\">" + text + "</td>"; }

std::string run_status(const Run& run) {
  if (run.result) return std::string(core::to_string(run.result->status));
  return std::string(storage::to_string(run.record.status));
}

double duration_of(const Run& run) {
  if (run.result) return run.result->duration_s;
  if (run.progress.size() >= 2) return run.progress.back().stamp_s - run.progress.front().stamp_s;
  return kNaN;
}

// Share of inspection samples tracked on the local (adaptive) plan; NaN without any.
double adaptive_share(const Run& run) {
  std::size_t inspecting = 0;
  std::size_t adaptive = 0;
  for (const auto& p : run.progress) {
    if (p.phase != core::TaskPhase::kInspecting) continue;
    ++inspecting;
    adaptive += p.mode == core::TrackingMode::kAdaptive ? 1 : 0;
  }
  return inspecting == 0 ? kNaN : static_cast<double>(adaptive) / static_cast<double>(inspecting);
}

double distance_travelled(const Run& run) {
  if (run.result) return run.result->path_length;
  return run.progress.empty() ? kNaN : run.progress.back().path_length;
}

std::string views_of(const Run& run) {
  if (run.result) {
    return std::to_string(run.result->views_visited) + " / " +
           std::to_string(run.result->views_planned);
  }
  if (run.progress.empty()) return "-";
  return std::to_string(run.progress.back().views_visited) + " / " +
         std::to_string(run.progress.back().views_planned);
}

std::string tasks_table(const ReportData& d) {
  std::string s =
      "<table class=\"tasks\"><thead><tr><th>task</th><th>robot</th><th>traversable "
      "distance (m)</th><th>duration (s, robot clock)</th><th>views visited / planned</th><th>mean "
      "utility</th><th>coverage at spec</th><th>GSD (mm, mean / max)</th><th>adaptive "
      "share</th><th>result</th><th>dropped views</th></tr></thead><tbody>";
  for (const TaskData& t : d.tasks) {
    std::vector<const Run*> runs;
    for (const Run& r : d.runs) {
      if (r.task() == t.id) runs.push_back(&r);
    }
    const std::string label = "<b>" + std::to_string(t.id) + "</b> " + markup_escape(t.name());
    if (runs.empty()) {
      s += "<tr data-task=\"" + std::to_string(t.id) + "\">" + cell(label) +
           "<td colspan=\"10\" class=\"none\">never assigned in this mission</td></tr>";
      continue;
    }
    for (const Run* r : runs) {
      std::string dropped;
      if (r->result) {
        for (const core::DroppedView& v : r->result->dropped) {
          dropped += "<div>#" + std::to_string(v.plan_index) + " " +
                     markup_escape(core::to_string(v.reason)) +
                     (v.detail.empty() ? "" : ": " + markup_escape(v.detail)) + "</div>";
        }
      }
      if (dropped.empty()) dropped = r->result ? "none" : "-";
      std::string result = markup_escape(run_status(*r));
      const std::string why = r->result ? r->result->reason : r->record.reason;
      if (!why.empty()) result += "<div class=\"why\">" + markup_escape(why) + "</div>";
      s += "<tr data-task=\"" + std::to_string(t.id) + "\" class=\"st-" +
           markup_escape(run_status(*r)) + "\">" + cell(label) +
           "<td><span class=\"dot\" style=\"background:" + r->colour + "\"></span>" +
           markup_escape(r->robot()) + "</td>" +
           num_cell(fixed(r->record.assignment.traversable_distance, 1)) +
           num_cell(fixed(duration_of(*r), 1)) + num_cell(views_of(*r)) +
           num_cell(r->result ? fixed(r->result->mean_utility, 3) : "-") +
           num_cell(r->result ? percent(r->result->coverage_at_spec) : "-") +
           num_cell(r->result
                        ? fixed(r->result->mean_gsd_mm, 1) + " / " + fixed(r->result->max_gsd_mm, 1)
                        : "-") +
           num_cell(percent(adaptive_share(*r))) + cell(result) + cell(dropped) + "</tr>";
    }
  }
  return s + "</tbody></table>";
}

std::string robots_table(const ReportData& d) {
  if (d.robots.empty()) return "<p class=\"none\">No robot was assigned a task.</p>";
  std::string s =
      "<table><thead><tr><th>robot</th><th>platform</th><th>tasks</th><th>distance "
      "travelled (m)</th><th>battery (last seen)</th><th>last seen</th></tr></thead><tbody>";
  for (const auto& [id, record] : d.robots) {
    std::string tasks;
    double travelled = 0.0;
    bool any = false;
    std::string colour;
    for (const Run& r : d.runs) {
      if (r.robot() != id) continue;
      colour = r.colour;
      tasks += (tasks.empty() ? "" : ", ") + std::to_string(r.task());
      const double m = distance_travelled(r);
      if (std::isfinite(m)) {
        travelled += m;
        any = true;
      }
    }
    s += "<tr data-robot=\"" + markup_escape(id) +
         "\"><td><span class=\"dot\" style=\"background:" + colour + "\"></span>" +
         markup_escape(id) + "</td>" +
         cell(record ? markup_escape(core::to_string(record->info.limits.kind)) : "not stored") +
         cell(tasks) + num_cell(any ? fixed(travelled, 1) : "-") +
         num_cell(record && record->battery ? percent(*record->battery) : "-") +
         cell(record ? utc(record->last_seen_s) : "-") + "</tr>";
  }
  return s + "</tbody></table>";
}

// Events about the mission: its own, its assignments', and its tasks' and robots' while it
// ran (the allocation decisions, re-offers, revocations, commands).
std::string events_table(const storage::SqliteStore& store, const ReportData& d,
                         const MissionReportOptions& o) {
  std::set<std::string> subjects{"mission:" + std::to_string(d.mission.id)};
  for (const Run& r : d.runs) {
    subjects.insert("assignment:" + r.id());
    subjects.insert("robot:" + r.robot());
  }
  for (const TaskData& t : d.tasks) subjects.insert("task:" + std::to_string(t.id));
  const double from = d.mission.created_s - 1.0;
  const double to = d.mission.ended_s ? *d.mission.ended_s + 1.0 : kEverything;
  std::vector<storage::Event> events;
  std::size_t left_out = 0;
  storage::Page page(0, storage::Page::kMaxLimit);
  for (;;) {
    auto got = store.events(from, to, page);
    for (auto& e : got.items) {
      if (!subjects.count(e.subject)) continue;
      if (e.action == "robot.present") continue;  // presence flaps: not decisions
      if (events.size() < o.max_events) {
        events.push_back(std::move(e));
      } else {
        ++left_out;
      }
    }
    if (!got.more || got.next.empty()) break;
    page = storage::Page(0, storage::Page::kMaxLimit, got.next);
  }
  if (events.empty()) return "<p class=\"none\">No event was logged for this mission.</p>";
  std::string s =
      "<table class=\"events\"><thead><tr><th>time</th><th>actor</th><th>action</th>"
      "<th>subject</th><th>detail</th></tr></thead><tbody>";
  for (const storage::Event& e : events) {
    s += "<tr>" + cell(utc(e.stamp_s)) + cell(markup_escape(e.actor)) +
         cell(markup_escape(e.action)) + cell(markup_escape(e.subject)) +
         cell(markup_escape(e.detail)) + "</tr>";
  }
  s += "</tbody></table>";
  if (left_out > 0) {
    s += "<p class=\"note\">" + std::to_string(left_out) + " later event(s) left out (at most " +
         std::to_string(o.max_events) + " shown).</p>";
  }
  return s;
}

// Earlier runs of a task: those of other missions created before this one.
std::vector<const storage::TaskRun*> earlier_runs(const TaskData& t, const ReportData& d,
                                                  std::size_t max_runs) {
  std::vector<const storage::TaskRun*> out;
  for (const storage::TaskRun& h : t.history) {
    const auto& a = h.assignment.assignment;
    if (a.mission_id == d.mission.id || h.assignment.created_s >= d.mission.created_s) continue;
    if (out.size() == max_runs) break;
    out.push_back(&h);
  }
  return out;
}

std::string trend_section(const storage::SqliteStore& store, const ReportData& d,
                          const MissionReportOptions& o) {
  std::string s;
  for (const TaskData& t : d.tasks) {
    const auto runs = earlier_runs(t, d, o.max_trend_runs);
    if (runs.empty()) continue;
    s += "<h3>Task " + std::to_string(t.id) + ": " + markup_escape(t.name()) +
         "</h3><table class=\"trend\"><thead><tr><th>mission</th><th>date</th><th>robot</th>"
         "<th>result</th><th>mean utility</th><th>views visited / planned</th></tr></thead>"
         "<tbody>";
    for (const storage::TaskRun* h : runs) {
      const auto& a = h->assignment.assignment;
      const auto m = store.mission(a.mission_id);
      const std::string result = h->result ? std::string(core::to_string(h->result->status))
                                           : std::string(storage::to_string(h->assignment.status));
      s += "<tr>" +
           cell(std::to_string(a.mission_id) + (m ? " " + markup_escape(m->mission.name) : "")) +
           cell(utc(h->assignment.created_s)) + cell(markup_escape(a.robot_id)) +
           cell(markup_escape(result)) +
           num_cell(h->result ? fixed(h->result->mean_utility, 3) : "-") +
           num_cell(h->result ? std::to_string(h->result->views_visited) + " / " +
                                    std::to_string(h->result->views_planned)
                              : "-") +
           "</tr>";
    }
    s += "</tbody></table>";
  }
  if (s.empty()) {
    return "<p class=\"none\">No task of this mission ran in an earlier mission: no trend "
           "yet.</p>";
  }
  return s;
}

// The map change from the version each task was last visited on to this mission's version:
// the stored changes between consecutive versions (a change not computed is said so).
std::string map_change_section(const storage::SqliteStore& store, const ReportData& d,
                               std::vector<storage::Box>& regions) {
  const auto& m = d.mission.mission;
  std::map<std::uint64_t, std::vector<std::int64_t>> since;  // last visit's version -> tasks
  for (const TaskData& t : d.tasks) {
    const auto runs = earlier_runs(t, d, 1);
    if (runs.empty()) continue;
    if (const auto before = store.mission(runs.front()->assignment.assignment.mission_id)) {
      if (before->mission.map_id == m.map_id) since[before->mission.map_version].push_back(t.id);
    }
  }
  if (since.empty()) {
    return "<p class=\"none\">No task of this mission was visited before on this map.</p>";
  }
  std::string s;
  for (const auto& [from, tasks] : since) {
    std::string names;
    for (const std::int64_t id : tasks) names += (names.empty() ? "" : ", ") + std::to_string(id);
    s +=
        "<h3>Since version " + std::to_string(from) + " (last visit of task(s) " + names + ")</h3>";
    if (from >= m.map_version) {
      s += "<p>The map has no newer version since: version " + std::to_string(m.map_version) +
           ".</p>";
      continue;
    }
    s += "<table><thead><tr><th>versions</th><th>voxels added</th><th>removed</th>"
         "<th>changed</th><th>regions</th></tr></thead><tbody>";
    for (std::uint64_t v = from; v < m.map_version; ++v) {
      const auto change = store.map_change(m.map_id, v, v + 1);
      const std::string versions = std::to_string(v) + " &rarr; " + std::to_string(v + 1);
      if (!change) {
        s += "<tr>" + cell(versions) +
             "<td colspan=\"4\" class=\"none\">not stored (not computed, e.g. the resolutions "
             "differ)</td></tr>";
        continue;
      }
      std::string boxes;
      for (const storage::Box& b : change->regions) {
        regions.push_back(b);
        boxes += "<div>[" + fixed(b.min.x(), 1) + ", " + fixed(b.min.y(), 1) + ", " +
                 fixed(b.min.z(), 1) + "] - [" + fixed(b.max.x(), 1) + ", " + fixed(b.max.y(), 1) +
                 ", " + fixed(b.max.z(), 1) + "] m</div>";
      }
      s += "<tr>" + cell(versions) + num_cell(std::to_string(change->added)) +
           num_cell(std::to_string(change->removed)) + num_cell(std::to_string(change->changed)) +
           cell(boxes.empty() ? "none" : boxes) + "</tr>";
    }
    s += "</tbody></table>";
  }
  return s;
}

constexpr const char* kStyle = R"(
body{font:14px/1.4 system-ui,-apple-system,"Segoe UI",Roboto,"DejaVu Sans",sans-serif;color:#222;margin:24px;background:#fff}
h1{font-size:22px;margin:0 0 4px}h2{font-size:18px;margin:28px 0 8px;border-bottom:1px solid #ddd}
h3{font-size:15px;margin:18px 0 6px}
table{border-collapse:collapse;margin:6px 0 12px}th,td{border:1px solid #ddd;padding:3px 7px;vertical-align:top;text-align:left}
th{background:#f3f3f3;font-weight:600}td.n{text-align:right;font-variant-numeric:tabular-nums}
.none{color:#777;font-style:italic}.note{color:#555;font-size:12px}.why{color:#a33;font-size:12px}
.dot{display:inline-block;width:10px;height:10px;border-radius:5px;margin-right:5px}
.charts{display:flex;flex-wrap:wrap;gap:8px}svg text{font-size:11px;fill:#333}
svg .ct{font-size:13px;font-weight:600}svg .grid{stroke:#e2e2e2}svg .roi{font-size:12px;font-weight:700;fill:#6a1b9a}
.legend span{margin-right:14px}.meta td:first-child{color:#555}
tr.st-completed td:nth-child(10){color:#2e7d32}tr.st-unreachable td:nth-child(10),tr.st-failed td:nth-child(10){color:#c62828}
)";

}  // namespace

std::optional<std::string> render_mission_report(const storage::SqliteStore& store,
                                                 std::int64_t mission_id,
                                                 const MissionReportOptions& options) {
  if (options.max_points < 2) {
    throw std::invalid_argument("max_points: " + std::to_string(options.max_points) +
                                " is too few; accepted: 2 or more");
  }
  if (options.max_map_cells < 8) {
    throw std::invalid_argument("max_map_cells: " + std::to_string(options.max_map_cells) +
                                " is too few; accepted: 8 or more");
  }
  auto mission = store.mission(mission_id);
  if (!mission) return std::nullopt;
  const ReportData d = read_report(store, std::move(*mission));
  const auto& m = d.mission;

  std::vector<storage::Box> change_regions;
  const std::string changes = map_change_section(store, d, change_regions);

  std::size_t completed = 0;
  for (const Run& r : d.runs) {
    completed += r.result && r.result->status == core::ResultStatus::kCompleted ? 1 : 0;
  }
  const std::string title = "Mission " + std::to_string(m.id) + ": " + m.mission.name;
  std::string h = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" +
                  markup_escape(title) + "</title><style>" + kStyle + "</style></head><body>";
  h += "<h1>" + markup_escape(title) + "</h1>";
  h += "<table class=\"meta\"><tbody>";
  h +=
      "<tr><td>status</td><td><b>" + markup_escape(storage::to_string(m.status)) + "</b></td></tr>";
  h += "<tr><td>map</td><td>" + markup_escape(m.mission.map_id) + " version " +
       std::to_string(m.mission.map_version) + "</td></tr>";
  h += "<tr><td>requested by</td><td>" + markup_escape(m.mission.requested_by) + "</td></tr>";
  h += "<tr><td>created / started / ended</td><td>" + utc(m.created_s) + " / " + utc(m.started_s) +
       " / " + utc(m.ended_s) + "</td></tr>";
  if (m.started_s && m.ended_s) {
    h += "<tr><td>duration</td><td>" + fixed(*m.ended_s - *m.started_s, 1) + " s</td></tr>";
  }
  h += "<tr><td>tasks / runs / completed</td><td>" + std::to_string(d.tasks.size()) + " / " +
       std::to_string(d.runs.size()) + " / " + std::to_string(completed) + "</td></tr>";
  h += "</tbody></table>";

  h += "<h2>Top view</h2>";
  h += top_view(d, options, change_regions);
  h += "<p class=\"legend\"><span>floor plan: the map's voxels projected to the floor (light: "
       "drift floor, dark: walls)</span><span style=\"color:#6a1b9a\">&#9632; ROI (T = task "
       "id), &#9675; view pose with heading</span><span style=\"color:#c79a00\">&#9644; "
       "adaptive tracking</span><span style=\"color:#e64a19\">&#9633; map change since the "
       "last visit</span><span>&#9679; start, &#9632; last pose of each run</span></p>";

  h += "<h2>Tasks</h2>" + tasks_table(d);
  h += "<p class=\"note\">Traversable distance: the allocation's distance from the robot to "
       "the task over the pathway graph. Duration and the charts' times are on the robot's clock "
       "(a simulated robot may run faster than the server's). Adaptive share: the fraction of "
       "inspection samples "
       "tracked on the local (adaptive) plan.</p>";

  h += "<h2>Time series</h2>";
  if (d.runs.empty()) h += "<p class=\"none\">No task was assigned: no run to chart.</p>";
  for (std::size_t i = 0; i < d.runs.size(); ++i) {
    const Run& r = d.runs[i];
    const TaskData* task = nullptr;
    for (const TaskData& t : d.tasks) {
      if (t.id == r.task()) task = &t;
    }
    if (task == nullptr) continue;
    h += "<h3 data-run=\"" + markup_escape(r.id()) +
         "\"><span class=\"dot\" style=\"background:" + r.colour + "\"></span>Task " +
         std::to_string(task->id) + " " + markup_escape(task->name()) + " by " +
         markup_escape(r.robot()) + " (" + markup_escape(r.id()) + ", " +
         markup_escape(run_status(r)) + ")</h3>";
    h += run_charts(r, *task, options, i);
  }

  h += "<h2>Robots</h2>" + robots_table(d);
  h += "<p class=\"note\">Battery: the robot's last reported state of charge (the database "
       "keeps only the last one).</p>";
  h += "<h2>Trend: the same tasks in earlier missions</h2>" + trend_section(store, d, options);
  h += "<h2>Map change since the last visit</h2>" + changes;
  h += "<h2>Events</h2>" + events_table(store, d, options);
  h += "<p class=\"note\">Made by adit-server from its database; opens offline (no script, no "
       "external resource).</p></body></html>\n";
  return h;
}

}  // namespace adit::server
