// Collision checks, distance map, pathway graph against a fine-grid ground truth, OMPL
// planning, pose repair and change detection on a synthetic tunnel with a wall and a door.

#include "adit/mapping/collision_checker.hpp"
#include "adit/mapping/distance_map.hpp"
#include "adit/mapping/map_change.hpp"
#include "adit/mapping/path_planner.hpp"
#include "adit/mapping/pathway_graph.hpp"
#include "adit/mapping/pose_repair.hpp"
#include "synthetic_maps.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <limits>

#include <random>
#include <thread>

namespace adit::mapping {
namespace {

constexpr double kRes = 0.2;

const OccupancyMap& tunnel_map() {
  static const OccupancyMap map =
      map_from_points(test::surface_cloud(test::tunnel_with_door(), kRes / 2), kRes);
  return map;
}

core::PlatformLimits ground() { return core::PlatformLimits::quadruped(); }
core::PlatformLimits aerial() { return core::PlatformLimits::aerial(); }

// Every point at a quarter voxel along the path is a valid position (denser than the checker's
// own half-voxel step) and lies in a voxel the map knows as free.
void expect_path_clear(const core::Path& path, const CollisionChecker& checker,
                       const OccupancyMap& map) {
  ASSERT_GE(path.size(), 2U);
  const double res = map.resolution();
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const double len = (path[i + 1] - path[i]).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / (res / 4))));
    for (int k = 0; k <= n; ++k) {
      const Vec3 p = path[i] + (path[i + 1] - path[i]) * (static_cast<double>(k) / n);
      ASSERT_TRUE(checker.is_free(p)) << "segment " << i << " at " << p.transpose();
      // Ground paths run on the floor surface: the feet voxel is the one above it.
      const Vec3 body =
          checker.platform().kind == core::PlatformKind::kGround
              ? Vec3(*checker.valid_position(p + Vec3(0, 0, kRes), 2 * kRes) + Vec3(0, 0, kRes / 2))
              : p;
      ASSERT_TRUE(map.is_free(body))
          << "segment " << i << " leaves free space at " << body.transpose();
    }
  }
}

TEST(CollisionChecker, GroundBodyNeedsFloorHeadroomAndClearance) {
  const CollisionChecker c(tunnel_map(), ground());
  EXPECT_TRUE(c.is_free(Vec3(5.0, 0.0, 0.2)));     // standing on the floor (top at z = 0.2)
  EXPECT_TRUE(c.is_free(Vec3(5.0, 0.0, 0.3)));     // snapped within one voxel
  EXPECT_FALSE(c.is_free(Vec3(5.0, 0.0, 1.2)));    // in the air: no floor below
  EXPECT_FALSE(c.is_free(Vec3(5.0, 1.75, 0.2)));   // body radius 0.4 touches the side wall
  EXPECT_FALSE(c.is_free(Vec3(15.0, -1.0, 0.2)));  // inside the dividing wall
  EXPECT_TRUE(c.is_free(Vec3(15.0, 0.9, 0.2)));    // in the door
  EXPECT_FALSE(c.is_free(Vec3(5.0, 0.0, 3.4)));    // on the roof's outer face: rock, unknown
  EXPECT_TRUE(c.segment_free(Vec3(1, 0, 0.2), Vec3(14, 0, 0.2)));
  EXPECT_FALSE(c.segment_free(Vec3(14, -1, 0.2), Vec3(16, -1, 0.2)));  // through the wall
  EXPECT_EQ(c.segment_free(Vec3(14, 0.9, 0.2), Vec3(16, 0.9, 0.2)),
            c.segment_free(Vec3(16, 0.9, 0.2), Vec3(14, 0.9, 0.2)));
  const auto floor = c.valid_position(Vec3(5.0, 0.0, 1.1), 1.2);
  ASSERT_TRUE(floor);
  EXPECT_NEAR(floor->z(), 0.2, 1e-9);
  EXPECT_EQ(c.first_blocked_segment({Vec3(1, 0, 0.2), Vec3(14, -1, 0.2), Vec3(16, -1, 0.2)}),
            std::optional<std::size_t>(1));
  EXPECT_THROW(CollisionChecker(OccupancyMap(0.1), ground()), std::invalid_argument);
  core::PlatformLimits bad = ground();
  bad.radius = -1.0;
  EXPECT_THROW(CollisionChecker(tunnel_map(), bad), std::invalid_argument);
}

// A 20 x 4 x 3 m tunnel at 0.5 m whose floor is cut across by a 2 m deep pit `width_m` wide from
// x = 8: the pit is enclosed free space, so its mouth is a real hole in the scanned floor.
OccupancyMap tunnel_with_pit(double width_m) {
  const test::Openings o{Box{Vec3(0, -2, 0), Vec3(20, 2, 3)},
                         Box{Vec3(8, -2, -2), Vec3(8 + width_m, 2, 0)}};
  return map_from_points(test::surface_cloud(o, 0.25), 0.5);
}

TEST(CollisionChecker, GroundBridgesFloorHolesUpToTheGapWidth) {
  // Pit walls occupy the voxels at x = 8 and x = 8 + width: a 1 m pit leaves a hole of one
  // voxel, bridged by the legged scan-support rule (max_gap_m 0.8: one voxel at 0.5 m); a 1.5 m
  // one leaves two, not bridged (the robot would fall in) unless the rule allows 1 m.
  ASSERT_DOUBLE_EQ(GroundRule::legged().max_gap_m, 0.8);
  const CollisionChecker narrow(tunnel_with_pit(1.0), ground(), false, GroundRule::legged());
  EXPECT_EQ(narrow.max_gap(), 1);
  const double z = 0.5;  // floor top: the floor points at z = 0 fill the voxels below 0.5
  EXPECT_TRUE(narrow.is_free(Vec3(8.75, 0, z)));  // over the hole
  EXPECT_TRUE(narrow.segment_free(Vec3(3, 0, z), Vec3(17, 0, z)));
  const PathwayGraph across = PathwayGraph::build(narrow);
  const auto d = across.distances_from(Vec3(3, 0, z), std::vector<Vec3>{Vec3(17, 0, z)});
  ASSERT_TRUE(d[0]);
  EXPECT_NEAR(*d[0], 14.0, 0.1);

  const CollisionChecker wide(tunnel_with_pit(1.5), ground(), false, GroundRule::legged());
  EXPECT_TRUE(wide.is_free(Vec3(3, 0, z)));
  EXPECT_FALSE(wide.is_free(Vec3(8.75, 0, z)));
  EXPECT_FALSE(wide.segment_free(Vec3(3, 0, z), Vec3(17, 0, z)));
  const PathwayGraph cut = PathwayGraph::build(wide);
  EXPECT_FALSE(cut.distances_from(Vec3(3, 0, z), std::vector<Vec3>{Vec3(17, 0, z)})[0]);

  GroundRule long_legs = GroundRule::legged();
  long_legs.max_gap_m = 1.0;
  const CollisionChecker wide_legs(tunnel_with_pit(1.5), ground(), false, long_legs);
  EXPECT_TRUE(wide_legs.is_free(Vec3(8.75, 0, z)));
  EXPECT_TRUE(wide_legs.segment_free(Vec3(3, 0, z), Vec3(17, 0, z)));
  // A wheeled robot (0.3 m) bridges no hole at 0.5 m; the envelope model (the default) bridges
  // holes up to 3 voxels whatever the platform.
  EXPECT_TRUE(CollisionChecker(tunnel_with_pit(2.0), ground()).is_free(Vec3(9.25, 0, z)));
  EXPECT_FALSE(CollisionChecker(tunnel_with_pit(2.5), ground()).is_free(Vec3(9.75, 0, z)));
  const CollisionChecker wheels(tunnel_with_pit(1.0), ground(), false, GroundRule::wheeled());
  EXPECT_EQ(wheels.max_gap(), 0);
  EXPECT_FALSE(wheels.is_free(Vec3(8.75, 0, z)));
}

// A region checker answers exactly as the whole map's wherever it says so (floor bridging
// included), is conservative elsewhere (a region smaller than the map: `partial`), and refuses
// a bad region.
void expect_region_matches_whole(const OccupancyMap& map, const core::PlatformLimits& platform,
                                 const Box& region, bool partial = true) {
  const CollisionChecker whole(map, platform);
  const CollisionChecker local(map, platform, region);
  EXPECT_EQ(local.map_checksum(), 0U);
  const Box b = whole.bounds();
  int exact = 0;
  int inexact = 0;
  const double s = map.resolution() / 2;
  for (double x = b.min.x(); x <= b.max.x(); x += s) {
    for (double y = b.min.y(); y <= b.max.y(); y += s) {
      for (double z = b.min.z(); z <= b.max.z(); z += s) {
        const Vec3 p(x, y, z);
        EXPECT_TRUE(whole.exact_at(p));
        if (!local.exact_at(p)) {
          ++inexact;
          continue;
        }
        ++exact;
        ASSERT_EQ(local.is_free(p), whole.is_free(p)) << p.transpose();
        const auto snapped = local.snap(p);
        const auto expected = whole.snap(p);
        ASSERT_EQ(snapped.has_value(), expected.has_value()) << p.transpose();
        if (snapped) {
          ASSERT_LT((*snapped - *expected).norm(), 1e-9) << p.transpose();
        }
        const Vec3 q = p + Vec3(3 * s, s, 0);
        if (local.exact_at(q)) {
          ASSERT_EQ(local.segment_free(p, q), whole.segment_free(p, q));
        }
      }
    }
  }
  EXPECT_GT(exact, 100);
  if (partial) {
    EXPECT_GT(inexact, 100);
  } else {
    EXPECT_EQ(inexact, 0);
  }
}

TEST(CollisionChecker, RegionAnswersAsTheWholeMapWhereExact) {
  const Box region{Vec3(3, -8, -8), Vec3(15, 8, 8)};
  expect_region_matches_whole(tunnel_with_pit(2.0), ground(), region);
  expect_region_matches_whole(tunnel_map(), ground(), region);
  expect_region_matches_whole(tunnel_map(), aerial(), region);
  EXPECT_THROW(CollisionChecker(tunnel_map(), ground(), Box{Vec3(1, 1, 1), Vec3(1, 2, 2)}),
               std::invalid_argument);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(CollisionChecker(tunnel_map(), ground(), Box{Vec3(nan, 0, 0), Vec3(1, 1, 1)}),
               std::invalid_argument);
}

// Any finite region is accepted: its grid keeps only the part over the map (beyond OctoMap's
// addressable range, or the map's known voxels for a huge region, nothing is known), and the
// answers stay those of the whole map.
TEST(CollisionChecker, RegionBeyondTheMapIsClippedToIt) {
  const Box known = *tunnel_map().bounds();
  const Box huge{Vec3::Constant(-1e9), Vec3::Constant(1e9)};
  for (const auto& platform : {ground(), aerial()}) {
    const CollisionChecker local(tunnel_map(), platform, huge);
    const Box b = local.bounds();
    EXPECT_TRUE((b.min.array() >= known.min.array() - kRes).all()) << b.min.transpose();
    EXPECT_TRUE((b.max.array() <= known.max.array() + kRes).all()) << b.max.transpose();
    EXPECT_TRUE(local.exact_at(Vec3(5.0, 0.0, 1.5)));
    EXPECT_EQ(local.is_free(Vec3(5.0, 0.0, 1.5)),
              CollisionChecker(tunnel_map(), platform).is_free(Vec3(5.0, 0.0, 1.5)));
  }
  expect_region_matches_whole(tunnel_map(), ground(), huge, false);
  // Beyond the addressable range on one side only (the agent's old roof margin of 2e9 m): the
  // grid ends at the range, the region's part over the map answers as the whole map.
  const double range = kRes * 32768;
  const Box tall{Vec3(3, -8, -8), Vec3(15, 8, 2e9)};
  const CollisionChecker local(tunnel_map(), aerial(), tall);
  EXPECT_LE(local.bounds().max.z(), range + 1e-9);
  EXPECT_GT(local.bounds().max.z(), known.max.z());
  expect_region_matches_whole(tunnel_map(), aerial(), tall);
  // A region beside the map keeps one voxel layer of it: all unknown, nothing free.
  const CollisionChecker beside(tunnel_map(), aerial(), Box{Vec3(1e6, 0, 0), Vec3(1e6 + 5, 1, 1)});
  EXPECT_FALSE(beside.is_free(Vec3(1e6 + 2, 0.5, 0.5)));
  EXPECT_FALSE(beside.is_free(Vec3(5.0, 0.0, 1.5)));  // outside the region: unknown
}

TEST(CollisionChecker, AerialSphereAndUnknownPolicy) {
  const CollisionChecker c(tunnel_map(), aerial());
  EXPECT_TRUE(c.is_free(Vec3(5.0, 0.0, 1.5)));
  EXPECT_FALSE(c.is_free(Vec3(5.0, 0.0, 2.8)));  // radius 0.35 reaches the roof
  EXPECT_FALSE(c.is_free(Vec3(5.0, 0.0, 6.0)));  // unknown rock
  const CollisionChecker optimistic(tunnel_map(), aerial(), true);
  EXPECT_TRUE(optimistic.is_free(Vec3(5.0, 0.0, 6.0)));
  EXPECT_FALSE(optimistic.is_free(Vec3(5.0, 0.0, 2.8)));
}

TEST(DistanceMap, ClearanceMatchesTheGeometry) {
  const Box box{Vec3(2, -1.9, 0.3), Vec3(8, 1.9, 2.7)};
  const DistanceMap d(tunnel_map(), box, 2.0);
  // Centre line at mid-height: the nearest surface is the floor/roof or a side wall, ~1.5 m.
  const auto mid = d.distance(Vec3(5.0, 0.0, 1.5));
  ASSERT_TRUE(mid);
  EXPECT_NEAR(*mid, 1.5, kRes);
  const auto near_wall = d.distance(Vec3(5.0, 1.5, 1.5));
  ASSERT_TRUE(near_wall);
  EXPECT_NEAR(*near_wall, 0.5, kRes);
  EXPECT_FALSE(d.distance(Vec3(20, 0, 1)));  // outside the box
  EXPECT_THROW(DistanceMap(tunnel_map(), Box{Vec3(0, 0, 0), Vec3(1e4, 1e4, 1e4)}, 1.0),
               std::invalid_argument);
  EXPECT_THROW(DistanceMap(tunnel_map(), box, 0.0), std::invalid_argument);
}

// 100 random start/goal pairs: the graph's distance is within 5 % of the fine-grid shortest
// path and its path is collision-free re-checked at a quarter voxel.
void check_graph_against_fine_grid(const OccupancyMap& map, const core::PlatformLimits& platform) {
  const CollisionChecker checker(map, platform);
  const PathwayGraph graph = PathwayGraph::build(checker);
  const test::FineGrid grid(checker);
  ASSERT_GT(graph.node_count(), 10U);
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::size_t> pick(0, grid.nodes().size() - 1);
  std::size_t compared = 0;
  double worst = 0.0;
  for (int s = 0; s < 10; ++s) {
    const std::size_t source = pick(rng);
    const std::vector<double> truth = grid.distances_from(source);
    std::vector<Vec3> goals;
    std::vector<double> expected;
    for (int k = 0; k < 10; ++k) {
      const std::size_t g = pick(rng);
      goals.push_back(grid.nodes()[g]);
      expected.push_back(truth[g]);
    }
    const auto got = graph.distances_from(grid.nodes()[source], goals);
    for (std::size_t k = 0; k < goals.size(); ++k) {
      // The tunnel is connected through the door, so every pair is reachable.
      ASSERT_TRUE(std::isfinite(expected[k]));
      ASSERT_TRUE(got[k].has_value()) << "graph misses a reachable goal";
      const double err = std::abs(*got[k] - expected[k]) / std::max(expected[k], map.resolution());
      worst = std::max(worst, err);
      EXPECT_LE(err, 0.05) << "graph " << *got[k] << " m vs fine grid " << expected[k] << " m";
      const auto path = graph.path(grid.nodes()[source], goals[k]);
      ASSERT_TRUE(path);
      EXPECT_NEAR(core::path_length(*path), *got[k], 1e-6);
      expect_path_clear(*path, checker, map);
      ++compared;
    }
  }
  EXPECT_EQ(compared, 100U);
  ::testing::Test::RecordProperty("worst_relative_error", std::to_string(worst));
}

TEST(PathwayGraph, GroundDistancesMatchTheFineGrid) {
  check_graph_against_fine_grid(tunnel_map(), ground());
}
TEST(PathwayGraph, AerialDistancesMatchTheFineGrid) {
  check_graph_against_fine_grid(tunnel_map(), aerial());
}

TEST(PathwayGraph, UnreachableIsExplicitAndBytesRoundTrip) {
  const OccupancyMap closed =
      map_from_points(test::surface_cloud(test::tunnel_with_door(false), kRes / 2), kRes);
  const CollisionChecker checker(closed, ground());
  const PathwayGraph graph = PathwayGraph::build(checker);
  const std::vector<Vec3> targets{Vec3(10, 0, 0.2), Vec3(20, 0, 0.2), Vec3(5, 0, 2.5)};
  const auto d = graph.distances_from(Vec3(2, 0, 0.2), targets);
  ASSERT_EQ(d.size(), 3U);
  ASSERT_TRUE(d[0]);
  EXPECT_GE(*d[0], 8.0 - 1e-9);  // along the tunnel: never shorter than the straight line
  EXPECT_LE(*d[0], 8.0 * 1.02);
  EXPECT_FALSE(d[1]);  // behind the closed wall
  EXPECT_FALSE(d[2]);  // not a valid position (in the air)
  EXPECT_FALSE(graph.path(Vec3(2, 0, 0.2), Vec3(20, 0, 0.2)));

  const std::vector<std::uint8_t> bytes = graph.to_bytes();
  const PathwayGraph back = PathwayGraph::from_bytes(bytes, checker);
  EXPECT_EQ(back.to_bytes(), bytes);
  EXPECT_EQ(back.node_count(), graph.node_count());
  EXPECT_EQ(back.edge_count(), graph.edge_count());
  EXPECT_EQ(back.distances_from(Vec3(2, 0, 0.2), targets), d);
  std::vector<std::uint8_t> corrupt = bytes;
  corrupt[bytes.size() / 2] ^= 1;
  EXPECT_THROW(static_cast<void>(PathwayGraph::from_bytes(corrupt, checker)),
               std::invalid_argument);
  EXPECT_THROW(static_cast<void>(PathwayGraph::from_bytes(
                   std::span<const std::uint8_t>(bytes).first(bytes.size() - 9), checker)),
               std::invalid_argument);
  // Built for another map version or platform.
  const CollisionChecker other_map(tunnel_map(), ground());
  EXPECT_THROW(static_cast<void>(PathwayGraph::from_bytes(bytes, other_map)),
               std::invalid_argument);
  const CollisionChecker other_platform(closed, aerial());
  EXPECT_THROW(static_cast<void>(PathwayGraph::from_bytes(bytes, other_platform)),
               std::invalid_argument);
  // A matrix row equals a single-source call.
  const auto m = graph.distance_matrix(std::vector<Vec3>{Vec3(2, 0, 0.2)}, targets);
  EXPECT_EQ(m.at(0), d);
}

// A seeded planner draws its own samples: the same problem and seed give the same path, in
// whatever order other planners run; another seed another path.
TEST(Planner, TheSeedFixesThePath) {
  const CollisionChecker checker(tunnel_map(), ground());
  const auto plan = [&](std::uint32_t seed) {
    return PathPlanner(checker, PlannerOptions{.seed = seed})
        .plan(Vec3(3, -1, 0.2), Vec3(27, -1, 0.2));
  };
  const PlanResult a = plan(7);
  const PlanResult other = plan(8);
  const PlanResult b = plan(7);
  ASSERT_TRUE(a.ok() && b.ok() && other.ok());
  EXPECT_EQ(a.path, b.path);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_NE(a.path, other.path);
}

// The search is bounded by iterations, not time: with every core busy (and planners on other
// threads drawing at the same time) each seed gives exactly the route it gives on a quiet
// machine, including how many iterations a failing budget used.
TEST(Planner, TheRouteDoesNotDependOnTheMachinesLoad) {
  const CollisionChecker checker(tunnel_map(), ground());
  const auto plan = [&](std::uint32_t seed, std::uint64_t iterations) {
    return PathPlanner(checker, PlannerOptions{.max_iterations = iterations, .seed = seed})
        .plan(Vec3(3, -1, 0.2), Vec3(27, -1, 0.2));
  };
  std::vector<PlanResult> quiet;
  for (std::uint32_t seed = 1; seed <= 6; ++seed) quiet.push_back(plan(seed, 20'000));
  const PlanResult quiet_short = plan(3, 2);
  ASSERT_EQ(quiet_short.status, PlanStatus::kBudgetExhausted);
  const adit::test::CpuHog hog;
  std::vector<PlanResult> loaded(quiet.size());
  {
    std::vector<std::thread> threads;  // the seeds planned at once, as agents on threads do
    for (std::size_t i = 0; i < quiet.size(); ++i) {
      threads.emplace_back([&, i] { loaded[i] = plan(static_cast<std::uint32_t>(i + 1), 20'000); });
    }
    for (auto& t : threads) t.join();
  }
  for (std::size_t i = 0; i < quiet.size(); ++i) {
    ASSERT_TRUE(quiet[i].ok()) << quiet[i].reason;
    EXPECT_EQ(loaded[i].status, quiet[i].status) << "seed " << i + 1;
    EXPECT_EQ(loaded[i].path, quiet[i].path) << "seed " << i + 1;
    EXPECT_EQ(loaded[i].iterations, quiet[i].iterations) << "seed " << i + 1;
    EXPECT_FALSE(loaded[i].time_capped);
  }
  const PlanResult loaded_short = plan(3, 2);
  EXPECT_EQ(loaded_short.status, PlanStatus::kBudgetExhausted);
  EXPECT_EQ(loaded_short.iterations, quiet_short.iterations);
}

TEST(Planner, FindsAPathThroughTheDoorAndReportsFailures) {
  const CollisionChecker checker(tunnel_map(), ground());
  const PathPlanner planner(checker);
  const PlanResult r = planner.plan(Vec3(3, -1, 0.2), Vec3(27, -1, 0.2));
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_TRUE(r.reason.empty());
  EXPECT_GT(r.iterations, 0U);
  expect_path_clear(r.path, checker, tunnel_map());
  EXPECT_NEAR(r.length_m, core::path_length(r.path), 1e-9);
  EXPECT_GE(r.length_m, 24.0);
  EXPECT_EQ(planner.plan(Vec3(15, -1, 0.2), Vec3(27, -1, 0.2)).status,
            PlanStatus::kStartInCollision);
  EXPECT_EQ(planner.plan(Vec3(3, -1, 0.2), Vec3(3, -1, 2.5)).status, PlanStatus::kGoalInCollision);

  // Proven: the door is closed.
  const OccupancyMap closed =
      map_from_points(test::surface_cloud(test::tunnel_with_door(false), kRes / 2), kRes);
  const CollisionChecker closed_checker(closed, ground());
  const PlanResult none = PathPlanner(closed_checker).plan(Vec3(3, -1, 0.2), Vec3(27, -1, 0.2));
  EXPECT_EQ(none.status, PlanStatus::kUnreachable);
  EXPECT_FALSE(none.reason.empty());

  // Not proven: the budget ran out, and the reason says so (never "unreachable").
  const PlanResult rushed = PathPlanner(checker, PlannerOptions{.max_iterations = 2})
                                .plan(Vec3(3, -1, 0.2), Vec3(27, -1, 0.2));
  EXPECT_EQ(rushed.status, PlanStatus::kBudgetExhausted);
  EXPECT_EQ(rushed.iterations, 2U);
  EXPECT_FALSE(rushed.time_capped);
  EXPECT_NE(rushed.reason.find("2 iterations"), std::string::npos) << rushed.reason;
  EXPECT_NE(rushed.reason.find("not proven unreachable"), std::string::npos) << rushed.reason;
  // The wall-clock safety cap is reported as such.
  const PlanResult capped =
      PathPlanner(checker, PlannerOptions{.max_iterations = 1'000'000'000, .time_cap_s = 1e-9})
          .plan(Vec3(3, -1, 0.2), Vec3(27, -1, 0.2));
  EXPECT_EQ(capped.status, PlanStatus::kBudgetExhausted);
  EXPECT_TRUE(capped.time_capped);
  EXPECT_NE(capped.reason.find("safety cap"), std::string::npos) << capped.reason;

  adit::test::expect_invalid([&] { PathPlanner(checker, PlannerOptions{.max_iterations = 0}); },
                             "max_iterations");
  adit::test::expect_invalid([&] { PathPlanner(checker, PlannerOptions{.time_cap_s = 0.0}); },
                             "time_cap_s");
  adit::test::expect_invalid([&] { PathPlanner(checker, PlannerOptions{.seed = 0}); }, "seed");
}

// The shortcut pass is deterministic and only keeps free segments: a zig-zag through the door
// becomes shorter, with the same ends, every segment free, the same result every time.
TEST(Planner, ShortensAPathWithFreeShortcutsOnly) {
  const CollisionChecker checker(tunnel_map(), ground());
  const PlanResult r =
      PathPlanner(checker, PlannerOptions{.seed = 5}).plan(Vec3(3, -1, 0.2), Vec3(27, -1, 0.2));
  ASSERT_TRUE(r.ok()) << r.reason;
  core::Path zigzag;
  for (std::size_t i = 0; i + 1 < r.path.size(); ++i) {
    zigzag.push_back(r.path[i]);
    // A free detour point half-way (sideways where that stays free).
    const Vec3 mid = 0.5 * (r.path[i] + r.path[i + 1]);
    for (const double dy : {0.6, -0.6, 0.3, -0.3, 0.0}) {
      const Vec3 p = mid + Vec3(0, dy, 0);
      if (checker.segment_free(r.path[i], p) && checker.segment_free(p, r.path[i + 1])) {
        zigzag.push_back(p);
        break;
      }
    }
  }
  zigzag.push_back(r.path.back());
  ASSERT_FALSE(checker.first_blocked_segment(zigzag));
  const core::Path shorter = shorten_path(zigzag, checker);
  EXPECT_EQ(shorter.front(), zigzag.front());
  EXPECT_EQ(shorter.back(), zigzag.back());
  EXPECT_FALSE(checker.first_blocked_segment(shorter));
  expect_path_clear(shorter, checker, tunnel_map());
  EXPECT_LT(core::path_length(shorter), core::path_length(zigzag));
  EXPECT_LE(core::path_length(shorter), r.length_m + 1e-9);
  EXPECT_EQ(shorten_path(zigzag, checker), shorter);
  EXPECT_THROW(static_cast<void>(shorten_path({}, checker)), std::invalid_argument);
}

TEST(PoseRepair, MovesAlongTheNormalOrDropsWithAReason) {
  const CollisionChecker checker(tunnel_map(), aerial());
  // An ROI on the side wall y = -2 (normal +y into the tunnel), d_view 2 m.
  const Vec3 n(0, 1, 0);
  core::PoseSequence poses{
      {Vec3(5.0, 0.0, 1.5), 0.0},    // free: unchanged
      {Vec3(6.0, -1.8, 1.5), 0.0},   // 0.2 m from the wall: moved along +n
      {Vec3(7.0, -4.0, 1.5), 0.0},   // 2 m inside rock: beyond 0.5 d_view, dropped
      {Vec3(15.0, -1.0, 1.5), 0.0},  // inside the dividing wall: moved sideways (along x)
  };
  const RepairResult r = update_plan(poses, n, 2.0, checker);
  ASSERT_EQ(r.details.size(), 4U);
  EXPECT_EQ(r.details[0].fix, PoseFix::kUnchanged);
  EXPECT_EQ(r.details[1].fix, PoseFix::kMoved);
  EXPECT_NEAR(r.details[1].pose.position.x(), 6.0, 1e-9);  // along the normal only
  EXPECT_GT(r.details[1].pose.position.y(), -1.8);
  EXPECT_LE(r.details[1].moved_m, 1.0);
  EXPECT_EQ(r.details[2].fix, PoseFix::kDropped);
  EXPECT_FALSE(r.details[2].reason.empty());
  EXPECT_EQ(r.details[3].fix, PoseFix::kMoved);
  EXPECT_GT(std::abs(r.details[3].pose.position.x() - 15.0), 0.3);
  EXPECT_EQ(r.moved, 2U);
  EXPECT_EQ(r.dropped, 1U);
  ASSERT_EQ(r.poses.size(), 3U);
  for (const core::ViewPose& p : r.poses) EXPECT_TRUE(pose_valid(p, checker));
  EXPECT_THROW(static_cast<void>(update_plan(poses, Vec3::Zero(), 2.0, checker)),
               std::invalid_argument);
}

TEST(MapChange, FindsAnAddedBlockNotASmallHole) {
  const OccupancyMap before = tunnel_map();
  OccupancyMap after = before;
  // Added: a 1 x 1 x 1 m block on the floor (5 x 5 x 5 voxels, all free before). Its lower two
  // layers lie within the tolerance (res sqrt 3 + 3 sigma = 0.5 m) of the floor.
  after.set_box(Box{Vec3(8.0, -1.0, 0.2), Vec3(9.0, 0.0, 1.2)}, Occupancy::kOccupied);
  // A hole through the dividing wall smaller than the tolerance: no change.
  after.set_box(Box{Vec3(14.4, -2.0, 0.8), Vec3(15.6, -1.6, 1.2)}, Occupancy::kFree);
  const MapChange change = compare_maps(before, after);
  EXPECT_EQ(change.became_occupied, 75U);
  EXPECT_EQ(change.became_free, 0U);
  ASSERT_EQ(change.regions.size(), 1U);
  const ChangedRegion& added = change.regions[0];
  EXPECT_EQ(added.kind, ChangeKind::kBecameOccupied);
  EXPECT_EQ(added.voxels, 75U);
  EXPECT_NEAR(added.box.min.x(), 8.0, 1e-6);
  EXPECT_NEAR(added.box.max.x(), 9.0, 1e-6);
  EXPECT_GT(added.displacement_m, 0.5);  // more than the tolerance from the old surface
  const MapChange none = compare_maps(before, before);
  EXPECT_EQ(none.became_occupied + none.became_free, 0U);
  EXPECT_TRUE(none.regions.empty());
  EXPECT_THROW(static_cast<void>(compare_maps(before, OccupancyMap(0.1))), std::invalid_argument);
}

}  // namespace
}  // namespace adit::mapping
