#include "adit/core/allocation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace adit::core {
namespace {

template <typename F>
void expect_invalid(F&& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one mentioning '" << needle << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

constexpr double kInf = std::numeric_limits<double>::infinity();

// Robots and tasks at points of a plane; travel cost = straight-line distance, with optional
// blocked robot -> task and task -> task legs.
struct PlaneWorld final : TravelCost {
  std::vector<Eigen::Vector2d> robot_at;
  std::vector<Eigen::Vector2d> task_at;
  std::set<std::pair<std::size_t, std::size_t>> blocked_entry;  // (robot, task)
  std::set<std::pair<std::size_t, std::size_t>> blocked_leg;    // (from, to)

  std::optional<double> robot_to_task(std::size_t r, std::size_t t) const override {
    if (blocked_entry.count({r, t}) != 0) return std::nullopt;
    return (robot_at[r] - task_at[t]).norm();
  }
  std::optional<double> task_to_task(std::size_t, std::size_t a, std::size_t b) const override {
    if (blocked_leg.count({a, b}) != 0) return std::nullopt;
    return (task_at[a] - task_at[b]).norm();
  }
  [[nodiscard]] MatrixTravelCost matrix() const {
    Eigen::MatrixXd entry(robot_at.size(), task_at.size());
    Eigen::MatrixXd between(task_at.size(), task_at.size());
    for (std::size_t r = 0; r < robot_at.size(); ++r) {
      for (std::size_t t = 0; t < task_at.size(); ++t) {
        entry(r, t) = robot_to_task(r, t).value_or(kInf);
      }
    }
    for (std::size_t a = 0; a < task_at.size(); ++a) {
      for (std::size_t b = 0; b < task_at.size(); ++b) {
        between(a, b) = task_to_task(0, a, b).value_or(kInf);
      }
    }
    return MatrixTravelCost(entry, between);
  }
};

// "r<index>" (built by appending: GCC 12 warns falsely on "literal" + std::string).
std::string robot_name(std::size_t r) {
  std::string name = "r";
  name += std::to_string(r);
  return name;
}

std::vector<AllocationRobot> ground_robots(std::size_t n) {
  std::vector<AllocationRobot> robots;
  for (std::size_t r = 0; r < n; ++r) robots.push_back({robot_name(r)});
  return robots;
}

std::vector<AllocationTask> plain_tasks(std::size_t n, double duration = 0.0) {
  std::vector<AllocationTask> tasks;
  for (std::size_t t = 0; t < n; ++t) {
    AllocationTask task;
    task.id = static_cast<std::int64_t>(t + 1);
    task.duration = duration;
    tasks.push_back(task);
  }
  return tasks;
}

// Robots and tasks on the x axis.
PlaneWorld line_world(const std::vector<double>& robots, const std::vector<double>& tasks) {
  PlaneWorld w;
  for (const double x : robots) w.robot_at.emplace_back(x, 0.0);
  for (const double x : tasks) w.task_at.emplace_back(x, 0.0);
  return w;
}

using Ids = std::vector<std::int64_t>;

// Every task appears at most once; assigned + unassigned = all; finish matches the costs.
void expect_consistent(const Allocation& a, const std::vector<AllocationTask>& tasks,
                       const PlaneWorld& world) {
  std::map<std::int64_t, std::size_t> index;
  for (std::size_t t = 0; t < tasks.size(); ++t) index[tasks[t].id] = t;
  std::multiset<std::int64_t> seen;
  double makespan = 0.0;
  for (std::size_t r = 0; r < a.routes.size(); ++r) {
    double cost = 0.0;
    std::optional<std::size_t> at;
    for (const std::int64_t id : a.routes[r].task_ids) {
      seen.insert(id);
      const std::size_t t = index.at(id);
      const auto leg = at ? world.task_to_task(r, *at, t) : world.robot_to_task(r, t);
      ASSERT_TRUE(leg.has_value()) << "route of " << a.routes[r].robot_id << " uses a blocked leg";
      cost += *leg + tasks[t].duration;
      at = t;
    }
    EXPECT_NEAR(a.routes[r].finish, cost, 1e-9);
    makespan = std::max(makespan, cost);
  }
  for (const auto& u : a.unassigned) seen.insert(u.task_id);
  for (const auto& t : tasks) EXPECT_EQ(seen.count(t.id), 1U) << "task " << t.id;
  EXPECT_EQ(seen.size(), tasks.size());
  EXPECT_NEAR(a.makespan, makespan, 1e-9);
}

TEST(Allocation, OneRobotTakesTheClosestTaskFirst) {
  const auto world = line_world({0.0}, {3.0, 1.0, 2.0});
  const auto tasks = plain_tasks(3);
  const Allocation a = allocate(ground_robots(1), tasks, world);
  ASSERT_EQ(a.routes.size(), 1U);
  EXPECT_EQ(a.routes[0].robot_id, "r0");
  EXPECT_EQ(a.routes[0].task_ids, (Ids{2, 3, 1}));
  EXPECT_DOUBLE_EQ(a.makespan, 3.0);
  EXPECT_TRUE(a.unassigned.empty());
  expect_consistent(a, tasks, world);
}

TEST(Allocation, EachRobotTakesItsOwnClosestTask) {
  const auto world = line_world({0.0, 10.0}, {9.0, 1.0});
  const auto tasks = plain_tasks(2);
  const Allocation a = allocate(ground_robots(2), tasks, world);
  EXPECT_EQ(a.routes[0].task_ids, (Ids{2}));
  EXPECT_EQ(a.routes[1].task_ids, (Ids{1}));
  EXPECT_DOUBLE_EQ(a.makespan, 1.0);
  EXPECT_DOUBLE_EQ(a.total_cost, 2.0);
}

TEST(Allocation, MoreRobotsThanTasksLeavesTheFarRobotsIdle) {
  // The robot at 0 sweeps all three tasks (done at 3) sooner than the one at 10 could help.
  const auto world = line_world({0.0, 10.0, 50.0}, {1.0, 2.0, 3.0});
  const auto tasks = plain_tasks(3);
  const Allocation a = allocate(ground_robots(3), tasks, world);
  EXPECT_EQ(a.routes[0].task_ids, (Ids{1, 2, 3}));
  EXPECT_TRUE(a.routes[1].task_ids.empty());
  EXPECT_TRUE(a.routes[2].task_ids.empty());
  EXPECT_DOUBLE_EQ(a.routes[1].finish, 0.0);
  EXPECT_DOUBLE_EQ(a.makespan, 3.0);
  expect_consistent(a, tasks, world);
}

TEST(Allocation, ImprovementSwapsTasksToLowerTheMakespan) {
  // Robots at 0 and 0.5, tasks at 1 and 2 taking 10 each. The construction gives the task at 1
  // to the nearer robot (0.5) and the one at 2 to the other: makespan 2 + 10 = 12. Swapping
  // them gives 11 and 11.5.
  const auto world = line_world({0.0, 0.5}, {1.0, 2.0});
  const auto tasks = plain_tasks(2, 10.0);
  AllocationOptions construction_only;
  construction_only.max_improvement_moves = 0;
  const Allocation greedy = allocate(ground_robots(2), tasks, world, construction_only);
  EXPECT_EQ(greedy.routes[0].task_ids, (Ids{2}));
  EXPECT_EQ(greedy.routes[1].task_ids, (Ids{1}));
  EXPECT_DOUBLE_EQ(greedy.makespan, 12.0);

  const Allocation improved = allocate(ground_robots(2), tasks, world);
  EXPECT_EQ(improved.routes[0].task_ids, (Ids{1}));
  EXPECT_EQ(improved.routes[1].task_ids, (Ids{2}));
  EXPECT_DOUBLE_EQ(improved.routes[0].finish, 11.0);
  EXPECT_DOUBLE_EQ(improved.makespan, 11.5);
  expect_consistent(improved, tasks, world);
}

TEST(Allocation, TheMiddleTaskGoesToTheRobotFreeFirst) {
  // Robot 0 at 0, robot 1 at 4; tasks of 6 at 1, 2 and 3. Each robot first takes its closest
  // task (1 and 3, both free at 7); the middle one is 1 away from either, the tie goes to
  // robot 0: makespan 14, the optimum (one robot must do two tasks: 1 + 6 + 1 + 6).
  const auto world = line_world({0.0, 4.0}, {1.0, 2.0, 3.0});
  const auto tasks = plain_tasks(3, 6.0);
  const Allocation a = allocate(ground_robots(2), tasks, world);
  EXPECT_EQ(a.routes[0].task_ids, (Ids{1, 2}));
  EXPECT_EQ(a.routes[1].task_ids, (Ids{3}));
  EXPECT_DOUBLE_EQ(a.makespan, 14.0);
  expect_consistent(a, tasks, world);
}

TEST(Allocation, PriorityBreaksTiesAndWeightsTheRanking) {
  // Tasks 1 (at -2) and 2 (at +2) are equally far; task 2 has the higher priority.
  auto tasks = plain_tasks(2);
  tasks[1].priority = 1.0;
  const Allocation tie = allocate(ground_robots(1), tasks, line_world({0.0}, {-2.0, 2.0}));
  EXPECT_EQ(tie.routes[0].task_ids, (Ids{2, 1}));
  const auto world = line_world({0.0}, {-2.0, 2.0, 5.0});
  tasks = plain_tasks(3);
  tasks[1].priority = 1.0;
  // Task 3 at +5 with priority 10: with a weight of 1 cost unit per priority unit it is
  // ranked first (5 - 10 < 2 - 1); by plain arrival it is last.
  tasks[2].priority = 10.0;
  AllocationOptions weighted;
  weighted.ranking = priority_weighted_ranking(1.0);
  weighted.max_improvement_moves = 0;
  EXPECT_EQ(allocate(ground_robots(1), tasks, world, weighted).routes[0].task_ids, (Ids{3, 2, 1}));
  AllocationOptions plain;
  plain.max_improvement_moves = 0;
  EXPECT_EQ(allocate(ground_robots(1), tasks, world, plain).routes[0].task_ids, (Ids{2, 3, 1}));
}

TEST(Allocation, UnreachableAndMismatchedTasksAreReportedWithTheirReason) {
  auto world = line_world({0.0, 1.0}, {1.0, 2.0, 3.0, 4.0, 5.0});
  std::vector<AllocationRobot> robots{{"quad", PlatformKind::kGround, 0b01},
                                      {"drone", PlatformKind::kAerial, 0b10}};
  auto tasks = plain_tasks(5);
  tasks[0].platform = PlatformKind::kGround;  // only the quadruped
  tasks[1].platform = PlatformKind::kAerial;
  tasks[1].required_capabilities = 0b01;   // the drone lacks bit 0
  tasks[2].required_capabilities = 0b100;  // nobody has bit 2
  world.blocked_entry = {{0, 3}, {1, 3}};  // task 4: no path for anyone
  tasks[4].platform = PlatformKind::kAerial;
  tasks[4].required_capabilities = 0b10;  // only the drone
  const Allocation a = allocate(robots, tasks, world);
  EXPECT_EQ(a.routes[0].task_ids, (Ids{1}));
  EXPECT_EQ(a.routes[1].task_ids, (Ids{5}));
  ASSERT_EQ(a.unassigned.size(), 3U);
  EXPECT_EQ(a.unassigned[0].task_id, 2);
  EXPECT_EQ(a.unassigned[0].reason, UnassignedReason::kMissingCapability);
  EXPECT_EQ(a.unassigned[1].task_id, 3);
  EXPECT_EQ(a.unassigned[1].reason, UnassignedReason::kMissingCapability);
  EXPECT_EQ(a.unassigned[2].task_id, 4);
  EXPECT_EQ(a.unassigned[2].reason, UnassignedReason::kUnreachable);
  EXPECT_EQ(to_string(UnassignedReason::kUnreachable), "unreachable");
  expect_consistent(a, tasks, world);

  // No aerial robot at all: the aerial tasks have no matching platform.
  const Allocation ground_only = allocate({robots[0]}, tasks, line_world({0.0}, {1, 2, 3, 4, 5}));
  std::map<std::int64_t, UnassignedReason> reasons;
  for (const auto& u : ground_only.unassigned) reasons[u.task_id] = u.reason;
  EXPECT_EQ(reasons.at(2), UnassignedReason::kNoMatchingPlatform);
  EXPECT_EQ(reasons.at(5), UnassignedReason::kNoMatchingPlatform);
  EXPECT_EQ(reasons.at(3), UnassignedReason::kMissingCapability);
}

TEST(Allocation, ATaskUnreachableFromEveryRouteEndIsInsertedEarlier) {
  // One robot at 0, tasks at 1 and 2; the leg 1 -> 2 is blocked, 2 -> 1 is open. Taking the
  // closest (1) first leaves 2 unreachable from there; it is put first instead.
  auto world = line_world({0.0}, {1.0, 2.0});
  world.blocked_leg = {{0, 1}};
  const auto tasks = plain_tasks(2);
  const Allocation a = allocate(ground_robots(1), tasks, world);
  EXPECT_EQ(a.routes[0].task_ids, (Ids{2, 1}));
  EXPECT_DOUBLE_EQ(a.makespan, 3.0);
  EXPECT_TRUE(a.unassigned.empty());
}

TEST(Allocation, NoRobotsOrNoTasks) {
  const auto tasks = plain_tasks(2);
  const Allocation none = allocate({}, tasks, line_world({}, {1.0, 2.0}));
  EXPECT_TRUE(none.routes.empty());
  ASSERT_EQ(none.unassigned.size(), 2U);
  EXPECT_EQ(none.unassigned[0].reason, UnassignedReason::kNoMatchingPlatform);
  const Allocation idle = allocate(ground_robots(2), {}, line_world({0.0, 1.0}, {}));
  ASSERT_EQ(idle.routes.size(), 2U);
  EXPECT_TRUE(idle.routes[0].task_ids.empty());
  EXPECT_DOUBLE_EQ(idle.makespan, 0.0);
}

struct RandomCase {
  PlaneWorld world;
  std::vector<AllocationRobot> robots;
  std::vector<AllocationTask> tasks;
};

RandomCase random_case(unsigned seed, std::size_t n_robots, std::size_t n_tasks) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 100.0);
  RandomCase c;
  for (std::size_t r = 0; r < n_robots; ++r) {
    c.world.robot_at.emplace_back(u(rng), u(rng));
    c.robots.push_back({robot_name(r), r % 3 == 2 ? PlatformKind::kAerial : PlatformKind::kGround,
                        static_cast<std::uint32_t>(rng() % 4)});
  }
  for (std::size_t t = 0; t < n_tasks; ++t) {
    c.world.task_at.emplace_back(u(rng), u(rng));
    AllocationTask task;
    task.id = static_cast<std::int64_t>(1000 + t);
    task.duration = u(rng) / 10.0;
    task.priority = static_cast<double>(rng() % 3);
    if (t % 7 == 3) task.platform = PlatformKind::kAerial;
    if (t % 5 == 1) task.required_capabilities = 0b1;
    c.tasks.push_back(task);
    if (t % 11 == 4) {
      for (std::size_t r = 0; r < n_robots; ++r) c.world.blocked_entry.insert({r, t});
    }
  }
  for (std::size_t k = 0; k < n_tasks; ++k) c.world.blocked_leg.insert({k, (k * 7 + 3) % n_tasks});
  return c;
}

TEST(Allocation, MatrixAndCallbackPathsAgreeAndStayConsistent) {
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const RandomCase c = random_case(seed, 6, 60);
    const Allocation by_callback = allocate(c.robots, c.tasks, c.world);
    const Allocation by_matrix = allocate(c.robots, c.tasks, c.world.matrix());
    expect_consistent(by_callback, c.tasks, c.world);
    ASSERT_EQ(by_callback.routes.size(), by_matrix.routes.size());
    for (std::size_t r = 0; r < by_callback.routes.size(); ++r) {
      EXPECT_EQ(by_callback.routes[r].task_ids, by_matrix.routes[r].task_ids);
    }
    EXPECT_EQ(by_callback.makespan, by_matrix.makespan);
    ASSERT_EQ(by_callback.unassigned.size(), by_matrix.unassigned.size());
    // Improvement never makes the construction worse.
    AllocationOptions construction_only;
    construction_only.max_improvement_moves = 0;
    EXPECT_LE(by_matrix.makespan,
              allocate(c.robots, c.tasks, c.world.matrix(), construction_only).makespan);
  }
}

// Exact minimum makespan by enumerating every assignment and every order.
double brute_force_makespan(const PlaneWorld& w, const std::vector<AllocationTask>& tasks,
                            std::size_t n_robots) {
  const std::size_t n = tasks.size();
  std::size_t combos = 1;
  for (std::size_t t = 0; t < n; ++t) combos *= n_robots;
  double best = kInf;
  for (std::size_t code = 0; code < combos; ++code) {
    double makespan = 0.0;
    std::size_t c = code;
    std::vector<std::vector<std::size_t>> own(n_robots);
    for (std::size_t t = 0; t < n; ++t, c /= n_robots) own[c % n_robots].push_back(t);
    for (std::size_t r = 0; r < n_robots && makespan < best; ++r) {
      double fastest = own[r].empty() ? 0.0 : kInf;
      std::sort(own[r].begin(), own[r].end());
      do {
        if (own[r].empty()) break;
        double cost = *w.robot_to_task(r, own[r][0]) + tasks[own[r][0]].duration;
        for (std::size_t k = 1; k < own[r].size(); ++k) {
          cost += *w.task_to_task(r, own[r][k - 1], own[r][k]) + tasks[own[r][k]].duration;
        }
        fastest = std::min(fastest, cost);
      } while (std::next_permutation(own[r].begin(), own[r].end()));
      makespan = std::max(makespan, fastest);
    }
    best = std::min(best, makespan);
  }
  return best;
}

TEST(Allocation, MakespanIsCloseToTheOptimumOnSmallInstances) {
  // 3 robots, 6 tasks: the construction alone is up to 30% above the optimum on these seeds,
  // the improvement moves bring every one within 5% (most to the optimum).
  AllocationOptions construction_only;
  construction_only.max_improvement_moves = 0;
  int improved_by_moves = 0;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 20.0);
    PlaneWorld w;
    for (int r = 0; r < 3; ++r) w.robot_at.emplace_back(u(rng), u(rng));
    auto tasks = plain_tasks(6);
    for (auto& t : tasks) {
      w.task_at.emplace_back(u(rng), u(rng));
      t.duration = u(rng) / 2.0;
    }
    const double optimum = brute_force_makespan(w, tasks, 3);
    const Allocation a = allocate(ground_robots(3), tasks, w);
    expect_consistent(a, tasks, w);
    EXPECT_GE(a.makespan, optimum - 1e-9);
    EXPECT_LE(a.makespan, 1.05 * optimum) << "seed " << seed;
    const double greedy = allocate(ground_robots(3), tasks, w, construction_only).makespan;
    EXPECT_LE(a.makespan, greedy);
    improved_by_moves += a.makespan < greedy - 1e-9 ? 1 : 0;
  }
  EXPECT_GE(improved_by_moves, 3);
}

TEST(Allocation, RejectsInvalidInputNamingTheField) {
  const auto world = line_world({0.0, 1.0}, {1.0, 2.0});
  const auto tasks = plain_tasks(2);
  expect_invalid([&] { (void)allocate({{""}, {"b"}}, tasks, world); }, "robot id at index 0");
  expect_invalid([&] { (void)allocate({{"a"}, {"a"}}, tasks, world); }, "'a' appears twice");
  auto bad = tasks;
  bad[1].id = bad[0].id;
  expect_invalid([&] { (void)allocate(ground_robots(2), bad, world); }, "task 1 appears twice");
  bad = tasks;
  bad[0].priority = std::numeric_limits<double>::quiet_NaN();
  expect_invalid([&] { (void)allocate(ground_robots(2), bad, world); }, "task 1 priority");
  bad = tasks;
  bad[1].duration = -1.0;
  expect_invalid([&] { (void)allocate(ground_robots(2), bad, world); }, "task 2 duration");
  AllocationOptions no_ranking;
  no_ranking.ranking = nullptr;
  expect_invalid([&] { (void)allocate(ground_robots(2), tasks, world, no_ranking); }, "ranking");
  expect_invalid([] { (void)priority_weighted_ranking(-1.0); }, "weight");

  struct NegativeCost final : TravelCost {
    std::optional<double> robot_to_task(std::size_t, std::size_t) const override { return -1.0; }
    std::optional<double> task_to_task(std::size_t, std::size_t, std::size_t) const override {
      return 1.0;
    }
  };
  expect_invalid([&] { (void)allocate(ground_robots(2), tasks, NegativeCost{}); },
                 "robot_to_task(0, 0)");
  expect_invalid([] { MatrixTravelCost(Eigen::MatrixXd::Ones(2, 3), Eigen::MatrixXd::Ones(2, 2)); },
                 "square with one row per column");
  Eigen::MatrixXd nan_between = Eigen::MatrixXd::Ones(2, 2);
  nan_between(1, 0) = std::numeric_limits<double>::quiet_NaN();
  expect_invalid([&] { MatrixTravelCost(Eigen::MatrixXd::Ones(2, 2), nan_between); },
                 "task_to_task(1, 0)");
  expect_invalid(
      [&] {
        (void)allocate(ground_robots(3), tasks,
                       MatrixTravelCost(Eigen::MatrixXd::Ones(2, 2), Eigen::MatrixXd::Ones(2, 2)));
      },
      "robots x tasks");
}

}  // namespace
}  // namespace adit::core
