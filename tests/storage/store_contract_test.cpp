// Contract suite of SqliteStore, run against a file database and ":memory:".

#include "adit/storage/sqlite_store.hpp"
#include "sqlite.hpp"
#include "sqlite_util.hpp"
#include "storage_fixture.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace adit::storage {
namespace {

using test::expect_ok;
using test::make_map;
using test::make_sample;
using test::make_task;

enum class Backing { kFile, kMemory };

class StoreContract : public ::testing::TestWithParam<Backing> {
 protected:
  StoreOptions options() {
    StoreOptions o;
    o.path = GetParam() == Backing::kFile ? dir_ / "adit.db" : std::filesystem::path(":memory:");
    o.max_blob_bytes = 1 << 20;
    o.clock = [this] { return clock_ += 1.0; };  // every call one second later
    return o;
  }
  SqliteStore& store() {
    if (!store_) store_ = std::make_unique<SqliteStore>(options());
    return *store_;
  }
  // A mission over `task_ids` with one assignment per task for robot "spot-1".
  std::int64_t mission_with_runs(const std::vector<std::int64_t>& task_ids,
                                 const std::string& prefix) {
    const auto m = expect_ok(store().create_mission({"routine", "mine", 1, task_ids, "ops"}, "ops"),
                             "mission");
    int rank = 0;
    for (const auto t : task_ids) {
      expect_ok(store().create_assignment(
                    {prefix + std::to_string(t), m, t, "spot-1", 1, rank++, 12.5}, "server"),
                "assignment");
    }
    return m;
  }

  adit::test::TempDir dir_;
  double clock_{1000.0};
  std::unique_ptr<SqliteStore> store_;
};

TEST_P(StoreContract, OpensAtCurrentSchemaAndPassesIntegrityCheck) {
  EXPECT_EQ(store().schema_version(), SqliteStore::kSchemaVersion);
  EXPECT_EQ(store().integrity_check(), "ok");
}

TEST_P(StoreContract, MapVersionsRoundTripWithProvenanceAndRefuseOldVersions) {
  auto& s = store();
  const auto v1 = make_map("mine", 1, 5000);
  const auto info =
      expect_ok(s.put_map_version({v1, 0.1, {"scan 'A'.bt", std::nullopt}}, "ops"), "v1");
  EXPECT_EQ(info.size_bytes, 5000U);
  EXPECT_EQ(info.checksum, v1.checksum);

  const auto again = s.put_map_version({v1, 0.1, {}}, "ops");
  EXPECT_EQ(again.outcome, Outcome::kConflict);
  EXPECT_NE(again.reason.find("not above the latest stored version 1"), std::string::npos);

  const auto ghost = s.put_map_version({make_map("mine", 2, 10), 0.1, {"", 77}}, "ops");
  EXPECT_EQ(ghost.outcome, Outcome::kNotFound);
  EXPECT_EQ(s.latest_map_version("mine")->version, 1U);
}

TEST_P(StoreContract, MapBlobsAreReturnedVerbatimAndListedInOrder) {
  auto& s = store();
  const auto tasks = test::seed(s, 1);
  const auto m = expect_ok(s.create_mission({"m", "mine", 1, tasks, "ops"}, "ops"), "mission");
  const auto v2 = make_map("mine", 2, 7000);
  expect_ok(s.put_map_version({v2, 0.05, {"", m}}, "agent"), "v2");
  expect_ok(s.put_map_version({make_map("mine", 5, 10), 0.05, {}}, "agent"), "v5");

  const auto blob = s.map_blob("mine", 2);
  ASSERT_TRUE(blob);
  EXPECT_EQ(blob->bytes, v2.bytes);
  EXPECT_EQ(blob->format, "bt");
  EXPECT_FALSE(s.map_blob("mine", 3));
  EXPECT_FALSE(s.map_blob("other", 1));

  const auto latest = s.latest_map_version("mine");
  ASSERT_TRUE(latest);
  EXPECT_EQ(latest->version, 5U);

  const auto first = s.map_versions("mine", {0, 2});
  ASSERT_EQ(first.items.size(), 2U);
  EXPECT_TRUE(first.more);
  EXPECT_EQ(first.items[0].version, 1U);
  EXPECT_EQ(first.items[0].provenance.imported_file, "mine.bt");
  EXPECT_EQ(first.items[1].version, 2U);
  EXPECT_EQ(first.items[1].provenance.mission, m);
  EXPECT_DOUBLE_EQ(first.items[1].resolution, 0.05);
  const auto rest = s.map_versions("mine", {2, 2});
  ASSERT_EQ(rest.items.size(), 1U);
  EXPECT_FALSE(rest.more);
  EXPECT_EQ(rest.items[0].version, 5U);
  EXPECT_EQ(s.maps({}).items, std::vector<std::string>{"mine"});
}

TEST_P(StoreContract, RefusesOversizeBlobsWithAReasonAndBadBlobsAsArguments) {
  auto& s = store();
  const auto big = s.put_map_version({make_map("big", 1, (1 << 20) + 1), 0.1, {}}, "ops");
  EXPECT_EQ(big.outcome, Outcome::kTooLarge);
  EXPECT_NE(big.reason.find("exceeds the limit of 1048576 bytes"), std::string::npos) << big.reason;
  EXPECT_FALSE(s.latest_map_version("big"));

  auto bad = make_map("m", 1, 100);
  bad.checksum ^= 1;
  EXPECT_THROW(static_cast<void>(s.put_map_version({bad, 0.1, {}}, "ops")), std::invalid_argument);
  EXPECT_THROW(static_cast<void>(s.put_map_version({make_map("m", 1, 100), 0.0, {}}, "ops")),
               std::invalid_argument);
  EXPECT_THROW(static_cast<void>(s.put_map_version({make_map("", 1, 100), 0.1, {}}, "ops")),
               std::invalid_argument);
}

TEST_P(StoreContract, MapChangesAreStoredVerbatimPerVersionPair) {
  auto& s = store();
  test::seed(s, 0);
  expect_ok(s.put_map_version({make_map("mine", 2, 100), 0.1, {}}, "ops"), "v2");
  const MapChange change{
      "mine", 1, 2, 120, 45, 3, {Box{{1, 2, 0}, {3, 4, 2}}, Box{{-5, -5, -1}, {-4, -4, 0.5}}}};
  expect_ok(s.put_map_change(change), "change");
  EXPECT_EQ(s.put_map_change(change).outcome, Outcome::kConflict);
  EXPECT_EQ(s.put_map_change({"mine", 2, 3, 1, 1, 1, {}}).outcome, Outcome::kNotFound);
  EXPECT_THROW(static_cast<void>(s.put_map_change({"mine", 2, 1, 0, 0, 0, {}})),
               std::invalid_argument);

  const auto got = s.map_change("mine", 1, 2);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->added, 120U);
  EXPECT_EQ(got->removed, 45U);
  EXPECT_EQ(got->changed, 3U);
  ASSERT_EQ(got->regions.size(), 2U);
  EXPECT_EQ(got->regions[1].min, core::Vec3(-5, -5, -1));
  EXPECT_EQ(got->regions[1].max, core::Vec3(-4, -4, 0.5));
  EXPECT_FALSE(s.map_change("mine", 2, 1));
}

TEST_P(StoreContract, PathwayGraphsAreKeptPerMapVersionAndPlatform) {
  auto& s = store();
  test::seed(s, 0);
  PathwayGraph g{"mine", 1, core::PlatformKind::kGround, "adit-graph-1", {1, 2, 3, 4}, 0};
  g.checksum = core::checksum64(g.bytes);
  expect_ok(s.put_pathway_graph(g), "ground");
  PathwayGraph a = g;
  a.platform = core::PlatformKind::kAerial;
  a.bytes = {9, 9};
  a.checksum = core::checksum64(a.bytes);
  expect_ok(s.put_pathway_graph(a), "aerial");
  g.bytes = {5, 6};
  g.checksum = core::checksum64(g.bytes);
  expect_ok(s.put_pathway_graph(g), "replace");

  EXPECT_EQ(s.pathway_graph("mine", 1, core::PlatformKind::kGround)->bytes,
            (std::vector<std::uint8_t>{5, 6}));
  EXPECT_EQ(s.pathway_graph("mine", 1, core::PlatformKind::kAerial)->bytes,
            (std::vector<std::uint8_t>{9, 9}));
  EXPECT_FALSE(s.pathway_graph("mine", 2, core::PlatformKind::kGround));
  g.map_version = 7;
  EXPECT_EQ(s.put_pathway_graph(g).outcome, Outcome::kNotFound);
}

TEST_P(StoreContract, NamesWithQuotesUnicodeAndSqlAreStoredVerbatim) {
  auto& s = store();
  test::seed(s, 0);
  const std::vector<std::string> names{"O'Brien \"pillar\" 7", "Stoß — Ортсбрust 北 🚧",
                                       "x'); DROP TABLE tasks; --", "%_\\ wildcard",
                                       std::string("nul\0inside", 10)};
  for (const auto& name : names) {
    const auto id = expect_ok(s.add_task(make_task("mine", name, 0), name), "task");
    const auto t = s.task(id);
    ASSERT_TRUE(t);
    EXPECT_EQ(t->task.name, name);
  }
  EXPECT_EQ(s.tasks({}).items.size(), names.size());
  core::RobotInfo r;
  r.robot_id = "robot 'quoted' ü";
  r.sensors = "lidar; DELETE FROM robots;";
  expect_ok(s.upsert_robot(r), "robot");
  EXPECT_EQ(s.robot(r.robot_id)->info.sensors, r.sensors);
  const auto events = s.events(0, 1e12, {0, 1000});
  std::set<std::string> actors;
  for (const auto& e : events.items) actors.insert(e.actor);
  for (const auto& name : names) EXPECT_TRUE(actors.count(name)) << name;
}

TEST_P(StoreContract, TasksKeepTheirParametersStatusAndSoftDeletion) {
  auto& s = store();
  test::seed(s, 0);
  NewTask t = make_task("mine", "face", 2);
  t.camera = core::CameraModel(60, 40, 1.5, 0.5, 0.7);
  t.priority = 7;
  t.platform = core::PlatformKind::kAerial;
  t.deviation_threshold = 0.4;
  t.horizon = 5;
  const auto id = expect_ok(s.add_task(t, "ops"), "task");
  const auto got = s.task(id);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->task.roi, t.roi);
  EXPECT_DOUBLE_EQ(got->task.camera.alpha_deg(), 60);
  EXPECT_DOUBLE_EQ(got->task.camera.d_view(), 1.5);
  EXPECT_DOUBLE_EQ(got->task.camera.gamma_v(), 0.7);
  EXPECT_EQ(got->task.priority, 7);
  EXPECT_EQ(got->task.platform, core::PlatformKind::kAerial);
  EXPECT_DOUBLE_EQ(got->task.deviation_threshold, 0.4);
  EXPECT_EQ(got->task.horizon, 5);
  EXPECT_EQ(got->status, TaskStatus::kActive);

  expect_ok(s.set_task_status(id, TaskStatus::kSuspended, "ops"), "status");
  EXPECT_EQ(s.task(id)->status, TaskStatus::kSuspended);
  expect_ok(s.delete_task(id, "ops"), "delete");
  EXPECT_EQ(s.delete_task(id, "ops").outcome, Outcome::kNotFound);
  EXPECT_EQ(s.set_task_status(id, TaskStatus::kActive, "ops").outcome, Outcome::kNotFound);
  EXPECT_TRUE(s.task(id)->deleted_s);
  EXPECT_TRUE(s.tasks({}).items.empty());
  EXPECT_EQ(s.tasks({}, true).items.size(), 1U);
  EXPECT_EQ(s.create_mission({"m", "mine", 1, {id}, "ops"}, "ops").outcome, Outcome::kNotFound);

  EXPECT_EQ(s.add_task(make_task("nowhere", "x", 0), "ops").outcome, Outcome::kNotFound);
  auto bad = make_task("mine", "line", 0);
  bad.roi = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  EXPECT_THROW(static_cast<void>(s.add_task(bad, "ops")), std::invalid_argument);
  EXPECT_THROW(static_cast<void>(s.add_task(make_task("mine", "", 0), "ops")),
               std::invalid_argument);
}

TEST_P(StoreContract, AnEditedTaskKeepsItsIdAndLosesItsViewPlans) {
  auto& s = store();
  const auto tasks = test::seed(s, 1);
  expect_ok(s.put_view_plan(tasks[0], 1, core::PlatformKind::kGround, {{core::Vec3(1, 2, 1), 0.5}}),
            "plan");
  expect_ok(s.put_view_plan(tasks[0], 1, core::PlatformKind::kAerial, {{core::Vec3(1, 2, 4), 0.0}}),
            "aerial plan");
  NewTask t = make_task("mine", "moved", 10);
  t.priority = 3;
  t.platform = core::PlatformKind::kGround;
  expect_ok(s.update_task(tasks[0], t, "ops"), "edit");
  const auto got = s.task(tasks[0]);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->task.name, "moved");
  EXPECT_EQ(got->task.roi, t.roi);
  EXPECT_EQ(got->task.priority, 3);
  EXPECT_EQ(got->task.platform, core::PlatformKind::kGround);
  EXPECT_FALSE(s.view_plan(tasks[0], 1, core::PlatformKind::kGround));
  EXPECT_FALSE(s.view_plan(tasks[0], 1, core::PlatformKind::kAerial));
  EXPECT_EQ(s.update_task(999, t, "ops").outcome, Outcome::kNotFound);
  EXPECT_EQ(s.update_task(tasks[0], make_task("nowhere", "x", 0), "ops").outcome,
            Outcome::kNotFound);
  auto bad = t;
  bad.horizon = 0;
  EXPECT_THROW(static_cast<void>(s.update_task(tasks[0], bad, "ops")), std::invalid_argument);
  EXPECT_EQ(s.task(tasks[0])->task.horizon, t.horizon);
  expect_ok(s.delete_task(tasks[0], "ops"), "delete");
  EXPECT_EQ(s.update_task(tasks[0], t, "ops").outcome, Outcome::kNotFound);
}

TEST_P(StoreContract, ViewPlansArePerTaskMapVersionAndPlatform) {
  auto& s = store();
  const auto tasks = test::seed(s, 1);
  const auto ground = core::PlatformKind::kGround;
  const auto aerial = core::PlatformKind::kAerial;
  const core::PoseSequence plan{{core::Vec3(1, 2, 1), 0.5}, {core::Vec3(2, 2, 1), -3.0}};
  const core::PoseSequence high{{core::Vec3(1, 2, 4), 0.0}};
  expect_ok(s.put_view_plan(tasks[0], 1, ground, plan), "plan");
  expect_ok(s.put_view_plan(tasks[0], 1, aerial, high), "aerial plan");
  const auto got = s.view_plan(tasks[0], 1, ground);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->platform, ground);
  ASSERT_EQ(got->poses.size(), 2U);
  EXPECT_EQ(got->poses[1].position, core::Vec3(2, 2, 1));
  EXPECT_DOUBLE_EQ(got->poses[1].yaw, -3.0);
  const auto up = s.view_plan(tasks[0], 1, aerial);
  ASSERT_TRUE(up);
  EXPECT_EQ(up->platform, aerial);
  ASSERT_EQ(up->poses.size(), 1U);
  EXPECT_EQ(up->poses[0].position, core::Vec3(1, 2, 4));
  // Replacing one platform's plan leaves the other's.
  expect_ok(s.put_view_plan(tasks[0], 1, aerial, plan), "replace aerial");
  EXPECT_EQ(s.view_plan(tasks[0], 1, aerial)->poses.size(), 2U);
  EXPECT_EQ(s.view_plan(tasks[0], 1, ground)->poses[0].position, core::Vec3(1, 2, 1));
  EXPECT_FALSE(s.view_plan(tasks[0], 2, ground));
  EXPECT_EQ(s.put_view_plan(999, 1, ground, plan).outcome, Outcome::kNotFound);
  EXPECT_FALSE(s.view_plan(999, 1, ground));
  EXPECT_THROW(static_cast<void>(s.put_view_plan(tasks[0], 1, ground, {})), std::invalid_argument);
  EXPECT_THROW(
      static_cast<void>(s.put_view_plan(tasks[0], 1, static_cast<core::PlatformKind>(7), plan)),
      std::invalid_argument);
}

TEST_P(StoreContract, RobotsAreUpsertedKeepingFirstSeen) {
  auto& s = store();
  core::RobotInfo r;
  r.robot_id = "drone-2";
  r.limits = core::PlatformLimits::aerial();
  r.software_version = "0.1";
  expect_ok(s.upsert_robot(r), "first");
  r.software_version = "0.2";
  expect_ok(s.upsert_robot(r), "second");
  const auto got = s.robot("drone-2");
  ASSERT_TRUE(got);
  EXPECT_EQ(got->info.software_version, "0.2");
  EXPECT_EQ(got->info.limits.kind, core::PlatformKind::kAerial);
  EXPECT_LT(got->first_seen_s, got->last_seen_s);
  EXPECT_FALSE(s.robot("nobody"));
  r.limits.max_speed = -1;
  EXPECT_THROW(static_cast<void>(s.upsert_robot(r)), std::invalid_argument);
}

TEST_P(StoreContract, RobotStateKeepsTheLastBatteryAndPoseAndTheFirstPoseAsHome) {
  auto& s = store();
  core::RobotInfo r;
  r.robot_id = "spot-1";
  expect_ok(s.upsert_robot(r), "announce");
  const auto announced = s.robot("spot-1");
  ASSERT_TRUE(announced);
  EXPECT_FALSE(announced->battery);
  EXPECT_FALSE(announced->pose);
  EXPECT_FALSE(announced->home);

  expect_ok(s.record_robot_seen("spot-1", 0.9, {core::Vec3(1, 2, 0.5), 0.25}), "first");
  expect_ok(s.record_robot_seen("spot-1", 0.4, {core::Vec3(30, -4, 0.5), -1.0}), "second");
  const auto got = s.robot("spot-1");
  ASSERT_TRUE(got && got->battery && got->pose && got->home);
  EXPECT_DOUBLE_EQ(*got->battery, 0.4);
  EXPECT_EQ(got->pose->position, core::Vec3(30, -4, 0.5));
  EXPECT_DOUBLE_EQ(got->pose->yaw, -1.0);
  EXPECT_EQ(got->home->position, core::Vec3(1, 2, 0.5));
  EXPECT_DOUBLE_EQ(got->home->yaw, 0.25);
  EXPECT_GT(got->last_seen_s, announced->last_seen_s);
  // A new announcement keeps the state and the home.
  expect_ok(s.upsert_robot(r), "again");
  EXPECT_EQ(s.robot("spot-1")->home->position, core::Vec3(1, 2, 0.5));
  EXPECT_DOUBLE_EQ(*s.robot("spot-1")->battery, 0.4);
  EXPECT_EQ(s.robots({}).items[0].pose->position, core::Vec3(30, -4, 0.5));

  const auto ghost = s.record_robot_seen("ghost", 0.5, {});
  EXPECT_EQ(ghost.outcome, Outcome::kNotFound);
  EXPECT_NE(ghost.reason.find("ghost"), std::string::npos) << ghost.reason;
  EXPECT_FALSE(s.robot("ghost"));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const double battery : {-0.1, 1.5, nan}) {
    EXPECT_THROW(static_cast<void>(s.record_robot_seen("spot-1", battery, {})),
                 std::invalid_argument)
        << battery;
  }
  EXPECT_THROW(static_cast<void>(s.record_robot_seen("spot-1", 0.5, {core::Vec3(nan, 0, 0), 0})),
               std::invalid_argument);
  EXPECT_THROW(static_cast<void>(s.record_robot_seen("spot-1", 0.5, {core::Vec3::Zero(), nan})),
               std::invalid_argument);
  EXPECT_DOUBLE_EQ(*s.robot("spot-1")->battery, 0.4) << "nothing stored by bad input";
  // Only the home is an audit event (the rest runs at presence rate).
  std::size_t homes = 0;
  for (const auto& e : s.events(0, 1e12, {0, 1000}).items) {
    EXPECT_NE(e.action, "robot.seen");
    if (e.action == "robot.home") ++homes;
  }
  EXPECT_EQ(homes, 1U);
}

TEST_P(StoreContract, SchedulesKeepTheirSpecTasksAndDueTimeListedById) {
  auto& s = store();
  const auto tasks = test::seed(s, 3);
  const auto daily = expect_ok(
      s.add_schedule(
          {"morning round", "every day at 06:00", "mine", {tasks[2], tasks[0]}, "alice", 1.8e9},
          "alice"),
      "daily");
  const auto all = expect_ok(
      s.add_schedule({"shift 'B'", "every 8 h", "mine", {}, "bob", 1.7e9 + 0.5}, "bob"), "all");
  EXPECT_LT(daily, all);

  const auto got = s.schedule(daily);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->id, daily);
  EXPECT_EQ(got->schedule.name, "morning round");
  EXPECT_EQ(got->schedule.spec, "every day at 06:00");
  EXPECT_EQ(got->schedule.map_id, "mine");
  EXPECT_EQ(got->schedule.task_ids, (std::vector<std::int64_t>{tasks[2], tasks[0]}));
  EXPECT_EQ(got->schedule.created_by, "alice");
  EXPECT_DOUBLE_EQ(got->schedule.next_due_s, 1.8e9);
  EXPECT_TRUE(got->enabled);
  EXPECT_FALSE(got->last_run_s);
  EXPECT_FALSE(got->last_mission);
  EXPECT_FALSE(got->deleted_s);
  EXPECT_GT(got->created_s, 0.0);
  const auto every = s.schedule(all);
  ASSERT_TRUE(every);
  EXPECT_TRUE(every->schedule.task_ids.empty()) << "every active task of the map";
  EXPECT_EQ(every->schedule.name, "shift 'B'");
  EXPECT_DOUBLE_EQ(every->schedule.next_due_s, 1.7e9 + 0.5);
  EXPECT_FALSE(s.schedule(all + 1));

  const auto first = s.schedules({0, 1});
  ASSERT_EQ(first.items.size(), 1U);
  EXPECT_TRUE(first.more);
  EXPECT_EQ(first.items[0].id, daily);
  EXPECT_EQ(first.items[0].schedule.task_ids.size(), 2U);
  const auto rest = s.schedules({1, 1});
  ASSERT_EQ(rest.items.size(), 1U);
  EXPECT_FALSE(rest.more);
  EXPECT_EQ(rest.items[0].id, all);
  EXPECT_THROW(static_cast<void>(s.schedules({0, 0})), std::invalid_argument);
}

TEST_P(StoreContract, AScheduleRunRecordsItsMissionAndMovesTheDueTime) {
  auto& s = store();
  const auto tasks = test::seed(s, 1);
  const auto id =
      expect_ok(s.add_schedule({"r", "every 8 h", "mine", tasks, "ops", 5000.0}, "ops"), "sch");
  const auto m = expect_ok(s.create_mission({"r", "mine", 1, tasks, "schedule"}, "server"), "m");
  expect_ok(s.record_schedule_run(id, m, 5001.0, 5000.0 + 8 * 3600), "run");
  const auto got = s.schedule(id);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->last_mission, m);
  EXPECT_EQ(got->last_run_s, 5001.0);
  EXPECT_DOUBLE_EQ(got->schedule.next_due_s, 5000.0 + 8 * 3600);

  // An unknown mission or schedule changes nothing.
  const auto ghost = s.record_schedule_run(id, m + 1, 9000.0, 9e9);
  EXPECT_EQ(ghost.outcome, Outcome::kNotFound);
  EXPECT_NE(ghost.reason.find("mission " + std::to_string(m + 1)), std::string::npos)
      << ghost.reason;
  EXPECT_EQ(s.record_schedule_run(id + 1, m, 9000.0, 9e9).outcome, Outcome::kNotFound);
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_THROW(static_cast<void>(s.record_schedule_run(id, m, std::nan(""), 9e9)),
               std::invalid_argument);
  EXPECT_THROW(static_cast<void>(s.record_schedule_run(id, m, 9000.0, inf)), std::invalid_argument);
  EXPECT_EQ(s.schedule(id)->last_run_s, 5001.0);
  EXPECT_DOUBLE_EQ(s.schedule(id)->schedule.next_due_s, 5000.0 + 8 * 3600);
  const auto events = s.events(0, 1e12, {0, 1000}).items;
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back().action, "schedule.run") << "the refused runs left no event";
  EXPECT_EQ(events.back().subject, "schedule:" + std::to_string(id));
  EXPECT_NE(events.back().detail.find("mission " + std::to_string(m)), std::string::npos);
}

TEST_P(StoreContract, SchedulesAreDisabledEnabledAndSoftDeletedWithAuditEvents) {
  auto& s = store();
  const auto tasks = test::seed(s, 1);
  const auto id =
      expect_ok(s.add_schedule({"r", "every 30 min", "mine", {}, "ops", 10.0}, "ops"), "sch");
  expect_ok(s.set_schedule_enabled(id, false, "alice"), "disable");
  EXPECT_FALSE(s.schedule(id)->enabled);
  EXPECT_FALSE(s.schedules({}).items[0].enabled);
  expect_ok(s.set_schedule_enabled(id, true, "bob"), "enable");
  EXPECT_TRUE(s.schedule(id)->enabled);
  EXPECT_EQ(s.set_schedule_enabled(id + 1, false, "bob").outcome, Outcome::kNotFound);

  expect_ok(s.delete_schedule(id, "carol"), "delete");
  EXPECT_TRUE(s.schedule(id)->deleted_s);
  EXPECT_TRUE(s.schedules({}).items.empty());
  ASSERT_EQ(s.schedules({}, true).items.size(), 1U);
  EXPECT_EQ(s.delete_schedule(id, "carol").outcome, Outcome::kNotFound);
  EXPECT_EQ(s.set_schedule_enabled(id, true, "bob").outcome, Outcome::kNotFound);
  const auto m = expect_ok(s.create_mission({"r", "mine", 1, tasks, "ops"}, "ops"), "m");
  EXPECT_EQ(s.record_schedule_run(id, m, 20.0, 30.0).outcome, Outcome::kNotFound)
      << "a deleted schedule never runs";
  EXPECT_FALSE(s.schedule(id)->last_run_s);

  std::vector<std::pair<std::string, std::string>> actions;
  for (const auto& e : s.events(0, 1e12, {0, 1000}).items) {
    if (e.subject == "schedule:" + std::to_string(id)) actions.emplace_back(e.action, e.actor);
  }
  const std::vector<std::pair<std::string, std::string>> want{{"schedule.add", "ops"},
                                                              {"schedule.disable", "alice"},
                                                              {"schedule.enable", "bob"},
                                                              {"schedule.delete", "carol"}};
  EXPECT_EQ(actions, want);
}

TEST_P(StoreContract, BadSchedulesAreRefusedNamingTheFlawWithNothingStored) {
  auto& s = store();
  const auto tasks = test::seed(s, 3);
  expect_ok(s.delete_task(tasks[1], "ops"), "delete");
  expect_ok(s.put_map_version({make_map("other", 1, 10), 0.1, {}}, "ops"), "other map");
  const auto elsewhere = expect_ok(s.add_task(make_task("other", "far", 0), "ops"), "far");
  const auto events_before = s.events(0, 1e12, {0, 1000}).items.size();
  const NewSchedule good{"r", "every 8 h", "mine", {tasks[0]}, "ops", 100.0};

  const auto expect_invalid = [&](NewSchedule bad, const std::string& field) {
    try {
      static_cast<void>(s.add_schedule(bad, "ops"));
      ADD_FAILURE() << "stored a schedule with a bad " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  NewSchedule bad = good;
  bad.name.clear();
  expect_invalid(bad, "NewSchedule.name");
  bad = good;
  bad.spec.clear();
  expect_invalid(bad, "NewSchedule.spec");
  bad = good;
  bad.map_id.clear();
  expect_invalid(bad, "NewSchedule.map_id");
  for (const double t : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    bad = good;
    bad.next_due_s = t;
    expect_invalid(bad, "NewSchedule.next_due_s");
  }
  bad = good;
  bad.task_ids = {tasks[0], tasks[0]};
  expect_invalid(bad, "NewSchedule.task_ids");

  bad = good;
  bad.map_id = "nowhere";
  const auto no_map = s.add_schedule(bad, "ops");
  EXPECT_EQ(no_map.outcome, Outcome::kNotFound);
  EXPECT_NE(no_map.reason.find("map nowhere"), std::string::npos) << no_map.reason;
  // A missing or deleted task is named; the tasks before it are not stored either.
  for (const auto missing : {std::int64_t{999}, tasks[1]}) {
    bad = good;
    bad.task_ids = {tasks[0], tasks[2], missing};
    const auto r = s.add_schedule(bad, "ops");
    EXPECT_EQ(r.outcome, Outcome::kNotFound);
    EXPECT_NE(r.reason.find("task " + std::to_string(missing)), std::string::npos) << r.reason;
  }
  bad = good;
  bad.task_ids = {tasks[0], elsewhere};
  const auto mixed = s.add_schedule(bad, "ops");
  EXPECT_EQ(mixed.outcome, Outcome::kConflict);
  EXPECT_NE(mixed.reason.find("is on map other"), std::string::npos) << mixed.reason;

  EXPECT_TRUE(s.schedules({}, true).items.empty());
  EXPECT_EQ(s.events(0, 1e12, {0, 1000}).items.size(), events_before);
  if (GetParam() == Backing::kFile) {
    EXPECT_EQ(test::query_int(dir_ / "adit.db", "SELECT count(*) FROM schedule_tasks"), 0);
  }
  // The good one is stored with id 1: the refused ones took no row.
  EXPECT_EQ(expect_ok(s.add_schedule(good, "ops"), "good"), 1);
}

TEST_P(StoreContract, MissionsAreQueriedByTimeRangeAndStatusWithStablePaging) {
  auto& s = store();
  const auto tasks = test::seed(s, 2);
  std::vector<std::int64_t> ids;
  for (int i = 0; i < 7; ++i) {
    // Named by appending: GCC 12 warns falsely (-Wrestrict) on "m" + to_string(i) here.
    std::string name = "m";
    name.append(std::to_string(i));
    ids.push_back(expect_ok(s.create_mission({name, "mine", 1, tasks, "ops"}, "ops"), "mission"));
  }
  expect_ok(s.set_mission_status(ids[2], MissionStatus::kRunning, "server"), "run");
  expect_ok(s.set_mission_status(ids[2], MissionStatus::kCompleted, "server"), "done");
  expect_ok(s.set_mission_status(ids[4], MissionStatus::kAborted, "ops"), "abort");
  EXPECT_EQ(s.set_mission_status(999, MissionStatus::kRunning, "ops").outcome, Outcome::kNotFound);

  const auto m2 = s.mission(ids[2]);
  ASSERT_TRUE(m2);
  EXPECT_EQ(m2->status, MissionStatus::kCompleted);
  ASSERT_TRUE(m2->started_s && m2->ended_s);
  EXPECT_LT(*m2->started_s, *m2->ended_s);
  EXPECT_EQ(m2->mission.task_ids, tasks);

  std::vector<std::int64_t> seen;
  Page page{0, 3};
  for (;;) {
    const auto p = s.missions({0, 1e12, std::nullopt}, page);
    for (const auto& m : p.items) seen.push_back(m.id);
    if (!p.more) break;
    page.offset += page.limit;
  }
  EXPECT_EQ(seen, ids);

  const auto done = s.missions({0, 1e12, MissionStatus::kCompleted}, {});
  ASSERT_EQ(done.items.size(), 1U);
  EXPECT_EQ(done.items[0].id, ids[2]);
  const double t3 = s.mission(ids[3])->created_s;
  const double t5 = s.mission(ids[5])->created_s;
  const auto window = s.missions({t3, t5, std::nullopt}, {});
  ASSERT_EQ(window.items.size(), 3U);
  EXPECT_EQ(window.items.front().id, ids[3]);
  EXPECT_EQ(window.items.back().id, ids[5]);
  EXPECT_THROW(static_cast<void>(s.missions({0, 1, std::nullopt}, {0, 0})), std::invalid_argument);
  EXPECT_THROW(static_cast<void>(s.missions({0, 1, std::nullopt}, {0, Page::kMaxLimit + 1})),
               std::invalid_argument);
  // A NaN or inverted window is bad input, not an empty answer.
  EXPECT_THROW(static_cast<void>(s.missions({t5, t3, std::nullopt}, {})), std::invalid_argument);
  EXPECT_THROW(static_cast<void>(s.missions({std::nan(""), t5, std::nullopt}, {})),
               std::invalid_argument);
}

TEST_P(StoreContract, AssignmentsFenceByEpoch) {
  auto& s = store();
  const auto tasks = test::seed(s, 1);
  const auto m = mission_with_runs(tasks, "a-");
  const std::string id = "a-" + std::to_string(tasks[0]);
  EXPECT_EQ(s.create_assignment({id, m, tasks[0], "spot-1", 1, 0, 1.0}, "server").outcome,
            Outcome::kConflict);
  EXPECT_EQ(s.create_assignment({"b", m, tasks[0], "ghost", 1, 0, 1.0}, "server").outcome,
            Outcome::kNotFound);
  EXPECT_EQ(s.create_assignment({"b", 999, tasks[0], "spot-1", 1, 0, 1.0}, "server").outcome,
            Outcome::kNotFound);
  EXPECT_THROW(
      static_cast<void>(s.create_assignment({"b", m, tasks[0], "spot-1", 0, 0, 1.0}, "server")),
      std::invalid_argument);

  const auto rec = s.assignment(id);
  ASSERT_TRUE(rec);
  EXPECT_EQ(rec->status, AssignmentStatus::kPending);
  EXPECT_DOUBLE_EQ(rec->assignment.traversable_distance, 12.5);
  EXPECT_EQ(s.open_assignments({}).items.size(), 1U);

  EXPECT_EQ(s.revoke_assignment(id, 1, "rockfall", "server").outcome, Outcome::kStaleEpoch);
  expect_ok(s.revoke_assignment(id, 2, "rockfall", "server"), "revoke");
  EXPECT_EQ(s.assignment(id)->status, AssignmentStatus::kRevoked);
  EXPECT_EQ(s.assignment(id)->reason, "rockfall");
  EXPECT_TRUE(s.open_assignments({}).items.empty());

  // Progress and results under the old epoch are stale.
  const std::vector<core::ProgressSample> old{make_sample("spot-1", id, 1, 0, 0, 0)};
  EXPECT_EQ(s.append_progress(old).stale, 1U);
  core::TaskResult result;
  result.robot_id = "spot-1";
  result.assignment_id = id;
  result.epoch = 1;
  result.task_id = tasks[0];
  EXPECT_EQ(s.record_result(result).outcome, Outcome::kStaleEpoch);

  EXPECT_EQ(s.reissue_assignment(id, 2, "spot-1", "server").outcome, Outcome::kStaleEpoch);
  expect_ok(s.reissue_assignment(id, 3, "spot-1", "server"), "reissue");
  EXPECT_EQ(s.assignment(id)->status, AssignmentStatus::kPending);
  EXPECT_EQ(s.assignment(id)->assignment.epoch, 3U);
  result.epoch = 3;
  expect_ok(s.record_result(result), "result");
  EXPECT_EQ(s.record_result(result).outcome, Outcome::kConflict);
  EXPECT_EQ(s.reissue_assignment(id, 4, "spot-1", "server").outcome, Outcome::kConflict);
  result.assignment_id = "nope";
  EXPECT_EQ(s.record_result(result).outcome, Outcome::kNotFound);
}

TEST_P(StoreContract, ProgressIsBatchedDeduplicatedAndKeepsNaN) {
  auto& s = store();
  const auto tasks = test::seed(s, 1);
  mission_with_runs(tasks, "p-");
  const std::string id = "p-" + std::to_string(tasks[0]);
  std::vector<core::ProgressSample> batch;
  for (std::uint64_t i = 0; i < 50; ++i) batch.push_back(make_sample("spot-1", id, 1, i, 100, 0));
  batch[3].utility = std::numeric_limits<double>::quiet_NaN();
  batch[3].viewing_distance = std::numeric_limits<double>::quiet_NaN();
  batch.push_back(make_sample("spot-1", "unknown", 1, 0, 100, 0));
  batch.push_back(make_sample("spot-1", id, 7, 99, 100, 0));  // epoch never issued

  const auto r = s.append_progress(batch);
  EXPECT_EQ(r.stored, 50U);
  EXPECT_EQ(r.unknown, 2U);
  const auto again = s.append_progress(std::span(batch).first(20));
  EXPECT_EQ(again.duplicates, 20U);
  EXPECT_EQ(again.stored, 0U);
  EXPECT_EQ(s.assignment(id)->status, AssignmentStatus::kActive);
  EXPECT_TRUE(s.assignment(id)->started_s);

  const auto p = s.assignment_progress(id, {0, 100});
  ASSERT_EQ(p.items.size(), 50U);
  EXPECT_FALSE(p.more);
  for (std::size_t i = 0; i < 50; ++i) EXPECT_EQ(p.items[i].seq, i);
  EXPECT_TRUE(std::isnan(p.items[3].utility));
  EXPECT_TRUE(std::isnan(p.items[3].viewing_distance));
  EXPECT_DOUBLE_EQ(p.items[4].utility, batch[4].utility);
  EXPECT_EQ(p.items[4].mode, batch[4].mode);
  EXPECT_EQ(p.items[4].pose.position, batch[4].pose.position);
  EXPECT_EQ(p.items[4].robot_id, "spot-1");

  auto bad = batch[0];
  bad.pose.position.x() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(static_cast<void>(s.append_progress(std::vector{bad})), std::invalid_argument);
}

TEST_P(StoreContract, TaskAndRobotHistoryListRunsNewestFirstWithResults) {
  auto& s = store();
  const auto tasks = test::seed(s, 2);
  for (int run = 0; run < 3; ++run) {
    mission_with_runs(tasks, "r" + std::to_string(run) + "-");
    core::TaskResult res;
    res.robot_id = "spot-1";
    res.assignment_id = "r" + std::to_string(run) + "-" + std::to_string(tasks[0]);
    res.epoch = 1;
    res.task_id = tasks[0];
    res.status = run == 1 ? core::ResultStatus::kUnreachable : core::ResultStatus::kCompleted;
    res.reason = run == 1 ? "drift blocked" : "";
    res.duration_s = 30.0 + run;
    res.mean_utility = 0.71;
    res.min_utility = 0.4;
    res.rms_distance_error = 0.12;
    res.adaptive_share = 0.25;
    expect_ok(s.record_result(res), "result");
  }
  const auto runs = s.task_runs(tasks[0], {});
  ASSERT_EQ(runs.items.size(), 3U);
  EXPECT_EQ(runs.items[0].assignment.assignment.assignment_id, "r2-" + std::to_string(tasks[0]));
  ASSERT_TRUE(runs.items[0].result);
  EXPECT_DOUBLE_EQ(runs.items[0].result->duration_s, 32.0);
  EXPECT_DOUBLE_EQ(runs.items[0].result->adaptive_share, 0.25);
  EXPECT_EQ(runs.items[1].assignment.status, AssignmentStatus::kUnreachable);
  EXPECT_EQ(runs.items[1].result->reason, "drift blocked");
  EXPECT_EQ(runs.items[0].assignment.assignment.robot_id, "spot-1");

  const auto other = s.task_runs(tasks[1], {});
  ASSERT_EQ(other.items.size(), 3U);
  EXPECT_FALSE(other.items[0].result);

  EXPECT_EQ(s.robot_runs("spot-1", false, {}).items.size(), 6U);
  const auto failures = s.robot_runs("spot-1", true, {});
  ASSERT_EQ(failures.items.size(), 1U);
  EXPECT_EQ(failures.items[0].result->status, core::ResultStatus::kUnreachable);
  const auto page = s.task_runs(tasks[0], {1, 1});
  ASSERT_EQ(page.items.size(), 1U);
  EXPECT_TRUE(page.more);
  EXPECT_EQ(page.items[0].assignment.assignment.assignment_id, "r1-" + std::to_string(tasks[0]));
}

TEST_P(StoreContract, DroppedViewsAreStoredWithTheResultAndQueriedByRunAndTask) {
  auto& s = store();
  const auto tasks = test::seed(s, 1);
  mission_with_runs(tasks, "d0-");
  mission_with_runs(tasks, "d1-");
  const std::string first = "d0-" + std::to_string(tasks[0]);
  const std::string second = "d1-" + std::to_string(tasks[0]);
  std::vector<core::ProgressSample> live;
  for (std::uint32_t i = 0; i < 3; ++i) {
    live.push_back(make_sample("spot-1", first, 1, i, 100, 0));
    live.back().views_dropped = i;
  }
  EXPECT_EQ(s.append_progress(live).stored, 3U);
  const auto progress = s.assignment_progress(first, {});
  ASSERT_EQ(progress.items.size(), 3U);
  for (std::uint32_t i = 0; i < 3; ++i) EXPECT_EQ(progress.items[i].views_dropped, i);

  const auto result = [&](const std::string& id, std::vector<core::DroppedView> dropped) {
    core::TaskResult r;
    r.robot_id = "spot-1";
    r.assignment_id = id;
    r.epoch = 1;
    r.task_id = tasks[0];
    r.status = core::ResultStatus::kCompleted;
    r.views_planned = 12;
    r.views_visited = 12 - static_cast<std::uint32_t>(dropped.size());
    r.views_dropped = static_cast<std::uint32_t>(dropped.size());
    r.dropped = std::move(dropped);
    return r;
  };
  expect_ok(s.record_result(result(first, {{7, core::DropReason::kInCollision, "in 'collision'"},
                                           {2, core::DropReason::kUnreachable, "held 3.0 s"}})),
            "first");
  expect_ok(s.record_result(result(second, {{7, core::DropReason::kNoProgress, "no progress"}})),
            "second");
  // A second result for a run is refused whole: its dropped views are not added.
  EXPECT_EQ(s.record_result(result(first, {{1, core::DropReason::kOther, "again"}})).outcome,
            Outcome::kConflict);

  const auto runs = s.task_runs(tasks[0], {});
  ASSERT_EQ(runs.items.size(), 2U);
  ASSERT_TRUE(runs.items[1].result);
  const core::TaskResult& got = *runs.items[1].result;  // oldest run last
  EXPECT_EQ(got.assignment_id, first);
  EXPECT_EQ(got.views_dropped, 2U);
  ASSERT_EQ(got.dropped.size(), 2U);
  EXPECT_EQ(got.dropped[0].plan_index, 7U);  // in the order dropped
  EXPECT_EQ(got.dropped[0].reason, core::DropReason::kInCollision);
  EXPECT_EQ(got.dropped[0].detail, "in 'collision'");
  EXPECT_EQ(got.dropped[1].plan_index, 2U);
  EXPECT_EQ(got.dropped[1].reason, core::DropReason::kUnreachable);
  ASSERT_EQ(runs.items[0].result->dropped.size(), 1U);
  EXPECT_EQ(runs.items[0].result->dropped[0].reason, core::DropReason::kNoProgress);
  const auto robot = s.robot_runs("spot-1", false, {});
  ASSERT_EQ(robot.items.size(), 2U);
  EXPECT_EQ(robot.items[1].result->dropped.size(), 2U);

  // By plan index, then by when the result was stored: pose 7 was given up on twice.
  const auto drops = s.task_dropped_views(tasks[0], {});
  ASSERT_EQ(drops.items.size(), 3U);
  EXPECT_FALSE(drops.more);
  EXPECT_EQ(drops.items[0].view.plan_index, 2U);
  EXPECT_EQ(drops.items[1].view.plan_index, 7U);
  EXPECT_EQ(drops.items[1].assignment_id, first);
  EXPECT_EQ(drops.items[2].view.plan_index, 7U);
  EXPECT_EQ(drops.items[2].assignment_id, second);
  EXPECT_EQ(drops.items[2].robot_id, "spot-1");
  EXPECT_LT(drops.items[1].recorded_s, drops.items[2].recorded_s);
  const auto page = s.task_dropped_views(tasks[0], {1, 1});
  ASSERT_EQ(page.items.size(), 1U);
  EXPECT_TRUE(page.more);
  EXPECT_EQ(page.items[0].assignment_id, first);
  EXPECT_TRUE(s.task_dropped_views(tasks[0] + 1, {}).items.empty());
}

TEST_P(StoreContract, ResultsWithAMiscountOrUnknownDropReasonAreRefusedAsArguments) {
  auto& s = store();
  const auto tasks = test::seed(s, 1);
  mission_with_runs(tasks, "x-");
  core::TaskResult r;
  r.robot_id = "spot-1";
  r.assignment_id = "x-" + std::to_string(tasks[0]);
  r.epoch = 1;
  r.task_id = tasks[0];
  r.views_planned = 12;
  r.dropped = {{3, core::DropReason::kUnreachable, "held"}};
  r.views_dropped = 2;
  try {
    static_cast<void>(s.record_result(r));
    ADD_FAILURE() << "miscounted result stored";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("TaskResult.views_dropped"), std::string::npos)
        << e.what();
  }
  r.views_dropped = 1;
  r.dropped[0].reason = static_cast<core::DropReason>(9);
  EXPECT_THROW(static_cast<void>(s.record_result(r)), std::invalid_argument);
  EXPECT_FALSE(s.task_runs(tasks[0], {}).items[0].result) << "nothing stored";
  EXPECT_EQ(s.assignment(r.assignment_id)->status, AssignmentStatus::kPending);
}

TEST_P(StoreContract, TaskSeriesSpansRunsInTimeOrderWithinTheWindow) {
  auto& s = store();
  const auto tasks = test::seed(s, 1);
  std::vector<core::ProgressSample> all;
  for (int run = 0; run < 3; ++run) {
    mission_with_runs(tasks, "s" + std::to_string(run) + "-");
    const std::string id = "s" + std::to_string(run) + "-" + std::to_string(tasks[0]);
    for (std::uint64_t i = 0; i < 20; ++i) {
      all.push_back(make_sample("spot-1", id, 1, i, 1000.0 * (3 - run), 0));
    }
  }
  EXPECT_EQ(s.append_progress(all).stored, 60U);
  const auto series = s.task_series(tasks[0], 0, 1e9, {0, 1000});
  ASSERT_EQ(series.items.size(), 60U);
  for (std::size_t i = 1; i < series.items.size(); ++i) {
    EXPECT_LE(series.items[i - 1].stamp_s, series.items[i].stamp_s);
  }
  EXPECT_EQ(series.items.front().assignment_id, "s2-" + std::to_string(tasks[0]));
  const auto window = s.task_series(tasks[0], 2000.0, 2000.95, {0, 1000});
  ASSERT_EQ(window.items.size(), 10U);
  EXPECT_EQ(window.items[0].assignment_id, "s1-" + std::to_string(tasks[0]));
  const auto p1 = s.task_series(tasks[0], 0, 1e9, {0, 25});
  const auto p2 = s.task_series(tasks[0], 0, 1e9, {25, 25});
  EXPECT_TRUE(p1.more);
  EXPECT_EQ(p2.items.front().stamp_s, series.items[25].stamp_s);
  EXPECT_EQ(p2.items.front().assignment_id, series.items[25].assignment_id);
  EXPECT_THROW(static_cast<void>(s.task_series(tasks[0], 1e9, 0, {})), std::invalid_argument);
  EXPECT_THROW(static_cast<void>(s.task_series(tasks[0], 0, std::nan(""), {})),
               std::invalid_argument);
}

TEST_P(StoreContract, SpatialQueriesFindViewsAndRunsInABoxOrNearAPointBetweenTimes) {
  auto& s = store();
  const auto tasks = test::seed(s, 2);
  mission_with_runs(tasks, "g-");
  std::vector<core::ProgressSample> samples;
  // Run on task 0: x from 0 to 9.9 at t 100..109.9; run on task 1: x from 20 at t 500.
  for (std::uint64_t i = 0; i < 100; ++i) {
    samples.push_back(make_sample("spot-1", "g-" + std::to_string(tasks[0]), 1, i, 100, 0));
    samples.push_back(make_sample("spot-1", "g-" + std::to_string(tasks[1]), 1, i, 500, 20));
  }
  s.append_progress(samples);

  // Box x in [2, 3] (y = 3, z = 1 for every sample): seq 20..30 of the first run only.
  const auto box = SpatialQuery::in_box({{2, 0, 0}, {3, 5, 5}}, 0, 1e9);
  const auto views = s.views_in(box, {0, 1000});
  ASSERT_EQ(views.items.size(), 11U);
  EXPECT_EQ(views.items.front().task_id, tasks[0]);
  EXPECT_NEAR(views.items.front().sample.pose.position.x(), 2.0, 1e-9);
  const auto runs = s.runs_in(box, {});
  ASSERT_EQ(runs.items.size(), 1U);
  EXPECT_EQ(runs.items[0].samples, 11U);
  EXPECT_NEAR(runs.items[0].first_s, 102.0, 1e-9);
  EXPECT_NEAR(runs.items[0].last_s, 103.0, 1e-9);

  // Time window cuts the box hits.
  EXPECT_EQ(s.views_in(SpatialQuery::in_box({{2, 0, 0}, {3, 5, 5}}, 102.45, 1e9), {}).items.size(),
            6U);
  // Near a point: radius 0.55 around (25, 3, 1) holds x in [24.45, 25.55] of the second run.
  const auto near = s.views_in(SpatialQuery::near({25, 3, 1}, 0.55, 0, 1e9), {});
  ASSERT_EQ(near.items.size(), 11U);
  EXPECT_EQ(near.items[0].task_id, tasks[1]);
  // The ball is tighter than its bounding box: 0.5 off the axis in y and z, radius 0.8, it
  // holds |x - 25| <= 0.374 (7 samples) where its box would hold 17.
  EXPECT_EQ(s.views_in(SpatialQuery::near({25, 3.5, 1.5}, 0.8, 0, 1e9), {}).items.size(), 7U);
  // A box spanning both runs: two runs ordered by first match.
  const auto both = s.runs_in(SpatialQuery::in_box({{0, 0, 0}, {30, 5, 5}}, 0, 1e9), {});
  ASSERT_EQ(both.items.size(), 2U);
  EXPECT_EQ(both.items[0].task_id, tasks[0]);
  EXPECT_EQ(both.items[1].samples, 100U);
  EXPECT_TRUE(
      s.views_in(SpatialQuery::in_box({{0, 0, 0}, {30, 5, 5}}, 200, 300), {}).items.empty());
  EXPECT_THROW(static_cast<void>(SpatialQuery::in_box({{1, 0, 0}, {0, 1, 1}}, 0, 1)),
               std::invalid_argument);
  EXPECT_THROW(static_cast<void>(SpatialQuery::near({0, 0, 0}, -1, 0, 1)), std::invalid_argument);
}

TEST_P(StoreContract, EveryWriteLeavesAnAuditEvent) {
  auto& s = store();
  const auto tasks = test::seed(s, 1);
  expect_ok(s.delete_task(tasks[0], "alice"), "delete");
  const auto id = s.append_event("bob", "note", "mission:1", "free text 'quoted'");
  const auto events = s.events(0, 1e12, {0, 100});
  ASSERT_GE(events.items.size(), 4U);
  EXPECT_EQ(events.items[0].action, "map.version");
  EXPECT_EQ(events.items[0].actor, "operator");
  EXPECT_EQ(events.items[1].action, "robot.announce");
  EXPECT_EQ(events.items[2].action, "task.add");
  const auto& del = events.items[events.items.size() - 2];
  EXPECT_EQ(del.action, "task.delete");
  EXPECT_EQ(del.actor, "alice");
  EXPECT_EQ(del.subject, "task:" + std::to_string(tasks[0]));
  EXPECT_EQ(events.items.back().id, id);
  EXPECT_EQ(events.items.back().detail, "free text 'quoted'");
}

TEST_P(StoreContract, OnlineBackupHoldsTheSameData) {
  auto& s = store();
  const auto tasks = test::seed(s, 3);
  const auto target = dir_ / "backup.db";
  const auto partial = dir_ / "backup.db.partial";
  std::ofstream(partial) << "left by a backup that was killed";
  s.backup_to(target);
  EXPECT_FALSE(std::filesystem::exists(partial));
  EXPECT_THROW(s.backup_to(target), std::invalid_argument);
  // A backup that fails leaves no file behind.
  const auto nowhere = dir_ / "no-such-dir" / "backup.db";
  EXPECT_THROW(s.backup_to(nowhere), StorageError);
  EXPECT_FALSE(std::filesystem::exists(nowhere));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "no-such-dir" / "backup.db.partial"));
  SqliteStore copy(target);
  EXPECT_EQ(copy.integrity_check(), "ok");
  EXPECT_EQ(copy.tasks({}).items.size(), 3U);
  EXPECT_EQ(copy.map_blob("mine", 1)->bytes, s.map_blob("mine", 1)->bytes);
}

INSTANTIATE_TEST_SUITE_P(Backings, StoreContract,
                         ::testing::Values(Backing::kFile, Backing::kMemory), [](const auto& info) {
                           return info.param == Backing::kFile ? "File" : "Memory";
                         });

// ---- file-only behaviour ----------------------------------------------------------------

TEST(StoreFile, DataSurvivesReopenAndWalIsOn) {
  adit::test::TempDir dir;
  const auto path = dir / "adit.db";
  {
    SqliteStore s(path);
    test::seed(s, 2);
  }
  SqliteStore s(path);
  EXPECT_EQ(s.tasks({}).items.size(), 2U);
  EXPECT_TRUE(std::filesystem::exists(dir / "adit.db-wal"));
}

TEST(StoreFile, SchedulesSurviveReopen) {
  adit::test::TempDir dir;
  const auto path = dir / "adit.db";
  std::int64_t id = 0;
  {
    SqliteStore s(path);
    const auto tasks = test::seed(s, 2);
    id = expect_ok(s.add_schedule({"r", "every day at 06:00", "mine", tasks, "ops", 7.0}, "ops"),
                   "sch");
    expect_ok(s.set_schedule_enabled(id, false, "ops"), "disable");
  }
  SqliteStore s(path);
  const auto got = s.schedule(id);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->schedule.spec, "every day at 06:00");
  EXPECT_EQ(got->schedule.task_ids.size(), 2U);
  EXPECT_FALSE(got->enabled);
  EXPECT_DOUBLE_EQ(got->schedule.next_due_s, 7.0);
}

TEST(StoreFile, AResultIsStoredWholeWithItsDroppedViewsOrNotAtAll) {
  adit::test::TempDir dir;
  const auto path = dir / "adit.db";
  std::int64_t task = 0;
  {
    SqliteStore s(path);
    task = test::seed(s, 1)[0];
    const auto m = expect_ok(s.create_mission({"routine", "mine", 1, {task}, "ops"}, "ops"), "m");
    expect_ok(s.create_assignment({"a", m, task, "spot-1", 1, 0, 1.0}, "ops"), "a");
  }
  // The third dropped view's row fails to insert, after the result's row and two others.
  test::exec_sql(path,
                 "CREATE TRIGGER refuse_99 BEFORE INSERT ON dropped_views WHEN NEW.plan_index = 99 "
                 "BEGIN SELECT RAISE(ABORT, 'refused by the test'); END;");
  SqliteStore s(path);
  core::TaskResult r;
  r.robot_id = "spot-1";
  r.assignment_id = "a";
  r.epoch = 1;
  r.task_id = task;
  r.status = core::ResultStatus::kCompleted;
  r.views_planned = 200;
  r.dropped = {{1, core::DropReason::kInCollision, "c"},
               {2, core::DropReason::kUnreachable, "u"},
               {99, core::DropReason::kNoProgress, "n"}};
  r.views_dropped = 3;
  EXPECT_THROW(static_cast<void>(s.record_result(r)), StorageError);
  EXPECT_EQ(test::query_int(path, "SELECT count(*) FROM results"), 0);
  EXPECT_EQ(test::query_int(path, "SELECT count(*) FROM dropped_views"), 0);
  EXPECT_EQ(s.assignment("a")->status, AssignmentStatus::kPending);
  r.dropped[2].plan_index = 98;
  expect_ok(s.record_result(r), "result");
  EXPECT_EQ(s.task_dropped_views(task, {}).items.size(), 3U);
  EXPECT_EQ(s.assignment("a")->status, AssignmentStatus::kCompleted);
}

TEST(StoreFile, EveryConnectionRunsWithTheDurabilityPragmas) {
  adit::test::TempDir dir;
  const auto path = dir / "adit.db";
  { SqliteStore s(path); }
  EXPECT_EQ(test::query_int(path, "SELECT journal_mode = 'wal' FROM pragma_journal_mode"), 1);
  // The store's writer and readers are all internal::Connection, which sets these per session.
  for (const bool read_only : {false, true}) {
    internal::Connection c(path, read_only, 1234);
    EXPECT_EQ(c.scalar("PRAGMA synchronous"), 2) << "FULL, read_only " << read_only;
    EXPECT_EQ(c.scalar("PRAGMA foreign_keys"), 1) << "read_only " << read_only;
    EXPECT_EQ(c.scalar("PRAGMA busy_timeout"), 1234) << "read_only " << read_only;
  }
}

TEST(StoreFile, ReadersRunConcurrentlyWithTheWriter) {
  adit::test::TempDir dir;
  SqliteStore s(dir / "adit.db");
  const auto tasks = test::seed(s, 1);
  const auto m = expect_ok(s.create_mission({"m", "mine", 1, tasks, "ops"}, "ops"), "m");
  expect_ok(s.create_assignment({"c", m, tasks[0], "spot-1", 1, 0, 1}, "server"), "a");
  constexpr int kBatches = 40;
  std::atomic<bool> done{false};
  std::atomic<int> reads{0};
  std::thread writer([&] {
    for (int b = 0; b < kBatches; ++b) {
      std::vector<core::ProgressSample> batch;
      for (int i = 0; i < 25; ++i) {
        batch.push_back(
            make_sample("spot-1", "c", 1, static_cast<std::uint64_t>(b * 25 + i), 0, 0));
      }
      s.append_progress(batch);
    }
    done = true;
  });
  std::vector<std::thread> readers;
  std::atomic<bool> monotonic{true};
  for (int r = 0; r < 3; ++r) {
    readers.emplace_back([&] {
      std::size_t last = 0;
      while (!done) {
        const auto n = s.task_series(tasks[0], 0, 1e9, {0, Page::kMaxLimit}).items.size();
        if (n < last || n % 25 != 0) monotonic = false;  // whole batches, never going back
        last = n;
        ++reads;
      }
    });
  }
  writer.join();
  for (auto& t : readers) t.join();
  EXPECT_TRUE(monotonic);
  EXPECT_GT(reads.load(), 0);
  EXPECT_EQ(s.task_series(tasks[0], 0, 1e9, {0, Page::kMaxLimit}).items.size(),
            static_cast<std::size_t>(kBatches * 25));
}

// More clients than read connections: each query waits its turn for one and gets a whole
// answer (whole batches, never fewer rows than its client saw before), none is lost.
TEST(StoreFile, MoreClientsThanReadConnectionsTakeTurnsAndGetWholeAnswers) {
  adit::test::TempDir dir;
  StoreOptions o;
  o.path = dir / "adit.db";
  o.read_connections = 2;
  SqliteStore s(o);
  const auto tasks = test::seed(s, 1);
  const auto m = expect_ok(s.create_mission({"m", "mine", 1, tasks, "ops"}, "ops"), "m");
  expect_ok(s.create_assignment({"c", m, tasks[0], "spot-1", 1, 0, 1}, "server"), "a");
  constexpr int kBatches = 20;
  constexpr int kClients = 12;
  constexpr int kQueries = 30;
  std::atomic<bool> whole{true};
  std::atomic<int> answered{0};
  std::thread writer([&] {
    for (int b = 0; b < kBatches; ++b) {
      std::vector<core::ProgressSample> batch;
      for (int i = 0; i < 25; ++i) {
        batch.push_back(
            make_sample("spot-1", "c", 1, static_cast<std::uint64_t>(b * 25 + i), 0, 0));
      }
      s.append_progress(batch);
    }
  });
  std::vector<std::thread> clients;
  for (int k = 0; k < kClients; ++k) {
    clients.emplace_back([&, k] {
      std::size_t last = 0;
      for (int i = 0; i < kQueries; ++i) {
        // Every sample lies on y = 3, z = 1 with x = 0.1 seq: the box holds all of them.
        const auto n = k % 2 == 0
                           ? s.views_in(SpatialQuery::in_box({{-1, 0, 0}, {100, 5, 5}}, 0, 1e9),
                                        {0, Page::kMaxLimit})
                                 .items.size()
                           : s.assignment_progress("c", {0, Page::kMaxLimit}).items.size();
        if (n < last || n % 25 != 0) whole = false;
        last = n;
        ++answered;
      }
    });
  }
  writer.join();
  for (auto& t : clients) t.join();
  EXPECT_TRUE(whole);
  EXPECT_EQ(answered.load(), kClients * kQueries);
  EXPECT_EQ(
      s.views_in(SpatialQuery::in_box({{-1, 0, 0}, {100, 5, 5}}, 0, 1e9), {0, Page::kMaxLimit})
          .items.size(),
      static_cast<std::size_t>(kBatches * 25));
}

TEST(StoreFile, OnlineBackupWhileWritingIsAConsistentSnapshot) {
  adit::test::TempDir dir;
  SqliteStore s(dir / "adit.db");
  const auto tasks = test::seed(s, 1);
  const auto m = expect_ok(s.create_mission({"m", "mine", 1, tasks, "ops"}, "ops"), "m");
  expect_ok(s.create_assignment({"c", m, tasks[0], "spot-1", 1, 0, 1}, "server"), "a");
  constexpr int kBatches = 60;
  std::atomic<int> written{0};
  std::thread writer([&] {
    for (int b = 0; b < kBatches; ++b) {
      std::vector<core::ProgressSample> batch;
      for (int i = 0; i < 25; ++i) {
        batch.push_back(
            make_sample("spot-1", "c", 1, static_cast<std::uint64_t>(b * 25 + i), 0, 0));
      }
      s.append_progress(batch);
      ++written;
    }
  });
  while (written < kBatches / 3) std::this_thread::yield();  // back up mid-stream
  s.backup_to(dir / "backup.db");
  writer.join();
  SqliteStore copy(dir / "backup.db");
  EXPECT_EQ(copy.integrity_check(), "ok");
  const auto n = copy.assignment_progress("c", {0, Page::kMaxLimit}).items.size();
  EXPECT_GE(n, static_cast<std::size_t>(kBatches / 3 * 25));
  EXPECT_EQ(n % 25, 0U) << "a batch was split by the backup";
  EXPECT_EQ(s.assignment_progress("c", {0, Page::kMaxLimit}).items.size(),
            static_cast<std::size_t>(kBatches * 25));
}

TEST(StoreFile, BadOptionsAreRefused) {
  EXPECT_THROW(SqliteStore(std::filesystem::path()), std::invalid_argument);
  StoreOptions o;
  o.path = ":memory:";
  o.read_connections = 0;
  EXPECT_THROW(SqliteStore{o}, std::invalid_argument);
  o.read_connections = 1;
  o.max_blob_bytes = std::size_t{2} << 30;
  EXPECT_THROW(SqliteStore{o}, std::invalid_argument);
}

TEST(StoreFile, AWriteLockHeldElsewhereEndsInBusyAfterTheTimeout) {
  adit::test::TempDir dir;
  StoreOptions o;
  o.path = dir / "adit.db";
  o.busy_timeout_ms = 50;
  SqliteStore s(o);
  test::seed(s, 0);
  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(o.path.c_str(), &other), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(other, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr), SQLITE_OK);
  try {
    static_cast<void>(s.add_task(make_task("mine", "t", 0), "ops"));
    ADD_FAILURE() << "wrote while another connection held the write lock";
  } catch (const StorageError& e) {
    EXPECT_EQ(e.kind(), StorageErrorKind::kBusy) << e.what();
  }
  EXPECT_EQ(s.tasks({}).items.size(), 0U);  // reads go on meanwhile
  ASSERT_EQ(sqlite3_exec(other, "ROLLBACK", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(other);
  EXPECT_TRUE(s.add_task(make_task("mine", "t", 0), "ops").ok());
}

TEST(StoreFile, UnopenablePathIsAClearIoError) {
  adit::test::TempDir dir;
  try {
    SqliteStore s(dir / "missing" / "dir" / "adit.db");
    ADD_FAILURE() << "opened a database in a missing folder";
  } catch (const StorageError& e) {
    EXPECT_EQ(e.kind(), StorageErrorKind::kIo);
    EXPECT_NE(std::string(e.what()).find("missing/dir/adit.db"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace adit::storage
