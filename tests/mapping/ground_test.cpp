// The ground model (GroundRule) against synthetic truths and against an independent truth from
// the raw points of the real Jinchuan scan (ground_truth.hpp). The Jinchuan part skips when
// ../shared/data is absent.

#include "adit/mapping/collision_checker.hpp"
#include "adit/mapping/map_import.hpp"
#include "adit/mapping/path_planner.hpp"
#include "adit/mapping/pathway_graph.hpp"
#include "ground_truth.hpp"
#include "synthetic_maps.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <random>

namespace adit::mapping {
namespace {

constexpr double kRes = 0.2;

// A 20 x 4 x 4 m tunnel (floor at z = 0) as scan points, plus `extra` points inside it.
std::vector<Vec3> tunnel_cloud(const std::vector<Vec3>& extra) {
  std::vector<Vec3> cloud =
      test::surface_cloud(test::Openings{Box{Vec3(0, -2, 0), Vec3(20, 2, 4)}}, kRes / 2);
  cloud.insert(cloud.end(), extra.begin(), extra.end());
  return cloud;
}

// A horizontal square of points at height z over x in [x0, x1], y in [y0, y1].
std::vector<Vec3> sheet(double x0, double x1, double y0, double y1, double z) {
  std::vector<Vec3> out;
  for (double x = x0; x <= x1 + 1e-9; x += kRes / 2) {
    for (double y = y0; y <= y1 + 1e-9; y += kRes / 2) out.emplace_back(x, y, z);
  }
  return out;
}

TEST(Ground, AFloatingSlabInADriftIsNotFloor) {
  // Points 1.5 m up over a 2 x 2 m square (a sparse return, a hanging duct): drift air under
  // them down to the floor, so not floor; the floor under the slab still carries the body.
  const OccupancyMap map = map_from_points(tunnel_cloud(sheet(8, 10, -1, 1, 1.5)), kRes);
  const CollisionChecker c(map, core::PlatformLimits::quadruped(), false, GroundRule::legged());
  EXPECT_FALSE(c.is_free(Vec3(9, 0, 1.6)));  // on the slab's top face
  EXPECT_TRUE(c.is_free(Vec3(9, 0, 0.2)));   // on the floor under it (0.7 m body fits)
  const auto drop = c.valid_position(Vec3(9, 0, 2.2), 2.5);
  ASSERT_TRUE(drop);
  EXPECT_NEAR(drop->z(), 0.2, 1e-9);  // through the slab to the floor
  for (const Vec3& p : c.valid_positions()) EXPECT_LT(p.z(), 0.5) << p.transpose();
  // A surface 1.5 m over the floor in one column reads as a ghost layer of the slab's area.
  const std::vector<GhostLayer> ghosts = c.ghost_floor_layers();
  ASSERT_EQ(ghosts.size(), 1U);
  EXPECT_NEAR(ghosts[0].separation_m, 1.4, kRes + 1e-9);
}

TEST(Ground, TwoFloorLayersAMetreApartAreReportedAsAGhostLayer) {
  // A misregistered second copy of the floor 1 m up over x in [5, 10].
  const OccupancyMap map = map_from_points(tunnel_cloud(sheet(5, 10, -2, 2, 1.0)), kRes);
  const CollisionChecker c(map, core::PlatformLimits::quadruped(), false, GroundRule::legged());
  const std::vector<GhostLayer> ghosts = c.ghost_floor_layers();
  ASSERT_EQ(ghosts.size(), 1U);
  EXPECT_NEAR(ghosts[0].separation_m, 1.0, kRes + 1e-9);
  EXPECT_GE(ghosts[0].area_m2, 0.7 * 5 * 4);  // its columns inside the walls
  EXPECT_LE(ghosts[0].area_m2, 1.2 * 5 * 4);
  EXPECT_LE(ghosts[0].region.min.x(), 5.2);
  EXPECT_GE(ghosts[0].region.max.x(), 9.8);
  EXPECT_FALSE(c.is_free(Vec3(7, 0, 1.2)));  // not on the upper copy
  EXPECT_TRUE(c.is_free(Vec3(7, 0, 0.2)));   // on the floor under it
  const PathwayGraph g = PathwayGraph::build(c);
  EXPECT_EQ(g.report().ghost_layers, 1U);
  EXPECT_NEAR(g.report().ghost_area_m2, ghosts[0].area_m2, 1e-9);
  EXPECT_EQ(g.report().pieces, 1U);
  EXPECT_EQ(g.report().largest_piece, g.node_count());

  const CollisionChecker clean(map_from_points(tunnel_cloud({}), kRes),
                               core::PlatformLimits::quadruped(), false, GroundRule::legged());
  // The envelope model (the default) reports no ghost layer.
  EXPECT_TRUE(
      CollisionChecker(map, core::PlatformLimits::quadruped()).ghost_floor_layers().empty());
  EXPECT_TRUE(clean.ghost_floor_layers().empty());
}

TEST(Ground, RulesAreValidatedAndStepAndSlopeBound) {
  GroundRule r = GroundRule::legged();
  r.max_slope_deg = 90;
  EXPECT_THROW(r.validate(), std::invalid_argument);
  r = GroundRule{};
  r.max_step_m = 0;
  EXPECT_THROW(r.validate(), std::invalid_argument);
  r = GroundRule{};
  r.max_gap_m = -1;
  EXPECT_THROW(CollisionChecker(map_from_points(tunnel_cloud({}), kRes),
                                core::PlatformLimits::quadruped(), false, r),
               std::invalid_argument);
  // A 0.6 m step up in the floor (x = 10): legged and wheeled robots stop at it.
  const test::Openings o{Box{Vec3(0, -2, 0), Vec3(10, 2, 4)},
                         Box{Vec3(10, -2, 0.6), Vec3(20, 2, 4)}};
  const OccupancyMap map = map_from_points(test::surface_cloud(o, kRes / 2), kRes);
  for (const GroundRule& rule : {GroundRule::legged(), GroundRule::wheeled()}) {
    const CollisionChecker c(map, core::PlatformLimits::quadruped(), false, rule);
    EXPECT_TRUE(c.is_free(Vec3(5, 0, 0.2)));
    EXPECT_TRUE(c.is_free(Vec3(15, 0, 0.8)));
    EXPECT_FALSE(c.segment_free(Vec3(5, 0, 0.2), Vec3(15, 0, 0.8)));
  }
}

// Figures of one ground model's graph against the truth.
struct TruthFigures {
  double high_positions{0.0};  ///< share of valid positions over 0.5 m above the scan
  double high_samples{0.0};    ///< share of route samples over 0.5 m above the scan
};

// The graph of the real scan against the truth from its raw points, at one resolution.
void check_against_truth(const std::vector<Vec3>& cloud, const OccupancyMap& map,
                         const GroundRule& rule, TruthFigures& out) {
  const double res = map.resolution();
  const CollisionChecker checker(map, core::PlatformLimits::quadruped(), false, rule);
  const PathwayGraph graph = PathwayGraph::build(checker);
  const GraphReport& report = graph.report();
  const test::GroundTruth truth(cloud);
  const auto [label, sizes] = truth.pieces();
  std::cout << (rule.scan_support ? "scan support" : "envelope") << ", res " << res
            << ": positions " << report.positions << ", nodes " << report.nodes << ", pieces "
            << report.pieces << ", largest " << report.largest_piece << " ("
            << 100.0 * report.largest_piece / report.nodes << " %), ghost layers "
            << report.ghost_layers << " (" << report.ghost_area_m2 << " m^2); truth cells "
            << truth.cells().size() << ", pieces " << sizes.size() << ", largest " << sizes[0]
            << "\n";

  // Every valid position stands on the scan: no more than 0.5 m over the lowest scan point
  // within 0.5 m (looking 3 m down).
  std::size_t high = 0;
  std::size_t very_high = 0;  // over 1.5 m, the measure
  std::size_t unsupported = 0;
  const std::vector<Vec3> positions = checker.valid_positions();
  for (const Vec3& p : positions) {
    const auto h = truth.height_over_scan(p, 0.5, 3.0, 0.3);
    if (!h) {
      ++unsupported;
    } else if (*h > 0.5) {
      ++high;
      very_high += *h > 1.5 ? 1 : 0;
    }
  }
  std::cout << "  positions over 0.5 m above the scan: " << high << " (over 1.5 m: " << very_high
            << "), without a scan point " << unsupported << " of " << positions.size() << "\n";

  // Seeded pairs of truth cells of the largest truth piece.
  std::mt19937 rng(7);
  std::vector<std::uint32_t> biggest;
  for (std::uint32_t k = 0; k < label.size(); ++k) {
    if (label[k] == 0) biggest.push_back(k);
  }
  std::uniform_int_distribution<std::size_t> pick(0, biggest.size() - 1);
  std::vector<std::uint32_t> cells;
  std::vector<Vec3> points;
  while (cells.size() < 24) {
    const std::uint32_t c = biggest[pick(rng)];
    cells.push_back(c);
    points.push_back(truth.position(c) + Vec3(0, 0, 0.3));
  }
  const auto matrix = graph.distance_matrix(points, points);
  std::size_t anchored = 0;
  for (const Vec3& p : points) anchored += graph.anchor(p).has_value() ? 1 : 0;
  std::size_t pairs = 0;
  std::size_t unreachable = 0;
  std::vector<double> ratios;
  std::size_t samples_high = 0;
  std::size_t samples = 0;
  std::size_t routes = 0;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const std::vector<double> d = truth.distances_from(cells[i]);
    for (std::size_t j = i + 1; j < cells.size(); ++j) {
      if (!std::isfinite(d[cells[j]]) || d[cells[j]] < 5.0) continue;
      ++pairs;
      if (!matrix[i][j]) {
        ++unreachable;
        continue;
      }
      ratios.push_back(*matrix[i][j] / d[cells[j]]);
      if (routes >= 20) continue;
      ++routes;
      const auto path = graph.path(points[i], points[j]);
      ASSERT_TRUE(path);
      for (std::size_t s = 0; s + 1 < path->size(); ++s) {
        const Vec3 a = (*path)[s];
        const Vec3 b = (*path)[s + 1];
        const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / (res / 4))));
        for (int k = 0; k <= n; ++k) {
          const Vec3 p = a + (b - a) * (static_cast<double>(k) / n);
          const auto h = truth.height_over_scan(p, 0.5, 3.0, 0.3);
          ++samples;
          if (h && *h > 0.5) ++samples_high;
        }
      }
    }
  }
  std::sort(ratios.begin(), ratios.end());
  std::cout << "  truth pairs " << pairs << " (points anchored " << anchored << " of "
            << points.size() << "), unreachable for the graph " << unreachable;
  if (!ratios.empty()) {
    std::cout << ", graph / truth median " << ratios[ratios.size() / 2] << " max " << ratios.back();
  }
  std::cout << ", route samples over 0.5 m above the scan " << samples_high << " (" << routes
            << " routes)\n";
  out.high_positions = static_cast<double>(high) / static_cast<double>(positions.size());
  out.high_samples =
      static_cast<double>(samples_high) / static_cast<double>(std::max<std::size_t>(1, samples));
}

// Both ground models at one resolution: the scan-support model stands on the scan more often
// than the envelope model (the figures, printed, are in shared/mapping/README.md).
void compare_models(double res) {
  ADIT_REQUIRE_DATA(file, "maps/jinchuan_mine/21_all_25_all_downsampled.pcd");
  const std::vector<Vec3> cloud = parse_pcd(read_file_bytes(file));
  const OccupancyMap map = map_from_points(cloud, res);
  TruthFigures envelope;
  TruthFigures scan;
  check_against_truth(cloud, map, GroundRule{}, envelope);
  check_against_truth(cloud, map, GroundRule::legged(), scan);
  EXPECT_LT(scan.high_positions, envelope.high_positions);
  EXPECT_LT(scan.high_samples, envelope.high_samples);
}

TEST(GroundJinchuan, AgainstTheTruthAt05) { compare_models(0.5); }
TEST(GroundJinchuan, AgainstTheTruthAt03) { compare_models(0.3); }

}  // namespace
}  // namespace adit::mapping
