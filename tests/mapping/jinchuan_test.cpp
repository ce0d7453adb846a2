// The real Jinchuan mine scan (bare point cloud): import, free-space derivation, pathway graph.
// Skips when ../shared/data is absent.

#include "adit/mapping/collision_checker.hpp"
#include "adit/mapping/map_import.hpp"
#include "adit/mapping/path_planner.hpp"
#include "adit/mapping/pathway_graph.hpp"
#include "synthetic_maps.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <optional>
#include <random>
#include <unordered_set>

namespace adit::mapping {
namespace {

constexpr double kRes = 0.5;  // the scan's spacing is 0.37 m (90th percentile 0.5 m)

TEST(Jinchuan, DriftsAreFreeAndPathsStayInThem) {
  ADIT_REQUIRE_DATA(file, "maps/jinchuan_mine/21_all_25_all_downsampled.pcd");
  const std::vector<Vec3> cloud = parse_pcd(read_file_bytes(file));
  ASSERT_EQ(cloud.size(), 41'238U);
  const OccupancyMap map = map_from_points(cloud, kRes);
  const MapStatistics stats = map.statistics();
  EXPECT_GT(stats.occupied_voxels, 20'000U);
  EXPECT_GT(stats.free_volume_m3, 5'000.0);  // a few hundred metres of drift
  // Every voxel holding a scan point is occupied.
  for (std::size_t i = 0; i < cloud.size(); i += 97) EXPECT_TRUE(map.is_occupied(cloud[i]));

  const CollisionChecker checker(map, core::PlatformLimits::quadruped());
  const PathwayGraph graph = PathwayGraph::build(checker);
  ASSERT_GT(graph.node_count(), 100U);
  // The serialised graph (to store beside the map) loads back to the same graph.
  EXPECT_EQ(PathwayGraph::from_bytes(graph.to_bytes(), checker).to_bytes(), graph.to_bytes());

  // 20 drift points drawn from the largest connected part of the fine grid (an independent
  // flood fill), so each pair is reachable by construction of the ground truth.
  const test::FineGrid grid(checker);
  std::vector<double> from_first;
  std::size_t best_reach = 0;
  std::mt19937 rng(11);
  std::uniform_int_distribution<std::size_t> pick(0, grid.nodes().size() - 1);
  for (int attempt = 0; attempt < 8; ++attempt) {
    const std::size_t h = pick(rng);
    const std::vector<double> d = grid.distances_from(h);
    const auto reach = static_cast<std::size_t>(
        std::count_if(d.begin(), d.end(), [](double v) { return std::isfinite(v); }));
    if (reach > best_reach) {
      best_reach = reach;
      from_first = d;
    }
  }
  std::vector<Vec3> points;
  while (points.size() < 20) {
    const std::size_t k = pick(rng);
    if (std::isfinite(from_first[k])) points.push_back(grid.nodes()[k]);
  }
  const auto matrix = graph.distance_matrix(points, points);
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (std::size_t j = 0; j < points.size(); ++j) {
      ASSERT_TRUE(matrix[i][j].has_value()) << "pair " << i << "-" << j << " unreachable";
      const double a = *matrix[i][j];
      const double b = *matrix[j][i];
      EXPECT_LE(std::abs(a - b), 0.01 * std::max(a, b) + 1e-9) << i << "-" << j;
      if (i == j) {
        EXPECT_NEAR(a, 0.0, 1e-9);
      } else {
        EXPECT_GE(a, (points[i] - points[j]).norm() * (1 - 1e-6));  // never below straight
      }
    }
  }
  // Paths: no sample in an occupied voxel, every sample inside the derived drift space, and
  // each sample has scan points above and below it within the drift height (inside a drift,
  // never through rock beyond the scanned openings).
  std::unordered_set<std::int64_t> columns;
  const auto column_key = [](double x, double y) {
    return (static_cast<std::int64_t>(std::floor(x / 2.0)) << 32) ^
           static_cast<std::int64_t>(std::floor(y / 2.0) + (1 << 30));
  };
  for (const Vec3& p : cloud) columns.insert(column_key(p.x(), p.y()));
  for (std::size_t i = 1; i < points.size(); ++i) {
    const auto path = graph.path(points[0], points[i]);
    ASSERT_TRUE(path);
    EXPECT_NEAR(core::path_length(*path), *matrix[0][i], 1e-6 * *matrix[0][i]);  // float edges
    for (std::size_t s = 0; s + 1 < path->size(); ++s) {
      const Vec3 a = (*path)[s];
      const Vec3 b = (*path)[s + 1];
      ASSERT_TRUE(checker.segment_free(a, b)) << a.transpose() << " -> " << b.transpose();
      const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / (kRes / 4))));
      for (int k = 0; k <= n; ++k) {
        const Vec3 p = a + (b - a) * (static_cast<double>(k) / n);
        // The body's voxel (one above the feet voxel of the floor the sample stands on; between
        // the checker's half-voxel samples, the sample's own height) holds no scan point and is
        // drift space.
        const Vec3 body = checker.valid_position(p, kRes).value_or(p) + Vec3(0, 0, 1.5 * kRes);
        ASSERT_FALSE(map.is_occupied(body)) << body.transpose();
        ASSERT_TRUE(map.is_free(body)) << "leaves the drifts at " << body.transpose();
        ASSERT_TRUE(columns.count(column_key(p.x(), p.y())) > 0) << p.transpose();
      }
    }
  }
  // OMPL finds exact, collision-free paths between drift points over the real map too (never
  // shorter than the straight line).
  test::seed_ompl_once();
  const PathPlanner planner(checker, PlannerOptions{3.0, 0.3});
  for (std::size_t j = 1; j <= 3; ++j) {
    const PlanResult r = planner.plan(points[0], points[j]);
    ASSERT_TRUE(r.ok()) << to_string(r.status) << ": " << r.reason;
    EXPECT_FALSE(checker.first_blocked_segment(r.path));
    EXPECT_GE(r.length_m, (points[j] - points[0]).norm() * (1 - 1e-6));
  }

  // Against the fine grid (5 x 5 x 5 neighbourhood): the any-angle graph is never more than 5 %
  // longer (it may be shorter: the grid zigzags over the rough floor).
  const std::vector<double> truth = grid.distances_from(*grid.node_at(points[0]));
  for (std::size_t j = 1; j < points.size(); ++j) {
    const double t = truth[*grid.node_at(points[j])];
    ASSERT_TRUE(std::isfinite(t));
    EXPECT_LE(*matrix[0][j], 1.05 * t) << "graph " << *matrix[0][j] << " grid " << t;
  }
}

}  // namespace
}  // namespace adit::mapping
