// The dispatcher's run report (adit-dispatch run / compare): summaries, their JSON and the
// side-by-side table, with the dropped view poses of a result.

#include "adit/server/run_report.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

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

}  // namespace
}  // namespace adit::server
