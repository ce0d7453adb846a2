#include "adit/core/alignment.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace adit::core {
namespace {

void require_pair(const Path& a, const Path& b, const char* name_a, const char* name_b) {
  require_valid_path(a, name_a);
  require_valid_path(b, name_b);
  if (a.size() != b.size()) {
    throw std::invalid_argument(std::string(name_a) + " and " + name_b +
                                " must have the same number of points, got " +
                                std::to_string(a.size()) + " and " + std::to_string(b.size()));
  }
}

Vec3 mean_of(const Path& p) {
  Vec3 m = Vec3::Zero();
  for (const auto& x : p) m += x;
  return m / static_cast<double>(p.size());
}

// True when the centred set spans less than a line: second singular value below
// `tolerance` times the first (or no extent at all).
bool near_collinear(const Path& p, const Vec3& mean, double tolerance) {
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& x : p) scatter += (x - mean) * (x - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(scatter, Eigen::EigenvaluesOnly);
  const double s1 = std::sqrt(std::max(es.eigenvalues()(2), 0.0));
  const double s2 = std::sqrt(std::max(es.eigenvalues()(1), 0.0));
  return s1 <= 0.0 || s2 <= tolerance * s1;
}

RigidTransform translation_only(const Vec3& source_mean, const Vec3& target_mean) {
  RigidTransform t;
  t.translation = target_mean - source_mean;
  return t;
}

}  // namespace

double RigidTransform::yaw() const { return std::atan2(rotation(1, 0), rotation(0, 0)); }

double rmse(const Path& a, const Path& b) {
  require_pair(a, b, "rmse path A", "rmse path B");
  double sum = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) sum += (a[i] - b[i]).squaredNorm();
  return std::sqrt(sum / static_cast<double>(a.size()));
}

Alignment align_paths(const Path& source, const Path& target, AlignmentMode mode,
                      double collinear_tolerance) {
  require_pair(source, target, "alignment source", "alignment target");
  require_finite(collinear_tolerance, "collinear_tolerance");
  if (collinear_tolerance < 0.0 || collinear_tolerance >= 1.0) {
    throw std::invalid_argument("collinear_tolerance must be in [0, 1), got " +
                                std::to_string(collinear_tolerance));
  }
  const Vec3 ms = mean_of(source);
  const Vec3 mt = mean_of(target);
  Alignment out;
  if (mode == AlignmentMode::kYawOnly) {
    // Closed-form 2D Kabsch about +z on the centred horizontal coordinates.
    double dot = 0.0;
    double cross = 0.0;
    for (std::size_t i = 0; i < source.size(); ++i) {
      const Vec3 a = source[i] - ms;
      const Vec3 b = target[i] - mt;
      dot += a.x() * b.x() + a.y() * b.y();
      cross += a.x() * b.y() - a.y() * b.x();
    }
    // No horizontal extent (or a symmetric, reflection-like pair): any yaw fits equally.
    const double scale = std::max({1.0, ms.norm(), mt.norm()});
    if (std::hypot(dot, cross) <= 1e-12 * scale * scale) {
      out.transform = translation_only(ms, mt);
      out.kind = AlignmentKind::kTranslationOnly;
    } else {
      out.transform.rotation = Eigen::AngleAxisd(std::atan2(cross, dot), Vec3::UnitZ()).matrix();
      out.transform.translation = mt - out.transform.rotation * ms;
      out.kind = AlignmentKind::kYawOnly;
    }
  } else if (near_collinear(source, ms, collinear_tolerance) ||
             near_collinear(target, mt, collinear_tolerance)) {
    out.transform = translation_only(ms, mt);
    out.kind = AlignmentKind::kTranslationOnly;
  } else {
    Eigen::Matrix3Xd src(3, static_cast<Eigen::Index>(source.size()));
    Eigen::Matrix3Xd dst(3, static_cast<Eigen::Index>(target.size()));
    for (std::size_t i = 0; i < source.size(); ++i) {
      src.col(static_cast<Eigen::Index>(i)) = source[i];
      dst.col(static_cast<Eigen::Index>(i)) = target[i];
    }
    const Eigen::Matrix4d t = Eigen::umeyama(src, dst, false);
    out.transform.rotation = t.topLeftCorner<3, 3>();
    out.transform.translation = t.topRightCorner<3, 1>();
    out.kind = AlignmentKind::kRigid3d;
  }
  Path moved;
  moved.reserve(source.size());
  for (const auto& x : source) moved.push_back(out.transform.apply(x));
  out.rmse_before = rmse(source, target);
  out.rmse_after = rmse(moved, target);
  return out;
}

}  // namespace adit::core
