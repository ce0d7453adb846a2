#include "adit/core/tour.hpp"

#include "core_test_helpers.hpp"
#include "test_support.hpp"
#include "tsplib.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace adit::core {
namespace {

using test::expect_invalid;

bool is_permutation_of_indices(const std::vector<std::size_t>& order, std::size_t n) {
  std::vector<std::size_t> sorted(order);
  std::sort(sorted.begin(), sorted.end());
  std::vector<std::size_t> expected(n);
  std::iota(expected.begin(), expected.end(), 0);
  return sorted == expected;
}

Path random_points(std::size_t n, unsigned seed, double extent = 10.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, extent);
  Path points;
  for (std::size_t i = 0; i < n; ++i) points.emplace_back(u(rng), u(rng), u(rng) * 0.2);
  return points;
}

double open_cost(const Vec3& start, const Path& points, const std::vector<std::size_t>& order) {
  double total = 0.0;
  Vec3 at = start;
  for (const std::size_t i : order) {
    total += (points[i] - at).norm();
    at = points[i];
  }
  return total;
}

// Exact optimum of an open tour from `start` by enumerating every order.
double brute_force_open(const Vec3& start, const Path& points) {
  std::vector<std::size_t> order(points.size());
  std::iota(order.begin(), order.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    best = std::min(best, open_cost(start, points, order));
  } while (std::next_permutation(order.begin(), order.end()));
  return best;
}

// Exact optimum of a closed tour (node 0 fixed first).
double brute_force_closed(const TourCostMatrix& c) {
  std::vector<std::size_t> order(c.size());
  std::iota(order.begin(), order.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    double total = c(order.back(), order.front());
    for (std::size_t k = 1; k < order.size(); ++k) total += c(order[k - 1], order[k]);
    best = std::min(best, total);
  } while (std::next_permutation(order.begin() + 1, order.end()));
  return best;
}

TourOptions deterministic_options(std::uint64_t seed = 1) {
  TourOptions o;
  o.seed = seed;
  o.time_cap_s = std::numeric_limits<double>::infinity();
  return o;
}

// ---------------------------------------------------------------------------------------------
// TSPLIB: closed tours in the TSPLIB EUC_2D metric against the published optima.

class TsplibTour : public ::testing::TestWithParam<const char*> {};

TEST_P(TsplibTour, WithinThreePercentOfTheOptimum) {
  const std::string name = GetParam();
  ADIT_REQUIRE_DATA(tsp, "tsplib/" + name + ".tsp");
  ADIT_REQUIRE_DATA(opt_tour, "tsplib/" + name + ".opt.tour");
  ADIT_REQUIRE_DATA(table, "tsplib/bestSolutions.txt");
  const auto inst = adit::test::read_tsplib(tsp);
  const auto optimum = adit::test::best_known_length(table, name);
  ASSERT_TRUE(optimum.has_value());
  // The reader and the metric reproduce the published optimum from the optimal tour.
  ASSERT_EQ(inst.closed_length(adit::test::read_tsplib_tour(opt_tour)), *optimum);

  const TourCostMatrix costs(inst.x.size(),
                             [&](std::size_t i, std::size_t j) { return inst.distance(i, j); });
  TourOptions options;
  options.seed = 7;
  const Tour tour = solve_closed_tour(costs, options);
  EXPECT_FALSE(tour.time_capped);
  ASSERT_TRUE(is_permutation_of_indices(tour.order, inst.x.size()));
  EXPECT_EQ(tour.order.front(), 0U);
  EXPECT_DOUBLE_EQ(tour.cost, inst.closed_length(tour.order));
  EXPECT_GE(tour.cost, *optimum);
  EXPECT_LE(tour.cost, 1.03 * *optimum)
      << name << " gap " << 100.0 * (tour.cost - *optimum) / *optimum << "%";
}

INSTANTIATE_TEST_SUITE_P(Instances, TsplibTour,
                         ::testing::Values("eil51", "berlin52", "st70", "kroA100", "ch150",
                                           "a280"));

// ---------------------------------------------------------------------------------------------
// Generated instances with known optima.

TEST(Tour, ShuffledPointsOnACircleAreVisitedInAngularOrder) {
  constexpr std::size_t kN = 40;
  std::vector<std::size_t> shuffle(kN);
  std::iota(shuffle.begin(), shuffle.end(), 0);
  std::shuffle(shuffle.begin(), shuffle.end(), std::mt19937(3));
  Path points(kN);  // points[i] sits at angle index shuffle[i]
  for (std::size_t i = 0; i < kN; ++i) {
    const double a = 2.0 * std::numbers::pi * static_cast<double>(shuffle[i]) / kN;
    points[i] = Vec3(5.0 * std::cos(a), 5.0 * std::sin(a), 1.0);
  }
  const Tour tour = solve_closed_tour(TourCostMatrix::euclidean(points), deterministic_options());
  const double chord = 2.0 * 5.0 * std::sin(std::numbers::pi / kN);
  EXPECT_NEAR(tour.cost, kN * chord, 1e-9);
  ASSERT_TRUE(is_permutation_of_indices(tour.order, kN));
  // Consecutive stops are neighbours on the circle.
  for (std::size_t k = 0; k < kN; ++k) {
    const std::size_t a = shuffle[tour.order[k]];
    const std::size_t b = shuffle[tour.order[(k + 1) % kN]];
    EXPECT_TRUE((a + 1) % kN == b || (b + 1) % kN == a) << "step " << k;
  }
}

TEST(Tour, OpenTourOnALineGoesToTheNearerSideFirst) {
  // Start at x = 0; stops at -1, -2 (near side) and 5, 6, 7 (far side), shuffled.
  const Path points{{6, 0, 0}, {-2, 0, 0}, {5, 0, 0}, {-1, 0, 0}, {7, 0, 0}};
  const Tour tour = plan_visiting_tour(Vec3::Zero(), points, deterministic_options());
  EXPECT_EQ(tour.order, (std::vector<std::size_t>{3, 1, 2, 0, 4}));
  EXPECT_NEAR(tour.cost, 2.0 + 9.0, 1e-12);
}

TEST(Tour, OpenTourMatchesTheBruteForceOptimum) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Path points = random_points(8, seed);
    const Vec3 start(-1.0, 5.0, 0.0);
    const Tour tour = plan_visiting_tour(start, points, deterministic_options(seed));
    ASSERT_TRUE(is_permutation_of_indices(tour.order, points.size()));
    EXPECT_NEAR(tour.cost, open_cost(start, points, tour.order), 1e-9);
    EXPECT_NEAR(tour.cost, brute_force_open(start, points), 1e-9) << "seed " << seed;
  }
}

TEST(Tour, ClosedTourMatchesTheBruteForceOptimum) {
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const TourCostMatrix costs = TourCostMatrix::euclidean(random_points(9, 100 + seed));
    const Tour tour = solve_closed_tour(costs, deterministic_options(seed));
    EXPECT_NEAR(tour.cost, brute_force_closed(costs), 1e-9) << "seed " << seed;
  }
}

TEST(Tour, EveryResultIsAValidOrderFromItsStart) {
  for (const std::size_t n : {1U, 2U, 3U, 4U, 5U, 7U, 12U, 57U, 130U}) {
    const Path points = random_points(n, static_cast<unsigned>(n));
    const TourCostMatrix costs = TourCostMatrix::euclidean(points);
    const Tour closed = solve_closed_tour(costs, deterministic_options());
    ASSERT_TRUE(is_permutation_of_indices(closed.order, n)) << "n " << n;
    EXPECT_EQ(closed.order.front(), 0U);
    const std::size_t start = n / 2;
    const Tour open = solve_open_tour(costs, start, deterministic_options());
    ASSERT_TRUE(is_permutation_of_indices(open.order, n)) << "n " << n;
    EXPECT_EQ(open.order.front(), start) << "n " << n;
    double length = 0.0;
    for (std::size_t k = 1; k < n; ++k) length += costs(open.order[k - 1], open.order[k]);
    EXPECT_NEAR(open.cost, length, 1e-9);
    // An open path is never longer than the closed tour through the same nodes.
    EXPECT_LE(open.cost, closed.cost + 1e-9) << "n " << n;
  }
}

TEST(Tour, CoincidentPointsCostNothing) {
  // Most stops at one place (zero-cost edges), two elsewhere.
  Path points(30, Vec3(1, 1, 1));
  points[4] = Vec3(5, 1, 1);
  points[17] = Vec3(6, 1, 1);
  const Tour tour = plan_visiting_tour(Vec3(1, 1, 1), points, deterministic_options());
  ASSERT_TRUE(is_permutation_of_indices(tour.order, points.size()));
  EXPECT_NEAR(tour.cost, 5.0, 1e-12);
  EXPECT_EQ(tour.order.back(), 17U);
}

TEST(Tour, SameSeedSameTourAndOtherSeedsStillValid) {
  const Path points = random_points(90, 42);
  const Vec3 start(5, 5, 0);
  const Tour a = plan_visiting_tour(start, points, deterministic_options(11));
  const Tour b = plan_visiting_tour(start, points, deterministic_options(11));
  EXPECT_EQ(a.order, b.order);
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_EQ(a.iterations, deterministic_options().max_iterations);
  for (std::uint64_t seed = 12; seed < 15; ++seed) {
    const Tour c = plan_visiting_tour(start, points, deterministic_options(seed));
    EXPECT_TRUE(is_permutation_of_indices(c.order, points.size()));
    EXPECT_NEAR(c.cost, a.cost, 0.05 * a.cost);  // a different, comparable local optimum
  }
}

TEST(Tour, TheCostCallbackDecidesTheOrder) {
  // Two close columns of stops on either side of x = 0. In Euclidean distance the best open
  // tour zig-zags between them; a wall along x = 0 that makes every crossing cost 100 extra
  // makes it clear one column and cross once.
  const auto wall = [](const Vec3& a, const Vec3& b) {
    return (a - b).norm() + ((a.x() < 0.0) != (b.x() < 0.0) ? 100.0 : 0.0);
  };
  Path points;
  for (int k = 0; k < 4; ++k) {
    points.emplace_back(-0.1, k, 0.0);
    points.emplace_back(0.1, k, 0.0);
  }
  const Vec3 start(-0.1, -1.0, 0.0);
  const auto crossings_and_cost = [&](const Tour& tour, const PointCostFn& cost) {
    int crossings = 0;
    double total = 0.0;
    Vec3 at = start;
    for (const std::size_t i : tour.order) {
      crossings += (at.x() < 0.0) != (points[i].x() < 0.0) ? 1 : 0;
      total += cost(at, points[i]);
      at = points[i];
    }
    return std::make_pair(crossings, total);
  };
  const Tour walled = plan_visiting_tour(start, points, deterministic_options(), wall);
  const auto [walled_crossings, walled_cost] = crossings_and_cost(walled, wall);
  EXPECT_EQ(walled_crossings, 1);
  EXPECT_NEAR(walled.cost, walled_cost, 1e-9);
  EXPECT_NEAR(walled.cost, 1.0 + 3.0 + 100.2 + 3.0, 1e-9);

  const Tour free = plan_visiting_tour(start, points, deterministic_options());
  const auto euclidean = [](const Vec3& a, const Vec3& b) { return (a - b).norm(); };
  const auto [free_crossings, free_cost] = crossings_and_cost(free, euclidean);
  EXPECT_GT(free_crossings, 1);
  EXPECT_NEAR(free.cost, free_cost, 1e-9);
  EXPECT_NEAR(free.cost, 4.0 + 4 * 0.2, 1e-9);
}

// The search is bounded by its trial count: with every core busy (and other solvers on other
// threads) a seed gives the very tour it gives on a quiet machine.
TEST(Tour, TheSameSeedGivesTheSameTourUnderLoad) {
  const Path points = random_points(300, 8);
  const Vec3 start(1, 2, 0);
  std::vector<Tour> quiet;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    quiet.push_back(plan_visiting_tour(start, points, TourOptions{.seed = seed}));
  }
  const adit::test::CpuHog hog;
  std::vector<Tour> loaded(quiet.size());
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < quiet.size(); ++i) {
    threads.emplace_back(
        [&, i] { loaded[i] = plan_visiting_tour(start, points, TourOptions{.seed = i + 1}); });
  }
  for (auto& t : threads) t.join();
  for (std::size_t i = 0; i < quiet.size(); ++i) {
    EXPECT_FALSE(quiet[i].time_capped);
    EXPECT_FALSE(loaded[i].time_capped);
    EXPECT_EQ(loaded[i].order, quiet[i].order) << "seed " << i + 1;
    EXPECT_EQ(loaded[i].cost, quiet[i].cost) << "seed " << i + 1;
    EXPECT_EQ(loaded[i].iterations, quiet[i].iterations);
  }
}

TEST(Tour, TheSafetyCapStillGivesAValidTourAndSaysSo) {
  const Path points = random_points(200, 5);
  TourOptions options;
  options.time_cap_s = 1e-9;
  const Tour tour = plan_visiting_tour(Vec3::Zero(), points, options);
  EXPECT_TRUE(is_permutation_of_indices(tour.order, points.size()));
  EXPECT_TRUE(tour.time_capped);
  EXPECT_LT(tour.iterations, options.max_iterations);
  EXPECT_NEAR(tour.cost, open_cost(Vec3::Zero(), points, tour.order), 1e-6);
}

TEST(Tour, RejectsInvalidInputNamingTheField) {
  const Path ok{{0, 0, 0}, {1, 0, 0}};
  expect_invalid([] { (void)plan_visiting_tour(Vec3::Zero(), {}); }, "tour points");
  expect_invalid(
      [] {
        (void)plan_visiting_tour(Vec3::Zero(),
                                 {{0, 0, 0}, {1, std::numeric_limits<double>::quiet_NaN(), 0}});
      },
      "tour points[1]");
  expect_invalid([&] { (void)plan_visiting_tour(Vec3(INFINITY, 0, 0), ok); }, "tour start");
  TourOptions zero_iterations;
  zero_iterations.max_iterations = 0;
  expect_invalid([&] { (void)plan_visiting_tour(Vec3::Zero(), ok, zero_iterations); },
                 "max_iterations");
  for (const double budget : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN()}) {
    TourOptions bad_time;
    bad_time.time_cap_s = budget;
    expect_invalid([&] { (void)plan_visiting_tour(Vec3::Zero(), ok, bad_time); }, "time_cap_s");
  }
  expect_invalid(
      [&] {
        (void)plan_visiting_tour(Vec3::Zero(), ok, {},
                                 [](const Vec3&, const Vec3&) { return -1.0; });
      },
      "tour cost(0, 1)");
  expect_invalid([] { (void)TourCostMatrix(0, [](std::size_t, std::size_t) { return 1.0; }); },
                 "size");
  expect_invalid([&] { (void)solve_open_tour(TourCostMatrix::euclidean(ok), 2); }, "start");
}

}  // namespace
}  // namespace adit::core
