#pragma once

#include "adit/core/geometry.hpp"

#include <Eigen/Core>

namespace adit::core {

/// A rigid transform `x -> rotation x + translation` (world frame, m).
struct RigidTransform {
  Eigen::Matrix3d rotation{Eigen::Matrix3d::Identity()};
  Vec3 translation{Vec3::Zero()};

  /// The transformed point.
  [[nodiscard]] Vec3 apply(const Vec3& x) const { return rotation * x + translation; }
  /// Rotation about +z implied by `rotation`, rad (exact for a yaw-only transform).
  [[nodiscard]] double yaw() const;
};

/// Which rotations an alignment may use.
enum class AlignmentMode {
  kRigid3d,  ///< any proper rotation (aerial robots)
  kYawOnly,  ///< rotation about +z only (ground robots)
};

/// What an alignment actually estimated.
enum class AlignmentKind {
  kRigid3d,          ///< full Kabsch / Umeyama rotation + translation
  kYawOnly,          ///< yaw rotation + translation
  kTranslationOnly,  ///< degenerate (near-collinear or single-point) input: translation only
};

/// The result of aligning a source path onto a target path.
struct Alignment {
  RigidTransform transform;
  AlignmentKind kind{AlignmentKind::kTranslationOnly};
  double rmse_before{0.0};  ///< RMSE source vs target, m
  double rmse_after{0.0};   ///< RMSE transformed source vs target, m
};

/// Default collinearity guard: the second singular value of a centred point set below this
/// share of the first counts as near-collinear.
inline constexpr double kCollinearTolerance = 1e-3;

/// Least-squares rigid transform (no scaling) taking `source[i]` onto `target[i]`: Umeyama
/// (`Eigen::umeyama`) for kRigid3d, closed-form 2D Kabsch about +z for kYawOnly, translation
/// only when either set is near-collinear (kRigid3d) or has no horizontal extent (kYawOnly).
/// Throws std::invalid_argument on empty, unequal-length or non-finite paths or a tolerance
/// outside [0, 1). Pure function; thread-safe.
[[nodiscard]] Alignment align_paths(const Path& source, const Path& target, AlignmentMode mode,
                                    double collinear_tolerance = kCollinearTolerance);

/// Root-mean-square distance between corresponding points, m. Throws std::invalid_argument on
/// empty, unequal-length or non-finite paths.
[[nodiscard]] double rmse(const Path& a, const Path& b);

}  // namespace adit::core
