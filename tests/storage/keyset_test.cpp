// Keyset paging of every list query of SqliteStore (Page::after, PageOf::next), on a file
// database and ":memory:".

#include "adit/storage/sqlite_store.hpp"
#include "storage_fixture.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace adit::storage {
namespace {

using test::expect_ok;
using test::make_map;
using test::make_sample;
using test::make_task;

// One page of any list, reduced to what the tests compare: an identity per item, the
// item's primary sort value (to show ties), and the paging fields.
struct Listed {
  std::vector<std::string> ids;
  std::vector<std::string> primary;
  bool more{false};
  std::string next;
};
using Lister = std::function<Listed(const Page&)>;

std::string num(double v) { return std::to_string(v); }

template <typename T, typename Id, typename Primary>
Listed listed(const PageOf<T>& page, Id id, Primary primary) {
  Listed out;
  for (const auto& item : page.items) {
    out.ids.push_back(id(item));
    out.primary.push_back(primary(item));
  }
  out.more = page.more;
  out.next = page.next;
  return out;
}

bool url_safe(const std::string& text) {
  for (const char c : text) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '~' || c == '-';
    if (!ok) return false;
  }
  return !text.empty();
}

// Every item, following `next` from the first page in pages of `limit`.
std::vector<std::string> by_cursor(const Lister& list, std::size_t limit) {
  std::vector<std::string> ids;
  Page page{0, limit};
  for (int pages = 0; pages < 1000; ++pages) {
    const Listed got = list(page);
    EXPECT_LE(got.ids.size(), limit);
    ids.insert(ids.end(), got.ids.begin(), got.ids.end());
    if (!got.more) {
      EXPECT_TRUE(got.next.empty()) << got.next;
      return ids;
    }
    EXPECT_EQ(got.ids.size(), limit);
    EXPECT_TRUE(url_safe(got.next)) << got.next;
    page = Page{0, limit, got.next};
  }
  ADD_FAILURE() << "paging did not end";
  return ids;
}

bool has_tie(const std::vector<std::string>& primary) {
  for (std::size_t k = 1; k < primary.size(); ++k) {
    if (primary[k] == primary[k - 1]) return true;
  }
  return false;
}

enum class Backing { kFile, kMemory };

class KeysetPaging : public ::testing::TestWithParam<Backing> {
 protected:
  // A history in which every list has at least 4 items and ties in its primary sort key:
  // the clock stands still but where a test moves it.
  void SetUp() override {
    StoreOptions o;
    o.path = GetParam() == Backing::kFile ? dir_ / "adit.db" : std::filesystem::path(":memory:");
    o.clock = [this] { return clock_; };
    store_ = std::make_unique<SqliteStore>(o);
    auto& s = *store_;
    tasks_ = test::seed(s, 4);  // map "mine" v1, robot spot-1, 4 tasks
    for (std::uint64_t v = 2; v <= 5; ++v) {
      expect_ok(s.put_map_version({make_map("mine", v, 64), 0.1, {}}, "ops"), "version");
    }
    for (const char* id : {"zeta", "mine-2", "b"}) {
      expect_ok(s.put_map_version({make_map(id, 1, 64), 0.1, {}}, "ops"), id);
    }
    for (const char* id : {"spot-3", "drone-1", "spot-2"}) {
      core::RobotInfo r;
      r.robot_id = id;
      expect_ok(s.upsert_robot(r), id);
    }
    expect_ok(s.add_task(make_task("mine", "extra", 100), "ops"), "task");
    expect_ok(s.delete_task(tasks_[3], "ops"), "delete");
    for (int k = 0; k < 5; ++k) {
      const auto id = expect_ok(
          s.add_schedule({"s" + std::to_string(k), "every 8 h", "mine", {}, "ops", 5000.0}, "ops"),
          "schedule");
      if (k == 2) expect_ok(s.delete_schedule(id, "ops"), "delete schedule");
    }
    // Six missions, three at each of two times; each runs tasks 0, 1, 2, 0 with ranks 0, 0,
    // 1, 1.
    for (int m = 0; m < 6; ++m) {
      clock_ = m < 3 ? 2000.0 : 2001.0;
      const auto mission = expect_ok(
          s.create_mission({"routine", "mine", 1, {tasks_[0], tasks_[1], tasks_[2]}, "ops"}, "ops"),
          "mission");
      missions_.push_back(mission);
      for (int k = 0; k < 4; ++k) {
        const std::string id = run_id(m, k);
        expect_ok(s.create_assignment({id, mission, tasks_[static_cast<std::size_t>(k % 3)],
                                       "spot-1", 1, k / 2, 1.0},
                                      "server"),
                  id);
      }
    }
    // Progress of task 0's runs: pairs of runs share their sample times (ties in stamp_s and in
    // the first match of runs_in), 5 samples each along x from 0.
    std::vector<core::ProgressSample> samples;
    for (int m = 0; m < 6; ++m) {
      for (std::uint64_t seq = 0; seq < 5; ++seq) {
        samples.push_back(make_sample("spot-1", run_id(m, 0), 1, seq, 100.0 * (1 + m / 2), 0));
      }
    }
    EXPECT_EQ(s.append_progress(samples).stored, samples.size());
    // Results of missions 0..3 (recorded at one time): task 0 drops plan pose 3 in each run
    // and pose 1 in two; odd missions fail task 0. The fourth runs and missions 4 and 5 stay
    // open.
    for (int m = 0; m < 4; ++m) {
      for (int k = 0; k < 3; ++k) {
        core::TaskResult r;
        r.robot_id = "spot-1";
        r.assignment_id = run_id(m, k);
        r.epoch = 1;
        r.task_id = tasks_[static_cast<std::size_t>(k)];
        r.status = m % 2 == 1 && k == 0 ? core::ResultStatus::kUnreachable
                                        : core::ResultStatus::kCompleted;
        if (k == 0) {
          r.dropped.push_back({3, core::DropReason::kInCollision, "pose 3 of " + run_id(m, k)});
          if (m < 2) r.dropped.push_back({1, core::DropReason::kOther, "pose 1"});
        }
        r.views_planned = 8;
        r.views_dropped = static_cast<std::uint32_t>(r.dropped.size());
        expect_ok(s.record_result(r), r.assignment_id);
      }
    }
  }

  static std::string run_id(int mission, int slot) {
    return "m" + std::to_string(mission) + "-" + std::to_string(slot);
  }

  // Every list query of the store, by name.
  std::vector<std::pair<std::string, Lister>> lists() {
    auto& s = *store_;
    const auto near = SpatialQuery::near({0.2, 3, 1}, 1.0, 0, 1e9);
    const auto task = [](const TaskRecord& t) { return std::to_string(t.id); };
    const auto run = [](const TaskRun& r) { return r.assignment.assignment.assignment_id; };
    const auto run_time = [](const TaskRun& r) { return num(r.assignment.created_s); };
    const auto sample = [](const core::ProgressSample& p) {
      return p.assignment_id + "#" + std::to_string(p.seq);
    };
    const auto assignment = [](const AssignmentRecord& a) { return a.assignment.assignment_id; };
    return {
        {"maps",
         [&s](const Page& p) {
           return listed(
               s.maps(p), [](const std::string& m) { return m; },
               [](const std::string& m) { return m; });
         }},
        {"map_versions",
         [&s](const Page& p) {
           return listed(
               s.map_versions("mine", p),
               [](const MapVersionInfo& v) { return std::to_string(v.version); },
               [](const MapVersionInfo& v) { return std::to_string(v.version); });
         }},
        {"tasks", [&s, task](const Page& p) { return listed(s.tasks(p, true), task, task); }},
        {"robots",
         [&s](const Page& p) {
           const auto id = [](const RobotRecord& r) { return r.info.robot_id; };
           return listed(s.robots(p), id, id);
         }},
        {"missions",
         [&s](const Page& p) {
           return listed(
               s.missions({0, 1e9, std::nullopt}, p),
               [](const MissionRecord& m) { return std::to_string(m.id); },
               [](const MissionRecord& m) { return num(m.created_s); });
         }},
        {"open_assignments",
         [&s, assignment](const Page& p) {
           return listed(s.open_assignments(p), assignment, assignment);
         }},
        {"mission_assignments",
         [&s, assignment, this](const Page& p) {
           return listed(
               s.mission_assignments(missions_[0], p), assignment,
               [](const AssignmentRecord& a) { return std::to_string(a.assignment.rank); });
         }},
        {"schedules",
         [&s](const Page& p) {
           const auto id = [](const ScheduleRecord& r) { return std::to_string(r.id); };
           return listed(s.schedules(p, true), id, id);
         }},
        {"events",
         [&s](const Page& p) {
           return listed(
               s.events(0, 1e9, p), [](const Event& e) { return std::to_string(e.id); },
               [](const Event& e) { return num(e.stamp_s); });
         }},
        {"task_runs",
         [&s, run, run_time, this](const Page& p) {
           return listed(s.task_runs(tasks_[0], p), run, run_time);
         }},
        {"robot_runs",
         [&s, run, run_time](const Page& p) {
           return listed(s.robot_runs("spot-1", false, p), run, run_time);
         }},
        {"task_dropped_views",
         [&s, this](const Page& p) {
           return listed(
               s.task_dropped_views(tasks_[0], p),
               [](const DroppedViewHit& d) { return d.assignment_id + ":" + d.view.detail; },
               [](const DroppedViewHit& d) { return std::to_string(d.view.plan_index); });
         }},
        {"task_series",
         [&s, sample, this](const Page& p) {
           return listed(s.task_series(tasks_[0], 0, 1e9, p), sample,
                         [](const core::ProgressSample& x) { return num(x.stamp_s); });
         }},
        {"assignment_progress",
         [&s, sample](const Page& p) {
           return listed(s.assignment_progress(run_id(0, 0), p), sample,
                         [](const core::ProgressSample& x) { return std::to_string(x.seq); });
         }},
        {"views_in",
         [&s, near](const Page& p) {
           return listed(
               s.views_in(near, p),
               [](const ViewHit& v) {
                 return v.sample.assignment_id + "#" + std::to_string(v.sample.seq);
               },
               [](const ViewHit& v) { return num(v.sample.stamp_s); });
         }},
        {"runs_in",
         [&s, near](const Page& p) {
           return listed(
               s.runs_in(near, p), [](const RunHit& r) { return r.assignment_id; },
               [](const RunHit& r) { return num(r.first_s); });
         }},
    };
  }

  adit::test::TempDir dir_;
  double clock_{1000.0};
  std::unique_ptr<SqliteStore> store_;
  std::vector<std::int64_t> tasks_;
  std::vector<std::int64_t> missions_;
};

TEST_P(KeysetPaging, SmallPagesByCursorGiveExactlyTheItemsOfOneBigPageInOrder) {
  // Ties in the primary sort key of these lists cross page boundaries (every boundary with
  // limit 1): the key's later columns keep them apart.
  const std::set<std::string> tied = {
      "missions",           "mission_assignments", "events",   "task_runs", "robot_runs",
      "task_dropped_views", "task_series",         "views_in", "runs_in"};
  for (const auto& [name, list] : lists()) {
    SCOPED_TRACE(name);
    const Listed whole = list(Page{0, Page::kMaxLimit});
    EXPECT_FALSE(whole.more);
    EXPECT_TRUE(whole.next.empty());
    ASSERT_GE(whole.ids.size(), 4U);
    EXPECT_TRUE(!tied.contains(name) || has_tie(whole.primary));
    for (std::size_t limit = 1; limit <= 3; ++limit) {
      SCOPED_TRACE("limit " + std::to_string(limit));
      EXPECT_EQ(by_cursor(list, limit), whole.ids);
    }
    // Offset paging still works, and a cursor page continues where an offset page ended.
    const Listed first = list(Page{1, 2});
    ASSERT_EQ(first.ids.size(), 2U);
    EXPECT_EQ(first.ids[0], whole.ids[1]);
    ASSERT_TRUE(first.more);
    const Listed then = list(Page{0, 1, first.next});
    ASSERT_EQ(then.ids.size(), 1U);
    EXPECT_EQ(then.ids[0], whole.ids[3]);
  }
}

TEST_P(KeysetPaging, AMalformedOrForeignCursorIsRefusedNamingPageAfter) {
  const auto all = lists();
  for (std::size_t k = 0; k < all.size(); ++k) {
    const auto& [name, list] = all[k];
    SCOPED_TRACE(name);
    const std::string good = list(Page{0, 1}).next;
    ASSERT_FALSE(good.empty());
    // The cursor of another query (the next list's), one field fewer, one more, an empty
    // field, a field of the wrong type, and texts that are no cursor at all.
    const std::string other = all[(k + 1) % all.size()].second(Page{0, 1}).next;
    for (const std::string& bad :
         {other, good.substr(0, good.rfind('.')), good + ".i1", good + ".", name + ".z00",
          name + ".", std::string("x"), std::string("not a cursor!")}) {
      SCOPED_TRACE(bad);
      try {
        static_cast<void>(list(Page{0, 2, bad}));
        ADD_FAILURE() << "accepted";
      } catch (const std::invalid_argument& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("page.after"), std::string::npos) << what;
        EXPECT_NE(what.find("is not a cursor of " + name), std::string::npos) << what;
      }
    }
    try {
      static_cast<void>(list(Page{3, 2, good}));
      ADD_FAILURE() << "offset with a cursor accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("page.offset must be 0"), std::string::npos) << e.what();
    }
  }
}

// Rows inserted before the cursor position between two pages are neither repeated nor make
// the next page skip an item: the next page starts after the last item seen.
TEST_P(KeysetPaging, RowsInsertedBeforeTheCursorDoNotShiftTheNextPage) {
  auto& s = *store_;
  std::map<std::string, std::vector<std::string>> before;
  std::map<std::string, std::string> cursors;
  for (const auto& [name, list] : lists()) {
    before[name] = list(Page{0, Page::kMaxLimit}).ids;
    cursors[name] = list(Page{0, 2}).next;
  }
  // Before every cursor: a map id and robot id sorting first, earlier missions, events and
  // samples (the clock set back), a newer run of task 0 (runs are listed newest first), an
  // assignment of rank 0 in the first mission.
  clock_ = 500.0;
  expect_ok(s.put_map_version({make_map("a", 1, 64), 0.1, {}}, "ops"), "map a");
  core::RobotInfo robot;
  robot.robot_id = "a-robot";
  expect_ok(s.upsert_robot(robot), "robot");
  const auto early =
      expect_ok(s.create_mission({"early", "mine", 1, {tasks_[0]}, "ops"}, "ops"), "early");
  clock_ = 9000.0;
  expect_ok(s.create_assignment({"z-new", early, tasks_[0], "spot-1", 1, 0, 1.0}, "ops"), "z-new");
  std::vector<core::ProgressSample> samples;
  for (std::uint64_t seq = 0; seq < 3; ++seq) {
    samples.push_back(make_sample("spot-1", "z-new", 1, seq, 10.0, 0));
  }
  EXPECT_EQ(s.append_progress(samples).stored, 3U);
  core::TaskResult r;
  r.robot_id = "spot-1";
  r.assignment_id = "z-new";
  r.epoch = 1;
  r.task_id = tasks_[0];
  r.status = core::ResultStatus::kCompleted;
  r.dropped.push_back({0, core::DropReason::kOther, "pose 0"});  // plan index 0 sorts first
  r.views_planned = 8;
  r.views_dropped = 1;
  expect_ok(s.record_result(r), "z-new result");

  // Lists by a key that only grows (row id, version, seq) get no row before their cursor.
  const std::set<std::string> appended = {"map_versions",     "tasks",
                                          "open_assignments", "mission_assignments",
                                          "schedules",        "assignment_progress"};

  for (const auto& [name, list] : lists()) {
    SCOPED_TRACE(name);
    const auto& old = before[name];
    const Listed next = list(Page{0, 2, cursors[name]});
    const std::vector<std::string> expected(old.begin() + 2,
                                            old.begin() + std::min<std::size_t>(4, old.size()));
    EXPECT_EQ(next.ids, expected);
    if (appended.contains(name)) continue;
    // The others did get new rows before the cursor (the last item of the first page).
    const auto now = list(Page{0, Page::kMaxLimit}).ids;
    const auto at = std::find(now.begin(), now.end(), old[1]);
    ASSERT_NE(at, now.end());
    EXPECT_GT(at - now.begin(), 1) << "nothing was inserted before the cursor of " << name;
  }
}

// views_in reads the R*Tree window after window of time: pages over a history whose runs
// lie 100 s to 10^8 s apart, stored out of time order (some sharing stamps), hold exactly the
// samples a plain scan of what was stored finds, in (time, row) order, at any page size and
// time range.
TEST(ViewsIn, PagesOverAHistorySpreadInTimeMatchAPlainScanOfWhatWasStored) {
  adit::test::TempDir dir;
  SqliteStore s(dir / "adit.db");
  const auto tasks = test::seed(s, 2);
  const auto mission =
      expect_ok(s.create_mission({"routine", "mine", 1, {tasks[0]}, "ops"}, "ops"), "mission");
  // Run starts (s), in the order stored: mostly in time, 100 twice (ties across runs), 1e8
  // stored before later ones and 1e3 after them (windows start at the first row's time and
  // the last takes in everything after the last row's).
  const std::vector<double> starts = {100, 3e3, 100, 2e4, 4e4, 1e8, 2e5, 6e5, 1e3, 7e6, 5e7, 9e7};
  struct Stored {
    double stamp_s;
    std::size_t row;  // order stored (the row id's order)
    std::string id;   // assignment#seq
    core::Vec3 position;
  };
  std::vector<Stored> stored;
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const std::string id = "r" + std::to_string(k);
    expect_ok(s.create_assignment({id, mission, tasks[0], "spot-1", 1, 0, 1.0}, "server"), id);
    std::vector<core::ProgressSample> samples;
    for (std::uint64_t seq = 0; seq < 70; ++seq) {  // two R*Tree segments: 64 + 6 samples
      samples.push_back(
          make_sample("spot-1", id, 1, seq, starts[k], -0.5 * static_cast<double>(k % 3)));
      stored.push_back({samples.back().stamp_s, stored.size(), id + "#" + std::to_string(seq),
                        samples.back().pose.position});
    }
    EXPECT_EQ(s.append_progress(samples).stored, samples.size());
  }
  const core::Vec3 centre(3, 3, 1);
  for (const auto& [from, to] : std::vector<std::pair<double, double>>{
           {0, 1e18}, {150, 1e18}, {1e3, 6e5}, {2e5 + 1, 9e7 + 2}, {1e9, 2e9}}) {
    SCOPED_TRACE("from " + num(from) + " to " + num(to));
    std::vector<Stored> expected;
    for (const Stored& x : stored) {
      if ((x.position - centre).norm() <= 2.5 && x.stamp_s >= from && x.stamp_s <= to) {
        expected.push_back(x);
      }
    }
    std::sort(expected.begin(), expected.end(), [](const Stored& a, const Stored& b) {
      return std::tie(a.stamp_s, a.row) < std::tie(b.stamp_s, b.row);
    });
    std::vector<std::string> ids;
    for (const Stored& x : expected) ids.push_back(x.id);
    const auto query = SpatialQuery::near(centre, 2.5, from, to);
    const Lister list = [&](const Page& p) {
      return listed(
          s.views_in(query, p),
          [](const ViewHit& v) {
            return v.sample.assignment_id + "#" + std::to_string(v.sample.seq);
          },
          [](const ViewHit& v) { return num(v.sample.stamp_s); });
    };
    EXPECT_EQ(list(Page{0, Page::kMaxLimit}).ids, ids);
    for (const std::size_t limit : {1, 7, 50}) {
      SCOPED_TRACE("limit " + std::to_string(limit));
      EXPECT_EQ(by_cursor(list, limit), ids);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Backings, KeysetPaging,
                         ::testing::Values(Backing::kFile, Backing::kMemory), [](const auto& info) {
                           return info.param == Backing::kFile ? std::string("File")
                                                               : std::string("Memory");
                         });

}  // namespace
}  // namespace adit::storage
