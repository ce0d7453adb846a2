// The mission report (issue 14, item 2): the HTML page rendered from a store holding a small
// hand-made mission - every task's row, every string escaped, the map and the charts drawn,
// the series thinned, the trend and the map change of a routine task, and no external URL.

#include "adit/mapping/occupancy_map.hpp"
#include "adit/server/mission_report.hpp"
#include "storage_fixture.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cstddef>
#include <string>
#include <vector>

namespace adit::server {
namespace {

using storage::test::expect_ok;
using storage::test::make_sample;

constexpr const char* kEvilName = "<script>alert(\"x\")</script> & 'wall'";

std::size_t count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

// A 12 x 4 m drift, 3 m high, at 0.2 m: floor and walls occupied, the inside free.
core::MapBlob drift_map(std::uint64_t version, double slab_x) {
  mapping::OccupancyMap map(0.2);
  using mapping::Box;
  using mapping::Occupancy;
  map.set_box(Box{{0.1, -1.9, 0.3}, {11.9, 1.9, 2.9}}, Occupancy::kFree);
  map.set_box(Box{{0.1, -2.1, 0.1}, {11.9, 2.1, 0.1}}, Occupancy::kOccupied);  // floor
  map.set_box(Box{{0.1, 2.1, 0.1}, {11.9, 2.1, 2.9}}, Occupancy::kOccupied);   // walls
  map.set_box(Box{{0.1, -2.1, 0.1}, {11.9, -2.1, 2.9}}, Occupancy::kOccupied);
  if (slab_x > 0)
    map.set_box(Box{{slab_x, 1.5, 0.3}, {slab_x + 2, 1.9, 2.5}}, Occupancy::kOccupied);
  return map.to_blob("drift", version);
}

class MissionReportTest : public ::testing::Test {
 protected:
  MissionReportTest() : store_(options()) {
    expect_ok(store_.put_map_version({drift_map(1, 4.0), 0.2, {"drift.bt", std::nullopt}}, "op"),
              "map");
    for (const auto& [id, limits] : {std::pair{"spot-1", core::PlatformLimits::quadruped()},
                                     std::pair{"spot-2", core::PlatformLimits::quadruped()}}) {
      core::RobotInfo robot;
      robot.robot_id = id;
      robot.limits = limits;
      expect_ok(store_.upsert_robot(robot), "robot");
    }
    storage::NewTask evil = storage::test::make_task("drift", kEvilName, 2.0);
    evil.roi = {{3, 1.9, 0.5}, {6, 1.9, 0.5}, {6, 1.9, 2.5}, {3, 1.9, 2.5}};
    evil_ = expect_ok(store_.add_task(evil, "op"), "task");
    storage::NewTask east = evil;
    east.name = "east wall";
    east.roi = {{8, -1.9, 0.5}, {11, -1.9, 0.5}, {11, -1.9, 2.5}, {8, -1.9, 2.5}};
    east_ = expect_ok(store_.add_task(east, "op"), "task");
    core::PoseSequence plan;
    for (int i = 0; i < 3; ++i) {
      core::ViewPose p;
      p.position = core::Vec3(3.5 + i, -0.1, 1.2);
      p.yaw = 1.57;
      plan.push_back(p);
    }
    expect_ok(store_.put_view_plan(evil_, 1, core::PlatformKind::kGround, plan), "plan");
  }

  storage::StoreOptions options() {
    storage::StoreOptions o;
    o.path = dir_ / "site.db";
    o.clock = [this] { return now_ += 1.0; };
    return o;
  }

  std::int64_t mission(const std::string& name, std::uint64_t version,
                       std::vector<std::int64_t> tasks) {
    const auto id = expect_ok(
        store_.create_mission({name, "drift", version, std::move(tasks), "alice"}, "alice"),
        "mission");
    expect_ok(store_.set_mission_status(id, storage::MissionStatus::kRunning, "server"), "run");
    return id;
  }

  void assign(const std::string& id, std::int64_t mission, std::int64_t task,
              const std::string& robot, double distance) {
    storage::NewAssignment a;
    a.assignment_id = id;
    a.mission_id = mission;
    a.task_id = task;
    a.robot_id = robot;
    a.traversable_distance = distance;
    expect_ok(store_.create_assignment(a, "server"), "assignment");
  }

  // `n` inspection samples along the drift, every 4th adaptive (make_sample), then its result.
  void run(const std::string& id, std::int64_t task, const std::string& robot, std::uint64_t n,
           core::ResultStatus status) {
    std::vector<core::ProgressSample> samples;
    for (std::uint64_t seq = 0; seq < n; ++seq) {
      auto s = make_sample(robot, id, 1, seq, 1000.0, 1.0);
      s.pose.position.x() = 1.0 + 10.0 * static_cast<double>(seq) / static_cast<double>(n);
      s.pose.position.y() = 0.0;
      samples.push_back(s);
    }
    const auto stored = store_.append_progress(samples);
    ASSERT_EQ(stored.stored, n);
    core::TaskResult r;
    r.robot_id = robot;
    r.assignment_id = id;
    r.epoch = 1;
    r.task_id = task;
    r.status = status;
    r.reason = status == core::ResultStatus::kCompleted ? "" : "blocked <drift>";
    r.duration_s = 0.1 * static_cast<double>(n);
    r.path_length = 9.5;
    r.views_visited = 2;
    r.views_planned = 3;
    r.mean_utility = 0.72;
    r.min_utility = 0.5;
    r.adaptive_share = 0.25;
    r.coverage_at_spec = 0.934;
    r.mean_gsd_mm = 17.4;
    r.max_gsd_mm = 19.31;
    r.settle_time_s = 3.5;
    r.steady_rms_error = 0.021;
    r.views_dropped = 1;
    r.dropped = {{2, core::DropReason::kInCollision, "in collision <near> the slab"}};
    expect_ok(store_.record_result(r), "result");
  }

  test::TempDir dir_;
  double now_{1.8e9};
  storage::SqliteStore store_;
  std::int64_t evil_{0};
  std::int64_t east_{0};
};

TEST_F(MissionReportTest, EveryTaskHasItsRowEveryStringIsEscapedAndNothingIsExternal) {
  const auto id = mission("morning <b>run</b>", 1, {evil_, east_});
  assign("a-1", id, evil_, "spot-1", 7.25);
  run("a-1", evil_, "spot-1", 120, core::ResultStatus::kCompleted);
  assign("a-2", id, east_, "spot-2", 3.5);  // dispatched, never reported on
  const auto page = render_mission_report(store_, id);
  ASSERT_TRUE(page.has_value());
  const std::string& h = *page;

  EXPECT_EQ(h.rfind("<!DOCTYPE html>", 0), 0U);
  EXPECT_NE(h.find("</html>"), std::string::npos);
  // One row per run, each naming its task.
  EXPECT_EQ(count(h, "data-task=\"" + std::to_string(evil_) + "\""), 1U) << h;
  EXPECT_EQ(count(h, "data-task=\"" + std::to_string(east_) + "\""), 1U) << h;
  EXPECT_NE(h.find("east wall"), std::string::npos);
  EXPECT_NE(h.find(">7.2<"), std::string::npos) << "traversable distance";  // 7.25, 1 decimal
  EXPECT_NE(h.find(">2 / 3<"), std::string::npos) << "views";
  EXPECT_NE(h.find(">0.720<"), std::string::npos) << "mean utility";
  EXPECT_NE(h.find(">25 %<"), std::string::npos) << "adaptive share: every 4th sample";
  EXPECT_NE(h.find("in_collision: in collision &lt;near&gt; the slab"), std::string::npos);
  // Escaped everywhere: the task name, the mission name, the dropped view's detail.
  EXPECT_EQ(h.find("<script"), std::string::npos);
  EXPECT_EQ(h.find("<b>run</b>"), std::string::npos);
  EXPECT_NE(h.find("&lt;script&gt;alert(&quot;x&quot;)&lt;/script&gt; &amp; &#39;wall&#39;"),
            std::string::npos);
  EXPECT_NE(h.find("morning &lt;b&gt;run&lt;/b&gt;"), std::string::npos);
  // Self-contained: no URL, no script, no external resource.
  EXPECT_EQ(h.find("http:"), std::string::npos);
  EXPECT_EQ(h.find("https:"), std::string::npos);
  EXPECT_EQ(h.find("src="), std::string::npos);
  EXPECT_EQ(h.find("<link"), std::string::npos);
  // The top view with the floor plan, the ROIs, the view poses and the run's path; four
  // charts of the run that reported, none of the one that did not (the paper's and the
  // coverage at spec).
  EXPECT_EQ(count(h, "data-check=\"map\""), 1U);
  EXPECT_GT(count(h, "<rect"), 10U);
  EXPECT_EQ(count(h, "<polygon"), 2U) << "one ROI per task";
  EXPECT_GE(count(h, "<circle"), 3U) << "the view poses";
  EXPECT_NE(h.find("stroke=\"#ffc400\""), std::string::npos) << "adaptive segments";
  EXPECT_EQ(count(h, "class=\"chart\""), 5U);
  for (const char* c : {"distance", "gamma", "rmse", "utility", "coverage"}) {
    EXPECT_EQ(count(h, std::string("data-check=\"chart-0-") + c + "\""), 1U) << c;
  }
  EXPECT_NE(h.find("d_view 2.00 m"), std::string::npos);
  EXPECT_NE(h.find("threshold 0.50"), std::string::npos);
  EXPECT_NE(h.find("distance (m)"), std::string::npos) << "axis with its unit";
  EXPECT_EQ(h.find("not measured"), std::string::npos) << "coverage at spec is stored";
  EXPECT_NE(h.find("<td class=\"n\">93 %</td>"), std::string::npos) << "coverage at spec";
  EXPECT_NE(h.find("17.4 / 19.3"), std::string::npos) << "GSD mean / max";
  EXPECT_NE(h.find("below 0.25 m after 3.5 s, then RMS 0.021 m"), std::string::npos);
  EXPECT_NE(h.find("No progress was stored for this run"), std::string::npos);
  // Robots and the decision log.
  EXPECT_NE(h.find("data-robot=\"spot-1\""), std::string::npos);
  EXPECT_NE(h.find("data-robot=\"spot-2\""), std::string::npos);
  EXPECT_NE(h.find("assignment.create"), std::string::npos);
  EXPECT_NE(h.find("mission.create"), std::string::npos);
  // Deterministic: the same database gives the same page.
  EXPECT_EQ(render_mission_report(store_, id), page);
}

TEST_F(MissionReportTest, AnUnknownMissionIsNoReportAndBadOptionsAreRefused) {
  EXPECT_FALSE(render_mission_report(store_, 42).has_value());
  const auto id = mission("m", 1, {evil_});
  MissionReportOptions o;
  o.max_points = 1;
  test::expect_invalid([&] { (void)render_mission_report(store_, id, o); }, "max_points");
  o = {};
  o.max_map_cells = 2;
  test::expect_invalid([&] { (void)render_mission_report(store_, id, o); }, "max_map_cells");
}

TEST_F(MissionReportTest, AMissionWithNoAssignmentOrProgressStillRenders) {
  const auto id = mission("just started", 1, {evil_, east_});
  const auto page = render_mission_report(store_, id);
  ASSERT_TRUE(page.has_value());
  EXPECT_EQ(count(*page, "never assigned in this mission"), 2U);
  EXPECT_EQ(count(*page, "data-task="), 2U);
  EXPECT_EQ(count(*page, "data-check=\"map\""), 1U) << "the map and the ROIs still";
  EXPECT_NE(page->find("No task was assigned"), std::string::npos);
  EXPECT_NE(page->find("no trend"), std::string::npos);
}

TEST_F(MissionReportTest, LongSeriesAreThinnedAndThePageSaysSo) {
  const auto id = mission("long", 1, {evil_});
  assign("a-1", id, evil_, "spot-1", 1.0);
  run("a-1", evil_, "spot-1", 3000, core::ResultStatus::kCompleted);
  MissionReportOptions o;
  o.max_points = 100;
  const auto page = render_mission_report(store_, id, o);
  ASSERT_TRUE(page.has_value());
  EXPECT_NE(page->find("3000 samples, 1 in 31 shown (98 points"), std::string::npos);
  // Each line of a chart has at most max_points vertices: count them in the first path.
  const auto chart = page->find("data-check=\"chart-0-distance\"");
  ASSERT_NE(chart, std::string::npos);
  const auto d = page->find("<path d=\"", chart);
  const auto end = page->find('"', d + 9);
  const std::string path = page->substr(d + 9, end - d - 9);
  EXPECT_LE(count(path, "L") + count(path, "M"), 100U);
  EXPECT_GE(count(path, "L") + count(path, "M"), 90U);
}

TEST_F(MissionReportTest, ARoutineTaskShowsItsEarlierRunsAndTheMapChangeSinceTheLastVisit) {
  const auto first = mission("monday", 1, {evil_});
  assign("a-1", first, evil_, "spot-1", 2.0);
  run("a-1", evil_, "spot-1", 40, core::ResultStatus::kUnreachable);
  expect_ok(store_.set_mission_status(first, storage::MissionStatus::kCompleted, "server"), "end");
  // The slab has gone: version 2, with the change the mapping library found.
  expect_ok(store_.put_map_version({drift_map(2, 0.0), 0.2, {"drift2.bt", std::nullopt}}, "op"),
            "map v2");
  storage::MapChange change;
  change.map_id = "drift";
  change.from_version = 1;
  change.to_version = 2;
  change.removed = 1234;
  change.regions = {storage::Box{{4, 1.5, 0.3}, {6, 1.9, 2.5}}};
  expect_ok(store_.put_map_change(change), "change");
  const auto second = mission("tuesday", 2, {evil_});
  assign("a-2", second, evil_, "spot-2", 2.0);
  run("a-2", evil_, "spot-2", 40, core::ResultStatus::kCompleted);

  const auto page = render_mission_report(store_, second);
  ASSERT_TRUE(page.has_value());
  const std::string& h = *page;
  const auto trend = h.find("class=\"trend\"");
  ASSERT_NE(trend, std::string::npos) << "the earlier run is listed";
  EXPECT_NE(h.find(std::to_string(first) + " monday", trend), std::string::npos);
  EXPECT_NE(h.find("unreachable", trend), std::string::npos);
  EXPECT_EQ(h.find(std::to_string(second) + " tuesday", trend), std::string::npos)
      << "not its own run";
  EXPECT_NE(h.find("Since version 1"), std::string::npos);
  EXPECT_NE(h.find(">1234<"), std::string::npos) << "voxels removed";
  EXPECT_NE(h.find("stroke=\"#e64a19\""), std::string::npos) << "the change drawn on the map";
  // The first mission had no visit before: no trend, no change.
  const auto before = render_mission_report(store_, first);
  ASSERT_TRUE(before.has_value());
  EXPECT_EQ(before->find("class=\"trend\""), std::string::npos);
  EXPECT_NE(before->find("was visited before"), std::string::npos);
}

}  // namespace
}  // namespace adit::server
