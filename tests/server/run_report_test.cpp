// The dispatcher's run report (adit-dispatch run / compare): summaries, their JSON and the
// side-by-side table, with the dropped view poses of a result; the progress CSV read back;
// the paper comparison's settle time, steady error, acceptance, Markdown, JSON and figure.

#include "adit/server/comparison_figure.hpp"
#include "adit/server/dispatch_cli.hpp"
#include "adit/server/run_report.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace adit::server {
namespace {

// A finished run: three inspecting samples, the second after a pose was dropped, and a
// result with three dropped views.
AssignmentRecord dropping_run() {
  AssignmentRecord r;
  r.assignment.assignment_id = "a-1";
  for (std::uint64_t seq = 0; seq < 3; ++seq) {
    core::ProgressSample s;
    s.seq = seq;
    s.stamp_s = 10.0 + static_cast<double>(seq);
    s.phase = seq == 2 ? core::TaskPhase::kDone : core::TaskPhase::kInspecting;
    s.viewing_distance_error = 0.1;
    s.views_dropped = seq == 0 ? 0 : 3;
    r.progress[seq] = s;
  }
  core::TaskResult res;
  res.status = core::ResultStatus::kCompleted;
  res.reason = "9 of 12 view poses visited, 3 dropped: ...";
  res.views_visited = 9;
  res.views_planned = 12;
  res.mean_utility = 0.75;
  res.min_utility = 0.5;
  res.rms_distance_error = 0.1;
  res.duration_s = 42.0;
  res.dropped = {{4, core::DropReason::kUnreachable, "not reachable safely: held 3.0 s"},
                 {7, core::DropReason::kInCollision, "in collision and \"no\" free position"},
                 {5, core::DropReason::kUnreachable, "not reachable safely: held 3.0 s"}};
  res.views_dropped = 3;
  r.result = res;
  return r;
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A run cut short (timeout, Ctrl-C): no result, so the views and the time come from the
// last progress sample that arrived.
TEST(RunReport, SummaryWithoutAResultTakesTheLastSample) {
  AssignmentRecord r = dropping_run();
  r.result.reset();
  r.progress[2].views_visited = 5;
  r.progress[2].views_planned = 12;
  const RunSummary s = summarize("cut", r);
  EXPECT_EQ(s.status, "none");
  EXPECT_EQ(s.samples, 3U);
  EXPECT_EQ(s.views_visited, 5U);
  EXPECT_EQ(s.views_planned, 12U);
  EXPECT_EQ(s.views_dropped, 3U);
  EXPECT_DOUBLE_EQ(s.duration_s, 2.0);
  EXPECT_TRUE(s.dropped.empty());
  const RunSummary empty = summarize("empty", AssignmentRecord{});
  EXPECT_EQ(empty.status, "none");
  EXPECT_EQ(empty.views_planned, 0U);
  EXPECT_EQ(empty.duration_s, 0.0);
}

TEST(RunReport, SummaryCarriesTheDroppedViewsThroughJson) {
  const RunSummary s = summarize("adaptive", dropping_run());
  EXPECT_EQ(s.views_dropped, 3U);
  ASSERT_EQ(s.dropped.size(), 3U);
  EXPECT_EQ(s.dropped[1].plan_index, 7U);

  adit::test::TempDir dir;
  write_summary_json(dir / "adaptive.json", s);
  const std::string text = read_file(dir / "adaptive.json");
  EXPECT_NE(text.find("\"views_dropped\": 3"), std::string::npos) << text;
  EXPECT_NE(text.find("\"reason\": \"in_collision\""), std::string::npos) << text;
  const RunSummary back = read_summary_json(dir / "adaptive.json");
  EXPECT_EQ(back.views_dropped, 3U);
  ASSERT_EQ(back.dropped.size(), 3U);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(back.dropped[i].plan_index, s.dropped[i].plan_index) << i;
    EXPECT_EQ(back.dropped[i].reason, s.dropped[i].reason) << i;
    EXPECT_EQ(back.dropped[i].detail, s.dropped[i].detail) << i;
  }
  EXPECT_EQ(back.views_visited, 9U);
}

TEST(RunReport, ASummaryWithAnUnknownDropReasonOrNoDropCountIsRefused) {
  adit::test::TempDir dir;
  write_summary_json(dir / "s.json", summarize("x", dropping_run()));
  std::string text = read_file(dir / "s.json");
  const auto at = text.find("\"unreachable\"");
  ASSERT_NE(at, std::string::npos);
  std::ofstream(dir / "bad_reason.json") << text.replace(at, 13, "\"sideways\"");
  try {
    (void)read_summary_json(dir / "bad_reason.json");
    ADD_FAILURE() << "unknown reason accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'sideways'"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "no_count.json")
      << R"({"label": "x", "status": "completed", "reason": "", "views_visited": 1,
             "views_planned": 1, "samples": 1, "dropped": []})";
  try {
    (void)read_summary_json(dir / "no_count.json");
    ADD_FAILURE() << "summary without views_dropped accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("views_dropped"), std::string::npos) << e.what();
  }
}

TEST(RunReport, TableShowsDroppedCountsByReasonAndCsvTheLiveCount) {
  const RunSummary adaptive = summarize("adaptive", dropping_run());
  AssignmentRecord clean = dropping_run();
  clean.result->dropped.clear();
  clean.result->views_dropped = 0;
  const RunSummary baseline = summarize("baseline", clean);
  const std::string table = comparison_table({adaptive, baseline});
  std::istringstream lines(table);
  std::string line;
  std::string row;
  while (std::getline(lines, line)) {
    if (line.rfind("views dropped", 0) == 0) row = line;
  }
  ASSERT_FALSE(row.empty()) << table;
  EXPECT_NE(row.find("| 3 (2 unreachable, 1 in_collision) |"), std::string::npos) << row;
  row.erase(row.find_last_not_of(' ') + 1);
  EXPECT_EQ(row.substr(row.rfind('|')), "| 0") << row;

  adit::test::TempDir dir;
  write_progress_csv(dir / "run.csv", dropping_run());
  std::istringstream csv(read_file(dir / "run.csv"));
  std::getline(csv, line);
  EXPECT_EQ(line.substr(line.rfind(',') + 1), "views_dropped") << line;
  std::vector<std::string> last;
  while (std::getline(csv, line)) last.push_back(line.substr(line.rfind(',') + 1));
  EXPECT_EQ(last, (std::vector<std::string>{"0", "3", "3"}));
}

// A run over the receding wall: a navigating sample (ignored), inspecting samples one second
// apart with these viewing-distance errors (d_view 2 m, so r = 2 + error), then the final one.
AssignmentRecord wall_run(const std::vector<double>& errors) {
  AssignmentRecord r;
  r.assignment.assignment_id = "receding-wall-spot";
  r.assignment.camera = core::CameraModel(60.0, 45.0, 2.0, 0.2, 0.2);
  r.assignment.deviation_threshold = 0.5;
  std::uint64_t seq = 0;
  const auto add = [&](core::TaskPhase phase, double stamp, double error) {
    core::ProgressSample p;
    p.seq = seq;
    p.stamp_s = stamp;
    p.phase = phase;
    p.viewing_distance_error = error;
    p.viewing_distance = std::isfinite(error) ? 2.0 + error : error;
    p.gamma_s = 0.55;
    p.utility = 0.8;
    p.path_length = 0.5 * static_cast<double>(seq);
    r.progress[seq++] = p;
  };
  add(core::TaskPhase::kNavigating, 9.0, 5.0);
  for (std::size_t i = 0; i < errors.size(); ++i) {
    add(core::TaskPhase::kInspecting, 10.0 + static_cast<double>(i), errors[i]);
  }
  add(core::TaskPhase::kDone, 10.0 + static_cast<double>(errors.size()), 0.0);
  core::TaskResult res;
  res.status = core::ResultStatus::kCompleted;
  res.views_visited = 4;
  res.views_planned = 4;
  res.mean_utility = 0.8;
  res.path_length = 12.5;
  res.duration_s = static_cast<double>(errors.size()) + 1.0;
  r.result = res;
  return r;
}

const std::vector<double> kAdaptiveErrors = {1.0, 0.5, 0.3, 0.2, 0.1, 0.2};
const std::vector<double> kBaselineErrors = {1.3, 1.3, 1.3, 1.3, 1.3, 1.3};

TEST(RunReport, SettleTimeAndSteadyErrorComeFromTheInspectingSamples) {
  const RunSummary a = summarize("adaptive", wall_run(kAdaptiveErrors));
  EXPECT_DOUBLE_EQ(a.settle_time_s, 2.0);  // the last error >= 0.25 m is at 12 s, 2 s in
  EXPECT_NEAR(a.steady_mean_error, 0.5 / 3.0, 1e-12);
  EXPECT_NEAR(a.steady_rms_error, std::sqrt(0.09 / 3.0), 1e-12);
  EXPECT_DOUBLE_EQ(a.path_length, 12.5);
  EXPECT_DOUBLE_EQ(a.d_view, 2.0);
  EXPECT_DOUBLE_EQ(a.deviation_threshold, 0.5);
  EXPECT_DOUBLE_EQ(a.error_threshold, 0.25);
  const RunSummary b = summarize("baseline", wall_run(kBaselineErrors));
  EXPECT_TRUE(std::isnan(b.settle_time_s));
  EXPECT_TRUE(std::isnan(b.steady_mean_error));
  EXPECT_TRUE(std::isnan(b.steady_rms_error));
  // A surface lost from view (NaN) at the end is not settled; a looser threshold settles earlier.
  std::vector<double> lost = kAdaptiveErrors;
  lost.push_back(std::numeric_limits<double>::quiet_NaN());
  lost.push_back(0.1);
  EXPECT_DOUBLE_EQ(summarize("lost", wall_run(lost)).settle_time_s, 6.0);
  EXPECT_DOUBLE_EQ(summarize("loose", wall_run(kAdaptiveErrors), 0.35).settle_time_s, 1.0);
  const RunSummary round = [&] {
    adit::test::TempDir dir;
    write_summary_json(dir / "a.json", a);
    return read_summary_json(dir / "a.json");
  }();
  EXPECT_DOUBLE_EQ(round.steady_rms_error, a.steady_rms_error);
  EXPECT_DOUBLE_EQ(round.path_length, 12.5);
  EXPECT_DOUBLE_EQ(round.d_view, 2.0);
}

TEST(RunReport, ProgressCsvReadsBackWhatWasWrittenAndRefusesWhatItDidNotWrite) {
  AssignmentRecord r = wall_run(kAdaptiveErrors);
  r.progress[2].utility = std::numeric_limits<double>::quiet_NaN();
  r.progress[3].mode = core::TrackingMode::kAdaptive;
  r.progress[3].pose.position = {1.0 / 3.0, -2.5, 0.45};
  r.progress[3].views_dropped = 2;
  adit::test::TempDir dir;
  write_progress_csv(dir / "run.csv", r);
  const auto back = read_progress_csv(dir / "run.csv");
  ASSERT_EQ(back.size(), r.progress.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    const core::ProgressSample& p = r.progress.at(i);
    EXPECT_EQ(back[i].seq, p.seq);
    EXPECT_EQ(back[i].stamp_s, p.stamp_s);
    EXPECT_EQ(back[i].phase, p.phase);
    EXPECT_EQ(back[i].mode, p.mode);
    EXPECT_EQ(back[i].pose.position, p.pose.position) << i;  // to the bit
    EXPECT_EQ(back[i].viewing_distance_error, p.viewing_distance_error);
    EXPECT_EQ(std::isnan(back[i].utility), std::isnan(p.utility)) << i;
    EXPECT_EQ(back[i].views_dropped, p.views_dropped);
    EXPECT_EQ(back[i].path_length, p.path_length);
  }

  const std::string text = read_file(dir / "run.csv");
  const auto expect_refused = [&](const std::string& content, const std::string& message) {
    std::ofstream(dir / "bad.csv") << content;
    try {
      (void)read_progress_csv(dir / "bad.csv");
      ADD_FAILURE() << "accepted: " << content.substr(0, 200);
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  };
  expect_refused("a,b\n1,2\n", "bad.csv:1: not a progress CSV");
  const std::string header = text.substr(0, text.find('\n') + 1);
  expect_refused(header + "0,1.5,inspecting\n", "bad.csv:2: 3 columns; expected 18");
  expect_refused(header + "0,x,inspecting,0,0,0,0,global,0,2,0,0.8,0,0,0,4,0,0\n",
                 "bad.csv:2: column 2: 'x' is not a number");
  expect_refused(header + "0,1,flying,0,0,0,0,global,0,2,0,0.8,0,0,0,4,0,0\n",
                 "bad.csv:2: phase 'flying' is not one of idle, navigating, inspecting");
  expect_refused(header + "0,1,done,0,0,0,0,global,0,2,0,0.8,0,0,0,-4,0,0\n",
                 "bad.csv:2: column 16: '-4' is not a count in 0..4294967295");
}

TEST(RunReport, AcceptanceWantsTheFirstRunSettledInTimeAndNoOtherEver) {
  const RunSummary a = summarize("adaptive", wall_run(kAdaptiveErrors));
  const RunSummary b = summarize("baseline", wall_run(kBaselineErrors));
  const Acceptance met = check_acceptance({a, b}, 5.0);
  EXPECT_TRUE(met.met) << met.verdict;
  EXPECT_EQ(met.verdict,
            "adaptive stays below 0.25 m after 2.0 s (goal: within 5.0 s); baseline never does "
            "(goal: never): met");
  const Acceptance slow = check_acceptance({a, b}, 1.5);
  EXPECT_FALSE(slow.met);
  EXPECT_NE(slow.verdict.find("NOT met"), std::string::npos) << slow.verdict;
  EXPECT_FALSE(check_acceptance({a, a}, 5.0).met) << "the second run settled as well";
  EXPECT_FALSE(check_acceptance({b, b}, 5.0).met) << "the first run never settled";
  AssignmentRecord aborted = wall_run(kBaselineErrors);
  aborted.result->status = core::ResultStatus::kAborted;
  const Acceptance cut = check_acceptance({a, summarize("baseline", aborted)}, 5.0);
  EXPECT_FALSE(cut.met);
  EXPECT_NE(cut.verdict.find("baseline ended aborted (goal: completed)"), std::string::npos)
      << cut.verdict;
  EXPECT_THROW((void)check_acceptance({a}, 5.0), std::invalid_argument);
  EXPECT_THROW((void)check_acceptance({a, b}, 0.0), std::invalid_argument);
}

TEST(RunReport, MarkdownAndJsonHoldTheRowsAndTheVerdict) {
  const std::vector<RunSummary> runs = {summarize("adaptive", wall_run(kAdaptiveErrors)),
                                        summarize("base|line", wall_run(kBaselineErrors))};
  const Acceptance acceptance = check_acceptance(runs, 5.0);
  const std::string md = comparison_markdown(runs, acceptance);
  EXPECT_EQ(md.substr(0, md.find('\n')), "| measure | adaptive | base\\|line |");
  for (const char* row : {"| time until error stays < 0.25 m (s) | 2.0 | never |",
                          "| error after it, mean / RMS (m) | 0.167 / 0.173 | n/a |",
                          "| path length (m) | 12.5 | 12.5 |", "| views dropped | 0 | 0 |",
                          "\nAcceptance: adaptive stays below 0.25 m after 2.0 s"}) {
    EXPECT_NE(md.find(row), std::string::npos) << row << "\n" << md;
  }
  EXPECT_EQ(comparison_markdown(runs, std::nullopt).find("Acceptance"), std::string::npos);
  const std::string json = comparison_json(runs, acceptance);
  for (const char* field : {"\"met\": true", "\"within_s\": 5.0", "\"settle_time_s\": 2.0",
                            "\"settle_time_s\": null", "\"path_length\": 12.5"}) {
    EXPECT_NE(json.find(field), std::string::npos) << field << "\n" << json;
  }
}

// The figure: one self-contained SVG, three panels (viewing distance with d_view and its band,
// Gamma_s with Gamma_t, utility), one line per run and panel, broken where a value is NaN.
TEST(ComparisonFigure, ThreePanelsOneLinePerRunBrokenAtNaN) {
  std::vector<double> lost = kAdaptiveErrors;
  lost.insert(lost.begin() + 3, std::numeric_limits<double>::quiet_NaN());
  const AssignmentRecord a = wall_run(lost);
  const AssignmentRecord b = wall_run(kBaselineErrors);
  const auto samples = [](const AssignmentRecord& r) {
    std::vector<core::ProgressSample> out;
    for (const auto& [seq, p] : r.progress) out.push_back(p);
    return out;
  };
  const std::string svg = comparison_svg(
      {{summarize("adaptive", a), samples(a)}, {summarize("baseline", b), samples(b)}},
      "receding: a<b & c");
  EXPECT_EQ(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0), 0U);
  EXPECT_EQ(svg.substr(svg.size() - 7), "</svg>\n");
  EXPECT_NE(svg.find("<title>receding: a&lt;b &amp; c</title>"), std::string::npos);
  EXPECT_EQ(svg.find("<script"), std::string::npos);
  EXPECT_EQ(svg.find("href"), std::string::npos) << "no external references";
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf"), std::string::npos);
  for (const char* text : {"Viewing distance r vs d_view (band: +-0.25 m)", "d_view = 2.00 m",
                           "Gamma_s vs threshold Gamma_t", "Gamma_t = 0.50", "Viewpoint utility",
                           "adaptive: 3.0 s", "baseline (never below 0.25 m"}) {
    EXPECT_NE(svg.find(text), std::string::npos) << text;
  }
  std::vector<std::string> paths;
  for (auto at = svg.find("<path d=\""); at != std::string::npos;
       at = svg.find("<path d=\"", at + 1)) {
    paths.push_back(svg.substr(at + 9, svg.find('"', at + 9) - at - 9));
  }
  ASSERT_EQ(paths.size(), 6U) << "three panels x two runs";
  const auto moves = [](const std::string& d) { return std::count(d.begin(), d.end(), 'M'); };
  EXPECT_EQ(moves(paths[0]), 2) << "the adaptive viewing distance breaks at the NaN";
  EXPECT_EQ(moves(paths[1]), 1);
  EXPECT_THROW((void)comparison_svg({}, "none"), std::invalid_argument);
}

// adit-dispatch compare over files as run writes them: the table, Markdown, JSON and the
// figure from the CSV beside each summary; --accept-within fails (1) when not met.
TEST(RunReport, CompareCliWritesTheTableTheFigureAndChecksTheAcceptance) {
  adit::test::TempDir dir;
  for (const auto& [label, errors] :
       {std::pair{"adaptive", kAdaptiveErrors}, std::pair{"baseline", kBaselineErrors}}) {
    const AssignmentRecord r = wall_run(errors);
    write_summary_json(dir / (std::string(label) + ".json"), summarize(label, r));
    write_progress_csv(dir / (std::string(label) + ".csv"), r);
  }
  const std::string a = (dir / "adaptive.json").string();
  const std::string b = (dir / "baseline.json").string();
  const auto compare = [&](std::vector<std::string> args) {
    std::ostringstream out;
    std::ostringstream err;
    const int rc = run_dispatch_cli(args, out, err);
    return std::tuple{rc, out.str(), err.str()};
  };
  const auto [rc, out, err] =
      compare({"compare", a, b, "--accept-within", "5", "--markdown", (dir / "c.md").string(),
               "--json", (dir / "c.json").string(), "--svg", (dir / "c.svg").string()});
  EXPECT_EQ(rc, 0) << err;
  EXPECT_NE(out.find("acceptance: adaptive stays below 0.25 m after 2.0 s"), std::string::npos)
      << out;
  EXPECT_EQ(read_file(dir / "c.md"),
            comparison_markdown({read_summary_json(a), read_summary_json(b)},
                                check_acceptance({read_summary_json(a), read_summary_json(b)}, 5)));
  EXPECT_NE(read_file(dir / "c.json").find("\"met\": true"), std::string::npos);
  EXPECT_NE(read_file(dir / "c.svg").find("</svg>"), std::string::npos);

  const auto [rc2, out2, err2] = compare({"compare", b, a, "--accept-within", "5"});
  EXPECT_EQ(rc2, 1);
  EXPECT_NE(err2.find("acceptance not met: baseline never stays below"), std::string::npos) << err2;
  const auto [rc3, out3, err3] = compare({"compare", a, "--accept-within", "5"});
  EXPECT_EQ(rc3, 2);
  EXPECT_NE(err3.find("--accept-within: needs two summaries or more"), std::string::npos) << err3;
  std::filesystem::remove(dir / "baseline.csv");
  const auto [rc4, out4, err4] = compare({"compare", a, b, "--svg", (dir / "d.svg").string()});
  EXPECT_EQ(rc4, 1);
  EXPECT_NE(err4.find("cannot read"), std::string::npos) << err4;
  EXPECT_NE(err4.find("baseline.csv"), std::string::npos) << err4;
}

}  // namespace
}  // namespace adit::server
