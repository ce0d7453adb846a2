#pragma once

#include "adit/core/camera.hpp"
#include "adit/core/geometry.hpp"
#include "adit/core/polygon.hpp"
#include "adit/core/utility.hpp"

#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

// Coverage at spec (METHOD.md §6): the share of an ROI's surface seen at least once within
// spec, on a grid of cells over the ROI polygon. The same cells and the same spec serve the
// agent's estimate (from its depth images) and the simulator's truth (from ray casts into
// its true world), so the two can be compared.

namespace adit::core {

/// What "seen within spec" means, and the grid it is counted on. Defaults (METHOD.md §6):
/// - `distance_tolerance` 0.25 m: a pixel's depth along the optical axis within
///   d_view +- 0.25 m, the band the viewing-distance error is judged by (settle time);
/// - `max_incidence_deg` 45: beyond it a pixel's footprint stretches by > 1.41 and relief
///   hides itself;
/// - `max_gsd_factor` 1.25: ground sampling distance at most 1.25 x the planned one (a pixel
///   head-on at d_view); a head-on view at d_view + 0.25 m gives 1.125 x, so the factor
///   leaves room for incidence up to ~35 deg at the far edge of the band;
/// - `cell_size` 0.05 m: cells of 5 x 5 cm, a few pixels of the paper's camera at 2 m
///   (17 mm per pixel at 160 px);
/// - `depth_search` 2.0 m either side of the polygon's plane: a cell is the ROI's surface
///   along the polygon's normal, wherever it is now (the `receding` face is 1.3 m behind
///   its polygon), and no farther than the drift's half-width, so the far wall never counts.
struct CoverageSpec {
  double distance_tolerance{0.25};  ///< m, > 0
  double max_incidence_deg{45.0};   ///< deg, (0, 90)
  double max_gsd_factor{1.25};      ///< x the planned GSD, >= 1
  double cell_size{0.05};           ///< m, > 0
  double depth_search{2.0};         ///< m, > 0

  /// Throws std::invalid_argument naming the first field out of its range.
  void validate() const;
};

/// Pixels either side of a pixel that its normal is taken from in a depth image
/// (InspectionQuality::add_image): the pixels this close to the image's border are not used,
/// by the estimate nor by the truth.
inline constexpr int kCoverageNormalSpan = 2;

/// One surface point seen by a pixel, as the spec judges it.
struct SurfaceSample {
  Vec3 point{Vec3::Zero()};   ///< world frame, m
  double depth{0.0};          ///< along the optical axis, m (> 0)
  double cos_off_axis{1.0};   ///< cos of the angle between the pixel's ray and the optical axis
  double cos_incidence{1.0};  ///< |cos| of the angle between the surface normal and the ray
};

/// Ground sampling distance of a pixel on the surface, m per pixel: the square root of the
/// pixel's footprint area, `depth * sqrt(cos_off_axis / cos_incidence) / focal` (`focal` in
/// pixels; a flat wall seen head-on at depth d has d / focal at every pixel). Infinity when
/// `cos_incidence` <= 0.
[[nodiscard]] double ground_sampling_distance(const SurfaceSample& s, double focal);

/// The cells of an ROI polygon: squares of `cell_size` in the polygon's plane whose centre is
/// inside the polygon, each extended `depth_search` either side along the normal (a prism).
/// Immutable; thread-safe.
class CoverageGrid {
 public:
  /// Throws std::invalid_argument when `cell_size` or `depth_search` is not > 0, or the
  /// polygon would need over 4 million cells.
  CoverageGrid(const Polygon& roi, double cell_size, double depth_search);

  /// Number of cells (> 0 for any valid polygon at least one cell wide).
  [[nodiscard]] std::size_t size() const { return cells_; }
  /// The cell holding `p` (world frame, m), or nullopt outside the prism.
  [[nodiscard]] std::optional<std::size_t> cell_of(const Vec3& p) const;
  /// Unit normal of the polygon's plane.
  [[nodiscard]] const Vec3& normal() const { return normal_; }

 private:
  Vec3 origin_;
  Vec3 u_;
  Vec3 v_;
  Vec3 normal_;
  double cell_size_;
  double depth_search_;
  int nu_{0};
  int nv_{0};
  std::vector<std::int32_t> index_;  // grid (nu x nv) -> cell id, -1 outside the polygon
  std::size_t cells_{0};
};

/// What one view (image) gave.
struct ViewQuality {
  double stamp_s{0.0};                                                 ///< robot clock, s
  Eigen::Isometry3d world_from_camera{Eigen::Isometry3d::Identity()};  ///< optical frame pose
  std::size_t roi_pixels{0};      ///< pixels whose point lies in the ROI's prism
  std::size_t in_spec_pixels{0};  ///< of those, within spec
  double coverage{0.0};           ///< share of the ROI's cells this view saw within spec
  double gsd_mm{0.0};             ///< median GSD over the ROI pixels, mm; NaN when none
};

/// Coverage at spec of one task's ROI, fed one view at a time (per inspection tick with a new
/// image). Not thread-safe; one per task.
class InspectionQuality {
 public:
  /// Throws std::invalid_argument for an invalid spec.
  InspectionQuality(const Polygon& roi, const CameraModel& camera, CoverageSpec spec = {});

  /// The agent's estimate: back-projects the valid pixels of `image` (depth in (0,
  /// `max_range`]) with `world_from_camera` (optical frame: x right, y down, z forward),
  /// keeps those in the ROI's prism, takes each one's normal from its neighbours two pixels
  /// away in the image, and marks the cells seen within spec. Throws std::invalid_argument
  /// on an invalid image (DepthImage::validate) or a non-positive range.
  const ViewQuality& add_image(const DepthImage& image, const Eigen::Isometry3d& world_from_camera,
                               double max_range, double stamp_s);
  /// One view as surface samples (what the simulator's truth feeds): marks the cells of the
  /// samples within spec; `focal` is the image's focal length, pixels (> 0).
  const ViewQuality& add_samples(std::span<const SurfaceSample> samples, double focal,
                                 const Eigen::Isometry3d& world_from_camera, double stamp_s);

  /// Share of the ROI's cells seen within spec by any view so far, [0, 1].
  [[nodiscard]] double coverage() const;
  /// Every view so far, in order.
  [[nodiscard]] const std::vector<ViewQuality>& views() const { return views_; }
  /// Mean and largest GSD of the views that saw the ROI, mm; NaN when none did.
  [[nodiscard]] double mean_gsd_mm() const;
  [[nodiscard]] double max_gsd_mm() const;
  /// Per cell: seen within spec.
  [[nodiscard]] const std::vector<bool>& covered() const { return covered_; }
  [[nodiscard]] const CoverageGrid& grid() const { return grid_; }
  [[nodiscard]] const CoverageSpec& spec() const { return spec_; }

 private:
  CoverageSpec spec_;
  double d_view_;
  double cos_max_incidence_;
  CoverageGrid grid_;
  std::vector<bool> covered_;
  std::size_t covered_count_{0};
  std::vector<ViewQuality> views_;
};

/// One viewing-distance error sample of a view-taking tick.
struct DistanceErrorSample {
  double stamp_s{0.0};  ///< s
  double error{0.0};    ///< |r - d_view|, m; NaN when no surface was in view
};

/// The viewing-distance error split into its approach transient and its steady state.
struct DistanceErrorPhases {
  /// From the first sample to the first one of the final run of samples with an error below
  /// the band, s (0 when every sample is below it); NaN when the last sample is not below it
  /// (or there is none).
  double settle_time_s{0.0};
  /// RMS error of that final run, m; NaN when it never settled.
  double steady_rms{0.0};
  std::size_t steady_samples{0};  ///< samples in that final run
};

/// Splits `samples` (in time order) at the time the error first stays below `band` (m, > 0;
/// a NaN error is not below it). Throws std::invalid_argument for a band not > 0. Pure.
[[nodiscard]] DistanceErrorPhases split_distance_error(std::span<const DistanceErrorSample> samples,
                                                       double band = 0.25);

}  // namespace adit::core
