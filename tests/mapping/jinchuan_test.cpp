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

  // The floor is one piece where the drifts are (an independent flood fill of the fine grid).
  // Measured at 0.5 m: 19,983 standing voxels; 4,826 of them fit the body but have no free
  // segment to any neighbour (a wall or rock within the body grown by half a sample spacing);
  // of the 15,157 others, 14,143 (93.3 %) are one piece that spans every drift of the outline,
  // the rest specks along the walls and two scan ends (without bridging the floor's holes:
  // 4,082 pieces, the largest 8.7 % of the standing voxels).
  const test::FineGrid grid(checker);
  const test::FineGrid::Pieces pieces = grid.pieces();
  std::vector<std::size_t> movable;  // fine-grid nodes with at least one edge
  for (std::size_t k = 0; k < grid.nodes().size(); ++k) {
    if (grid.degree(k) > 0) movable.push_back(k);
  }
  EXPECT_GT(pieces.sizes[0], 0.9 * static_cast<double>(movable.size()));
  EXPECT_GT(pieces.sizes[0], 0.65 * static_cast<double>(grid.nodes().size()));

  // 20 drift points drawn across the whole map (from every voxel the robot can move from), the
  // first from the largest piece. Pairs in one piece of the fine grid must be reachable over the
  // graph, and most pairs are.
  std::mt19937 rng(11);
  std::uniform_int_distribution<std::size_t> pick(0, movable.size() - 1);
  std::vector<std::size_t> cells;
  while (cells.empty() || pieces.of_node[cells[0]] != 0) cells.assign(1, movable[pick(rng)]);
  while (cells.size() < 20) cells.push_back(movable[pick(rng)]);
  std::vector<Vec3> points;
  for (const std::size_t k : cells) points.push_back(grid.nodes()[k]);
  const auto matrix = graph.distance_matrix(points, points);
  std::size_t reachable = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (std::size_t j = 0; j < points.size(); ++j) {
      if (pieces.of_node[cells[i]] == pieces.of_node[cells[j]]) {
        ASSERT_TRUE(matrix[i][j].has_value()) << "pair " << i << "-" << j << " unreachable";
      }
      ASSERT_EQ(matrix[i][j].has_value(), matrix[j][i].has_value()) << i << "-" << j;
      if (!matrix[i][j]) continue;
      ++reachable;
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
  EXPECT_GE(reachable, 320U) << "of 400 ordered pairs";
  std::vector<std::size_t> from_first;  // targets reachable from points[0]
  for (std::size_t j = 1; j < points.size(); ++j) {
    if (matrix[0][j]) from_first.push_back(j);
  }
  ASSERT_GE(from_first.size(), 15U);
  // Paths: no sample in an occupied voxel, every sample inside the derived drift space, and
  // each sample has scan points above and below it within the drift height (inside a drift,
  // never through rock beyond the scanned openings).
  std::unordered_set<std::int64_t> columns;
  const auto column_key = [](double x, double y) {
    return (static_cast<std::int64_t>(std::floor(x / 2.0)) << 32) ^
           static_cast<std::int64_t>(std::floor(y / 2.0) + (1 << 30));
  };
  for (const Vec3& p : cloud) columns.insert(column_key(p.x(), p.y()));
  for (const std::size_t i : from_first) {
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
  const PathPlanner planner(checker, PlannerOptions{.max_iterations = 100'000});
  for (std::size_t k = 0; k < 3; ++k) {
    const std::size_t j = from_first[k];
    const PlanResult r = planner.plan(points[0], points[j]);
    ASSERT_TRUE(r.ok()) << to_string(r.status) << ": " << r.reason;
    EXPECT_FALSE(checker.first_blocked_segment(r.path));
    EXPECT_GE(r.length_m, (points[j] - points[0]).norm() * (1 - 1e-6));
  }

  // Against the fine grid (5 x 5 x 5 neighbourhood): the any-angle graph is never more than 5 %
  // longer (it may be shorter: the grid zigzags over the rough floor).
  const std::vector<double> truth = grid.distances_from(cells[0]);
  std::size_t compared = 0;
  for (const std::size_t j : from_first) {
    const double t = truth[cells[j]];
    if (!std::isfinite(t)) continue;  // joined by a straight segment longer than the grid's
    ++compared;
    EXPECT_LE(*matrix[0][j], 1.05 * t) << "graph " << *matrix[0][j] << " grid " << t;
  }
  EXPECT_GE(compared, 15U);
}

}  // namespace
}  // namespace adit::mapping
