// Driver: a ground model's pathway graph on the Jinchuan merge against the independent truth
// from its raw points (ground_truth.hpp), with issue 15's bars for items 1-2. Longer than a test
// (a 0.2 m run takes 20-30 s on 2 cores), so not a ctest.
//
//   build/tests/bench/ground_report RES MODEL [UNKNOWN] [POINTS]
//
// RES: resolution, m (0.2, 0.3, 0.5); MODEL: envelope | legged | wheeled (GroundRule{},
// GroundRule::legged(), GroundRule::wheeled()); UNKNOWN: 1 to build the checker with
// unknown_is_free (default 0, as the Site does); POINTS: seeded truth cells of the truth's
// largest piece (default 24, pairs >= 5 m apart). Data: ADIT_DATA_DIR or ../shared/data.

#include "adit/mapping/collision_checker.hpp"
#include "adit/mapping/map_import.hpp"
#include "adit/mapping/pathway_graph.hpp"
#include "ground_truth.hpp"
#include "test_support.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <random>
#include <string>

namespace {

using adit::core::Vec3;
using namespace adit::mapping;

const char* met(bool ok) { return ok ? "met" : "NOT met"; }

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: ground_report RES envelope|legged|wheeled [UNKNOWN 0|1] [POINTS]\n";
    return 2;
  }
  const double res = std::stod(argv[1]);
  const std::string model = argv[2];
  if (model != "envelope" && model != "legged" && model != "wheeled") {
    std::cerr << "ground_report: MODEL must be envelope, legged or wheeled, not '" << model
              << "'\n";
    return 2;
  }
  const GroundRule rule = model == "envelope" ? GroundRule{}
                          : model == "legged" ? GroundRule::legged()
                                              : GroundRule::wheeled();
  const bool unknown_free = argc > 3 && std::string(argv[3]) == "1";
  const std::size_t n_points = argc > 4 ? std::stoul(argv[4]) : 24;
  const auto file = adit::test::data_file("maps/jinchuan_mine/21_all_25_all_downsampled.pcd");
  if (!file) {
    std::cerr << "ground_report: no ../shared/data (set ADIT_DATA_DIR)\n";
    return 2;
  }
  const std::vector<Vec3> cloud = parse_pcd(read_file_bytes(*file));
  const OccupancyMap map = map_from_points(cloud, res);
  const auto t0 = std::chrono::steady_clock::now();
  const CollisionChecker checker(map, adit::core::PlatformLimits::quadruped(), unknown_free, rule);
  const PathwayGraph graph = PathwayGraph::build(checker);
  const double build_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const GraphReport& report = graph.report();
  const adit::mapping::test::GroundTruth truth(cloud);
  const auto [label, sizes] = truth.pieces();
  const double largest = 100.0 * static_cast<double>(report.largest_piece) /
                         static_cast<double>(std::max<std::size_t>(1, report.nodes));
  std::cout << "res " << res << " m, " << model << (unknown_free ? ", unknown free" : "")
            << ": positions " << report.positions << ", nodes " << report.nodes << ", pieces "
            << report.pieces << ", largest " << report.largest_piece << " (" << largest
            << " %), ghost layers " << report.ghost_layers << ", build " << build_s
            << " s; truth cells " << truth.cells().size() << ", pieces " << sizes.size()
            << ", largest " << sizes[0] << "\n";

  // Why truth cells fail the body check: unknown or occupied voxels in the body cylinder
  // (0.3-0.7 m over the floor; occupied: within the radius, and within radius + res / 2).
  std::size_t in_piece = 0;
  std::size_t standable = 0;  // the checker snaps it to a floor within a voxel and a step
  std::size_t with_unknown = 0;
  std::size_t with_occupied = 0;
  std::size_t with_occupied_grown = 0;
  const double radius = adit::core::PlatformLimits::quadruped().radius;
  for (std::uint32_t c = 0; c < label.size(); ++c) {
    if (label[c] != 0) continue;
    ++in_piece;
    const Vec3 f = truth.position(c);
    bool unknown = false;
    bool occupied = false;
    bool grown = false;
    const double reach = radius + res / 2;
    for (double z = std::floor((f.z() + 0.3) / res) * res + res / 2; z < f.z() + 0.7; z += res) {
      for (double y = std::floor((f.y() - reach) / res) * res + res / 2; y <= f.y() + reach;
           y += res) {
        for (double x = std::floor((f.x() - reach) / res) * res + res / 2; x <= f.x() + reach;
             x += res) {
          const double d = std::hypot(x - f.x(), y - f.y());
          if (d >= reach) continue;
          const Occupancy o = map.occupancy(Vec3(x, y, z));
          if (o == Occupancy::kOccupied) {
            grown = true;
            occupied = occupied || d < radius;
          } else if (o == Occupancy::kUnknown && d < radius) {
            unknown = true;
          }
        }
      }
    }
    const auto stand = checker.snap(f + Vec3(0, 0, 0.3));
    standable += stand && std::abs(stand->z() - f.z()) <= res + 0.3 ? 1 : 0;
    with_unknown += unknown ? 1 : 0;
    with_occupied += occupied ? 1 : 0;
    with_occupied_grown += grown ? 1 : 0;
  }
  std::cout << "  truth cells of its largest piece " << in_piece << ": unknown voxel in the body "
            << with_unknown << ", occupied within the radius " << with_occupied
            << ", within radius + res / 2 " << with_occupied_grown << "; standable for the checker "
            << standable << "\n";

  std::size_t high = 0;
  std::size_t very_high = 0;
  const std::vector<Vec3> positions = checker.valid_positions();
  for (const Vec3& p : positions) {
    const auto h = truth.height_over_scan(p, 0.5, 3.0, 0.3);
    if (h && *h > 0.5) {
      ++high;
      very_high += *h > 1.5 ? 1 : 0;
    }
  }
  std::cout << "  positions over 0.5 m above the scan " << high << " (over 1.5 m " << very_high
            << ") of " << positions.size() << "\n";

  std::mt19937 rng(7);
  std::vector<std::uint32_t> biggest;
  for (std::uint32_t k = 0; k < label.size(); ++k) {
    if (label[k] == 0) biggest.push_back(k);
  }
  std::uniform_int_distribution<std::size_t> pick(0, biggest.size() - 1);
  std::vector<std::uint32_t> cells;
  std::vector<Vec3> points;
  while (cells.size() < n_points) {
    cells.push_back(biggest[pick(rng)]);
    points.push_back(truth.position(cells.back()) + Vec3(0, 0, 0.3));
  }
  const auto matrix = graph.distance_matrix(points, points);
  std::size_t anchored = 0;
  for (const Vec3& p : points) anchored += graph.anchor(p) ? 1 : 0;
  std::size_t pairs = 0;
  std::size_t unreachable = 0;
  std::size_t samples = 0;
  std::size_t samples_high = 0;
  double worst = 0.0;
  std::vector<double> ratios;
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
      const auto path = graph.path(points[i], points[j]);
      if (!path) continue;
      for (std::size_t s = 0; s + 1 < path->size(); ++s) {
        const Vec3 a = (*path)[s];
        const Vec3 b = (*path)[s + 1];
        const int m = std::max(1, static_cast<int>(std::ceil((b - a).norm() / (res / 4))));
        for (int k = 0; k <= m; ++k) {
          const auto h =
              truth.height_over_scan(a + (b - a) * (static_cast<double>(k) / m), 0.5, 3.0, 0.3);
          ++samples;
          if (h && *h > 0.5) {
            ++samples_high;
            worst = std::max(worst, *h);
          }
        }
      }
    }
  }
  std::sort(ratios.begin(), ratios.end());
  const double median = ratios.empty() ? NAN : ratios[ratios.size() / 2];
  const double max = ratios.empty() ? NAN : ratios.back();
  const double lost = 100.0 * static_cast<double>(unreachable) /
                      static_cast<double>(std::max<std::size_t>(1, pairs));
  std::cout << "  truth points anchored " << anchored << " of " << points.size() << "\n"
            << "  route samples over 0.5 m above the floor: " << samples_high << " of " << samples
            << " (worst " << worst << " m); bar 0: " << met(samples_high == 0) << "\n"
            << "  graph / truth distance over " << ratios.size() << " pairs: median " << median
            << " (bar <= 1.02: " << met(median <= 1.02) << "), max " << max
            << " (bar <= 1.15: " << met(max <= 1.15) << ")\n"
            << "  truth-connected pairs unreachable for the graph: " << unreachable << " of "
            << pairs << " (" << lost << " %; bar <= 2 %: " << met(lost <= 2.0) << ")\n"
            << "  largest piece " << largest << " % of nodes (bar >= 90 %: " << met(largest >= 90.0)
            << ")\n";
  return 0;
}
