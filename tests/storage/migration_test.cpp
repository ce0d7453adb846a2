// Migration from every earlier schema version (SQL fixtures in fixtures/) to the current one.

#include "adit/storage/sqlite_store.hpp"
#include "sqlite_util.hpp"
#include "storage_fixture.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace adit::storage {
namespace {

const std::filesystem::path kFixtures = ADIT_STORAGE_FIXTURES;

// Expects opening `path` to throw StorageError of `kind` with `needle` in its message.
void expect_refused(const std::filesystem::path& path, StorageErrorKind kind,
                    const std::string& needle) {
  try {
    SqliteStore s(path);
    ADD_FAILURE() << "opened " << path;
  } catch (const StorageError& e) {
    EXPECT_EQ(e.kind(), kind) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
}

// Records a completed result of `assignment_id` (task 1, robot spot-1) with two dropped
// views and expects both back from the history queries.
void record_dropping_result(SqliteStore& s, const std::string& assignment_id, std::uint64_t epoch) {
  core::TaskResult r;
  r.robot_id = "spot-1";
  r.assignment_id = assignment_id;
  r.epoch = epoch;
  r.task_id = 1;
  r.status = core::ResultStatus::kCompleted;
  r.views_visited = 10;
  r.views_planned = 12;
  r.dropped = {{4, core::DropReason::kInCollision, "in collision"},
               {9, core::DropReason::kUnreachable, "held"}};
  r.views_dropped = 2;
  test::expect_ok(s.record_result(r), "result with dropped views");
  const auto drops = s.task_dropped_views(1, {});
  ASSERT_EQ(drops.items.size(), 2U);
  EXPECT_EQ(drops.items[0].assignment_id, assignment_id);
  EXPECT_EQ(drops.items[0].view.plan_index, 4U);
  EXPECT_EQ(drops.items[1].view.reason, core::DropReason::kUnreachable);
  EXPECT_EQ(drops.items[1].view.detail, "held");
}

TEST(Migration, EveryEarlierVersionHasAFixture) {
  for (int v = 1; v < SqliteStore::kSchemaVersion; ++v) {
    // Built by appending: GCC 12 warns falsely (-Wrestrict) on "v" + to_string(v) here.
    std::string name = "v";
    name.append(std::to_string(v)).append(".sql");
    EXPECT_TRUE(std::filesystem::exists(kFixtures / name)) << v;
  }
}

TEST(Migration, FromV1KeepsEveryRecordAndIndexesOldProgressSpatially) {
  adit::test::TempDir dir;
  const auto path = dir / "v1.db";
  test::exec_sql(path, test::read_text(kFixtures / "v1.sql"));
  ASSERT_EQ(test::query_int(path, "PRAGMA user_version"), 1);
  {
    SqliteStore s(path);
    EXPECT_EQ(s.schema_version(), SqliteStore::kSchemaVersion);
    EXPECT_EQ(s.integrity_check(), "ok");

    const auto task = s.task(1);
    ASSERT_TRUE(task);
    EXPECT_EQ(task->task.name, "pillar 'P7' — Nord");
    EXPECT_EQ(task->task.roi.size(), 4U);
    EXPECT_EQ(task->task.priority, 3);
    EXPECT_EQ(s.map_blob("mine", 1)->bytes, (std::vector<std::uint8_t>{1, 2, 3, 4}));
    EXPECT_EQ(s.pathway_graph("mine", 1, core::PlatformKind::kGround)->bytes.size(), 2U);
    EXPECT_EQ(s.view_plan(1, 1, core::PlatformKind::kGround)->poses.size(), 2U);
    EXPECT_EQ(s.mission(1)->status, MissionStatus::kCompleted);
    const auto runs = s.task_runs(1, {});
    ASSERT_EQ(runs.items.size(), 1U);
    ASSERT_TRUE(runs.items[0].result);
    EXPECT_DOUBLE_EQ(runs.items[0].result->mean_utility, 0.71);
    EXPECT_EQ(runs.items[0].result->views_dropped, 0U) << "not recorded before v3";
    EXPECT_TRUE(runs.items[0].result->dropped.empty());
    EXPECT_EQ(s.assignment_progress("a-1", {}).items.size(), 3U);
    EXPECT_EQ(s.assignment_progress("a-1", {}).items[2].views_dropped, 0U);
    EXPECT_EQ(s.events(0, 1e9, {}).items.size(), 1U);

    // v2 indexed the v1 progress rows: x = 1, 2, 3 at y = 3, z = 1.
    const auto views = s.views_in(SpatialQuery::in_box({{1.5, 0, 0}, {3.5, 5, 5}}, 0, 1e9), {});
    ASSERT_EQ(views.items.size(), 2U);
    EXPECT_EQ(views.items[0].sample.seq, 1U);
    // New rows are indexed too; the new v2 tables work.
    EXPECT_EQ(s.reissue_assignment("a-1", 2, "spot-1", "ops").outcome, Outcome::kConflict);
    const auto m = test::expect_ok(s.create_mission({"again", "mine", 1, {1}, "ops"}, "ops"), "m");
    test::expect_ok(s.create_assignment({"a-2", m, 1, "spot-1", 1, 0, 3.0}, "ops"), "a-2");
    const std::vector<core::ProgressSample> fresh_samples{
        test::make_sample("spot-1", "a-2", 1, 0, 500, 2.0)};
    EXPECT_EQ(s.append_progress(fresh_samples).stored, 1U);
    EXPECT_EQ(s.views_in(SpatialQuery::in_box({{1.5, 0, 0}, {3.5, 5, 5}}, 0, 1e9), {}).items.size(),
              3U);
    test::expect_ok(s.put_map_version({test::make_map("mine", 2, 64), 0.1, {}}, "ops"), "v2");
    test::expect_ok(s.put_map_change({"mine", 1, 2, 1, 2, 3, {}}), "change");
    record_dropping_result(s, "a-2", 1);
  }
  // The migrated file has exactly the schema of a fresh one.
  const auto fresh = dir / "fresh.db";
  { SqliteStore s(fresh); }
  EXPECT_EQ(test::schema_of(path), test::schema_of(fresh));
}

TEST(Migration, FromV2KeepsEveryRecordAndAddsDroppedViews) {
  adit::test::TempDir dir;
  const auto path = dir / "v2.db";
  test::exec_sql(path, test::read_text(kFixtures / "v2.sql"));
  ASSERT_EQ(test::query_int(path, "PRAGMA user_version"), 2);
  {
    SqliteStore s(path);
    EXPECT_EQ(s.schema_version(), SqliteStore::kSchemaVersion);
    EXPECT_EQ(s.integrity_check(), "ok");
    const auto runs = s.task_runs(1, {});
    ASSERT_EQ(runs.items.size(), 2U);
    ASSERT_TRUE(runs.items[0].result);
    EXPECT_EQ(runs.items[0].result->status, core::ResultStatus::kUnreachable);
    EXPECT_EQ(runs.items[0].result->reason, "drift blocked");
    EXPECT_EQ(runs.items[0].result->views_dropped, 0U);
    EXPECT_TRUE(runs.items[0].result->dropped.empty());
    EXPECT_DOUBLE_EQ(runs.items[1].result->mean_utility, 0.71);
    EXPECT_EQ(s.assignment_progress("a-2", {}).items.size(), 1U);
    EXPECT_EQ(s.robot_runs("spot-1", true, {}).items.size(), 1U);
    EXPECT_TRUE(s.task_dropped_views(1, {}).items.empty());
    // The v2 spatial index still answers: x = 1, 2, 3 (a-1) and 4 (a-2) at y = 3, z = 1.
    EXPECT_EQ(s.views_in(SpatialQuery::in_box({{2.5, 0, 0}, {4.5, 5, 5}}, 0, 1e9), {}).items.size(),
              2U);
    // New progress carries its count; a new run's result its dropped views.
    const auto m = test::expect_ok(s.create_mission({"again", "mine", 1, {1}, "ops"}, "ops"), "m");
    test::expect_ok(s.create_assignment({"a-3", m, 1, "spot-1", 1, 0, 3.0}, "ops"), "a-3");
    auto sample = test::make_sample("spot-1", "a-3", 1, 0, 500, 2.0);
    sample.views_dropped = 2;
    EXPECT_EQ(s.append_progress(std::vector{sample}).stored, 1U);
    EXPECT_EQ(s.assignment_progress("a-3", {}).items[0].views_dropped, 2U);
    record_dropping_result(s, "a-3", 1);
  }
  const auto fresh = dir / "fresh.db";
  { SqliteStore s(fresh); }
  EXPECT_EQ(test::schema_of(path), test::schema_of(fresh));
}

TEST(Migration, FromV3KeepsEveryRecordWithViewPlansAsGroundAndAddsRobotStateAndSchedules) {
  adit::test::TempDir dir;
  const auto path = dir / "v3.db";
  test::exec_sql(path, test::read_text(kFixtures / "v3.sql"));
  ASSERT_EQ(test::query_int(path, "PRAGMA user_version"), 3);
  {
    SqliteStore s(path);
    EXPECT_EQ(s.schema_version(), SqliteStore::kSchemaVersion);
    EXPECT_EQ(s.integrity_check(), "ok");
    // Both v3 view plans read as ground plans with their poses and times; none is aerial.
    const auto v1 = s.view_plan(1, 1, core::PlatformKind::kGround);
    ASSERT_TRUE(v1);
    EXPECT_EQ(v1->platform, core::PlatformKind::kGround);
    ASSERT_EQ(v1->poses.size(), 2U);
    EXPECT_EQ(v1->poses[1].position, core::Vec3(2, 2, 1));
    EXPECT_DOUBLE_EQ(v1->poses[1].yaw, -1.0);
    EXPECT_DOUBLE_EQ(v1->created_s, 103.0);
    const auto v2 = s.view_plan(1, 2, core::PlatformKind::kGround);
    ASSERT_TRUE(v2);
    ASSERT_EQ(v2->poses.size(), 1U);
    EXPECT_EQ(v2->poses[0].position, core::Vec3(3, 2, 2));
    EXPECT_FALSE(s.view_plan(1, 1, core::PlatformKind::kAerial));
    EXPECT_EQ(test::query_int(path, "SELECT count(*) FROM view_plans"), 2);
    // v3 records are all there.
    const auto runs = s.task_runs(1, {});
    ASSERT_EQ(runs.items.size(), 2U);
    ASSERT_TRUE(runs.items[1].result);
    ASSERT_EQ(runs.items[1].result->dropped.size(), 1U);
    EXPECT_EQ(runs.items[1].result->dropped[0].plan_index, 5U);
    EXPECT_EQ(runs.items[1].result->dropped[0].reason, core::DropReason::kUnreachable);
    EXPECT_EQ(s.assignment_progress("a-1", {}).items[2].views_dropped, 1U);
    EXPECT_EQ(s.views_in(SpatialQuery::in_box({{2.5, 0, 0}, {4.5, 5, 5}}, 0, 1e9), {}).items.size(),
              2U);
    // The robot has no state yet; the first one seen becomes its home.
    const auto robot = s.robot("spot-1");
    ASSERT_TRUE(robot);
    EXPECT_DOUBLE_EQ(robot->last_seen_s, 104.0);
    EXPECT_FALSE(robot->battery);
    EXPECT_FALSE(robot->pose);
    EXPECT_FALSE(robot->home);
    test::expect_ok(s.record_robot_seen("spot-1", 0.8, {core::Vec3(1, 2, 0), 0.5}), "seen");
    EXPECT_EQ(s.robot("spot-1")->home->position, core::Vec3(1, 2, 0));
    // An aerial plan sits beside the ground one.
    test::expect_ok(s.put_view_plan(1, 1, core::PlatformKind::kAerial, {{core::Vec3(0, 0, 3), 0}}),
                    "aerial plan");
    EXPECT_EQ(s.view_plan(1, 1, core::PlatformKind::kGround)->poses.size(), 2U);
    EXPECT_EQ(s.view_plan(1, 1, core::PlatformKind::kAerial)->poses.size(), 1U);
    // Schedules can be stored and run.
    const auto id = test::expect_ok(
        s.add_schedule({"daily", "every day at 06:00", "mine", {1}, "ops", 200.0}, "ops"), "sch");
    test::expect_ok(s.record_schedule_run(id, 1, 201.0, 86600.0), "run");
    EXPECT_EQ(s.schedule(id)->last_mission, 1);
    EXPECT_EQ(s.schedule(id)->schedule.task_ids, std::vector<std::int64_t>{1});
  }
  const auto fresh = dir / "fresh.db";
  { SqliteStore s(fresh); }
  EXPECT_EQ(test::schema_of(path), test::schema_of(fresh));
}

TEST(Migration, FromV4KeepsEveryRecordAndMovesTheSpatialIndexIntoOneTable) {
  adit::test::TempDir dir;
  const auto path = dir / "v4.db";
  test::exec_sql(path, test::read_text(kFixtures / "v4.sql"));
  ASSERT_EQ(test::query_int(path, "PRAGMA user_version"), 4);
  {
    SqliteStore s(path);
    EXPECT_EQ(s.schema_version(), SqliteStore::kSchemaVersion);
    EXPECT_EQ(s.integrity_check(), "ok");
    // Both segments moved with their bounds, assignment and row range; the old tables are
    // gone.
    EXPECT_EQ(test::query_int(path, "SELECT count(*) FROM progress_index"), 2);
    EXPECT_EQ(test::query_int(path,
                              "SELECT count(*) FROM progress_index WHERE id = 1 AND assignment = 1 "
                              "AND first_id = 1 AND last_id = 3 AND min_t = 110 AND max_t = 112"),
              1);
    EXPECT_EQ(test::query_int(path,
                              "SELECT count(*) FROM sqlite_master WHERE name LIKE "
                              "'progress_rtree%' OR name = 'progress_segments'"),
              0);
    // The spatial queries find the v4 samples (x 1..3 in run a-1, x 4 in run a-2).
    const auto views = s.views_in(SpatialQuery::in_box({{2.5, 0, 0}, {4.5, 5, 5}}, 0, 1e9), {});
    ASSERT_EQ(views.items.size(), 2U);
    EXPECT_EQ(views.items[0].sample.assignment_id, "a-1");
    EXPECT_EQ(views.items[0].sample.seq, 2U);
    EXPECT_EQ(views.items[1].sample.assignment_id, "a-2");
    const auto runs = s.runs_in(SpatialQuery::near({2, 3, 1}, 5, 0, 1e9), {});
    ASSERT_EQ(runs.items.size(), 2U);
    EXPECT_EQ(runs.items[0].assignment_id, "a-1");
    EXPECT_EQ(runs.items[0].samples, 3U);
    EXPECT_DOUBLE_EQ(runs.items[0].first_s, 110.0);
    EXPECT_EQ(runs.items[1].samples, 1U);
    // v4 records are all there: robot state, plans per platform, schedules, results.
    EXPECT_EQ(s.robot("spot-1")->home->position, core::Vec3(0, 0, 0));
    EXPECT_DOUBLE_EQ(*s.robot("spot-1")->battery, 0.8);
    EXPECT_TRUE(s.view_plan(1, 2, core::PlatformKind::kAerial));
    EXPECT_EQ(s.schedule(1)->schedule.task_ids, std::vector<std::int64_t>{1});
    const auto task_runs = s.task_runs(1, {});
    ASSERT_EQ(task_runs.items.size(), 2U);
    ASSERT_EQ(task_runs.items[1].result->dropped.size(), 1U);
    // New progress goes into the new index and is found.
    test::expect_ok(s.create_assignment({"a-3", 1, 1, "spot-1", 1, 2, 1.0}, "server"), "a-3");
    std::vector<core::ProgressSample> more{test::make_sample("spot-1", "a-3", 1, 0, 300, 50)};
    EXPECT_EQ(s.append_progress(more).stored, 1U);
    EXPECT_EQ(s.views_in(SpatialQuery::near({50, 3, 1}, 0.5, 0, 1e9), {}).items.size(), 1U);
  }
  const auto fresh = dir / "fresh.db";
  { SqliteStore s(fresh); }
  EXPECT_EQ(test::schema_of(path), test::schema_of(fresh));
}

TEST(Migration, FromV5KeepsEveryRecordWithInspectionQualityNotMeasured) {
  adit::test::TempDir dir;
  const auto path = dir / "v5.db";
  test::exec_sql(path, test::read_text(kFixtures / "v5.sql"));
  ASSERT_EQ(test::query_int(path, "PRAGMA user_version"), 5);
  {
    SqliteStore s(path);
    EXPECT_EQ(s.schema_version(), SqliteStore::kSchemaVersion);
    EXPECT_EQ(s.integrity_check(), "ok");
    // v5 results read the new figures as NaN (not measured); inspecting samples took a view
    // (every inspecting tick counted then), the navigating one did not.
    const auto runs = s.task_runs(1, {});
    ASSERT_EQ(runs.items.size(), 2U);
    for (const auto& run : runs.items) {
      ASSERT_TRUE(run.result);
      EXPECT_TRUE(std::isnan(run.result->coverage_at_spec));
      EXPECT_TRUE(std::isnan(run.result->mean_gsd_mm));
      EXPECT_TRUE(std::isnan(run.result->max_gsd_mm));
      EXPECT_TRUE(std::isnan(run.result->settle_time_s));
      EXPECT_TRUE(std::isnan(run.result->steady_rms_error));
      EXPECT_NO_THROW(run.result->validate());
    }
    const auto a1 = s.assignment_progress("a-1", {});
    ASSERT_EQ(a1.items.size(), 3U);
    for (const auto& p : a1.items) {
      EXPECT_TRUE(p.taking_view) << p.seq;
      EXPECT_TRUE(std::isnan(p.coverage));
      EXPECT_TRUE(std::isnan(p.gsd_mm));
    }
    const auto a2 = s.assignment_progress("a-2", {});
    ASSERT_EQ(a2.items.size(), 1U);
    EXPECT_FALSE(a2.items[0].taking_view) << "navigating";
    // New records keep their figures.
    test::expect_ok(s.create_assignment({"a-3", 1, 1, "spot-1", 1, 2, 1.0}, "server"), "a-3");
    core::ProgressSample p = test::make_sample("spot-1", "a-3", 1, 0, 300, 50);
    p.taking_view = true;
    p.coverage = 0.4;
    p.gsd_mm = 17.5;
    EXPECT_EQ(s.append_progress(std::vector<core::ProgressSample>{p}).stored, 1U);
    const auto back = s.assignment_progress("a-3", {});
    ASSERT_EQ(back.items.size(), 1U);
    EXPECT_TRUE(back.items[0].taking_view);
    EXPECT_EQ(back.items[0].coverage, 0.4);
    EXPECT_EQ(back.items[0].gsd_mm, 17.5);
    core::TaskResult r;
    r.robot_id = "spot-1";
    r.assignment_id = "a-3";
    r.epoch = 1;
    r.task_id = 1;
    r.status = core::ResultStatus::kCompleted;
    r.coverage_at_spec = 0.96;
    r.mean_gsd_mm = 17.4;
    r.max_gsd_mm = 18.9;
    r.settle_time_s = 2.5;
    r.steady_rms_error = std::numeric_limits<double>::quiet_NaN();
    test::expect_ok(s.record_result(r), "a-3 result");
    const auto all = s.task_runs(1, {});
    ASSERT_EQ(all.items.size(), 3U);
    const auto& got = *all.items[0].result;  // newest first
    EXPECT_EQ(got.coverage_at_spec, 0.96);
    EXPECT_EQ(got.mean_gsd_mm, 17.4);
    EXPECT_EQ(got.max_gsd_mm, 18.9);
    EXPECT_EQ(got.settle_time_s, 2.5);
    EXPECT_TRUE(std::isnan(got.steady_rms_error));
  }
  const auto fresh = dir / "fresh.db";
  { SqliteStore s(fresh); }
  EXPECT_EQ(test::schema_of(path), test::schema_of(fresh));
}

TEST(Migration, AFailingMigrationFromV4LeavesItAtV4WithItsSpatialIndex) {
  adit::test::TempDir dir;
  const auto path = dir / "v4.db";
  // An object that migration 5 would create already exists.
  test::exec_sql(path, test::read_text(kFixtures / "v4.sql") + "CREATE TABLE progress_index (x);");
  try {
    SqliteStore s(path);
    ADD_FAILURE() << "migration should have failed";
  } catch (const StorageError& e) {
    EXPECT_NE(std::string(e.what()).find("progress_index"), std::string::npos) << e.what();
  }
  EXPECT_EQ(test::query_int(path, "PRAGMA user_version"), 4);
  EXPECT_EQ(test::query_int(path, "SELECT count(*) FROM progress_rtree"), 2);
  EXPECT_EQ(test::query_int(path, "SELECT count(*) FROM progress_segments"), 2);
}

TEST(Migration, AFailingMigrationFromV3LeavesItAtV3WithItsViewPlans) {
  adit::test::TempDir dir;
  const auto path = dir / "v3.db";
  // An object that migration 4 would create already exists: the migration fails after it
  // moved the view plans aside and built their new table.
  test::exec_sql(path, test::read_text(kFixtures / "v3.sql") + "CREATE TABLE schedules (x);");
  try {
    SqliteStore s(path);
    ADD_FAILURE() << "migration should have failed";
  } catch (const StorageError& e) {
    EXPECT_NE(std::string(e.what()).find("schedules"), std::string::npos) << e.what();
  }
  EXPECT_EQ(test::query_int(path, "PRAGMA user_version"), 3);
  EXPECT_EQ(test::query_int(path, "SELECT count(*) FROM view_plans"), 2);
  EXPECT_EQ(test::query_int(path,
                            "SELECT count(*) FROM pragma_table_info('view_plans') WHERE name = "
                            "'platform'"),
            0);
  EXPECT_EQ(
      test::query_int(path, "SELECT count(*) FROM sqlite_master WHERE name = 'view_plans_v3'"), 0);
  EXPECT_EQ(test::query_int(path,
                            "SELECT count(*) FROM pragma_table_info('robots') WHERE name = "
                            "'battery'"),
            0);
}

TEST(Migration, AFailingMigrationFromV2LeavesItAtV2) {
  adit::test::TempDir dir;
  const auto path = dir / "v2.db";
  // An object that migration 3 would create already exists: the migration fails midway,
  // after its ALTER TABLEs.
  test::exec_sql(path, test::read_text(kFixtures / "v2.sql") + "CREATE TABLE dropped_views (x);");
  EXPECT_THROW(SqliteStore s(path), StorageError);
  EXPECT_EQ(test::query_int(path, "PRAGMA user_version"), 2);
  EXPECT_EQ(test::query_int(path,
                            "SELECT count(*) FROM pragma_table_info('results') WHERE name = "
                            "'views_dropped'"),
            0);
  EXPECT_EQ(test::query_int(path, "SELECT count(*) FROM results"), 2);
}

TEST(Migration, AFailingMigrationLeavesTheOldVersionIntact) {
  adit::test::TempDir dir;
  const auto path = dir / "v1.db";
  // An object that migration 2 would create already exists: the migration fails midway.
  test::exec_sql(path, test::read_text(kFixtures / "v1.sql") + "CREATE TABLE map_changes (x);");
  try {
    SqliteStore s(path);
    ADD_FAILURE() << "migration should have failed";
  } catch (const StorageError& e) {
    EXPECT_NE(std::string(e.what()).find("map_changes"), std::string::npos) << e.what();
  }
  EXPECT_EQ(test::query_int(path, "PRAGMA user_version"), 1);
  EXPECT_EQ(
      test::query_int(path, "SELECT count(*) FROM sqlite_master WHERE name LIKE 'progress_rtree%'"),
      0);
  EXPECT_EQ(test::query_int(path, "SELECT count(*) FROM progress"), 3);
}

TEST(Migration, NewerDatabaseIsRefusedWithAClearMessage) {
  adit::test::TempDir dir;
  const auto path = dir / "new.db";
  { SqliteStore s(path); }
  test::exec_sql(path, "PRAGMA user_version = 99;");
  expect_refused(path, StorageErrorKind::kNewerSchema,
                 "schema version 99 is newer than this binary");
  EXPECT_EQ(test::query_int(path, "PRAGMA user_version"), 99);
}

TEST(Migration, ADatabaseOfAnotherApplicationIsRefused) {
  adit::test::TempDir dir;
  const auto path = dir / "other.db";
  test::exec_sql(path, "PRAGMA application_id = 42; CREATE TABLE t (x);");
  expect_refused(path, StorageErrorKind::kCorrupt, "another application");
  const auto foreign = dir / "foreign.db";
  test::exec_sql(foreign, "CREATE TABLE maps (x);");
  expect_refused(foreign, StorageErrorKind::kCorrupt, "not an adit database");
  EXPECT_EQ(test::query_int(foreign, "SELECT count(*) FROM sqlite_master"), 1);
}

}  // namespace
}  // namespace adit::storage
