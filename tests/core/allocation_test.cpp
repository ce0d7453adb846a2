#include "adit/core/allocation.hpp"

#include "core_test_helpers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace adit::core {
namespace {

using test::expect_invalid;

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

// The ranked construction alone: no moves, no search, no exact solver.
AllocationOptions construction_only() {
  AllocationOptions options;
  options.max_improvement_moves = 0;
  options.search_iterations = 0;
  options.exact_work_limit = 0;
  return options;
}

// The heuristic alone (construction, moves, search), with this many search iterations.
AllocationOptions heuristic(std::size_t iterations, std::uint64_t seed = 1) {
  AllocationOptions options;
  options.exact_work_limit = 0;
  options.search_iterations = iterations;
  options.seed = seed;
  return options;
}

// Every task appears at most once; assigned + unassigned = all; finish matches the costs.
void expect_consistent(const Allocation& a, const std::vector<AllocationTask>& tasks,
                       const PlaneWorld& world, RouteEnd end = RouteEnd::kOpen,
                       const std::vector<AllocationRobot>* robots = nullptr) {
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
      if (robots != nullptr) {
        const AllocationRobot& robot = (*robots)[r];
        EXPECT_TRUE(!tasks[t].platform || *tasks[t].platform == robot.platform) << "task " << id;
        EXPECT_EQ(robot.capabilities & tasks[t].required_capabilities,
                  tasks[t].required_capabilities)
            << "task " << id;
      }
    }
    if (at && end == RouteEnd::kClosed) cost += *world.task_to_home(r, *at);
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
  const Allocation greedy = allocate(ground_robots(2), tasks, world, construction_only());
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
  AllocationOptions weighted = construction_only();
  weighted.ranking = priority_weighted_ranking(1.0);
  EXPECT_EQ(allocate(ground_robots(1), tasks, world, weighted).routes[0].task_ids, (Ids{3, 2, 1}));
  EXPECT_EQ(allocate(ground_robots(1), tasks, world, construction_only()).routes[0].task_ids,
            (Ids{2, 3, 1}));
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
    const Allocation by_callback = allocate(c.robots, c.tasks, c.world, heuristic(1000, seed));
    const Allocation by_matrix =
        allocate(c.robots, c.tasks, c.world.matrix(), heuristic(1000, seed));
    expect_consistent(by_callback, c.tasks, c.world, RouteEnd::kOpen, &c.robots);
    ASSERT_EQ(by_callback.routes.size(), by_matrix.routes.size());
    for (std::size_t r = 0; r < by_callback.routes.size(); ++r) {
      EXPECT_EQ(by_callback.routes[r].task_ids, by_matrix.routes[r].task_ids);
    }
    EXPECT_EQ(by_callback.makespan, by_matrix.makespan);
    ASSERT_EQ(by_callback.unassigned.size(), by_matrix.unassigned.size());
    // Improvement never makes the construction worse.
    EXPECT_LE(by_matrix.makespan,
              allocate(c.robots, c.tasks, c.world.matrix(), construction_only()).makespan);
  }
}

// The exact optimum by enumerating every assignment and every order: route value = cost
// (closed: home included) + weight x sum of max(priority, 0) x arrival time.
double brute_force(const PlaneWorld& w, const std::vector<AllocationTask>& tasks,
                   std::size_t n_robots, const AllocationOptions& options) {
  const std::size_t n = tasks.size();
  std::size_t combos = 1;
  for (std::size_t t = 0; t < n; ++t) combos *= n_robots;
  double best = kInf;
  for (std::size_t code = 0; code < combos; ++code) {
    double objective = 0.0;
    std::size_t c = code;
    std::vector<std::vector<std::size_t>> own(n_robots);
    for (std::size_t t = 0; t < n; ++t, c /= n_robots) own[c % n_robots].push_back(t);
    for (std::size_t r = 0; r < n_robots; ++r) {
      double fastest = own[r].empty() ? 0.0 : kInf;
      do {
        if (own[r].empty()) break;
        double time = 0.0;
        double weighted = 0.0;
        for (std::size_t k = 0; k < own[r].size(); ++k) {
          const std::size_t t = own[r][k];
          time += k == 0 ? *w.robot_to_task(r, t) : *w.task_to_task(r, own[r][k - 1], t);
          weighted += options.priority_weight * std::max(tasks[t].priority, 0.0) * time;
          time += tasks[t].duration;
        }
        if (options.route_end == RouteEnd::kClosed) time += *w.task_to_home(r, own[r].back());
        fastest = std::min(fastest, time + weighted);
      } while (std::next_permutation(own[r].begin(), own[r].end()));
      objective = options.objective == AllocationObjective::kMakespan ? std::max(objective, fastest)
                                                                      : objective + fastest;
    }
    best = std::min(best, objective);
  }
  return best;
}

// Robots and tasks uniform in a 20 x 20 square, tasks of 0-10 with priorities 0-2.
RandomCase euclidean_case(unsigned seed, std::size_t n_robots, std::size_t n_tasks) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 20.0);
  RandomCase c;
  for (std::size_t r = 0; r < n_robots; ++r) c.world.robot_at.emplace_back(u(rng), u(rng));
  c.robots = ground_robots(n_robots);
  c.tasks = plain_tasks(n_tasks);
  for (auto& t : c.tasks) {
    c.world.task_at.emplace_back(u(rng), u(rng));
    t.duration = u(rng) / 2.0;
    t.priority = static_cast<double>(rng() % 3);
  }
  return c;
}

TEST(Allocation, TheExactSolverMatchesBruteForceForEachObjective) {
  // Every objective, route end and a priority weight, on tiny instances: the exact path's
  // objective is the enumerated optimum, and it reports it optimal.
  int cases = 0;
  for (const auto objective : {AllocationObjective::kMakespan, AllocationObjective::kTotal}) {
    for (const auto end : {RouteEnd::kOpen, RouteEnd::kClosed}) {
      for (const double weight : {0.0, 0.5}) {
        for (unsigned seed = 1; seed <= 6; ++seed) {
          const std::size_t robots = 2 + seed % 2;
          const RandomCase c = euclidean_case(seed, robots, 5);
          AllocationOptions options;
          options.objective = objective;
          options.route_end = end;
          options.priority_weight = weight;
          const Allocation a = allocate(c.robots, c.tasks, c.world.matrix(), options);
          ASSERT_TRUE(a.optimal);
          expect_consistent(a, c.tasks, c.world, end);
          EXPECT_NEAR(a.objective, brute_force(c.world, c.tasks, robots, options), 1e-9)
              << "seed " << seed << " weight " << weight;
          ++cases;
        }
      }
    }
  }
  EXPECT_EQ(cases, 48);
}

TEST(Allocation, TheHeuristicIsCloseToTheExactOptimum) {
  // 240 random instances of four sizes; the exact solver is the oracle. Before issue 16 the
  // heuristic (construction + relocate / swap) was 2-8% off on average and up to 44% at worst
  // on such instances; the search with a small budget (1,000 iterations) is checked here, the
  // default budget in bench_tour_allocation.
  const std::pair<std::size_t, std::size_t> sizes[] = {{2, 6}, {3, 8}, {3, 10}, {4, 12}};
  double sum = 0.0;
  double worst = 0.0;
  int optimal = 0;
  int n = 0;
  for (const auto& [robots, tasks] : sizes) {
    for (unsigned seed = 1; seed <= 60; ++seed) {
      RandomCase c = euclidean_case(seed * 7919U + static_cast<unsigned>(tasks), robots, tasks);
      for (auto& t : c.tasks) t.priority = 0.0;
      const MatrixTravelCost costs = c.world.matrix();
      const Allocation exact = allocate(c.robots, c.tasks, costs);
      ASSERT_TRUE(exact.optimal);
      const Allocation found = allocate(c.robots, c.tasks, costs, heuristic(1000));
      EXPECT_FALSE(found.optimal);
      expect_consistent(found, c.tasks, c.world);
      EXPECT_GE(found.makespan, exact.makespan - 1e-9);
      const double gap = (found.makespan - exact.makespan) / exact.makespan;
      sum += gap;
      worst = std::max(worst, gap);
      optimal += gap < 1e-9 ? 1 : 0;
      ++n;
    }
  }
  EXPECT_EQ(n, 240);
  EXPECT_LE(sum / n, 0.01) << "mean gap";
  EXPECT_LE(worst, 0.08) << "worst gap";
  EXPECT_GE(optimal, 190);
}

TEST(Allocation, TheSearchIsDeterministicUnderLoad) {
  // Same seed, same answer, also while every core is kept busy: the budget is work, not time.
  const RandomCase c = random_case(3, 6, 40);
  const MatrixTravelCost costs = c.world.matrix();
  const Allocation quiet = allocate(c.robots, c.tasks, costs, heuristic(2000, 7));
  std::atomic<bool> stop{false};
  std::vector<std::thread> hogs;
  const unsigned n_hogs = std::max(2U, std::thread::hardware_concurrency());
  for (unsigned i = 0; i < n_hogs; ++i) {
    hogs.emplace_back([&stop] {
      volatile std::uint64_t x = 0;
      while (!stop.load(std::memory_order_relaxed)) x = x + 1;
    });
  }
  const Allocation loaded = allocate(c.robots, c.tasks, costs, heuristic(2000, 7));
  stop = true;
  for (auto& h : hogs) h.join();
  ASSERT_EQ(quiet.routes.size(), loaded.routes.size());
  for (std::size_t r = 0; r < quiet.routes.size(); ++r) {
    EXPECT_EQ(quiet.routes[r].task_ids, loaded.routes[r].task_ids);
  }
  EXPECT_EQ(quiet.makespan, loaded.makespan);
  expect_consistent(loaded, c.tasks, c.world, RouteEnd::kOpen, &c.robots);
  // The search does better than the moves alone here.
  EXPECT_LT(quiet.makespan, allocate(c.robots, c.tasks, costs, heuristic(0)).makespan);
}

TEST(Allocation, ClosedRoutesCountTheWayHome) {
  // Task 1 is 1 from robot 0 but 100 back; robot 1 is 2 away both ways.
  Eigen::MatrixXd entry(2, 1);
  entry << 1.0, 2.0;
  Eigen::MatrixXd home(2, 1);
  home << 100.0, 2.0;
  const MatrixTravelCost costs(entry, Eigen::MatrixXd::Zero(1, 1), home);
  const auto tasks = plain_tasks(1, 1.0);
  const Allocation open = allocate(ground_robots(2), tasks, costs);
  EXPECT_EQ(open.routes[0].task_ids, (Ids{1}));
  EXPECT_DOUBLE_EQ(open.makespan, 2.0);
  AllocationOptions closed;
  closed.route_end = RouteEnd::kClosed;
  const Allocation back = allocate(ground_robots(2), tasks, costs, closed);
  EXPECT_EQ(back.routes[1].task_ids, (Ids{1}));
  EXPECT_DOUBLE_EQ(back.makespan, 5.0);
  EXPECT_TRUE(back.optimal);
  // The default cost home is the entry cost (paths the same both ways).
  const auto world = line_world({0.0}, {2.0, 3.0});
  const Allocation tour = allocate(ground_robots(1), plain_tasks(2), world, closed);
  EXPECT_DOUBLE_EQ(tour.makespan, 6.0);
  expect_consistent(tour, plain_tasks(2), world, RouteEnd::kClosed);
}

TEST(Allocation, TotalTravelAndMakespanChooseDifferently) {
  // Robots at 0 and 5, tasks of 10 at 1 and 2. Makespan: one each (11 and 13); total: robot 0
  // does both (22 against 24).
  const auto world = line_world({0.0, 5.0}, {1.0, 2.0});
  const auto tasks = plain_tasks(2, 10.0);
  const Allocation minmax = allocate(ground_robots(2), tasks, world);
  EXPECT_DOUBLE_EQ(minmax.makespan, 13.0);
  EXPECT_DOUBLE_EQ(minmax.total_cost, 24.0);
  AllocationOptions total;
  total.objective = AllocationObjective::kTotal;
  for (const std::size_t limit : {std::size_t{5'000'000}, std::size_t{0}}) {  // exact, heuristic
    total.exact_work_limit = limit;
    const Allocation sum = allocate(ground_robots(2), tasks, world, total);
    EXPECT_EQ(sum.routes[0].task_ids, (Ids{1, 2}));
    EXPECT_DOUBLE_EQ(sum.total_cost, 22.0);
    EXPECT_DOUBLE_EQ(sum.objective, 22.0);
  }
}

TEST(Allocation, PriorityWeightPullsUrgentTasksEarlier) {
  // One robot at 0; task 1 at -1 (priority 0), task 2 at +2 (priority 10). Unweighted: -1
  // first (cost 4). Weight 1: 2 first, cost 5 + 10 x arrival 2 = 25 (the other order: 4 +
  // 10 x 4 = 44).
  const auto world = line_world({0.0}, {-1.0, 2.0});
  auto tasks = plain_tasks(2);
  tasks[1].priority = 10.0;
  EXPECT_EQ(allocate(ground_robots(1), tasks, world).routes[0].task_ids, (Ids{1, 2}));
  AllocationOptions weighted;
  weighted.priority_weight = 1.0;
  for (const std::size_t limit : {std::size_t{5'000'000}, std::size_t{0}}) {  // exact, heuristic
    weighted.exact_work_limit = limit;
    const Allocation a = allocate(ground_robots(1), tasks, world, weighted);
    EXPECT_EQ(a.routes[0].task_ids, (Ids{2, 1}));
    EXPECT_DOUBLE_EQ(a.makespan, 5.0);
    EXPECT_DOUBLE_EQ(a.objective, 25.0);
  }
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
  AllocationOptions negative_weight;
  negative_weight.priority_weight = -1.0;
  expect_invalid([&] { (void)allocate(ground_robots(2), tasks, world, negative_weight); },
                 "priority_weight must be >= 0");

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
  expect_invalid(
      [] {
        MatrixTravelCost(Eigen::MatrixXd::Ones(2, 2), Eigen::MatrixXd::Ones(2, 2),
                         Eigen::MatrixXd::Ones(1, 2));
      },
      "task_to_home must be the shape of robot_to_task");
}

}  // namespace
}  // namespace adit::core
