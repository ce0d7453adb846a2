#include "adit/server/run_report.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <initializer_list>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <utility>

namespace adit::server {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The progress CSV's columns, in order (write_progress_csv / read_progress_csv).
constexpr std::string_view kCsvHeader =
    "seq,stamp_s,phase,x,y,z,yaw,mode,gamma_s,viewing_distance,viewing_distance_error,utility,"
    "rmse_before,rmse_after,views_visited,views_planned,path_length,views_dropped";
constexpr std::size_t kCsvColumns = 18;

template <typename Enum>
Enum enum_named(std::string_view name, std::initializer_list<Enum> values, const char* what) {
  std::string accepted;
  for (const Enum v : values) {
    if (core::to_string(v) == name) return v;
    accepted += (accepted.empty() ? "" : ", ") + std::string(core::to_string(v));
  }
  throw std::invalid_argument(std::string(what) + " '" + std::string(name) + "' is not one of " +
                              accepted);
}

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
  return enum_named(name,
                    {core::DropReason::kInCollision, core::DropReason::kUnreachable,
                     core::DropReason::kNoProgress, core::DropReason::kOther},
                    "summary: dropped reason");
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

nlohmann::json summary_to_json(const RunSummary& s) {
  nlohmann::json dropped = nlohmann::json::array();
  for (const auto& d : s.dropped) {
    dropped.push_back({{"plan_index", d.plan_index},
                       {"reason", core::to_string(d.reason)},
                       {"detail", d.detail}});
  }
  return {{"label", s.label},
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
          {"dropped", dropped},
          {"error_threshold", number(s.error_threshold)},
          {"steady_mean_error", number(s.steady_mean_error)},
          {"steady_rms_error", number(s.steady_rms_error)},
          {"path_length", number(s.path_length)},
          {"d_view", number(s.d_view)},
          {"deviation_threshold", number(s.deviation_threshold)}};
}

}  // namespace

RunSummary summarize(const std::string& label, const AssignmentRecord& record,
                     double error_threshold) {
  if (!(error_threshold > 0.0)) {
    throw std::invalid_argument("summarize: error_threshold must be > 0");
  }
  RunSummary s;
  s.label = label;
  s.error_threshold = error_threshold;
  s.samples = record.progress.size();
  s.d_view = record.assignment.camera.d_view();
  s.deviation_threshold = record.assignment.deviation_threshold;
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
    s.path_length = r.path_length;
  } else if (!record.progress.empty()) {
    // No result (timeout, interruption): what the last sample says so far.
    s.status = "none";
    const core::ProgressSample& last = record.progress.rbegin()->second;
    s.views_visited = last.views_visited;
    s.views_planned = last.views_planned;
    s.views_dropped = last.views_dropped;
    s.path_length = last.path_length;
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
  // The steady error: every inspecting sample after the last bad one (all of them when none
  // was bad), only when it settled.
  s.steady_mean_error = kNaN;
  s.steady_rms_error = kNaN;
  if (std::isfinite(s.settle_time_s)) {
    double sum = 0.0;
    double sum_sq = 0.0;
    std::size_t n = 0;
    for (const auto& [seq, p] : record.progress) {
      if (p.phase != core::TaskPhase::kInspecting || (last_bad && p.stamp_s <= *last_bad)) continue;
      sum += p.viewing_distance_error;
      sum_sq += p.viewing_distance_error * p.viewing_distance_error;
      ++n;
    }
    s.steady_mean_error = sum / static_cast<double>(n);  // n > 0: the last sample was good
    s.steady_rms_error = std::sqrt(sum_sq / static_cast<double>(n));
  }
  return s;
}

void write_progress_csv(const std::filesystem::path& path, const AssignmentRecord& record) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path.string());
  out << kCsvHeader << '\n';
  out << std::setprecision(17);  // every double read back to the same bits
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

std::vector<core::ProgressSample> read_progress_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::string line;
  if (!std::getline(in, line) || line != kCsvHeader) {
    throw std::invalid_argument(path.string() + ":1: not a progress CSV; expected the header " +
                                std::string(kCsvHeader));
  }
  std::vector<core::ProgressSample> out;
  for (std::size_t number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    std::vector<std::string_view> cells;
    for (std::size_t from = 0;;) {
      const std::size_t comma = line.find(',', from);
      cells.emplace_back(line.data() + from,
                         (comma == std::string::npos ? line.size() : comma) - from);
      if (comma == std::string::npos) break;
      from = comma + 1;
    }
    const std::string where = path.string() + ":" + std::to_string(number) + ": ";
    if (cells.size() != kCsvColumns) {
      throw std::invalid_argument(where + std::to_string(cells.size()) + " columns; expected " +
                                  std::to_string(kCsvColumns));
    }
    std::size_t column = 0;
    const auto real = [&]() {
      const std::string cell(cells[column++]);
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);  // "nan" too
      if (cell.empty() || end != cell.c_str() + cell.size()) {
        throw std::invalid_argument(where + "column " + std::to_string(column) + ": '" + cell +
                                    "' is not a number");
      }
      return v;
    };
    const auto count = [&](std::uint64_t max) {
      const std::string_view cell = cells[column++];
      std::uint64_t v = 0;
      const auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
      if (ec != std::errc{} || ptr != cell.data() + cell.size() || v > max) {
        throw std::invalid_argument(where + "column " + std::to_string(column) + ": '" +
                                    std::string(cell) + "' is not a count in 0.." +
                                    std::to_string(max));
      }
      return v;
    };
    constexpr std::uint64_t kMax32 = std::numeric_limits<std::uint32_t>::max();
    const auto name = [&]() { return std::string(cells[column++]); };
    core::ProgressSample p;
    try {
      p.seq = count(core::kMaxCounter);
      p.stamp_s = real();
      p.phase = enum_named(
          name(),
          {core::TaskPhase::kIdle, core::TaskPhase::kNavigating, core::TaskPhase::kInspecting,
           core::TaskPhase::kReturning, core::TaskPhase::kPaused, core::TaskPhase::kDone},
          "phase");
      p.pose.position.x() = real();
      p.pose.position.y() = real();
      p.pose.position.z() = real();
      p.pose.yaw = real();
      p.mode =
          enum_named(name(), {core::TrackingMode::kGlobal, core::TrackingMode::kAdaptive}, "mode");
      p.gamma_s = real();
      p.viewing_distance = real();
      p.viewing_distance_error = real();
      p.utility = real();
      p.rmse_before = real();
      p.rmse_after = real();
      p.views_visited = static_cast<std::uint32_t>(count(kMax32));
      p.views_planned = static_cast<std::uint32_t>(count(kMax32));
      p.path_length = real();
      p.views_dropped = static_cast<std::uint32_t>(count(kMax32));
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      throw std::invalid_argument(what.rfind(where, 0) == 0 ? what : where + what);
    }
    out.push_back(std::move(p));
  }
  return out;
}

void write_summary_json(const std::filesystem::path& path, const RunSummary& s) {
  std::ofstream out(path);
  out << summary_to_json(s).dump(2) << '\n';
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
  s.error_threshold = read_number(j, "error_threshold");
  s.steady_mean_error = read_number(j, "steady_mean_error");
  s.steady_rms_error = read_number(j, "steady_rms_error");
  s.path_length = read_number(j, "path_length");
  s.d_view = read_number(j, "d_view");
  s.deviation_threshold = read_number(j, "deviation_threshold");
  return s;
}

Acceptance check_acceptance(const std::vector<RunSummary>& runs, double within_s) {
  if (runs.size() < 2) {
    throw std::invalid_argument("check_acceptance: " + std::to_string(runs.size()) +
                                " runs; accepted: at least two (the adaptive one first)");
  }
  if (!std::isfinite(within_s) || !(within_s > 0.0)) {
    throw std::invalid_argument("check_acceptance: within_s must be a finite number > 0");
  }
  Acceptance a;
  a.within_s = within_s;
  const RunSummary& first = runs.front();
  a.met = std::isfinite(first.settle_time_s) && first.settle_time_s <= within_s;
  std::ostringstream v;
  v << first.label << " "
    << (std::isfinite(first.settle_time_s)
            ? "stays below " + fixed(first.error_threshold, 2) + " m after " +
                  fixed(first.settle_time_s, 1) + " s"
            : "never stays below " + fixed(first.error_threshold, 2) + " m")
    << " (goal: within " << fixed(within_s, 1) << " s)";
  for (std::size_t i = 1; i < runs.size(); ++i) {
    const RunSummary& r = runs[i];
    const bool never = !std::isfinite(r.settle_time_s);
    a.met = a.met && never;
    v << "; " << r.label << " "
      << (never ? "never does" : "stays below after " + fixed(r.settle_time_s, 1) + " s")
      << " (goal: never)";
  }
  for (const auto& r : runs) {
    if (r.status != "completed") {
      a.met = false;
      v << "; " << r.label << " ended " << r.status << " (goal: completed)";
    }
  }
  v << ": " << (a.met ? "met" : "NOT met");
  a.verdict = v.str();
  return a;
}

namespace {

// The comparison's rows: a measure's name and one cell per run.
std::vector<std::pair<std::string, std::vector<std::string>>> comparison_rows(
    const std::vector<RunSummary>& runs) {
  const std::string threshold = fixed(runs.empty() ? 0.25 : runs.front().error_threshold, 2);
  std::vector<std::pair<std::string, std::vector<std::string>>> rows = {
      {"result", {}},
      {"time until error stays < " + threshold + " m (s)", {}},
      {"error after it, mean / RMS (m)", {}},
      {"RMS viewing-distance error (m)", {}},
      {"mean viewpoint utility", {}},
      {"min viewpoint utility", {}},
      {"ticks in adaptive mode", {}},
      {"views visited / planned", {}},
      {"views dropped", {}},
      {"path length (m)", {}},
      {"task time (s)", {}},
      {"progress samples", {}},
  };
  for (const auto& r : runs) {
    std::size_t i = 0;
    rows[i++].second.push_back(r.status);
    rows[i++].second.push_back(std::isfinite(r.settle_time_s) ? fixed(r.settle_time_s, 1)
                                                              : "never");
    rows[i++].second.push_back(std::isfinite(r.settle_time_s)
                                   ? fixed(r.steady_mean_error, 3) + " / " +
                                         fixed(r.steady_rms_error, 3)
                                   : "n/a");
    rows[i++].second.push_back(fixed(r.rms_distance_error, 3));
    rows[i++].second.push_back(fixed(r.mean_utility, 3));
    rows[i++].second.push_back(fixed(r.min_utility, 3));
    rows[i++].second.push_back(fixed(100.0 * r.adaptive_share, 1) + " %");
    rows[i++].second.push_back(std::to_string(r.views_visited) + " / " +
                               std::to_string(r.views_planned));
    rows[i++].second.push_back(dropped_cell(r));
    rows[i++].second.push_back(fixed(r.path_length, 1));
    rows[i++].second.push_back(fixed(r.duration_s, 1));
    rows[i++].second.push_back(std::to_string(r.samples));
  }
  return rows;
}

// A Markdown table cell: pipes escaped, no line breaks.
std::string markdown_cell(std::string text) {
  std::string out;
  for (const char c : text) {
    if (c == '|')
      out += "\\|";
    else
      out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out;
}

}  // namespace

std::string comparison_table(const std::vector<RunSummary>& runs) {
  const auto rows = comparison_rows(runs);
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

std::string comparison_markdown(const std::vector<RunSummary>& runs,
                                const std::optional<Acceptance>& acceptance) {
  std::ostringstream out;
  out << "| measure |";
  for (const auto& r : runs) out << ' ' << markdown_cell(r.label) << " |";
  out << "\n|---|";
  for (std::size_t c = 0; c < runs.size(); ++c) out << "---:|";
  out << '\n';
  for (const auto& [name, values] : comparison_rows(runs)) {
    out << "| " << markdown_cell(name) << " |";
    for (const auto& v : values) out << ' ' << markdown_cell(v) << " |";
    out << '\n';
  }
  if (acceptance) out << "\nAcceptance: " << acceptance->verdict << '\n';
  return out.str();
}

std::string comparison_json(const std::vector<RunSummary>& runs,
                            const std::optional<Acceptance>& acceptance) {
  nlohmann::json j = {{"runs", nlohmann::json::array()}};
  for (const auto& r : runs) j["runs"].push_back(summary_to_json(r));
  if (acceptance) {
    j["acceptance"] = {{"within_s", acceptance->within_s},
                       {"met", acceptance->met},
                       {"verdict", acceptance->verdict}};
  }
  return j.dump(2) + "\n";
}

}  // namespace adit::server
