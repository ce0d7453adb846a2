#pragma once

#include "adit/server/dispatcher.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace adit::server {

/// The summary of one recorded run (a row of the demo's table).
struct RunSummary {
  std::string label;
  std::string status;  ///< core::to_string(ResultStatus), or "none" without a result
  std::string reason;
  double error_threshold{0.25};  ///< m, the viewing-distance offset the settle time is for
  /// Inspection time (s, from the first inspecting sample) after which the viewing-distance
  /// error stayed below error_threshold; NaN when it never settled.
  double settle_time_s{0.0};
  /// Mean and RMS viewing-distance error (m) of the inspecting samples after the settle time;
  /// NaN when it never settled.
  double steady_mean_error{0.0};
  double steady_rms_error{0.0};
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
  double path_length{0.0};                 ///< m, travelled in the assignment
  double d_view{0.0};                      ///< m, the camera's viewing distance (assignment)
  double deviation_threshold{0.0};         ///< Gamma_t of the assignment
};

/// Summary of `record`: the result's measures (without a result: status "none", the views,
/// path and time of the last progress sample) plus the settle time and the steady error
/// after it, computed from the inspecting progress samples for `error_threshold` (m, > 0;
/// throws std::invalid_argument otherwise), and the assignment's d_view and Gamma_t.
[[nodiscard]] RunSummary summarize(const std::string& label, const AssignmentRecord& record,
                                   double error_threshold = 0.25);

/// Writes every progress sample (seq order) as CSV with a header; throws std::runtime_error
/// when the file cannot be written.
void write_progress_csv(const std::filesystem::path& path, const AssignmentRecord& record);
/// Reads what write_progress_csv wrote, in file order; throws std::runtime_error (I/O) or
/// std::invalid_argument (another header, a short row, a bad number or name; naming the
/// file, line and column).
[[nodiscard]] std::vector<core::ProgressSample> read_progress_csv(
    const std::filesystem::path& path);
/// Writes / reads a summary as JSON; throw std::runtime_error (I/O) or
/// std::invalid_argument (malformed file, naming the field).
void write_summary_json(const std::filesystem::path& path, const RunSummary& summary);
[[nodiscard]] RunSummary read_summary_json(const std::filesystem::path& path);

/// The paper's acceptance (issue 14) over runs of one scenario: the first run's
/// viewing-distance error stays below its threshold within `within_s` s of inspection, no
/// other run's ever settles, and every run completed.
struct Acceptance {
  double within_s{5.0};
  bool met{false};
  std::string verdict;  ///< one line: what each run did, then "met" or "NOT met"
};
/// Checks `runs` (at least two; throws std::invalid_argument otherwise, or for `within_s` not
/// finite and > 0).
[[nodiscard]] Acceptance check_acceptance(const std::vector<RunSummary>& runs, double within_s);

/// The runs side by side, one column per run, one row per measure (plain text).
[[nodiscard]] std::string comparison_table(const std::vector<RunSummary>& runs);
/// The same rows as a Markdown table, followed by the acceptance verdict when given.
[[nodiscard]] std::string comparison_markdown(const std::vector<RunSummary>& runs,
                                              const std::optional<Acceptance>& acceptance);
/// The runs' summaries (as write_summary_json writes each) and the acceptance when given, as
/// one JSON document: {"runs": [...], "acceptance": {"within_s", "met", "verdict"}}.
[[nodiscard]] std::string comparison_json(const std::vector<RunSummary>& runs,
                                          const std::optional<Acceptance>& acceptance);

}  // namespace adit::server
