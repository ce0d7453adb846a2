#pragma once

namespace adit::core {

/// Inspection camera model of METHOD.md: fields of view, desired viewing distance, overlaps.
///
/// Validated on construction (std::invalid_argument naming the field): FOVs in (0, 180) deg,
/// `d_view` > 0, overlaps in [0, 1). Immutable value type.
class CameraModel {
 public:
  /// The paper's camera: 69.5 x 45 deg, 2 m, overlaps 0.6 / 0.6.
  CameraModel() : CameraModel(69.5, 45.0, 2.0, 0.6, 0.6) {}
  /// Degrees for the FOVs, metres for `d_view`, fractions for the overlaps.
  CameraModel(double alpha_deg, double beta_deg, double d_view_m, double gamma_h, double gamma_v);

  /// Horizontal field of view, radians.
  [[nodiscard]] double alpha() const { return alpha_; }
  /// Vertical field of view, radians.
  [[nodiscard]] double beta() const { return beta_; }
  [[nodiscard]] double alpha_deg() const;
  [[nodiscard]] double beta_deg() const;
  /// Desired camera-to-surface distance, metres.
  [[nodiscard]] double d_view() const { return d_view_; }
  /// Horizontal overlap between successive images, [0, 1).
  [[nodiscard]] double gamma_h() const { return gamma_h_; }
  /// Vertical overlap between successive images, [0, 1).
  [[nodiscard]] double gamma_v() const { return gamma_v_; }
  /// Footprint width at distance `r` (m): 2 r tan(alpha/2).
  [[nodiscard]] double footprint_width(double r) const;
  /// Footprint height at distance `r` (m): 2 r tan(beta/2).
  [[nodiscard]] double footprint_height(double r) const;

 private:
  double alpha_;
  double beta_;
  double d_view_;
  double gamma_h_;
  double gamma_v_;
};

}  // namespace adit::core
