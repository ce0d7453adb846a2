#pragma once

#include "adit/core/mission.hpp"
#include "adit/server/run_report.hpp"

#include <string>
#include <vector>

namespace adit::server {

/// One run of a comparison figure: its summary and its progress samples (seq order).
struct ComparedRun {
  RunSummary summary;
  std::vector<core::ProgressSample> samples;
};

/// The paper-style comparison figure as one self-contained SVG document (no scripts, no
/// external references): three panels over inspection time (s from each run's first
/// inspecting sample), one line per run - the viewing distance with d_view and the band of
/// +-error_threshold around it (and where each run settles), Gamma_s with the threshold
/// Gamma_t, and the viewpoint utility. d_view, Gamma_t and the threshold are the first run's.
/// Only inspecting samples are drawn; NaN values break a line. Throws std::invalid_argument
/// for no runs. Pure function.
[[nodiscard]] std::string comparison_svg(const std::vector<ComparedRun>& runs,
                                         const std::string& title);

}  // namespace adit::server
