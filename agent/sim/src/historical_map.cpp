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

// Voxel states over the mesh's bounds, indexed by OctoMap keys: 0 unknown, 1 free,
// 2 occupied; a voxel keeps the highest state it is given (occupied wins over free).
class VoxelStates {
 public:
  VoxelStates(const octomap::OcTree& tree, const Eigen::AlignedBox3d& bounds) {
    const double margin = 2.0 * tree.getResolution();
    lo_ = tree.coordToKey(to_point(bounds.min() - core::Vec3::Constant(margin)));
    const octomap::OcTreeKey hi =
        tree.coordToKey(to_point(bounds.max() + core::Vec3::Constant(margin)));
    for (int a = 0; a < 3; ++a) size_[a] = static_cast<std::size_t>(hi[a] - lo_[a]) + 1;
    states_.assign(size_[0] * size_[1] * size_[2], 0);
  }
  void raise(const octomap::OcTreeKey& key, std::uint8_t state) {
    if (key[0] < lo_[0] || key[1] < lo_[1] || key[2] < lo_[2]) return;
    const std::size_t i = static_cast<std::size_t>(key[0] - lo_[0]);
    const std::size_t j = static_cast<std::size_t>(key[1] - lo_[1]);
    const std::size_t k = static_cast<std::size_t>(key[2] - lo_[2]);
    if (i >= size_[0] || j >= size_[1] || k >= size_[2]) return;
    std::uint8_t& v = states_[(i * size_[1] + j) * size_[2] + k];
    v = std::max(v, state);
  }
  // Calls `f(key, state)` for every known voxel.
  template <typename F>
  void for_each_known(F&& f) const {
    for (std::size_t i = 0; i < size_[0]; ++i) {
      for (std::size_t j = 0; j < size_[1]; ++j) {
        for (std::size_t k = 0; k < size_[2]; ++k) {
          const std::uint8_t v = states_[(i * size_[1] + j) * size_[2] + k];
          if (v != 0) {
            f(octomap::OcTreeKey(static_cast<octomap::key_type>(lo_[0] + i),
                                 static_cast<octomap::key_type>(lo_[1] + j),
                                 static_cast<octomap::key_type>(lo_[2] + k)),
              v);
          }
        }
      }
    }
  }

 private:
  octomap::OcTreeKey lo_;
  std::size_t size_[3]{0, 0, 0};
  std::vector<std::uint8_t> states_;
};

constexpr std::uint8_t kFree = 1;
constexpr std::uint8_t kOccupied = 2;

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
  internal::VoxelStates voxels(*tree, historical.bounds());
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
          voxels.raise(tree->coordToKey(internal::to_point(p)), internal::kOccupied);
          if (tree->computeRayKeys(internal::to_point(s), internal::to_point(p), ray)) {
            for (const auto& key : ray) voxels.raise(key, internal::kFree);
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
        for (const auto& key : ray) voxels.raise(key, internal::kFree);
      }
    }
  }
  const float free_log = tree->getClampingThresMinLog();
  const float occupied_log = tree->getClampingThresMaxLog();
  voxels.for_each_known([&](const octomap::OcTreeKey& key, std::uint8_t state) {
    tree->setNodeValue(key, state == internal::kOccupied ? occupied_log : free_log, true);
  });
  tree->updateInnerOccupancy();
  tree->prune();
  return tree;
}

}  // namespace adit::sim
