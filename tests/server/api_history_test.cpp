// The history routes over loopback HTTP, on a store seeded with runs: what each answers, its
// JSON, keyset paging through `next`, and the errors that name the bad parameter.

#include "adit/server/api_history.hpp"

#include "adit/storage/sqlite_store.hpp"
#include "storage_fixture.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <httplib.h>

namespace adit::server {
namespace {

using nlohmann::json;
using storage::test::expect_ok;
using storage::test::make_sample;

class ApiHistoryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    store_ = std::make_unique<storage::SqliteStore>(dir_.path() / "history.db");
    tasks_ = storage::test::seed(*store_, 2);
    storage::NewMission m;
    m.name = "morning";
    m.map_id = "mine";
    m.map_version = 1;
    m.task_ids = tasks_;
    m.requested_by = "alice";
    mission_ = expect_ok(store_->create_mission(m, "alice"), "mission");
    // Task 0 runs three times (x from 0, 10, 20), task 1 once (x from 100).
    run("a1", tasks_[0], 0.0, 1000.0, core::ResultStatus::kUnreachable);
    run("a2", tasks_[0], 10.0, 2000.0, core::ResultStatus::kCompleted);
    run("a3", tasks_[0], 20.0, 3000.0, core::ResultStatus::kCompleted);
    run("b1", tasks_[1], 100.0, 4000.0, core::ResultStatus::kCompleted);
    HttpOptions options;
    options.port = 0;
    api_ = std::make_unique<HttpApi>(options);
    add_history_routes(*api_, *store_);
    client_ = std::make_unique<httplib::Client>("127.0.0.1", api_->start());
  }

  void run(const std::string& id, std::int64_t task, double x0, double t0,
           core::ResultStatus status) {
    storage::NewAssignment a;
    a.assignment_id = id;
    a.mission_id = mission_;
    a.task_id = task;
    a.robot_id = "spot-1";
    a.traversable_distance = 12.5;
    expect_ok(store_->create_assignment(a, "server"), "assignment");
    std::vector<core::ProgressSample> samples;
    for (std::uint64_t seq = 0; seq < 20; ++seq) {
      samples.push_back(make_sample("spot-1", id, 1, seq, t0, x0));
    }
    store_->append_progress(samples);
    core::TaskResult r;
    r.robot_id = "spot-1";
    r.assignment_id = id;
    r.epoch = 1;
    r.task_id = task;
    r.status = status;
    r.views_planned = 12;
    if (status != core::ResultStatus::kCompleted) {
      r.reason = "rockfall";
      r.dropped = {{3, core::DropReason::kUnreachable, "no clear pose"}};
      r.views_dropped = 1;
    }
    expect_ok(store_->record_result(r), "result");
  }

  json get(const std::string& path, int status = 200) {
    const auto r = client_->Get(path);
    EXPECT_TRUE(r) << path;
    if (!r) return {};
    EXPECT_EQ(r->status, status) << path << ": " << r->body;
    return json::parse(r->body);
  }

  // Every item of a list, following `next` from pages of `limit`.
  std::vector<json> all(const std::string& path, int limit) {
    std::vector<json> out;
    std::string cursor;
    for (int pages = 0; pages < 100; ++pages) {
      const std::string sep = path.find('?') == std::string::npos ? "?" : "&";
      const json page = get(path + sep + "limit=" + std::to_string(limit) +
                            (cursor.empty() ? "" : "&after=" + cursor));
      for (const json& item : page["items"]) out.push_back(item);
      if (page["next"].is_null()) return out;
      cursor = page["next"].get<std::string>();
    }
    ADD_FAILURE() << "more than 100 pages";
    return out;
  }

  test::TempDir dir_;
  std::unique_ptr<storage::SqliteStore> store_;
  std::vector<std::int64_t> tasks_;
  std::int64_t mission_{0};
  std::unique_ptr<HttpApi> api_;
  std::unique_ptr<httplib::Client> client_;
};

TEST_F(ApiHistoryTest, TheRunsOfATaskComeNewestFirstWithTheirResultsAndPageByCursor) {
  const std::string path = "/api/v1/history/tasks/" + std::to_string(tasks_[0]) + "/runs";
  const json one = get(path);
  ASSERT_EQ(one["items"].size(), 3U);
  EXPECT_TRUE(one["next"].is_null());
  EXPECT_EQ(one["items"][0]["assignment"]["assignment_id"], "a3");
  EXPECT_EQ(one["items"][2]["assignment"]["assignment_id"], "a1");
  EXPECT_EQ(one["items"][2]["result"]["status"], "unreachable");
  EXPECT_EQ(one["items"][2]["result"]["dropped"][0]["reason"], "unreachable");
  EXPECT_EQ(one["items"][0]["assignment"]["traversable_distance"], 12.5);
  const auto paged = all(path, 1);
  ASSERT_EQ(paged.size(), 3U);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(paged[i], one["items"][i]);
}

TEST_F(ApiHistoryTest, ARobotsFailuresAndATasksDroppedViewsAndSeries) {
  const json failures = get("/api/v1/history/robots/spot-1/runs?failures=1");
  ASSERT_EQ(failures["items"].size(), 1U);
  EXPECT_EQ(failures["items"][0]["assignment"]["assignment_id"], "a1");
  EXPECT_EQ(all("/api/v1/history/robots/spot-1/runs", 3).size(), 4U);

  const json dropped = get("/api/v1/history/tasks/" + std::to_string(tasks_[0]) + "/dropped");
  ASSERT_EQ(dropped["items"].size(), 1U);
  EXPECT_EQ(dropped["items"][0]["plan_index"], 3);

  // The series between two times: runs a2 (t 2000..2001.9) only.
  const auto series = all(
      "/api/v1/history/tasks/" + std::to_string(tasks_[0]) + "/series?since=1500&until=2500", 7);
  ASSERT_EQ(series.size(), 20U);
  for (const json& s : series) EXPECT_EQ(s["assignment_id"], "a2");
  EXPECT_EQ(all("/api/v1/history/assignments/b1/progress", 6).size(), 20U);
}

TEST_F(ApiHistoryTest, WhatWasInspectedNearAPointOrInABoxBetweenTwoTimes) {
  // Run b1 moves along y = 3, z = 1 from x 100 to 101.9.
  const auto views = all("/api/v1/history/views?near=101,3,1&radius=0.25", 2);
  ASSERT_EQ(views.size(), 5U);  // x 100.8 .. 101.2
  for (const json& v : views) {
    EXPECT_EQ(v["task_id"], tasks_[1]);
    EXPECT_NEAR(v["sample"]["pose"]["x"].get<double>(), 101.0, 0.25 + 1e-9);
  }
  const json runs = get("/api/v1/history/runs?box=0,0,0,30,6,3&until=2500");
  ASSERT_EQ(runs["items"].size(), 2U);  // a1 and a2; a3 started at t 3000
  EXPECT_EQ(runs["items"][0]["assignment_id"], "a1");
  EXPECT_EQ(runs["items"][0]["samples"], 20);
  EXPECT_EQ(get("/api/v1/history/runs?box=0,0,0,30,6,3&since=2026-12-17T00:00:00Z")["items"].size(),
            0U);
}

TEST_F(ApiHistoryTest, BadQueriesNameTheParameterAndUnknownIdsAre404) {
  EXPECT_EQ(get("/api/v1/history/tasks/999/runs", 404)["field"], "id");
  EXPECT_EQ(get("/api/v1/history/tasks/x/runs", 400)["field"], "id");
  EXPECT_EQ(get("/api/v1/history/robots/ghost/runs", 404)["field"], "id");
  EXPECT_EQ(get("/api/v1/history/assignments/zz/progress", 404)["field"], "id");
  EXPECT_EQ(get("/api/v1/history/views", 400)["field"], "near");
  EXPECT_EQ(get("/api/v1/history/views?near=1,2&radius=1", 400)["field"], "near");
  EXPECT_EQ(get("/api/v1/history/views?near=1,2,3", 400)["field"], "radius");
  EXPECT_EQ(get("/api/v1/history/views?near=1,2,3&radius=-1", 400)["field"], "radius");
  EXPECT_EQ(get("/api/v1/history/runs?box=5,0,0,1,1,1", 400)["field"], "box");
  EXPECT_EQ(get("/api/v1/history/runs?near=1,2,3&radius=1&box=0,0,0,1,1,1", 400)["field"], "box");
  EXPECT_EQ(get("/api/v1/history/runs?box=0,0,0,1,1,1&since=tomorrow", 400)["field"], "since");
  EXPECT_EQ(get("/api/v1/history/runs?box=0,0,0,1,1,1&since=10&until=5", 400)["field"], "since");
  EXPECT_EQ(get("/api/v1/history/tasks/1/runs?limit=0", 400)["field"], "limit");
  EXPECT_EQ(get("/api/v1/history/tasks/1/runs?limit=1001", 400)["field"], "limit");
}

}  // namespace
}  // namespace adit::server
