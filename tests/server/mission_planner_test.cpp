// The mission planner (issue 12 item 5): ranking by traversable distance over the pathway graphs
// (GraphTravelCost), allocation by platform, and every route within its robot's battery.
// Checked against references written here: a 2-D grid Dijkstra over the openings (not the
// mapping library) for distances, and each route's energy recomputed leg by leg.

#include "adit/server/energy.hpp"
#include "adit/server/mission_planner.hpp"
#include "adit/server/travel_cost.hpp"
#include "planner_maps.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <queue>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace adit::server {
namespace {

using core::PlatformKind;
using core::Vec3;
using test::Openings;

constexpr double kRes = 0.2;

// A U of two 20 m drifts, 3 m wide and 3 m high, side by side with a 1 m wall of rock between
// them, joined by a 3 m cross-cut at x = 20..23: from drift A to drift B is 4 m in a straight
// line through the wall and about 40 m round by the cross-cut.
const Openings& u_openings() {
  static const Openings o{test::Box{Vec3(0, 0, 0), Vec3(20, 3, 3)},
                          test::Box{Vec3(0, 4, 0), Vec3(20, 7, 3)},
                          test::Box{Vec3(20, 0, 0), Vec3(23, 7, 3)}};
  return o;
}

const test::SiteGraphs& u_site() {
  static const test::OccupancyMap map = test::openings_map(u_openings(), kRes);
  static const test::SiteGraphs site(map);
  return site;
}

// Reference distances: Dijkstra on a 0.1 m 2-D grid (8 neighbours) over the cells whose disc of
// the ground body's clearance (radius + half a voxel) lies inside the openings.
class GridReference {
 public:
  GridReference(const Openings& openings, double clearance) {
    for (const test::Box& b : openings) {
      max_x_ = std::max(max_x_, b.max.x());
      max_y_ = std::max(max_y_, b.max.y());
    }
    nx_ = static_cast<int>(std::ceil(max_x_ / kCell));
    ny_ = static_cast<int>(std::ceil(max_y_ / kCell));
    free_.assign(static_cast<std::size_t>(nx_ * ny_), false);
    const auto inside = [&](double x, double y) {
      return std::any_of(openings.begin(), openings.end(), [&](const test::Box& b) {
        return x >= b.min.x() && x <= b.max.x() && y >= b.min.y() && y <= b.max.y();
      });
    };
    for (int i = 0; i < nx_; ++i) {
      for (int j = 0; j < ny_; ++j) {
        const double x = (i + 0.5) * kCell;
        const double y = (j + 0.5) * kCell;
        bool ok = inside(x, y);
        for (int k = 0; k < 16 && ok; ++k) {
          const double a = k * std::numbers::pi / 8.0;
          ok = inside(x + clearance * std::cos(a), y + clearance * std::sin(a));
        }
        free_[static_cast<std::size_t>(i * ny_ + j)] = ok;
      }
    }
  }

  // Metres from a to b (x, y only); +inf when either is off the free cells or unconnected.
  [[nodiscard]] double distance(const Vec3& a, const Vec3& b) const {
    const int s = cell(a);
    const int g = cell(b);
    constexpr double kInf = std::numeric_limits<double>::infinity();
    if (s < 0 || g < 0) return kInf;
    std::vector<double> dist(free_.size(), kInf);
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    dist[static_cast<std::size_t>(s)] = 0.0;
    queue.emplace(0.0, s);
    while (!queue.empty()) {
      const auto [d, u] = queue.top();
      queue.pop();
      if (u == g) return d;
      if (d > dist[static_cast<std::size_t>(u)]) continue;
      const int ui = u / ny_;
      const int uj = u % ny_;
      for (int di = -1; di <= 1; ++di) {
        for (int dj = -1; dj <= 1; ++dj) {
          const int vi = ui + di;
          const int vj = uj + dj;
          if ((di == 0 && dj == 0) || vi < 0 || vj < 0 || vi >= nx_ || vj >= ny_) continue;
          const int v = vi * ny_ + vj;
          if (!free_[static_cast<std::size_t>(v)]) continue;
          const double nd = d + kCell * std::hypot(di, dj);
          if (nd < dist[static_cast<std::size_t>(v)]) {
            dist[static_cast<std::size_t>(v)] = nd;
            queue.emplace(nd, v);
          }
        }
      }
    }
    return kInf;
  }

 private:
  static constexpr double kCell = 0.1;
  [[nodiscard]] int cell(const Vec3& p) const {
    const int i = static_cast<int>(std::floor(p.x() / kCell));
    const int j = static_cast<int>(std::floor(p.y() / kCell));
    if (i < 0 || j < 0 || i >= nx_ || j >= ny_) return -1;
    const int c = i * ny_ + j;
    return free_[static_cast<std::size_t>(c)] ? c : -1;
  }
  double max_x_{0.0};
  double max_y_{0.0};
  int nx_{0};
  int ny_{0};
  std::vector<bool> free_;
};

const GridReference& reference() {
  static const GridReference ref(u_openings(), core::PlatformLimits::quadruped().radius + kRes / 2);
  return ref;
}

// The graph's metres agree with the reference within the graph's any-angle and the grid's
// 8-neighbour errors (a straight line through the wall would be off by a factor of ten).
void expect_near_reference(double graph_m, const Vec3& a, const Vec3& b) {
  const double ref = reference().distance(a, b);
  ASSERT_TRUE(std::isfinite(ref)) << "reference has no path";
  EXPECT_NEAR(graph_m, ref, 0.1 * ref + 0.5)
      << "from (" << a.transpose() << ") to (" << b.transpose() << ")";
}

PlanningRobot robot(std::string id, PlatformKind kind, const Vec3& at, double battery = 1.0) {
  const core::PlatformLimits limits = kind == PlatformKind::kAerial
                                          ? core::PlatformLimits::aerial()
                                          : core::PlatformLimits::quadruped();
  return PlanningRobot{
      std::move(id), kind, limits.max_speed, at, at, battery, EnergyModel::for_platform(kind)};
}

// Ground plans at camera height over the floor (x, y, 1.0), aerial ones at (x, y, 1.5); a 2 m
// plan along +x taking 20 s.
TaskGeometry geometry_at(double x, double y, PlatformKind kind) {
  const double z = kind == PlatformKind::kAerial ? 1.5 : 1.0;
  return TaskGeometry{Vec3(x, y, z), Vec3(x + 2.0, y, z), 2.0, 20.0};
}

PlanningTask task(std::int64_t id, double x, double y, std::optional<PlatformKind> platform,
                  bool ground_plan = true, bool aerial_plan = true) {
  PlanningTask t;
  t.id = id;
  t.platform = platform;
  if (ground_plan) t.geometry[0] = geometry_at(x, y, PlatformKind::kGround);
  if (aerial_plan) t.geometry[1] = geometry_at(x, y, PlatformKind::kAerial);
  return t;
}

const Vec3 kInA(1.5, 1.5, 0.0);  // ground robot in drift A, on the floor

core::AllocationOptions open_routes() {
  core::AllocationOptions o;
  o.route_end = core::RouteEnd::kOpen;
  return o;
}

core::AllocationOptions closed_routes() {
  core::AllocationOptions o;
  o.route_end = core::RouteEnd::kClosed;
  return o;
}

std::vector<std::int64_t> ids(const PlannedRoute& r) { return r.task_ids; }

// --- Energy model --------------------------------------------------------------------------

TEST(EnergyModel, FiguresMatchTheirSources) {
  const EnergyModel q = EnergyModel::quadruped();
  // Spot: 90 min walking (at the quadruped's 1 m/s), 180 min standing.
  EXPECT_NEAR(q.moving(1.0 * 90 * 60, 1.0), 1.0, 1e-9);
  EXPECT_NEAR(q.still(180 * 60), 1.0, 1e-9);
  const EnergyModel a = EnergyModel::aerial();
  // About 12 min of flight, hovering or flying.
  EXPECT_NEAR(a.still(12 * 60), 1.0, 1e-9);
  EXPECT_NEAR(a.moving(1.5 * 12 * 60, 1.5), 1.0, 1e-9);
  EXPECT_EQ(EnergyModel::for_platform(PlatformKind::kAerial).reserve, a.reserve);
  EXPECT_EQ(EnergyModel::for_platform(PlatformKind::kGround).reserve, q.reserve);
  // An inspection: its length moving, the rest of its time still.
  EXPECT_NEAR(q.inspection(2.0, 20.0, 1.0), q.moving(2.0, 1.0) + q.still(18.0), 1e-12);
  q.validate();
  a.validate();
}

TEST(EnergyModel, BadFiguresNameTheField) {
  EnergyModel m = EnergyModel::quadruped();
  m.reserve = 1.0;
  EXPECT_THROW(
      {
        try {
          m.validate();
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("reserve"), std::string::npos) << e.what();
          throw;
        }
      },
      std::invalid_argument);
  m = EnergyModel::aerial();
  m.per_metre = -1.0;
  EXPECT_THROW(m.validate(), std::invalid_argument);
  m = EnergyModel::aerial();
  m.per_second_still = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(m.validate(), std::invalid_argument);
}

// --- Travel costs --------------------------------------------------------------------------

TEST(GraphTravelCost, TraversableMetresAgreeWithTheReferenceAndCostsAreSeconds) {
  const auto& site = u_site();
  std::vector<PlanningRobot> robots{robot("q", PlatformKind::kGround, kInA)};
  robots[0].speed_mps = 0.5;
  std::vector<PlanningTask> tasks{task(1, 1.5, 5.5, PlatformKind::kGround),   // behind the wall
                                  task(2, 12.0, 1.5, PlatformKind::kGround),  // down drift A
                                  task(3, 12.0, 5.5, PlatformKind::kGround)};
  const GraphTravelCost costs(robots, tasks, site.graph_for());
  // Its home where it is: one search from the robot to the entries and exits; none yet
  // between tasks.
  EXPECT_EQ(costs.searches(), 1U);
  for (std::size_t t = 0; t < tasks.size(); ++t) {
    const TaskGeometry& g = *tasks[t].geometry[0];
    const auto m = costs.distance_m(0, t);
    ASSERT_TRUE(m) << t;
    expect_near_reference(*m, kInA, g.entry);
    const auto home = costs.home_m(0, t);
    ASSERT_TRUE(home) << t;
    expect_near_reference(*home, g.exit, kInA);
    EXPECT_NEAR(*costs.robot_to_task(0, t), *m / 0.5, 1e-9);
    EXPECT_NEAR(*costs.task_to_home(0, t), *home / 0.5, 1e-9);
  }
  // Behind the wall: 4 m in a straight line, ten times that to walk.
  EXPECT_GT(*costs.distance_m(0, 0), 8.0 * 4.0);
  for (std::size_t from = 0; from < tasks.size(); ++from) {
    for (std::size_t to = 0; to < tasks.size(); ++to) {
      const auto m = costs.between_m(0, from, to);
      ASSERT_TRUE(m);
      expect_near_reference(*m, tasks[from].geometry[0]->exit, tasks[to].geometry[0]->entry);
      EXPECT_NEAR(*costs.task_to_task(0, from, to), *m / 0.5, 1e-9);
    }
  }
  // One search per task the legs started from, kept with the anchors: costs for another robot
  // over the same anchors search only from that robot.
  EXPECT_EQ(costs.searches(), 1U);
  EXPECT_EQ(costs.anchors()->rows_computed(), tasks.size());
  const GraphTravelCost other({robot("q2", PlatformKind::kGround, Vec3(12, 5.5, 0))},
                              costs.anchors());
  EXPECT_EQ(other.searches(), 1U);
  EXPECT_NEAR(*other.between_m(0, 1, 2), *costs.between_m(0, 1, 2), 1e-12);
  EXPECT_EQ(costs.anchors()->rows_computed(), tasks.size());
  EXPECT_THROW(static_cast<void>(costs.distance_m(1, 0)), std::out_of_range);
}

TEST(GraphTravelCost, APlatformThatTakesLongerPaysTheDifferenceIntoTheTask) {
  const auto& site = u_site();
  std::vector<PlanningRobot> robots{robot("q", PlatformKind::kGround, kInA),
                                    robot("d", PlatformKind::kAerial, Vec3(1.5, 1.5, 1.5))};
  PlanningTask t = task(1, 10.0, 1.5, std::nullopt);
  t.geometry[0]->duration_s = 50.0;  // the drone's plan takes 20 s
  const GraphTravelCost costs(robots, {t}, site.graph_for());
  EXPECT_EQ(t.base_duration_s(), 20.0);
  EXPECT_NEAR(*costs.robot_to_task(0, 0), *costs.distance_m(0, 0) / robots[0].speed_mps + 30.0,
              1e-9);
  EXPECT_NEAR(*costs.robot_to_task(1, 0), *costs.distance_m(1, 0) / robots[1].speed_mps, 1e-9);
}

// --- Ranking and allocation ------------------------------------------------------------------

TEST(MissionPlanner, ClosestTaskFirstByTraversableDistanceNotStraightLine) {
  const auto& site = u_site();
  const std::vector<PlanningRobot> robots{robot("q", PlatformKind::kGround, kInA)};
  // Task 1 is 4 m away through the wall (about 40 m to walk), task 2 10.5 m down the drift.
  const std::vector<PlanningTask> tasks{task(1, 1.5, 5.5, PlatformKind::kGround),
                                        task(2, 12.0, 1.5, PlatformKind::kGround)};
  const MissionPlan plan = plan_mission(robots, tasks, site.graph_for(), open_routes());
  ASSERT_EQ(plan.routes.size(), 1U);
  EXPECT_EQ(ids(plan.routes[0]), (std::vector<std::int64_t>{2, 1}));
  ASSERT_EQ(plan.routes[0].distance_m.size(), 2U);
  expect_near_reference(plan.routes[0].distance_m[0], kInA, tasks[1].geometry[0]->entry);
  expect_near_reference(plan.routes[0].distance_m[1], tasks[1].geometry[0]->exit,
                        tasks[0].geometry[0]->entry);

  // The same allocation over straight-line costs goes through the wall first: the graph is
  // what decides.
  Eigen::MatrixXd entry(1, 2);
  Eigen::MatrixXd between(2, 2);
  for (int t = 0; t < 2; ++t) {
    entry(0, t) = (tasks[static_cast<std::size_t>(t)].geometry[0]->entry - kInA).head<2>().norm();
    for (int u = 0; u < 2; ++u) {
      between(t, u) = (tasks[static_cast<std::size_t>(u)].geometry[0]->entry -
                       tasks[static_cast<std::size_t>(t)].geometry[0]->exit)
                          .head<2>()
                          .norm();
    }
  }
  const core::Allocation straight = core::allocate(
      {{"q", PlatformKind::kGround, 0}},
      {{1, 0.0, PlatformKind::kGround, 0, 0.0}, {2, 0.0, PlatformKind::kGround, 0, 0.0}},
      core::MatrixTravelCost(entry, between), open_routes());
  EXPECT_EQ(straight.routes[0].task_ids, (std::vector<std::int64_t>{1, 2}));
}

// --- Task anchors kept per map version (issue 15 item 3) -----------------------------------

// Every cost of `a` and `b` (same robots and tasks) is the same double, or both have none.
void expect_same_costs(const GraphTravelCost& a, const GraphTravelCost& b) {
  ASSERT_EQ(a.robots().size(), b.robots().size());
  ASSERT_EQ(a.tasks().size(), b.tasks().size());
  for (std::size_t r = 0; r < a.robots().size(); ++r) {
    for (std::size_t t = 0; t < a.tasks().size(); ++t) {
      EXPECT_EQ(a.robot_to_task(r, t), b.robot_to_task(r, t)) << r << " " << t;
      EXPECT_EQ(a.task_to_home(r, t), b.task_to_home(r, t)) << r << " " << t;
      for (std::size_t u = 0; u < a.tasks().size(); ++u) {
        EXPECT_EQ(a.task_to_task(r, t, u), b.task_to_task(r, t, u)) << r << " " << t << " " << u;
      }
    }
  }
}

// Tasks of both platforms around the U (one ground only, one aerial only, one ground plan
// only) and one robot of each platform in each drift (one of each with its home elsewhere).
std::vector<PlanningTask> u_tasks() {
  return {task(1, 1.5, 5.5, std::nullopt), task(2, 12.0, 1.5, PlatformKind::kGround),
          task(3, 16.0, 5.5, PlatformKind::kAerial), task(4, 21.0, 3.5, std::nullopt, true, false),
          task(5, 6.0, 1.5, std::nullopt)};
}

std::vector<PlanningRobot> u_robots() {
  std::vector<PlanningRobot> out{robot("q1", PlatformKind::kGround, kInA),
                                 robot("q2", PlatformKind::kGround, Vec3(8, 5.5, 0)),
                                 robot("d1", PlatformKind::kAerial, Vec3(3, 1.5, 1.5)),
                                 robot("d2", PlatformKind::kAerial, Vec3(14, 5.5, 1.5))};
  out[1].home = Vec3(18, 1.5, 0);  // homes elsewhere: their rows kept by a cache
  out[3].home = Vec3(2, 5.5, 1.5);
  return out;
}

TEST(TaskAnchorCache, GivesExactlyTheCostsOfAnchoringAnewAcrossRankings) {
  const auto& site = u_site();
  const TaskAnchorCache cache(site.graph_for());
  const std::vector<PlanningRobot> robots = u_robots();
  std::vector<PlanningTask> tasks = u_tasks();
  const GraphTravelCost fresh(robots, tasks, site.graph_for());
  const GraphTravelCost first(robots, tasks, cache);
  expect_same_costs(first, fresh);
  const std::size_t anchored = cache.anchored();
  const std::size_t rows = cache.rows_computed();
  EXPECT_EQ(anchored, 7U) << "5 tasks: 4 for a quadruped, 3 for a drone, each anchored once";
  EXPECT_GT(rows, 0U);

  // A re-plan: other robots, the tasks in another order, one of them done. Nothing is anchored
  // or searched again but the robots.
  std::reverse(tasks.begin(), tasks.end());
  tasks.pop_back();
  std::vector<PlanningRobot> moved = robots;
  moved[0].position = Vec3(18, 1.5, 0);
  moved[0].home = moved[0].position;
  const GraphTravelCost again(moved, tasks, cache);
  expect_same_costs(again, GraphTravelCost(moved, tasks, site.graph_for()));
  EXPECT_EQ(again.searches(), robots.size()) << "one per robot; the homes' rows were kept";
  EXPECT_EQ(cache.anchored(), anchored);
  EXPECT_EQ(cache.rows_computed(), rows);
  EXPECT_EQ(cache.size(), 7U);

  // The same plans through plan_mission.
  const MissionPlan cached = plan_mission(robots, u_tasks(), cache, closed_routes());
  const MissionPlan anew = plan_mission(robots, u_tasks(), site.graph_for(), closed_routes());
  ASSERT_EQ(cached.routes.size(), anew.routes.size());
  for (std::size_t r = 0; r < anew.routes.size(); ++r) {
    EXPECT_EQ(cached.routes[r].task_ids, anew.routes[r].task_ids);
    EXPECT_EQ(cached.routes[r].distance_m, anew.routes[r].distance_m);
    EXPECT_EQ(cached.routes[r].home_m, anew.routes[r].home_m);
  }
}

TEST(TaskAnchorCache, AnEditedPlanIsAnchoredAgainAndAForgottenTaskDropped) {
  const auto& site = u_site();
  const TaskAnchorCache cache(site.graph_for());
  const std::vector<PlanningRobot> robots{robot("q", PlatformKind::kGround, kInA)};
  std::vector<PlanningTask> tasks{task(1, 1.5, 5.5, PlatformKind::kGround),
                                  task(2, 12.0, 1.5, PlatformKind::kGround)};
  const GraphTravelCost before(robots, tasks, cache);
  EXPECT_GT(*before.distance_m(0, 0), 30.0) << "behind the wall";
  EXPECT_EQ(cache.anchored(), 2U);

  // Task 1's plan moves into drift A (an edit): the next ranking anchors it at its new entry.
  tasks[0] = task(1, 4.0, 1.5, PlatformKind::kGround);
  const GraphTravelCost after(robots, tasks, cache);
  expect_same_costs(after, GraphTravelCost(robots, tasks, site.graph_for()));
  EXPECT_LT(*after.distance_m(0, 0), 5.0) << "in drift A now";
  EXPECT_EQ(cache.anchored(), 3U);
  EXPECT_EQ(cache.size(), 2U);

  // The Site warms a plan when it stores it: ranking it then anchors nothing.
  const TaskGeometry& moved = *task(1, 8.0, 1.5, PlatformKind::kGround).geometry[0];
  cache.warm(1, PlatformKind::kGround, moved.entry, moved.exit);
  EXPECT_EQ(cache.anchored(), 4U);
  tasks[0] = task(1, 8.0, 1.5, PlatformKind::kGround);
  expect_same_costs(GraphTravelCost(robots, tasks, cache),
                    GraphTravelCost(robots, tasks, site.graph_for()));
  EXPECT_EQ(cache.anchored(), 4U);

  // Deleted: dropped; the costs kept by a ranking made before stay whole.
  cache.forget(1);
  EXPECT_EQ(cache.size(), 1U);
  cache.forget(1);  // no-op
  EXPECT_EQ(cache.size(), 1U);
  EXPECT_EQ(before.between_m(0, 0, 1), GraphTravelCost(robots,
                                                       {task(1, 1.5, 5.5, PlatformKind::kGround),
                                                        task(2, 12.0, 1.5, PlatformKind::kGround)},
                                                       site.graph_for())
                                           .between_m(0, 0, 1));
}

TEST(TaskAnchorCache, TwoThreadsRankingAtOnceGetTheCostsOfAnchoringAnew) {
  const auto& site = u_site();
  const TaskAnchorCache cache(site.graph_for());
  const std::vector<PlanningRobot> robots = u_robots();
  const std::vector<PlanningTask> tasks = u_tasks();
  const GraphTravelCost fresh(robots, tasks, site.graph_for());
  // Each thread ranks over the shared cache (anchoring, rows, warming and forgetting a task
  // the other does not rank) and keeps its costs; checked after both joined.
  std::vector<std::unique_ptr<GraphTravelCost>> got(2);
  const auto rank = [&](std::size_t k) {
    for (int round = 0; round < 3; ++round) {
      auto costs = std::make_unique<GraphTravelCost>(robots, tasks, cache);
      for (std::size_t r = 0; r < robots.size(); ++r) {
        for (std::size_t t = 0; t < tasks.size(); ++t) {
          for (std::size_t u = 0; u < tasks.size(); ++u) (void)costs->task_to_task(r, t, u);
        }
      }
      const auto g = geometry_at(2.0 + double(round), 1.5, PlatformKind::kGround);
      cache.warm(100 + static_cast<std::int64_t>(k), PlatformKind::kGround, g.entry, g.exit);
      cache.forget(100 + static_cast<std::int64_t>(k));
      got[k] = std::move(costs);
    }
  };
  std::thread other(rank, 1);
  rank(0);
  other.join();
  for (const auto& costs : got) expect_same_costs(*costs, fresh);
  EXPECT_EQ(cache.size(), 7U);
}

TEST(MissionPlanner, TheTaskBehindTheWallGoesToTheRobotNearestByPath) {
  const auto& site = u_site();
  // q1 in drift A 4 m from task 1 through the wall; q2 in drift B, 10.5 m from it along B.
  const std::vector<PlanningRobot> robots{robot("q1", PlatformKind::kGround, kInA),
                                          robot("q2", PlatformKind::kGround, Vec3(12, 5.5, 0))};
  const std::vector<PlanningTask> tasks{task(1, 1.5, 5.5, PlatformKind::kGround),
                                        task(2, 5.0, 1.5, PlatformKind::kGround)};
  const MissionPlan plan = plan_mission(robots, tasks, site.graph_for(), closed_routes());
  ASSERT_EQ(plan.routes.size(), 2U);
  EXPECT_EQ(ids(plan.routes[0]), (std::vector<std::int64_t>{2}));
  EXPECT_EQ(ids(plan.routes[1]), (std::vector<std::int64_t>{1}));
  EXPECT_TRUE(plan.unassigned.empty());
  EXPECT_TRUE(plan.battery_limited.empty());
}

TEST(MissionPlanner, APlatformMismatchIsNeverAssigned) {
  const auto& site = u_site();
  const std::vector<PlanningRobot> robots{robot("q", PlatformKind::kGround, kInA),
                                          robot("d", PlatformKind::kAerial, Vec3(1.5, 5.5, 1.5))};
  std::vector<PlanningTask> tasks;
  std::int64_t id = 0;
  for (double x : {3.0, 9.0, 15.0}) {
    tasks.push_back(task(++id, x, 1.5, PlatformKind::kGround));
    tasks.push_back(task(++id, x, 5.5, PlatformKind::kAerial));
    tasks.push_back(task(++id, x, 1.5, std::nullopt));
  }
  // Either platform, but only a ground plan: the drone cannot do it.
  tasks.push_back(task(++id, 6.0, 5.5, std::nullopt, true, false));
  const std::int64_t ground_plan_only = id;
  // Aerial only, with no aerial plan: nobody can.
  tasks.push_back(task(++id, 6.0, 5.5, PlatformKind::kAerial, true, false));
  const std::int64_t no_plan = id;

  for (const auto& options : {open_routes(), closed_routes()}) {
    const MissionPlan plan = plan_mission(robots, tasks, site.graph_for(), options);
    std::set<std::int64_t> seen;
    for (std::size_t r = 0; r < plan.routes.size(); ++r) {
      for (const std::int64_t t : plan.routes[r].task_ids) {
        const PlanningTask& pt = tasks[static_cast<std::size_t>(t - 1)];
        EXPECT_TRUE(!pt.platform || *pt.platform == robots[r].platform) << "task " << t;
        EXPECT_NE(pt.for_platform(robots[r].platform), nullptr) << "task " << t;
        EXPECT_TRUE(seen.insert(t).second) << "task " << t << " twice";
      }
    }
    EXPECT_TRUE(seen.contains(ground_plan_only));
    ASSERT_EQ(plan.unassigned.size(), 1U);
    EXPECT_EQ(plan.unassigned[0].task_id, no_plan);
    EXPECT_EQ(plan.unassigned[0].reason, core::UnassignedReason::kUnreachable);
    EXPECT_EQ(seen.size() + 1, tasks.size());
  }

  // Only drones: the ground tasks have no platform to go to.
  const MissionPlan drones = plan_mission({robots[1]}, tasks, site.graph_for(), closed_routes());
  for (const core::UnassignedTask& u : drones.unassigned) {
    const PlanningTask& pt = tasks[static_cast<std::size_t>(u.task_id - 1)];
    if (pt.platform == PlatformKind::kGround) {
      EXPECT_EQ(u.reason, core::UnassignedReason::kNoMatchingPlatform) << u.task_id;
    }
  }
  EXPECT_EQ(std::count_if(drones.unassigned.begin(), drones.unassigned.end(),
                          [](const core::UnassignedTask& u) {
                            return u.reason == core::UnassignedReason::kNoMatchingPlatform;
                          }),
            3);
}

// --- Endurance -----------------------------------------------------------------------------

// A drone at (x, y, 1.5) in the U, its energy for a task alone by the reference distances.
double reference_alone(const PlanningRobot& r, const PlanningTask& t) {
  const TaskGeometry& g = *t.geometry[1];
  const double m = reference().distance(r.position, g.entry) + reference().distance(g.exit, r.home);
  return r.energy.moving(m, r.speed_mps) +
         r.energy.inspection(g.length_m, g.duration_s, r.speed_mps);
}

TEST(MissionPlanner, ADroneWithTooLittleBatteryForAFarTaskGetsANearOne) {
  const auto& site = u_site();
  PlanningRobot drone = robot("d", PlatformKind::kAerial, Vec3(1.5, 1.5, 1.5));
  const PlanningTask near = task(1, 5.0, 1.5, std::nullopt);
  const PlanningTask far = task(2, 1.5, 5.5, std::nullopt);  // behind the wall
  const double e_near = reference_alone(drone, near);
  const double e_far = reference_alone(drone, far);
  ASSERT_LT(2.0 * e_near, e_far);  // the map makes the far one far
  drone.battery = drone.energy.reserve + 0.5 * (e_near + e_far);

  const MissionPlan plan = plan_mission({drone}, {near, far}, site.graph_for(), closed_routes());
  ASSERT_EQ(plan.routes.size(), 1U);
  EXPECT_EQ(ids(plan.routes[0]), (std::vector<std::int64_t>{1}));
  EXPECT_LE(plan.routes[0].energy + drone.energy.reserve, drone.battery);
  EXPECT_NEAR(plan.routes[0].energy, e_near, 0.1 * e_near);
  EXPECT_TRUE(plan.unassigned.empty());
  ASSERT_EQ(plan.battery_limited.size(), 1U);
  EXPECT_EQ(plan.battery_limited[0].task_id, 2);
  EXPECT_EQ(plan.battery_limited[0].reason, BatteryLimit::kAlone);
  EXPECT_GT(plan.battery_limited[0].energy_needed, drone.battery);
  EXPECT_EQ(to_string(plan.battery_limited[0].reason), "battery_alone");

  // With a charged quadruped beside it the far task goes to the quadruped, never the drone.
  const PlanningRobot quad = robot("q", PlatformKind::kGround, kInA);
  const MissionPlan both =
      plan_mission({drone, quad}, {near, far}, site.graph_for(), closed_routes());
  EXPECT_EQ(std::count(both.routes[0].task_ids.begin(), both.routes[0].task_ids.end(), 2), 0);
  EXPECT_EQ(std::count(both.routes[1].task_ids.begin(), both.routes[1].task_ids.end(), 2), 1);
  EXPECT_TRUE(both.battery_limited.empty());
}

TEST(MissionPlanner, ARouteIsCutAtItsFirstTaskItCannotAffordAndTheCutIsReported) {
  const auto& site = u_site();
  PlanningRobot drone = robot("d", PlatformKind::kAerial, Vec3(1.5, 1.5, 1.5));
  const PlanningTask a = task(1, 5.0, 1.5, PlatformKind::kAerial);
  const PlanningTask b = task(2, 15.0, 1.5, PlatformKind::kAerial);
  const double e_a = reference_alone(drone, a);
  const double e_b = reference_alone(drone, b);
  // Either alone, not both: the pair costs their inspections plus the drift to b and back.
  drone.battery = drone.energy.reserve + std::max(e_a, e_b) * 1.1;
  const MissionPlan plan = plan_mission({drone}, {a, b}, site.graph_for(), closed_routes());
  ASSERT_EQ(plan.routes[0].task_ids.size(), 1U);
  EXPECT_LE(plan.routes[0].energy + drone.energy.reserve, drone.battery);
  ASSERT_EQ(plan.battery_limited.size(), 1U);
  const BatteryLimitedTask& cut = plan.battery_limited[0];
  EXPECT_NE(cut.task_id, plan.routes[0].task_ids[0]);
  EXPECT_EQ(cut.reason, BatteryLimit::kRouteCut);
  EXPECT_EQ(cut.robot_id, "d");
  EXPECT_GT(cut.energy_needed, drone.battery);
  EXPECT_EQ(to_string(cut.reason), "battery_route_cut");
}

// Every route's energy recomputed leg by leg from the graphs' own distance queries (not the
// planner's cost tables), and every task accounted for exactly once, on seeded fleets.
TEST(MissionPlanner, EveryRouteIsWithinItsBatteryRecomputedLegByLeg) {
  const auto& site = u_site();
  std::map<BatteryLimit, int> limits;  // over all seeds: both kinds of left-out occur
  for (std::uint32_t seed = 1; seed <= 4; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> along(1.0, 19.0);
    // Drones just above their reserve (0.3): some aerial tasks out of reach alone.
    std::uniform_real_distribution<double> drone_charge(0.31, 0.42);
    std::uniform_real_distribution<double> quad_charge(0.25, 1.0);
    std::uniform_int_distribution<int> kind(0, 2);
    std::vector<PlanningRobot> robots;
    for (int k = 0; k < 4; ++k) {
      const bool aerial = k % 2 == 1;
      const double y = k < 2 ? 1.5 : 5.5;
      robots.push_back(robot(
          "r" + std::to_string(k), aerial ? PlatformKind::kAerial : PlatformKind::kGround,
          Vec3(along(rng), y, aerial ? 1.5 : 0.0), aerial ? drone_charge(rng) : quad_charge(rng)));
    }
    std::vector<PlanningTask> tasks;
    for (std::int64_t id = 1; id <= 24; ++id) {
      const int k = kind(rng);
      const std::optional<PlatformKind> platform =
          k == 0
              ? std::nullopt
              : std::optional<PlatformKind>(k == 1 ? PlatformKind::kGround : PlatformKind::kAerial);
      tasks.push_back(task(id, along(rng), id % 2 == 0 ? 1.5 : 5.5, platform));
    }
    const MissionPlan plan = plan_mission(robots, tasks, site.graph_for(), closed_routes());
    const MissionPlan again = plan_mission(robots, tasks, site.graph_for(), closed_routes());

    std::map<std::int64_t, int> count;
    for (std::size_t r = 0; r < robots.size(); ++r) {
      const PlanningRobot& rb = robots[r];
      const PlannedRoute& route = plan.routes[r];
      EXPECT_EQ(route.robot_id, rb.id);
      EXPECT_EQ(route.task_ids, again.routes[r].task_ids) << "not deterministic, seed " << seed;
      const mapping::PathwayGraph& g = site.graph(rb.platform);
      Vec3 at = rb.position;
      double energy = 0.0;
      for (std::size_t k = 0; k < route.task_ids.size(); ++k) {
        const PlanningTask& t = tasks[static_cast<std::size_t>(route.task_ids[k] - 1)];
        ++count[t.id];
        const TaskGeometry* geo = t.for_platform(rb.platform);
        ASSERT_NE(geo, nullptr);
        const std::vector<Vec3> to{geo->entry};
        const auto leg = g.distances_from(at, to)[0];
        ASSERT_TRUE(leg);
        EXPECT_NEAR(route.distance_m[k], *leg, 1e-6);
        energy += rb.energy.moving(*leg, rb.speed_mps) +
                  rb.energy.inspection(geo->length_m, geo->duration_s, rb.speed_mps);
        at = geo->exit;
      }
      if (!route.task_ids.empty()) {
        const std::vector<Vec3> home{rb.home};
        const auto back = g.distances_from(at, home)[0];
        ASSERT_TRUE(back);
        EXPECT_NEAR(route.home_m, *back, 1e-6);
        energy += rb.energy.moving(*back, rb.speed_mps);
      }
      EXPECT_NEAR(route.energy, energy, 1e-9);
      EXPECT_LE(energy + rb.energy.reserve, rb.battery + 1e-12)
          << rb.id << " seed " << seed << " over its battery";
    }
    for (const core::UnassignedTask& u : plan.unassigned) ++count[u.task_id];
    for (const BatteryLimitedTask& b : plan.battery_limited) {
      ++count[b.task_id];
      ++limits[b.reason];
      if (b.reason != BatteryLimit::kAlone) continue;
      // Nobody capable could afford it alone.
      const PlanningTask& t = tasks[static_cast<std::size_t>(b.task_id - 1)];
      for (const PlanningRobot& rb : robots) {
        const TaskGeometry* geo = t.for_platform(rb.platform);
        if (geo == nullptr) continue;
        const mapping::PathwayGraph& g = site.graph(rb.platform);
        const std::vector<Vec3> to{geo->entry};
        const std::vector<Vec3> home{rb.home};
        const auto there = g.distances_from(rb.position, to)[0];
        const auto back = g.distances_from(geo->exit, home)[0];
        if (!there || !back) continue;
        const double alone = rb.energy.moving(*there + *back, rb.speed_mps) +
                             rb.energy.inspection(geo->length_m, geo->duration_s, rb.speed_mps);
        EXPECT_GT(alone + rb.energy.reserve, rb.battery) << "task " << b.task_id << " " << rb.id;
      }
    }
    for (const PlanningTask& t : tasks) {
      EXPECT_EQ(count[t.id], 1) << "task " << t.id << " seed " << seed;
    }
  }
  EXPECT_GT(limits[BatteryLimit::kAlone], 0);
  EXPECT_GT(limits[BatteryLimit::kRouteCut], 0);
}

TEST(MissionPlanner, BadInputNamesTheFieldAndAMissingGraphMeansUnreachable) {
  const auto& site = u_site();
  const auto expect_bad = [&](std::vector<PlanningRobot> robots, std::vector<PlanningTask> tasks,
                              const std::string& field) {
    try {
      static_cast<void>(plan_mission(robots, tasks, site.graph_for(), closed_routes()));
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  const PlanningTask ok_task = task(1, 5.0, 1.5, std::nullopt);
  PlanningRobot r = robot("q", PlatformKind::kGround, kInA);
  r.speed_mps = 0.0;
  expect_bad({r}, {ok_task}, "speed_mps");
  r = robot("q", PlatformKind::kGround, kInA, 1.5);
  expect_bad({r}, {ok_task}, "battery");
  r = robot("q", PlatformKind::kGround, kInA);
  r.energy.reserve = -0.1;
  expect_bad({r}, {ok_task}, "reserve");
  r = robot("", PlatformKind::kGround, kInA);
  expect_bad({r}, {ok_task}, "id");
  PlanningTask t = ok_task;
  t.geometry[0]->duration_s = -1.0;
  expect_bad({robot("q", PlatformKind::kGround, kInA)}, {t}, "duration_s");
  t = ok_task;
  t.priority = std::numeric_limits<double>::infinity();
  expect_bad({robot("q", PlatformKind::kGround, kInA)}, {t}, "priority");

  // No graph for the platform: its robots reach nothing; nothing throws.
  const MissionPlan plan = plan_mission(
      {robot("q", PlatformKind::kGround, kInA)}, {ok_task}, [](PlatformKind) { return nullptr; },
      closed_routes());
  EXPECT_TRUE(plan.routes[0].task_ids.empty());
  ASSERT_EQ(plan.unassigned.size(), 1U);
  EXPECT_EQ(plan.unassigned[0].reason, core::UnassignedReason::kUnreachable);
}

}  // namespace
}  // namespace adit::server
