#include "adit/sim/ray_caster.hpp"
#include "adit/sim/scenario.hpp"

#include <nanoflann.hpp>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace adit::sim {
namespace internal {
namespace {

constexpr double kSeedSpacing = 1.0;   // m between survey scan positions
constexpr double kSurveyRange = 20.0;  // m, the survey scanner's range
constexpr std::size_t kCandidateSeeds = 6;

using SeedMatrix = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using SeedTree = nanoflann::KDTreeEigenMatrixAdaptor<SeedMatrix, 3>;

octomap::point3d to_point(const core::Vec3& p) {
  return {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
}

SeedMatrix survey_seeds(const core::Path& survey) {
  std::vector<core::Vec3> seeds{survey.front()};
  for (std::size_t i = 1; i < survey.size(); ++i) {
    const core::Vec3 d = survey[i] - survey[i - 1];
    const int n = std::max(1, static_cast<int>(std::ceil(d.norm() / kSeedSpacing)));
    for (int k = 1; k <= n; ++k) seeds.push_back(survey[i - 1] + d * (static_cast<double>(k) / n));
  }
  SeedMatrix m(static_cast<Eigen::Index>(seeds.size()), 3);
  for (std::size_t i = 0; i < seeds.size(); ++i) m.row(static_cast<Eigen::Index>(i)) = seeds[i];
  return m;
}

}  // namespace
}  // namespace internal

std::unique_ptr<octomap::OcTree> build_historical_octree(const TriangleMesh& historical,
                                                         const core::Path& survey,
                                                         double resolution) {
  if (!(resolution > 0.0) || !std::isfinite(resolution)) {
    throw std::invalid_argument("historical map resolution = " + std::to_string(resolution) +
                                " m; accepted: finite and > 0");
  }
  core::require_valid_path(survey, "historical map survey");
  const RayCaster caster(historical);
  const internal::SeedMatrix seeds = internal::survey_seeds(survey);
  const internal::SeedTree seed_tree(3, std::cref(seeds), 10);
  const std::size_t k =
      std::min<std::size_t>(internal::kCandidateSeeds, static_cast<std::size_t>(seeds.rows()));

  auto tree = std::make_unique<octomap::OcTree>(resolution);
  octomap::KeySet free;
  octomap::KeySet occupied;
  octomap::KeyRay ray;
  std::vector<Eigen::Index> nearest(k);
  std::vector<double> nearest_d2(k);
  // Sample every triangle at a spacing below the voxel size; a sample seen from a survey
  // position is an occupied voxel and the voxels on the way to it are free.
  const double spacing = 0.7 * resolution;
  for (const auto& t : historical.triangles) {
    const core::Vec3& a = historical.vertices[t[0]];
    const core::Vec3 ab = historical.vertices[t[1]] - a;
    const core::Vec3 ac = historical.vertices[t[2]] - a;
    const double longest = std::max({ab.norm(), ac.norm(), (ac - ab).norm()});
    const int n = std::max(1, static_cast<int>(std::ceil(longest / spacing)));
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; i + j <= n; ++j) {
        const core::Vec3 p =
            a + ab * (static_cast<double>(i) / n) + ac * (static_cast<double>(j) / n);
        seed_tree.query(p.data(), k, nearest.data(), nearest_d2.data());
        for (std::size_t c = 0; c < k; ++c) {
          const double d = std::sqrt(nearest_d2[c]);
          if (d > internal::kSurveyRange) break;
          const core::Vec3 s = seeds.row(nearest[c]).transpose();
          if (d < 1e-9) continue;
          const auto hit = caster.cast(s, (p - s) / d, d + 0.01);
          if (hit && *hit < d - 0.5 * resolution) continue;  // occluded from this seed
          occupied.insert(tree->coordToKey(internal::to_point(p)));
          if (tree->computeRayKeys(internal::to_point(s), internal::to_point(p), ray)) {
            free.insert(ray.begin(), ray.end());
          }
          break;
        }
      }
    }
  }
  // Every survey position also scans all around it, so the space near the survey is free
  // even where no surface sample's ray passes (about one ray per voxel at 1 m).
  const int directions =
      static_cast<int>(std::ceil(4.0 * std::numbers::pi / (resolution * resolution)));
  for (Eigen::Index i = 0; i < seeds.rows(); ++i) {
    const core::Vec3 s = seeds.row(i).transpose();
    for (int d = 0; d < directions; ++d) {
      // Fibonacci sphere: evenly spread unit directions.
      const double z = 1.0 - 2.0 * (d + 0.5) / directions;
      const double r = std::sqrt(1.0 - z * z);
      const double phi = d * std::numbers::pi * (3.0 - std::sqrt(5.0));
      const core::Vec3 dir(r * std::cos(phi), r * std::sin(phi), z);
      const double range = caster.cast(s, dir, internal::kSurveyRange).value_or(0.0);
      if (range <= 0.0) continue;  // no surface within range: nothing known that way
      const core::Vec3 e = s + range * dir;
      if (tree->computeRayKeys(internal::to_point(s), internal::to_point(e), ray)) {
        free.insert(ray.begin(), ray.end());
      }
    }
  }
  const float free_log = tree->getClampingThresMinLog();
  const float occupied_log = tree->getClampingThresMaxLog();
  for (const auto& key : free) {
    if (occupied.find(key) == occupied.end()) tree->setNodeValue(key, free_log, true);
  }
  for (const auto& key : occupied) tree->setNodeValue(key, occupied_log, true);
  tree->updateInnerOccupancy();
  tree->prune();
  return tree;
}

}  // namespace adit::sim
