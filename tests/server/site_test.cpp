// The Site: map import (versions, graphs per platform, change), observed maps, tasks with view
// plans per platform (validated, re-planned per map version, edited, soft-deleted), restart,
// site folders (a generated scenario's site.json) and a real OctoMap file.

#include "adit/server/site.hpp"

#include "db_digest.hpp"

#include "adit/core/checksum.hpp"
#include "adit/mapping/map_import.hpp"
#include "adit/server/travel_cost.hpp"
#include "adit/server/view_planning.hpp"
#include "adit/sim/scenario.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <fstream>
#include <map>
#include <set>
#include <stdexcept>
#include <string>

namespace adit::server {
namespace {

namespace fs = std::filesystem;
using core::PlatformKind;
using core::Vec3;
using storage::Outcome;

constexpr double kRes = 0.4;  // coarse: the graphs' build time grows with the voxels

// A straight drift along x (0..12 m, 4 m wide, 3 m high): rock floor, walls and roof
// occupied, the inside free; `blocked` adds a rock slab across part of it at x 9..10.
mapping::OccupancyMap drift(bool blocked) {
  mapping::OccupancyMap map(kRes);
  using mapping::Box;
  using mapping::Occupancy;
  map.set_box(Box{Vec3(-0.3, -2.3, -0.3), Vec3(12.3, 2.3, 3.3)}, Occupancy::kOccupied);
  map.set_box(Box{Vec3(0.1, -1.9, 0.1), Vec3(11.9, 1.9, 2.9)}, Occupancy::kFree);
  if (blocked) map.set_box(Box{Vec3(9.1, -1.9, 0.1), Vec3(9.9, 0.5, 2.9)}, Occupancy::kOccupied);
  return map;
}

fs::path write_bt(const fs::path& file, const mapping::OccupancyMap& map) {
  const auto bytes = map.to_bytes();
  std::ofstream out(file, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) throw std::runtime_error("cannot write " + file.string());
  return file;
}

// A 3 x 1.5 m patch of the north wall (y = 1.9), seen from the drift (normal toward -y).
TaskDefinition wall_task(const std::string& map_id, double x0 = 4.0) {
  TaskDefinition t;
  t.map_id = map_id;
  t.name = "north wall at " + std::to_string(x0);
  t.roi = {Vec3(x0, 1.9, 0.5), Vec3(x0, 1.9, 2.0), Vec3(x0 + 3, 1.9, 2.0), Vec3(x0 + 3, 1.9, 0.5)};
  return t;
}

// Same poses, exactly (stored plans round-trip bit for bit).
bool same(const core::PoseSequence& a, const core::PoseSequence& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].position != b[i].position || a[i].yaw != b[i].yaw) return false;
  }
  return true;
}

class SiteTest : public ::testing::Test {
 protected:
  test::TempDir dir;
  fs::path db_file = dir / "site.db";
  storage::SqliteStore store{db_file};
  fs::path v1 = write_bt(dir / "drift-v1.bt", drift(false));
  fs::path v2 = write_bt(dir / "drift-v2.bt", drift(true));
};

TEST_F(SiteTest, ImportStoresVersionsGraphsPerPlatformAndTheChangeAndReplansTasks) {
  Site site(store, {});
  EXPECT_EQ(site.current_map("drift"), nullptr);
  const auto r1 = site.import_map(v1, "drift", "ops");
  ASSERT_TRUE(r1.ok()) << r1.reason;
  EXPECT_EQ(r1.value.version, 1U);
  EXPECT_EQ(r1.value.format, "bt");
  EXPECT_DOUBLE_EQ(r1.value.resolution, kRes);
  EXPECT_EQ(r1.value.provenance.imported_file, v1.string());
  EXPECT_FALSE(r1.value.provenance.mission);
  const auto m1 = site.current_map("drift");
  ASSERT_NE(m1, nullptr);
  EXPECT_EQ(m1->info().version, 1U);
  EXPECT_EQ(m1->blob().checksum, m1->map().checksum());
  for (const auto kind : {PlatformKind::kGround, PlatformKind::kAerial}) {
    EXPECT_EQ(m1->checker(kind).platform().kind, kind);
    EXPECT_GT(m1->graph(kind).node_count(), 3U) << core::to_string(kind);
    // Stored, and bound to this map's checksum: it loads over a checker of this version.
    const auto g = store.pathway_graph("drift", 1, kind);
    ASSERT_TRUE(g) << core::to_string(kind);
    EXPECT_EQ(g->bytes, m1->graph(kind).to_bytes());
    EXPECT_NO_THROW(
        static_cast<void>(mapping::PathwayGraph::from_bytes(g->bytes, m1->checker(kind))));
  }
  // Ground: the drift floor joins its two ends.
  const auto d = m1->graph(PlatformKind::kGround)
                     .distances_from(Vec3(1, -1, 0.2), std::vector{Vec3(11, -1, 0.2)});
  ASSERT_TRUE(d[0]);
  EXPECT_NEAR(*d[0], 10.0, 1.0);

  const auto task = site.add_task(wall_task("drift"), "ops");
  ASSERT_TRUE(task.ok()) << task.reason;
  const auto ground = site.view_plan(task.value, PlatformKind::kGround);
  const auto aerial = site.view_plan(task.value, PlatformKind::kAerial);
  ASSERT_TRUE(ground && aerial);
  EXPECT_FALSE(ground->empty());
  EXPECT_TRUE(same(*ground, store.view_plan(task.value, 1, PlatformKind::kGround)->poses));
  // The poses face the wall from the drift.
  for (const auto& p : *ground) EXPECT_LT(p.position.y(), 1.5);

  const auto r2 = site.import_map(v2, "drift", "ops");
  ASSERT_TRUE(r2.ok()) << r2.reason;
  EXPECT_EQ(r2.value.version, 2U);
  EXPECT_EQ(site.current_map("drift")->info().version, 2U);
  EXPECT_EQ(m1->info().version, 1U) << "a mission keeps the version it started on";
  const auto change = store.map_change("drift", 1, 2);
  ASSERT_TRUE(change);
  // The slab (2 x 6 x 7 voxels) registered onto version 1: its voxels more than the tolerance
  // (res sqrt 3 + 3 sigma) from the walls and floor of version 1 are new surface.
  EXPECT_EQ(change->added, 24U);
  EXPECT_EQ(change->removed, 0U);
  ASSERT_FALSE(change->regions.empty());
  EXPECT_NEAR(change->regions[0].min.x(), 9.0, 0.3);
  EXPECT_TRUE(store.pathway_graph("drift", 2, PlatformKind::kAerial));
  // Re-planned on version 2, for both platforms.
  EXPECT_TRUE(store.view_plan(task.value, 2, PlatformKind::kGround));
  EXPECT_TRUE(store.view_plan(task.value, 2, PlatformKind::kAerial));
  // The slab cuts the floor: the ground graph no longer joins the ends the short way.
  const auto d2 = site.current_map("drift")
                      ->graph(PlatformKind::kGround)
                      .distances_from(Vec3(1, -1, 0.2), std::vector{Vec3(11, -1, 0.2)});
  ASSERT_TRUE(d2[0]);
  EXPECT_GT(*d2[0], *d[0] + 0.5);
}

TEST_F(SiteTest, AnOlderVersionLoadsOnRequestWithItsPlansAnchored) {
  Site site(store, {});
  ASSERT_TRUE(site.import_map(v1, "drift", "ops").ok());
  const auto id = site.add_task(wall_task("drift"), "ops");
  ASSERT_TRUE(id.ok()) << id.reason;
  ASSERT_TRUE(site.import_map(v2, "drift", "ops").ok());
  // A mission that started on version 1 (restored after version 2 was imported) gets it.
  const auto old = Site(store, {}).map_version("drift", 1);
  ASSERT_NE(old, nullptr);
  EXPECT_EQ(old->info().version, 1U);
  EXPECT_EQ(old->blob().checksum, store.map_blob("drift", 1)->checksum);
  EXPECT_GT(old->task_anchors().size(), 0U) << "the task's version-1 plans are anchored";
  EXPECT_EQ(site.map_version("drift", 2), site.current_map("drift"));
  EXPECT_EQ(site.map_version("drift", 9), nullptr);
  EXPECT_EQ(site.map_version("elsewhere", 1), nullptr);
}

TEST_F(SiteTest, AFileThatFailsToImportIsNamedAndStoresNothing) {
  Site site(store, {});
  ASSERT_TRUE(site.import_map(v1, "drift", "ops").ok());
  ASSERT_TRUE(site.add_task(wall_task("drift"), "ops").ok());
  const auto before = test::digest(db_file);
  ASSERT_GT(before.at("events").first, 0);

  const fs::path garbage = dir / "garbage.bt";
  {
    std::ofstream out(garbage);
    out << "# Octomap OcTree binary file\nid OcTree\nsize 99\nres 0.1\ndata\nxx";
  }
  test::expect_invalid([&] { static_cast<void>(site.import_map(garbage, "drift", "ops")); },
                       "garbage.bt");
  std::vector<std::uint8_t> bt = drift(false).to_bytes();
  bt.resize(bt.size() / 2);
  const fs::path truncated = dir / "truncated.bt";
  std::ofstream(truncated, std::ios::binary)
      .write(reinterpret_cast<const char*>(bt.data()), static_cast<std::streamsize>(bt.size()));
  test::expect_invalid([&] { static_cast<void>(site.import_map(truncated, "drift", "ops")); },
                       "truncated.bt");
  const fs::path text = dir / "map.txt";
  std::ofstream(text) << "1 2 3\n";
  test::expect_invalid([&] { static_cast<void>(site.import_map(text, "drift", "ops")); }, "pcd");
  test::expect_invalid(
      [&] { static_cast<void>(site.import_map(dir / "absent.pcd", "drift", "ops")); },
      "absent.pcd");
  const fs::path cloud = dir / "bad.pcd";
  std::ofstream(cloud) << "VERSION 0.7\nFIELDS x y z\n";
  test::expect_invalid([&] { static_cast<void>(site.import_map(cloud, "drift", "ops")); },
                       "bad.pcd");
  test::expect_invalid([&] { static_cast<void>(site.import_map(v1, "", "ops")); }, "map id");
  test::expect_invalid(
      [&] {
        static_cast<void>(
            site.import_map(v1, core::observed_map_id({"drift", "spot", "a1"}), "ops"));
      },
      "observed");
  EXPECT_EQ(test::digest(db_file), before);
  EXPECT_EQ(site.current_map("drift")->info().version, 1U);
}

TEST_F(SiteTest, TasksAreValidatedAndPlannedPerAllowedPlatform) {
  Site site(store, {});
  ASSERT_TRUE(site.import_map(v1, "drift", "ops").ok());
  const auto before = test::digest(db_file);

  auto bad = wall_task("drift");
  bad.roi = {Vec3(0, 1.9, 0), Vec3(1, 1.9, 0), Vec3(2, 1.9, 0)};
  test::expect_invalid([&] { static_cast<void>(site.add_task(bad, "ops")); }, "roi");
  bad = wall_task("drift");
  bad.roi.resize(2);
  test::expect_invalid([&] { static_cast<void>(site.add_task(bad, "ops")); }, "roi");
  bad = wall_task("drift");
  bad.deviation_threshold = 1.0;
  test::expect_invalid([&] { static_cast<void>(site.add_task(bad, "ops")); },
                       "deviation_threshold");
  bad = wall_task("drift");
  bad.horizon = 0;
  test::expect_invalid([&] { static_cast<void>(site.add_task(bad, "ops")); }, "horizon");
  bad = wall_task("drift");
  bad.name.clear();
  test::expect_invalid([&] { static_cast<void>(site.add_task(bad, "ops")); }, "name");
  test::expect_invalid([] { static_cast<void>(core::CameraModel(200, 45, 2, 0.6, 0.6)); }, "alpha");

  const auto unknown = site.add_task(wall_task("elsewhere"), "ops");
  EXPECT_EQ(unknown.outcome, Outcome::kNotFound);
  EXPECT_NE(unknown.reason.find("elsewhere"), std::string::npos) << unknown.reason;
  // An ROI out in unknown space has no free side: refused with the platforms tried.
  auto lost = wall_task("drift", 40.0);
  const auto refused = site.add_task(lost, "ops");
  EXPECT_EQ(refused.outcome, Outcome::kConflict);
  EXPECT_NE(refused.reason.find("ground"), std::string::npos) << refused.reason;
  EXPECT_NE(refused.reason.find("aerial"), std::string::npos) << refused.reason;
  EXPECT_EQ(test::digest(db_file), before) << "nothing stored for refused tasks";

  auto aerial_only = wall_task("drift");
  aerial_only.platform = PlatformKind::kAerial;
  const auto id = site.add_task(aerial_only, "ops");
  ASSERT_TRUE(id.ok()) << id.reason;
  EXPECT_TRUE(site.view_plan(id.value, PlatformKind::kAerial));
  EXPECT_FALSE(site.view_plan(id.value, PlatformKind::kGround));
  EXPECT_FALSE(store.view_plan(id.value, 1, PlatformKind::kGround)) << "not planned for ground";
  const auto stored = store.task(id.value);
  ASSERT_TRUE(stored);
  EXPECT_EQ(stored->task.platform, PlatformKind::kAerial);
  EXPECT_EQ(stored->task.roi, aerial_only.roi);
  // Its plan's ends are anchored on the version's aerial graph once, at definition: missions
  // rank it without anchoring it again; a restarted site anchors it on load.
  EXPECT_EQ(site.current_map("drift")->task_anchors().size(), 1U) << "one task, one platform";
  EXPECT_EQ(Site(store, {}).current_map("drift")->task_anchors().size(), 1U);
}

TEST_F(SiteTest, EditReplansAndDeleteHidesThePlans) {
  Site site(store, {});
  ASSERT_TRUE(site.import_map(v1, "drift", "ops").ok());
  const auto id = site.add_task(wall_task("drift", 2.0), "ops");
  ASSERT_TRUE(id.ok()) << id.reason;
  const auto first = site.view_plan(id.value, PlatformKind::kGround);
  ASSERT_TRUE(first);

  auto moved = wall_task("drift", 7.0);
  moved.platform = PlatformKind::kGround;
  moved.priority = 5;
  ASSERT_TRUE(site.edit_task(id.value, moved, "ops").ok());
  const auto second = site.view_plan(id.value, PlatformKind::kGround);
  ASSERT_TRUE(second);
  EXPECT_GT(second->front().position.x(), first->front().position.x() + 4.0);
  EXPECT_FALSE(site.view_plan(id.value, PlatformKind::kAerial));
  EXPECT_FALSE(store.view_plan(id.value, 1, PlatformKind::kAerial)) << "the old plan was dropped";
  EXPECT_EQ(store.task(id.value)->task.priority, 5);

  // A bad or unplannable edit changes nothing.
  const auto before = test::digest(db_file);
  auto bad = moved;
  bad.horizon = 0;
  test::expect_invalid([&] { static_cast<void>(site.edit_task(id.value, bad, "ops")); }, "horizon");
  EXPECT_EQ(site.edit_task(id.value, wall_task("drift", 40.0), "ops").outcome, Outcome::kConflict);
  EXPECT_EQ(site.edit_task(999, moved, "ops").outcome, Outcome::kNotFound);
  EXPECT_EQ(test::digest(db_file), before);
  EXPECT_TRUE(same(*site.view_plan(id.value, PlatformKind::kGround), *second));

  ASSERT_TRUE(site.delete_task(id.value, "ops").ok());
  EXPECT_FALSE(site.view_plan(id.value, PlatformKind::kGround));
  EXPECT_TRUE(store.task(id.value)->deleted_s) << "soft: the record stays";
  EXPECT_EQ(site.delete_task(id.value, "ops").outcome, Outcome::kNotFound);
  EXPECT_EQ(site.edit_task(id.value, moved, "ops").outcome, Outcome::kNotFound);
  // A deleted task is not re-planned on the next version.
  ASSERT_TRUE(site.import_map(v2, "drift", "ops").ok());
  EXPECT_FALSE(store.view_plan(id.value, 2, PlatformKind::kGround));
}

// The task as the Coordinator ranks it on `map` (its stored plan per platform).
PlanningTask planning_task(const Site& site, std::int64_t id) {
  PlanningTask t;
  t.id = id;
  for (const auto kind : {PlatformKind::kGround, PlatformKind::kAerial}) {
    if (const auto plan = site.view_plan(id, kind)) {
      t.geometry[static_cast<std::size_t>(kind)] =
          TaskGeometry{plan->front().position, plan->back().position, 1.0, 10.0};
    }
  }
  return t;
}

// Metres from `robot` to the task over the map's kept anchors; checked equal, cost for cost, to
// anchoring anew on the map's graphs.
double ranked(const LoadedMap& map, const PlanningRobot& robot, const PlanningTask& task) {
  const GraphTravelCost cached({robot}, {task}, map.task_anchors());
  const GraphTravelCost anew({robot}, {task}, [&](PlatformKind k) { return &map.graph(k); });
  EXPECT_EQ(cached.distance_m(0, 0), anew.distance_m(0, 0));
  EXPECT_EQ(cached.home_m(0, 0), anew.home_m(0, 0));
  EXPECT_EQ(cached.between_m(0, 0, 0), anew.between_m(0, 0, 0));
  const auto d = cached.distance_m(0, 0);
  EXPECT_TRUE(d) << "the robot reaches the task";
  return d.value_or(-1.0);
}

TEST_F(SiteTest, TaskAnchorsFollowEditsDeletesAndMapVersions) {
  Site site(store, {});
  ASSERT_TRUE(site.import_map(v1, "drift", "ops").ok());
  const auto id = site.add_task(wall_task("drift", 2.0), "ops");
  ASSERT_TRUE(id.ok()) << id.reason;
  const auto v1_map = site.current_map("drift");
  const TaskAnchorCache& v1_anchors = v1_map->task_anchors();
  EXPECT_EQ(v1_anchors.graph(PlatformKind::kGround), &v1_map->graph(PlatformKind::kGround));
  const std::size_t plans = v1_anchors.size();
  EXPECT_EQ(plans, 2U) << "a plan per platform, anchored when stored";
  const std::size_t anchored = v1_anchors.anchored();
  const double z = site.view_plan(id.value, PlatformKind::kGround)->front().position.z();
  const PlanningRobot robot{"q",
                            PlatformKind::kGround,
                            1.0,
                            Vec3(11.0, 0.0, z),
                            Vec3(11.0, 0.0, z),
                            1.0,
                            EnergyModel::for_platform(PlatformKind::kGround)};
  const double at_2 = ranked(*v1_map, robot, planning_task(site, id.value));
  EXPECT_EQ(v1_anchors.anchored(), anchored) << "ranked without anchoring the task again";

  // Edited (ground only, further along): the next ranking uses the new plan's anchors, which
  // the edit put there.
  auto moved = wall_task("drift", 6.0);
  moved.platform = PlatformKind::kGround;
  ASSERT_TRUE(site.edit_task(id.value, moved, "ops").ok());
  EXPECT_EQ(v1_anchors.size(), 1U) << "the aerial plan's anchors went with it";
  EXPECT_EQ(v1_anchors.anchored(), anchored + 1);
  const double at_6 = ranked(*v1_map, robot, planning_task(site, id.value));
  EXPECT_LT(at_6, at_2 - 3.0);
  EXPECT_EQ(v1_anchors.anchored(), anchored + 1);

  // A new version (a slab across the drift at x 9..10): its own anchors, on its own graphs,
  // the robot's way round the slab longer.
  ASSERT_TRUE(site.import_map(v2, "drift", "ops").ok());
  const auto v2_map = site.current_map("drift");
  ASSERT_NE(v2_map, v1_map);
  const TaskAnchorCache& v2_anchors = v2_map->task_anchors();
  EXPECT_NE(&v2_anchors, &v1_anchors);
  EXPECT_EQ(v2_anchors.graph(PlatformKind::kGround), &v2_map->graph(PlatformKind::kGround));
  EXPECT_EQ(v2_anchors.size(), 1U) << "the task re-planned on version 2, anchored there";
  const std::size_t v2_anchored = v2_anchors.anchored();
  const double on_v2 = ranked(*v2_map, robot, planning_task(site, id.value));
  EXPECT_GT(on_v2, at_6 + 0.5) << "round the slab";
  EXPECT_EQ(v2_anchors.anchored(), v2_anchored);

  // Deleted: dropped from the current version's anchors.
  ASSERT_TRUE(site.delete_task(id.value, "ops").ok());
  EXPECT_EQ(v2_anchors.size(), 0U);
}

TEST_F(SiteTest, ARestartLoadsTheLatestVersionAndRebuildsAGraphThatDoesNotLoad) {
  std::int64_t task = 0;
  std::vector<std::uint8_t> aerial;
  {
    Site site(store, {});
    ASSERT_TRUE(site.import_map(v1, "drift", "ops").ok());
    ASSERT_TRUE(site.import_map(v2, "drift", "ops").ok());
    const auto r = site.add_task(wall_task("drift"), "ops");
    ASSERT_TRUE(r.ok()) << r.reason;
    task = r.value;
    aerial = site.current_map("drift")->graph(PlatformKind::kAerial).to_bytes();
  }
  // Version 2's ground graph replaced by version 1's (bytes for another map checksum).
  auto wrong = store.pathway_graph("drift", 1, PlatformKind::kGround);
  ASSERT_TRUE(wrong);
  wrong->map_version = 2;
  ASSERT_TRUE(store.put_pathway_graph(*wrong).ok());

  const Site site(store, {});
  const auto m = site.current_map("drift");
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->info().version, 2U);
  EXPECT_EQ(m->graph(PlatformKind::kAerial).to_bytes(), aerial) << "loaded as stored";
  const auto ground = store.pathway_graph("drift", 2, PlatformKind::kGround);
  ASSERT_TRUE(ground);
  EXPECT_NE(ground->bytes, wrong->bytes) << "rebuilt and stored";
  EXPECT_EQ(ground->bytes, m->graph(PlatformKind::kGround).to_bytes());
  EXPECT_NO_THROW(static_cast<void>(
      mapping::PathwayGraph::from_bytes(ground->bytes, m->checker(PlatformKind::kGround))));
  EXPECT_TRUE(site.view_plan(task, PlatformKind::kGround));
}

TEST_F(SiteTest, ObservedMapsAreStoredAsVersionsOfTheirMission) {
  Site site(store, {});
  ASSERT_TRUE(site.import_map(v1, "drift", "ops").ok());
  const auto task = site.add_task(wall_task("drift"), "ops");
  ASSERT_TRUE(task.ok());
  const auto mission = store.create_mission({"m", "drift", 1, {task.value}, "ops"}, "ops");
  ASSERT_TRUE(mission.ok()) << mission.reason;

  const std::string id = core::observed_map_id({"drift", "spot-1", "a-7"});
  const core::MapBlob blob = drift(true).to_blob(id, 1);
  const auto r = site.store_observed_map(blob, mission.value, "spot-1");
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_EQ(r.value.map_id, id);
  EXPECT_EQ(r.value.provenance.mission, mission.value);
  EXPECT_TRUE(r.value.provenance.imported_file.empty());
  EXPECT_EQ(store.map_blob(id, 1)->bytes, blob.bytes);
  EXPECT_EQ(site.store_observed_map(blob, mission.value, "spot-1").outcome, Outcome::kConflict);
  const std::string other = core::observed_map_id({"drift", "spot-1", "a-8"});
  EXPECT_EQ(site.store_observed_map(drift(true).to_blob(other, 1), 999, "spot-1").outcome,
            Outcome::kNotFound);

  const auto before = test::digest(db_file);
  test::expect_invalid(
      [&] {
        static_cast<void>(
            site.store_observed_map(drift(true).to_blob("drift", 2), mission.value, "x"));
      },
      "observed map id");
  core::MapBlob corrupt = drift(true).to_blob(other, 1);
  corrupt.bytes[corrupt.bytes.size() / 2] ^= 0x5a;
  test::expect_invalid(
      [&] { static_cast<void>(site.store_observed_map(corrupt, mission.value, "x")); }, other);
  EXPECT_EQ(test::digest(db_file), before);
  // Observed maps are records of missions, not site maps: a restart does not load them.
  const Site again(store, {});
  EXPECT_EQ(again.current_map(id), nullptr);
  EXPECT_NE(again.current_map("drift"), nullptr);
}

TEST_F(SiteTest, AMalformedSiteFileIsNamedAndStoresNothing) {
  Site site(store, {});
  const auto before = test::digest(db_file);
  const auto write = [&](const std::string& text) { std::ofstream(dir / "site.json") << text; };
  test::expect_invalid([&] { static_cast<void>(site.import_site(dir.path(), "ops")); },
                       "site.json: cannot be read");
  write("{\"format\": \"adit-site\", \"version\": 1, \"maps\": [");
  test::expect_invalid([&] { static_cast<void>(site.import_site(dir.path(), "ops")); },
                       "malformed JSON");
  write(R"({"format": "adit-site", "version": 1, "maps": [{"id": "drift", "file": "none.bt"}]})");
  test::expect_invalid([&] { static_cast<void>(site.import_site(dir.path(), "ops")); },
                       "$.maps[0].file");
  write(R"({"format": "adit-site", "version": 1, "maps": [{"id": "drift", "file": "drift-v1.bt",
        "tasks": [{"name": "t", "roi": [[0, 1.9, 0], [1, 1.9, 0]], "platform": "ground"}]}]})");
  test::expect_invalid([&] { static_cast<void>(site.import_site(dir.path(), "ops")); },
                       "$.maps[0].tasks[0]: TaskDefinition.roi");
  write(R"({"format": "adit-site", "version": 1, "maps": [{"id": "drift", "file": "drift-v1.bt",
        "tasks": [{"name": "t", "roi": [[4, 1.9, 0.5], [4, 1.9, 2], [7, 1.9, 2]],
                   "platform": "boat"}]}]})");
  test::expect_invalid([&] { static_cast<void>(site.import_site(dir.path(), "ops")); },
                       "$.maps[0].tasks[0].platform");
  write(R"({"format": "adit-site", "version": 1, "maps": [{"id": "drift", "file": "drift-v1.bt",
        "up": "x"}]})");
  test::expect_invalid([&] { static_cast<void>(site.import_site(dir.path(), "ops")); },
                       "$.maps[0].up: up axis 'x' is not accepted; accepted: z, y");
  write(R"({"format": "adit-site", "version": 1, "maps": [{"id": "drift", "file": "drift-v1.bt",
        "up": "y", "scale": 0}]})");
  test::expect_invalid([&] { static_cast<void>(site.import_site(dir.path(), "ops")); },
                       "$.maps[0].scale");
  EXPECT_EQ(test::digest(db_file), before);
  EXPECT_EQ(site.current_map("drift"), nullptr);
}

// The aerial graph at 0.5 m: at 0.25 m it takes a minute to build on the `mine` scenario.
SiteOptions fast_options() {
  SiteOptions o;
  o.aerial_graph_resolution_m = 0.5;
  return o;
}

// The generated `mine` scenario's site.json (written by adit-scenario generate, 0.2 m): its map
// and every task, each planned for its platform on the full map; the graphs over the map
// coarsened (0.25 m ground, 0.5 m aerial) join every robot to a view of every task of its
// platform.
TEST_F(SiteTest, AGeneratedScenarioImportsAsASite) {
  sim::Scenario scenario = sim::generate_scenario("mine", 1);
  ASSERT_LT(scenario.map_resolution, SiteOptions{}.graph_resolution_m);
  const fs::path folder = dir / "mine";
  sim::write_scenario(scenario, folder);
  ASSERT_TRUE(fs::exists(folder / "site.json"));

  Site site(store, fast_options());
  const auto r = site.import_site(folder, "ops");
  ASSERT_TRUE(r.ok()) << r.reason;
  ASSERT_EQ(r.value.maps.size(), 1U);
  EXPECT_EQ(r.value.maps[0].map_id, "mine");
  ASSERT_EQ(r.value.task_ids.size(), scenario.tasks.size());
  const auto map = site.current_map("mine");
  ASSERT_NE(map, nullptr);
  EXPECT_DOUBLE_EQ(map->map().resolution(), scenario.map_resolution);
  EXPECT_DOUBLE_EQ(map->graph_map(PlatformKind::kGround).resolution(), 0.25);
  EXPECT_DOUBLE_EQ(map->graph_map(PlatformKind::kAerial).resolution(), 0.5);
  for (std::size_t i = 0; i < scenario.tasks.size(); ++i) {
    const auto& want = scenario.tasks[i];
    const auto t = store.task(r.value.task_ids[i]);
    ASSERT_TRUE(t);
    EXPECT_EQ(t->task.name, want.name);
    EXPECT_EQ(t->task.platform, want.platform);
    EXPECT_EQ(t->task.roi, want.roi.vertices());
    EXPECT_DOUBLE_EQ(t->task.camera.d_view(), want.camera.d_view());
    const auto plan = site.view_plan(t->id, want.platform);
    ASSERT_TRUE(plan) << want.name;
    // The same plan the dispatcher would send (plan_assignment with the reference limits).
    EXPECT_TRUE(same(
        *plan, plan_assignment(map->map(), want.roi, want.camera, reference_limits(want.platform))
                   .view_plan))
        << want.name;
  }
  // Each platform's graph joins every robot's start to a view of every task of the platform.
  for (const auto kind : {PlatformKind::kGround, PlatformKind::kAerial}) {
    const auto& graph = map->graph(kind);
    std::vector<Vec3> views;
    std::vector<std::size_t> task_of;  // per view: index of its task
    for (std::size_t i = 0; i < scenario.tasks.size(); ++i) {
      if (scenario.tasks[i].platform != kind) continue;
      const auto plan = site.view_plan(r.value.task_ids[i], kind);
      ASSERT_TRUE(plan);
      for (const auto& pose : *plan) {
        views.push_back(pose.position);
        task_of.push_back(i);
      }
    }
    ASSERT_FALSE(views.empty()) << core::to_string(kind);
    std::size_t robots = 0;
    for (const auto& robot : scenario.robots) {
      if (robot.limits.kind != kind) continue;
      ++robots;
      const auto d = graph.distances_from(robot.start.position, views);
      std::set<std::size_t> reached;
      for (std::size_t v = 0; v < d.size(); ++v) {
        if (d[v]) reached.insert(task_of[v]);
      }
      EXPECT_EQ(reached, std::set<std::size_t>(task_of.begin(), task_of.end())) << robot.name;
    }
    EXPECT_GT(robots, 0U) << core::to_string(kind);
  }
}

// Ground distances on the mine over the coarse graph (0.25 m, the default) agree with those
// over the full-resolution graph (0.2 m) within a few percent: from every quadruped's start to
// every ground view.
TEST_F(SiteTest, CoarseGraphDistancesAgreeWithTheFullResolutionGraph) {
  sim::Scenario scenario = sim::generate_scenario("mine", 1);
  const fs::path folder = dir / "mine";
  sim::write_scenario(scenario, folder);
  Site coarse(store, fast_options());
  const auto r = coarse.import_site(folder, "ops");
  ASSERT_TRUE(r.ok()) << r.reason;
  test::TempDir other;
  storage::SqliteStore full_store(other / "site.db");
  SiteOptions full_options = fast_options();
  full_options.graph_resolution_m = scenario.map_resolution;
  Site full(full_store, full_options);
  ASSERT_TRUE(full.import_map(folder / "historical.bt", "mine", "ops").ok());
  const auto coarse_map = coarse.current_map("mine");
  const auto full_map = full.current_map("mine");
  ASSERT_DOUBLE_EQ(full_map->graph_map(PlatformKind::kGround).resolution(),
                   scenario.map_resolution);
  std::vector<Vec3> views;
  for (std::size_t i = 0; i < scenario.tasks.size(); ++i) {
    if (scenario.tasks[i].platform != PlatformKind::kGround) continue;
    const auto plan = coarse.view_plan(r.value.task_ids[i], PlatformKind::kGround);
    ASSERT_TRUE(plan);
    for (const auto& pose : *plan) views.push_back(pose.position);
  }
  std::size_t compared = 0;
  for (const auto& robot : scenario.robots) {
    if (robot.limits.kind != PlatformKind::kGround) continue;
    const auto want =
        full_map->graph(PlatformKind::kGround).distances_from(robot.start.position, views);
    const auto got =
        coarse_map->graph(PlatformKind::kGround).distances_from(robot.start.position, views);
    for (std::size_t v = 0; v < views.size(); ++v) {
      if (!want[v] || !got[v]) continue;  // a view off the floor of one of the maps
      EXPECT_NEAR(*got[v], *want[v], 0.03 * *want[v] + 0.5)
          << robot.name << " to " << views[v].transpose();
      ++compared;
    }
  }
  EXPECT_GT(compared, views.size()) << "most views compared, from more than one robot";
}

// The real Jinchuan mine scan (a bare point cloud, .pcd) imported at 0.5 m (its point spacing
// is 0.37 m): graphs per platform over its drifts, stored, and loaded back on a restart.
// (The real OctoMap file, fr078 at 0.05 m, takes minutes to build graphs for: not a unit test.)
TEST(SiteRealData, TheJinchuanScanImportsWithGraphsThatLoadBack) {
  ADIT_REQUIRE_DATA(file, "maps/jinchuan_mine/21_all_25_all_downsampled.pcd");
  test::TempDir dir;
  storage::SqliteStore store(dir / "site.db");
  SiteOptions options;
  options.import_resolution_m = 0.5;
  std::vector<std::uint8_t> ground;
  {
    Site site(store, options);
    const auto r = site.import_map(file, "jinchuan", "ops");
    ASSERT_TRUE(r.ok()) << r.reason;
    EXPECT_DOUBLE_EQ(r.value.resolution, 0.5);
    EXPECT_EQ(r.value.provenance.imported_file, file.string());
    const auto map = site.current_map("jinchuan");
    ASSERT_NE(map, nullptr);
    EXPECT_GT(map->map().statistics().occupied_voxels, 20'000U);
    EXPECT_GT(map->graph(PlatformKind::kGround).node_count(), 100U);
    EXPECT_GT(map->graph(PlatformKind::kAerial).node_count(), 100U);
    ground = map->graph(PlatformKind::kGround).to_bytes();
  }
  const auto before = test::digest(dir / "site.db");
  const Site site(store, options);
  ASSERT_NE(site.current_map("jinchuan"), nullptr);
  EXPECT_EQ(site.current_map("jinchuan")->graph(PlatformKind::kGround).to_bytes(), ground);
  EXPECT_EQ(test::digest(dir / "site.db"), before) << "graphs loaded, not rebuilt";
}

}  // namespace
}  // namespace adit::server
