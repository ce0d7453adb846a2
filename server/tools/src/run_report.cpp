#include "adit/server/run_report.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace adit::server {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// JSON has no NaN: it is written as null and read back as NaN.
nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }

double read_number(const nlohmann::json& j, const char* field) {
  if (!j.contains(field)) {
    throw std::invalid_argument(std::string("summary: missing field '") + field + "'");
  }
  if (j.at(field).is_null()) return kNaN;
  if (!j.at(field).is_number()) {
    throw std::invalid_argument(std::string("summary: field '") + field + "' is not a number");
  }
  return j.at(field).get<double>();
}

core::DropReason drop_reason_named(const std::string& name) {
  for (const auto r : {core::DropReason::kInCollision, core::DropReason::kUnreachable,
                       core::DropReason::kNoProgress, core::DropReason::kOther}) {
    if (core::to_string(r) == name) return r;
  }
  throw std::invalid_argument("summary: dropped reason '" + name +
                              "' is not one of in_collision, unreachable, no_progress, other");
}

// "3 (2 unreachable, 1 in_collision)": the count, then how many of each reason.
std::string dropped_cell(const RunSummary& r) {
  std::string cell = std::to_string(r.views_dropped);
  std::vector<std::pair<core::DropReason, int>> counts;
  for (const auto& d : r.dropped) {
    auto it = std::find_if(counts.begin(), counts.end(),
                           [&](const auto& c) { return c.first == d.reason; });
    if (it == counts.end()) it = counts.insert(counts.end(), {d.reason, 0});
    ++it->second;
  }
  for (std::size_t i = 0; i < counts.size(); ++i) {
    cell += (i == 0 ? " (" : ", ") + std::to_string(counts[i].second) + " " +
            std::string(core::to_string(counts[i].first));
  }
  return counts.empty() ? cell : cell + ")";
}

std::string fixed(double v, int digits) {
  if (!std::isfinite(v)) return "n/a";
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

}  // namespace

RunSummary summarize(const std::string& label, const AssignmentRecord& record,
                     double error_threshold) {
  if (!(error_threshold > 0.0)) {
    throw std::invalid_argument("summarize: error_threshold must be > 0");
  }
  RunSummary s;
  s.label = label;
  s.samples = record.progress.size();
  if (record.result) {
    const core::TaskResult& r = *record.result;
    s.status = std::string(core::to_string(r.status));
    s.reason = r.reason;
    s.mean_utility = r.mean_utility;
    s.min_utility = r.min_utility;
    s.rms_distance_error = r.rms_distance_error;
    s.adaptive_share = r.adaptive_share;
    s.views_visited = r.views_visited;
    s.views_planned = r.views_planned;
    s.duration_s = r.duration_s;
    s.views_dropped = r.views_dropped;
    s.dropped = r.dropped;
  } else if (!record.progress.empty()) {
    // No result (timeout, interruption): what the last sample says so far.
    s.status = "none";
    const core::ProgressSample& last = record.progress.rbegin()->second;
    s.views_visited = last.views_visited;
    s.views_planned = last.views_planned;
    s.views_dropped = last.views_dropped;
    s.duration_s = last.stamp_s - record.progress.begin()->second.stamp_s;
  } else {
    s.status = "none";
  }
  // Settle time: after the last inspecting sample at or above the threshold (or without a
  // surface in view), measured from the first inspecting sample.
  std::optional<double> first;
  std::optional<double> last_bad;
  double last_stamp = kNaN;
  for (const auto& [seq, p] : record.progress) {
    if (p.phase != core::TaskPhase::kInspecting) continue;
    if (!first) first = p.stamp_s;
    last_stamp = p.stamp_s;
    if (!(p.viewing_distance_error < error_threshold)) last_bad = p.stamp_s;
  }
  if (!first) {
    s.settle_time_s = kNaN;
  } else if (!last_bad) {
    s.settle_time_s = 0.0;
  } else if (*last_bad >= last_stamp) {
    s.settle_time_s = kNaN;  // still off at the end
  } else {
    s.settle_time_s = *last_bad - *first;
  }
  return s;
}

void write_progress_csv(const std::filesystem::path& path, const AssignmentRecord& record) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path.string());
  out << "seq,stamp_s,phase,x,y,z,yaw,mode,gamma_s,viewing_distance,viewing_distance_error,"
         "utility,rmse_before,rmse_after,views_visited,views_planned,path_length,views_dropped\n";
  out << std::setprecision(9);
  for (const auto& [seq, p] : record.progress) {
    out << p.seq << ',' << p.stamp_s << ',' << core::to_string(p.phase) << ','
        << p.pose.position.x() << ',' << p.pose.position.y() << ',' << p.pose.position.z() << ','
        << p.pose.yaw << ',' << core::to_string(p.mode) << ',' << p.gamma_s << ','
        << p.viewing_distance << ',' << p.viewing_distance_error << ',' << p.utility << ','
        << p.rmse_before << ',' << p.rmse_after << ',' << p.views_visited << ',' << p.views_planned
        << ',' << p.path_length << ',' << p.views_dropped << '\n';
  }
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

void write_summary_json(const std::filesystem::path& path, const RunSummary& s) {
  nlohmann::json dropped = nlohmann::json::array();
  for (const auto& d : s.dropped) {
    dropped.push_back({{"plan_index", d.plan_index},
                       {"reason", core::to_string(d.reason)},
                       {"detail", d.detail}});
  }
  const nlohmann::json j = {{"label", s.label},
                            {"status", s.status},
                            {"reason", s.reason},
                            {"settle_time_s", number(s.settle_time_s)},
                            {"mean_utility", number(s.mean_utility)},
                            {"min_utility", number(s.min_utility)},
                            {"rms_distance_error", number(s.rms_distance_error)},
                            {"adaptive_share", number(s.adaptive_share)},
                            {"views_visited", s.views_visited},
                            {"views_planned", s.views_planned},
                            {"samples", s.samples},
                            {"duration_s", number(s.duration_s)},
                            {"views_dropped", s.views_dropped},
                            {"dropped", dropped}};
  std::ofstream out(path);
  out << j.dump(2) << '\n';
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

RunSummary read_summary_json(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    throw std::invalid_argument(path.string() + " is not a JSON object");
  }
  RunSummary s;
  try {
    s.label = j.at("label").get<std::string>();
    s.status = j.at("status").get<std::string>();
    s.reason = j.at("reason").get<std::string>();
    s.views_visited = j.at("views_visited").get<std::uint32_t>();
    s.views_planned = j.at("views_planned").get<std::uint32_t>();
    s.samples = j.at("samples").get<std::size_t>();
    s.views_dropped = j.at("views_dropped").get<std::uint32_t>();
    for (const auto& d : j.at("dropped")) {
      s.dropped.push_back(core::DroppedView{d.at("plan_index").get<std::uint32_t>(),
                                            drop_reason_named(d.at("reason").get<std::string>()),
                                            d.at("detail").get<std::string>()});
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(path.string() + ": " + e.what());
  }
  s.settle_time_s = read_number(j, "settle_time_s");
  s.mean_utility = read_number(j, "mean_utility");
  s.min_utility = read_number(j, "min_utility");
  s.rms_distance_error = read_number(j, "rms_distance_error");
  s.adaptive_share = read_number(j, "adaptive_share");
  s.duration_s = read_number(j, "duration_s");
  return s;
}

std::string comparison_table(const std::vector<RunSummary>& runs) {
  std::vector<std::pair<std::string, std::vector<std::string>>> rows = {
      {"result", {}},
      {"time to error < 0.25 m (s)", {}},
      {"mean viewpoint utility", {}},
      {"min viewpoint utility", {}},
      {"RMS viewing-distance error (m)", {}},
      {"ticks in adaptive mode", {}},
      {"views visited / planned", {}},
      {"views dropped", {}},
      {"task time (s)", {}},
      {"progress samples", {}},
  };
  for (const auto& r : runs) {
    rows[0].second.push_back(r.status);
    rows[1].second.push_back(std::isfinite(r.settle_time_s) ? fixed(r.settle_time_s, 1) : "never");
    rows[2].second.push_back(fixed(r.mean_utility, 3));
    rows[3].second.push_back(fixed(r.min_utility, 3));
    rows[4].second.push_back(fixed(r.rms_distance_error, 3));
    rows[5].second.push_back(fixed(100.0 * r.adaptive_share, 1) + " %");
    rows[6].second.push_back(std::to_string(r.views_visited) + " / " +
                             std::to_string(r.views_planned));
    rows[7].second.push_back(dropped_cell(r));
    rows[8].second.push_back(fixed(r.duration_s, 1));
    rows[9].second.push_back(std::to_string(r.samples));
  }
  std::size_t name_width = 0;
  for (const auto& [name, values] : rows) name_width = std::max(name_width, name.size());
  std::vector<std::size_t> widths;
  for (std::size_t c = 0; c < runs.size(); ++c) {
    std::size_t w = runs[c].label.size();
    for (const auto& [name, values] : rows) w = std::max(w, values[c].size());
    widths.push_back(w);
  }
  std::ostringstream out;
  out << std::left << std::setw(static_cast<int>(name_width)) << "measure";
  for (std::size_t c = 0; c < runs.size(); ++c) {
    out << " | " << std::setw(static_cast<int>(widths[c])) << runs[c].label;
  }
  out << '\n' << std::string(name_width, '-');
  for (const std::size_t w : widths) out << "-+-" << std::string(w, '-');
  out << '\n';
  for (const auto& [name, values] : rows) {
    out << std::setw(static_cast<int>(name_width)) << name;
    for (std::size_t c = 0; c < runs.size(); ++c) {
      out << " | " << std::setw(static_cast<int>(widths[c])) << values[c];
    }
    out << '\n';
  }
  return out.str();
}

}  // namespace adit::server
