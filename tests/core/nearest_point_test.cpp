#include "adit/core/nearest_point.hpp"

#include "core_test_helpers.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <thread>

namespace adit::core {
namespace {

using test::expect_invalid;

// The same contract, run against every implementation (parameter: its name).
class NearestPointContract : public ::testing::TestWithParam<std::string> {
 protected:
  [[nodiscard]] std::unique_ptr<NearestPointQuery> make(std::vector<Vec3> pts) const {
    if (GetParam() == "KdTree") return std::make_unique<KdTreeCloud>(std::move(pts));
    return std::make_unique<BruteForceCloud>(std::move(pts));
  }
};

TEST_P(NearestPointContract, EmptyCloudFindsNothing) {
  const auto cloud = make({});
  EXPECT_EQ(cloud->size(), 0u);
  EXPECT_FALSE(cloud->nearest(Vec3::Zero(), {}).has_value());
}

TEST_P(NearestPointContract, UnfilteredQueryReturnsTheClosestPoint) {
  const auto cloud = make({{5, 0, 0}, {0, 2, 0}, {0, 0, -3}, {1, 1, 1}});
  const auto nn = cloud->nearest(Vec3(0.1, 0.1, 0.1), {});
  ASSERT_TRUE(nn.has_value());
  EXPECT_EQ(nn->index, 3u);
  EXPECT_TRUE(nn->point.isApprox(Vec3(1, 1, 1)));
  EXPECT_NEAR(nn->distance, std::sqrt(3 * 0.81), 1e-12);
}

TEST_P(NearestPointContract, RangeConeAndGroundFiltersExcludePoints) {
  // A quadruped's camera at z = 0.6 m: floor just below, a wall 3 m ahead, a point behind.
  const auto cloud = make({{0, 0, 0}, {0, 3, 0.6}, {0, -1, 0.6}, {0, 1.0, 0.0}});
  PointFilter f;
  f.direction = Vec3(0, 1, 0);
  const Vec3 q(0, 0, 0.6);
  EXPECT_EQ(cloud->nearest(q, f)->index, 0u);  // unfiltered: the floor below, 0.6 m
  f.cone_half_angle = 34.75 * std::numbers::pi / 180.0;
  EXPECT_EQ(cloud->nearest(q, f)->index, 3u);  // the floor ahead is in the cone (31 deg)
  f.min_z = 0.15;
  const auto wall = cloud->nearest(q, f);
  ASSERT_TRUE(wall.has_value());
  EXPECT_EQ(wall->index, 1u);  // floor removed, the point behind is outside the cone
  EXPECT_NEAR(wall->distance, 3.0, 1e-12);
  f.max_range = 2.9;
  EXPECT_FALSE(cloud->nearest(q, f).has_value());
  f.max_range = 3.0;  // the range bound is inclusive
  EXPECT_TRUE(cloud->nearest(q, f).has_value());
}

TEST_P(NearestPointContract, AgreesWithAnExhaustiveScanOnRandomFilteredQueries) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  std::uniform_real_distribution<double> ang(0.05, std::numbers::pi);
  std::vector<Vec3> pts(3000);
  for (auto& p : pts) p = Vec3(u(rng), u(rng), u(rng));
  const auto cloud = make(pts);
  for (int i = 0; i < 500; ++i) {
    const Vec3 q(u(rng), u(rng), u(rng));
    PointFilter f;
    f.direction = Vec3(u(rng), u(rng), u(rng));
    f.cone_half_angle = ang(rng);
    f.max_range = 1.0 + std::abs(u(rng));
    f.min_z = u(rng);
    const auto got = cloud->nearest(q, f);
    double best = INFINITY;
    for (const auto& p : pts) {
      if (f.accepts(q, p)) best = std::min(best, (p - q).norm());
    }
    ASSERT_EQ(got.has_value(), std::isfinite(best)) << i;
    if (got) {
      EXPECT_NEAR(got->distance, best, 1e-12);
      EXPECT_TRUE(f.accepts(q, got->point));
      EXPECT_TRUE(got->point.isApprox(pts[got->index]));
    }
  }
}

TEST_P(NearestPointContract, RejectsInvalidInputNamingTheField) {
  expect_invalid([&] { (void)make({{0, 0, 0}, {1, 1, NAN}}); }, "cloud point 1");
  const auto cloud = make({{0, 0, 0}});
  expect_invalid([&] { (void)cloud->nearest(Vec3(NAN, 0, 0), {}); }, "query position");
  PointFilter f;
  f.direction = Vec3::Zero();
  expect_invalid([&] { (void)cloud->nearest(Vec3::Zero(), f); }, "direction");
  f = PointFilter{};
  f.cone_half_angle = 0.0;
  expect_invalid([&] { (void)cloud->nearest(Vec3::Zero(), f); }, "cone_half_angle");
  f = PointFilter{};
  f.max_range = -1.0;
  expect_invalid([&] { (void)cloud->nearest(Vec3::Zero(), f); }, "max_range");
  f = PointFilter{};
  f.min_z = NAN;
  expect_invalid([&] { (void)cloud->nearest(Vec3::Zero(), f); }, "min_z");
}

// The kd-tree prunes whole subtrees below the ground cut: on a floor-and-wall scene, where
// many splits fall near the cut, it must still agree with the linear scan.
TEST(KdTreeCloud, GroundPruningAgreesWithTheLinearScanOnAFloorAndWall) {
  const std::vector<Vec3> scene = test::wall_scene(1.5, -2.0, 8.0, 3.0, 0.1, 4.0);
  const KdTreeCloud tree(scene);
  const BruteForceCloud scan(scene);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> x(-3.0, 9.0);
  std::uniform_real_distribution<double> y(-3.0, 1.4);
  std::uniform_real_distribution<double> z(0.05, 2.5);
  std::uniform_real_distribution<double> cut(-0.2, 1.0);
  for (int i = 0; i < 400; ++i) {
    const Vec3 q(x(rng), y(rng), z(rng));
    PointFilter f;
    f.direction = Vec3(0, 1, -0.2 * (i % 3));
    f.cone_half_angle = 0.6;
    f.max_range = 6.0;
    f.min_z = cut(rng);
    const auto a = tree.nearest(q, f);
    const auto b = scan.nearest(q, f);
    ASSERT_EQ(a.has_value(), b.has_value()) << i;
    if (a) {
      EXPECT_NEAR(a->distance, b->distance, 1e-12) << i;
    }
  }
}

// Concurrent queries with different ground cuts do not disturb each other (the cut is per
// query thread).
TEST(KdTreeCloud, ConcurrentQueriesWithDifferentGroundCutsStayIndependent) {
  const std::vector<Vec3> scene = test::wall_scene(1.5, -2.0, 8.0, 3.0, 0.1, 4.0);
  const KdTreeCloud tree(scene);
  const BruteForceCloud scan(scene);
  const auto worker = [&](double min_z, int& mismatches) {
    PointFilter f;
    f.direction = Vec3(0, 1, -0.3);
    f.min_z = min_z;
    for (int i = 0; i < 300; ++i) {
      const Vec3 q(0.02 * i, -1.0, 1.0);
      const auto a = tree.nearest(q, f);
      const auto b = scan.nearest(q, f);
      if (a.has_value() != b.has_value() || (a && std::abs(a->distance - b->distance) > 1e-12)) {
        ++mismatches;
      }
    }
  };
  int low = 0;
  int high = 0;
  std::thread t1(worker, -1.0, std::ref(low));
  std::thread t2(worker, 0.5, std::ref(high));
  t1.join();
  t2.join();
  EXPECT_EQ(low, 0);
  EXPECT_EQ(high, 0);
}

INSTANTIATE_TEST_SUITE_P(Implementations, NearestPointContract,
                         ::testing::Values("KdTree", "BruteForce"),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param;
                         });

}  // namespace
}  // namespace adit::core
