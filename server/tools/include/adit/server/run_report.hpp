#pragma once

#include "adit/server/dispatcher.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace adit::server {

/// The summary of one recorded run (a row of the demo's table).
struct RunSummary {
  std::string label;
  std::string status;  ///< core::to_string(ResultStatus), or "none" without a result
  std::string reason;
  /// Inspection time (s, from the first inspecting sample) after which the viewing-distance
  /// error stayed below the threshold; NaN when it never settled.
  double settle_time_s{0.0};
  double mean_utility{0.0};
  double min_utility{0.0};
  double rms_distance_error{0.0};  ///< m
  double adaptive_share{0.0};
  std::uint32_t views_visited{0};
  std::uint32_t views_planned{0};
  std::size_t samples{0};
  double duration_s{0.0};
  std::uint32_t views_dropped{0};
  std::vector<core::DroppedView> dropped;  ///< the result's dropped views, in the order dropped
};

/// Summary of `record`: the result's measures (without a result: status "none", the views
/// of the last progress sample and the time it covers) plus the settle time computed from
/// the progress samples for `error_threshold` (m, > 0; throws std::invalid_argument
/// otherwise).
[[nodiscard]] RunSummary summarize(const std::string& label, const AssignmentRecord& record,
                                   double error_threshold = 0.25);

/// Writes every progress sample (seq order) as CSV with a header; throws std::runtime_error
/// when the file cannot be written.
void write_progress_csv(const std::filesystem::path& path, const AssignmentRecord& record);
/// Writes / reads a summary as JSON; throw std::runtime_error (I/O) or
/// std::invalid_argument (malformed file, naming the field).
void write_summary_json(const std::filesystem::path& path, const RunSummary& summary);
[[nodiscard]] RunSummary read_summary_json(const std::filesystem::path& path);

/// The runs side by side, one column per run, one row per measure (plain text).
[[nodiscard]] std::string comparison_table(const std::vector<RunSummary>& runs);

}  // namespace adit::server
