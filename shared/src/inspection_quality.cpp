#include "adit/core/inspection_quality.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace adit::core {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Largest grid a polygon may need (cells of the bounding rectangle).
constexpr double kMaxGridCells = 4.0e6;

bool positive(double v) { return std::isfinite(v) && v > 0.0; }

std::string field(const char* name, double v, const char* accepted) {
  return std::string("CoverageSpec::") + name + " = " + std::to_string(v) + ": accepted " +
         accepted;
}

// Even-odd test of (x, y) against the polygon `ring` (2-D).
bool inside(const std::vector<Eigen::Vector2d>& ring, double x, double y) {
  bool in = false;
  for (std::size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
    const Eigen::Vector2d& a = ring[i];
    const Eigen::Vector2d& b = ring[j];
    if ((a.y() > y) != (b.y() > y) && x < (b.x() - a.x()) * (y - a.y()) / (b.y() - a.y()) + a.x()) {
      in = !in;
    }
  }
  return in;
}

}  // namespace

void CoverageSpec::validate() const {
  if (!positive(distance_tolerance)) {
    throw std::invalid_argument(field("distance_tolerance", distance_tolerance, "> 0 m"));
  }
  if (!(max_incidence_deg > 0.0 && max_incidence_deg < 90.0)) {
    throw std::invalid_argument(field("max_incidence_deg", max_incidence_deg, "(0, 90) deg"));
  }
  if (!(std::isfinite(max_gsd_factor) && max_gsd_factor >= 1.0)) {
    throw std::invalid_argument(field("max_gsd_factor", max_gsd_factor, ">= 1"));
  }
  if (!positive(cell_size)) throw std::invalid_argument(field("cell_size", cell_size, "> 0 m"));
  if (!positive(depth_search)) {
    throw std::invalid_argument(field("depth_search", depth_search, "> 0 m"));
  }
}

double ground_sampling_distance(const SurfaceSample& s, double focal) {
  if (!(s.cos_incidence > 0.0)) return std::numeric_limits<double>::infinity();
  return s.depth * std::sqrt(s.cos_off_axis / s.cos_incidence) / focal;
}

CoverageGrid::CoverageGrid(const Polygon& roi, double cell_size, double depth_search)
    : normal_(roi.normal()), cell_size_(cell_size), depth_search_(depth_search) {
  if (!positive(cell_size)) {
    throw std::invalid_argument("coverage grid: cell_size must be > 0 m, got " +
                                std::to_string(cell_size));
  }
  if (!positive(depth_search)) {
    throw std::invalid_argument("coverage grid: depth_search must be > 0 m, got " +
                                std::to_string(depth_search));
  }
  const auto& vs = roi.vertices();
  // In-plane axes: the first edge, and the normal across it.
  u_ = (vs[1] - vs[0]) - (vs[1] - vs[0]).dot(normal_) * normal_;
  u_.normalize();
  v_ = normal_.cross(u_);
  const Vec3 c = roi.centroid();
  std::vector<Eigen::Vector2d> ring;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (const auto& p : vs) {
    const Eigen::Vector2d q((p - c).dot(u_), (p - c).dot(v_));
    ring.push_back(q);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  const double nu = std::ceil((hi.x() - lo.x()) / cell_size);
  const double nv = std::ceil((hi.y() - lo.y()) / cell_size);
  if (nu * nv > kMaxGridCells) {
    throw std::invalid_argument("coverage grid: the ROI needs " + std::to_string(nu * nv) +
                                " cells of " + std::to_string(cell_size) +
                                " m; accepted at most 4e6 (a larger cell_size)");
  }
  nu_ = std::max(1, static_cast<int>(nu));
  nv_ = std::max(1, static_cast<int>(nv));
  origin_ = c + lo.x() * u_ + lo.y() * v_;
  index_.assign(static_cast<std::size_t>(nu_) * static_cast<std::size_t>(nv_), -1);
  for (int j = 0; j < nv_; ++j) {
    for (int i = 0; i < nu_; ++i) {
      if (inside(ring, lo.x() + (i + 0.5) * cell_size, lo.y() + (j + 0.5) * cell_size)) {
        index_[static_cast<std::size_t>(j) * static_cast<std::size_t>(nu_) +
               static_cast<std::size_t>(i)] = static_cast<std::int32_t>(cells_++);
      }
    }
  }
}

std::optional<std::size_t> CoverageGrid::cell_of(const Vec3& p) const {
  const Vec3 d = p - origin_;
  if (!(std::abs(d.dot(normal_)) <= depth_search_)) return std::nullopt;
  const double a = std::floor(d.dot(u_) / cell_size_);
  const double b = std::floor(d.dot(v_) / cell_size_);
  if (!(a >= 0.0 && b >= 0.0 && a < nu_ && b < nv_)) return std::nullopt;
  const std::int32_t id = index_[static_cast<std::size_t>(b) * static_cast<std::size_t>(nu_) +
                                 static_cast<std::size_t>(a)];
  if (id < 0) return std::nullopt;
  return static_cast<std::size_t>(id);
}

InspectionQuality::InspectionQuality(const Polygon& roi, const CameraModel& camera,
                                     CoverageSpec spec)
    : spec_((spec.validate(), spec)),
      d_view_(camera.d_view()),
      cos_max_incidence_(std::cos(spec.max_incidence_deg * std::numbers::pi / 180.0)),
      grid_(roi, spec.cell_size, spec.depth_search),
      covered_(grid_.size(), false) {}

const ViewQuality& InspectionQuality::add_image(const DepthImage& image,
                                                const Eigen::Isometry3d& world_from_camera,
                                                double max_range, double stamp_s) {
  image.validate();
  if (!positive(max_range)) {
    throw std::invalid_argument("InspectionQuality::add_image: max_range must be > 0 m, got " +
                                std::to_string(max_range));
  }
  const int w = image.width;
  const int h = image.height;
  const auto z_at = [&](int u, int v) -> double {
    const float z = image.depth[static_cast<std::size_t>(v) * static_cast<std::size_t>(w) +
                                static_cast<std::size_t>(u)];
    return std::isfinite(z) && z > 0.0F && z <= max_range ? double(z) : 0.0;
  };
  const auto optical = [&](int u, int v, double z) {
    return Vec3((u - image.cx) / image.fx * z, (v - image.cy) / image.fy * z, z);
  };
  std::vector<SurfaceSample> samples;
  for (int v = kCoverageNormalSpan; v < h - kCoverageNormalSpan; ++v) {
    for (int u = kCoverageNormalSpan; u < w - kCoverageNormalSpan; ++u) {
      const double z = z_at(u, v);
      if (z == 0.0) continue;
      const Vec3 p = optical(u, v, z);
      const Vec3 world = world_from_camera * p;
      if (!grid_.cell_of(world)) continue;
      const double zl = z_at(u - kCoverageNormalSpan, v);
      const double zr = z_at(u + kCoverageNormalSpan, v);
      const double zu = z_at(u, v - kCoverageNormalSpan);
      const double zd = z_at(u, v + kCoverageNormalSpan);
      SurfaceSample s;
      s.point = world;
      s.depth = z;
      const Vec3 ray = p.normalized();
      s.cos_off_axis = ray.z();
      s.cos_incidence = 0.0;  // no normal without every neighbour: never within spec
      if (zl > 0.0 && zr > 0.0 && zu > 0.0 && zd > 0.0) {
        const Vec3 n =
            (optical(u + kCoverageNormalSpan, v, zr) - optical(u - kCoverageNormalSpan, v, zl))
                .cross(optical(u, v + kCoverageNormalSpan, zd) -
                       optical(u, v - kCoverageNormalSpan, zu));
        if (n.norm() > 0.0) s.cos_incidence = std::abs(n.normalized().dot(ray));
      }
      samples.push_back(s);
    }
  }
  return add_samples(samples, std::sqrt(image.fx * image.fy), world_from_camera, stamp_s);
}

const ViewQuality& InspectionQuality::add_samples(std::span<const SurfaceSample> samples,
                                                  double focal,
                                                  const Eigen::Isometry3d& world_from_camera,
                                                  double stamp_s) {
  if (!positive(focal)) {
    throw std::invalid_argument("InspectionQuality::add_samples: focal must be > 0 px, got " +
                                std::to_string(focal));
  }
  const double max_gsd = spec_.max_gsd_factor * d_view_ / focal;
  ViewQuality view;
  view.stamp_s = stamp_s;
  view.world_from_camera = world_from_camera;
  std::vector<bool> seen(grid_.size(), false);
  std::size_t seen_count = 0;
  std::vector<double> gsd;
  for (const SurfaceSample& s : samples) {
    const auto cell = grid_.cell_of(s.point);
    if (!cell) continue;
    ++view.roi_pixels;
    const double g = ground_sampling_distance(s, focal);
    if (std::isfinite(g)) gsd.push_back(g);
    const bool in_spec = std::abs(s.depth - d_view_) <= spec_.distance_tolerance &&
                         s.cos_incidence >= cos_max_incidence_ && g <= max_gsd;
    if (!in_spec) continue;
    ++view.in_spec_pixels;
    if (!seen[*cell]) {
      seen[*cell] = true;
      ++seen_count;
    }
    if (!covered_[*cell]) {
      covered_[*cell] = true;
      ++covered_count_;
    }
  }
  view.coverage = grid_.size() > 0 ? double(seen_count) / double(grid_.size()) : 0.0;
  view.gsd_mm = kNaN;
  if (!gsd.empty()) {
    const auto mid = gsd.begin() + static_cast<std::ptrdiff_t>(gsd.size() / 2);
    std::nth_element(gsd.begin(), mid, gsd.end());
    view.gsd_mm = 1000.0 * *mid;
  }
  views_.push_back(view);
  return views_.back();
}

double InspectionQuality::coverage() const {
  return grid_.size() > 0 ? double(covered_count_) / double(grid_.size()) : 0.0;
}

double InspectionQuality::mean_gsd_mm() const {
  double sum = 0.0;
  std::size_t n = 0;
  for (const auto& v : views_) {
    if (std::isfinite(v.gsd_mm)) {
      sum += v.gsd_mm;
      ++n;
    }
  }
  return n > 0 ? sum / double(n) : kNaN;
}

double InspectionQuality::max_gsd_mm() const {
  double m = kNaN;
  for (const auto& v : views_) {
    if (std::isfinite(v.gsd_mm) && !(v.gsd_mm <= m)) m = v.gsd_mm;
  }
  return m;
}

DistanceErrorPhases split_distance_error(std::span<const DistanceErrorSample> samples,
                                         double band) {
  if (!positive(band)) {
    throw std::invalid_argument("split_distance_error: band must be > 0 m, got " +
                                std::to_string(band));
  }
  DistanceErrorPhases out{kNaN, kNaN, 0};
  if (samples.empty() || !(samples.back().error < band)) return out;
  std::size_t first = samples.size() - 1;
  while (first > 0 && samples[first - 1].error < band) --first;
  double sum_sq = 0.0;
  for (std::size_t i = first; i < samples.size(); ++i)
    sum_sq += samples[i].error * samples[i].error;
  out.steady_samples = samples.size() - first;
  out.settle_time_s = samples[first].stamp_s - samples.front().stamp_s;
  out.steady_rms = std::sqrt(sum_sq / double(out.steady_samples));
  return out;
}

}  // namespace adit::core
