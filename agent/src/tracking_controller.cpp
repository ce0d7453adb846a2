#include "adit/agent/tracking_controller.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace adit::agent {
namespace {

void require_positive(double v, const char* field) {
  if (!std::isfinite(v) || v <= 0.0) {
    throw std::invalid_argument(std::string("TrackingConfig.") + field + " must be finite and > 0");
  }
}

void require_non_negative(double v, const char* field) {
  if (!std::isfinite(v) || v < 0.0) {
    throw std::invalid_argument(std::string("TrackingConfig.") + field +
                                " must be finite and >= 0");
  }
}

// Reference positions and headings at the H prediction steps: from the robot to the closest
// point of the reference polyline, then along it, walked at `speed` and held at its end.
// Joining at the closest point (not at the first pose) keeps a pose the robot has already
// passed from pulling it back.
struct ReferenceSamples {
  std::vector<core::Vec3> positions;
  std::vector<double> yaws;
};

ReferenceSamples sample_reference(const core::Vec3& start, const core::PoseSequence& reference,
                                  double speed, double dt, int horizon) {
  // The join point, and the index of the first reference pose after it.
  core::Vec3 join = reference.front().position;
  std::size_t next = 1;
  double best = (start - join).squaredNorm();
  for (std::size_t i = 0; i + 1 < reference.size(); ++i) {
    const core::Vec3 a = reference[i].position;
    const core::Vec3 ab = reference[i + 1].position - a;
    const double t = ab.squaredNorm() > 1e-12
                         ? std::clamp((start - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0)
                         : 0.0;
    const core::Vec3 c = a + t * ab;
    if ((start - c).squaredNorm() < best - 1e-12) {
      best = (start - c).squaredNorm();
      join = c;
      next = i + 1;
    }
  }
  // points[j] -> points[j + 1] is walked with the heading headings[j]: that of the pose
  // being approached.
  const bool at_first = next == 1 && (join - reference.front().position).squaredNorm() < 1e-12;
  std::vector<core::Vec3> points{start, join};
  std::vector<double> headings{at_first ? reference.front().yaw : reference[next].yaw};
  for (std::size_t i = next; i < reference.size(); ++i) {
    points.push_back(reference[i].position);
    headings.push_back(reference[i].yaw);
  }
  std::vector<double> cumulative{0.0};
  for (std::size_t i = 1; i < points.size(); ++i) {
    cumulative.push_back(cumulative.back() + (points[i] - points[i - 1]).norm());
  }
  ReferenceSamples out;
  std::size_t segment = 0;
  for (int k = 1; k <= horizon; ++k) {
    const double s = std::min(speed * dt * k, cumulative.back());
    while (segment + 2 < points.size() && cumulative[segment + 1] < s) ++segment;
    const double length = cumulative[segment + 1] - cumulative[segment];
    const double t = length > 1e-9 ? (s - cumulative[segment]) / length : 1.0;
    out.positions.push_back(points[segment] + t * (points[segment + 1] - points[segment]));
    out.yaws.push_back(headings[segment]);
  }
  return out;
}

}  // namespace

void TrackingConfig::validate() const {
  if (horizon < 1 || horizon > 100) {
    throw std::invalid_argument("TrackingConfig.horizon must be in [1, 100]");
  }
  if (iterations < 1 || iterations > 50) {
    throw std::invalid_argument("TrackingConfig.iterations must be in [1, 50]");
  }
  require_positive(step_s, "step_s");
  require_positive(weight_position, "weight_position");
  require_non_negative(weight_terminal, "weight_terminal");
  require_positive(weight_smooth, "weight_smooth");
  require_positive(weight_yaw, "weight_yaw");
  require_non_negative(weight_clearance, "weight_clearance");
  require_non_negative(clearance, "clearance");
}

TrackingController::TrackingController(core::PlatformLimits limits, TrackingConfig config)
    : limits_(limits), config_(config) {
  limits_.validate();
  config_.validate();
  reset();
}

void TrackingController::reset() {
  velocities_.assign(static_cast<std::size_t>(config_.horizon), core::Vec3::Zero());
  predicted_.clear();
}

VelocityCommand TrackingController::solve(const Odometry& state,
                                          const core::PoseSequence& reference, double speed,
                                          const ObstacleQuery& obstacles) {
  if (!std::isfinite(speed) || speed <= 0.0) {
    throw std::invalid_argument("TrackingController::solve: speed must be finite and > 0");
  }
  if (reference.empty()) {
    throw std::invalid_argument("TrackingController::solve: reference must hold >= 1 pose");
  }
  for (const auto& pose : reference) {
    core::require_finite(pose.position, "reference position");
    core::require_finite(pose.yaw, "reference yaw");
  }
  core::require_finite(state.position, "state.position");
  core::require_finite(state.velocity, "state.velocity");
  core::require_finite(state.yaw, "state.yaw");
  core::require_finite(state.yaw_rate, "state.yaw_rate");

  const int h = config_.horizon;
  const double dt = config_.step_s;
  const bool ground = limits_.kind == core::PlatformKind::kGround;
  const double keep_out = limits_.radius + config_.clearance;
  const ReferenceSamples ref =
      sample_reference(state.position, reference, std::min(speed, limits_.max_speed), dt, h);

  // Warm start: the previous velocities shifted by one step (the yaw problem is linear).
  std::rotate(velocities_.begin(), velocities_.begin() + 1, velocities_.end());

  const auto feasible = [&](Eigen::VectorXd& x) {
    core::Vec3 previous = state.velocity;
    for (int k = 0; k < h; ++k) {
      core::Vec3 v = x.segment<3>(3 * k);
      const core::Vec3 dv = v - previous;
      const double max_dv = limits_.max_accel * dt;
      if (dv.norm() > max_dv) v = previous + dv * (max_dv / dv.norm());
      if (v.norm() > limits_.max_speed) v *= limits_.max_speed / v.norm();
      x.segment<3>(3 * k) = v;
      previous = v;
    }
  };
  const auto position_at = [&](const Eigen::VectorXd& x, int k) {  // p_{k+1}
    core::Vec3 p = state.position;
    for (int j = 0; j <= k; ++j) p += dt * x.segment<3>(3 * j);
    return p;
  };

  // Linear part: positions, smoothness. Rows of J are residuals; unknowns v_0..v_{H-1}.
  const int n = 3 * h;
  Eigen::VectorXd x(n);
  for (int k = 0; k < h; ++k) x.segment<3>(3 * k) = velocities_[static_cast<std::size_t>(k)];
  feasible(x);
  for (int iteration = 0; iteration < config_.iterations; ++iteration) {
    Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd gradient = Eigen::VectorXd::Zero(n);
    for (int k = 0; k < h; ++k) {
      const double w = config_.weight_position + (k == h - 1 ? config_.weight_terminal : 0.0);
      const core::Vec3 p = position_at(x, k);
      const core::Vec3 e = p - ref.positions[static_cast<std::size_t>(k)];
      // d p_{k+1} / d v_j = dt I for j <= k.
      for (int a = 0; a <= k; ++a) {
        gradient.segment<3>(3 * a) += w * dt * e;
        for (int b = 0; b <= k; ++b) {
          normal.block<3, 3>(3 * a, 3 * b).diagonal().array() += w * dt * dt;
        }
      }
      if (obstacles && config_.weight_clearance > 0.0) {
        const std::optional<core::Vec3> q = obstacles(p);
        if (q) {
          core::Vec3 away = p - *q;
          if (ground) away.z() = 0.0;
          const double d = away.norm();
          if (d < keep_out && d > 1e-6) {
            const core::Vec3 nrm = away / d;  // gradient of d
            const double r = keep_out - d;    // residual; d r / d v_j = -dt nrm
            for (int a = 0; a <= k; ++a) {
              gradient.segment<3>(3 * a) += config_.weight_clearance * (-dt * nrm) * r;
              for (int b = 0; b <= k; ++b) {
                normal.block<3, 3>(3 * a, 3 * b) +=
                    config_.weight_clearance * dt * dt * (nrm * nrm.transpose());
              }
            }
          }
        }
      }
      // Smoothness residual v_k - v_{k-1} (v_{-1} = current velocity).
      const core::Vec3 previous = k == 0 ? state.velocity : core::Vec3(x.segment<3>(3 * (k - 1)));
      const core::Vec3 change = x.segment<3>(3 * k) - previous;
      gradient.segment<3>(3 * k) += config_.weight_smooth * change;
      normal.block<3, 3>(3 * k, 3 * k).diagonal().array() += config_.weight_smooth;
      if (k > 0) {
        gradient.segment<3>(3 * (k - 1)) -= config_.weight_smooth * change;
        normal.block<3, 3>(3 * (k - 1), 3 * (k - 1)).diagonal().array() += config_.weight_smooth;
        normal.block<3, 3>(3 * k, 3 * (k - 1)).diagonal().array() -= config_.weight_smooth;
        normal.block<3, 3>(3 * (k - 1), 3 * k).diagonal().array() -= config_.weight_smooth;
      }
    }
    const Eigen::VectorXd step = normal.ldlt().solve(-gradient);
    x += step;
    feasible(x);
    if (step.norm() < 1e-6) break;
  }

  // Heading: linear least squares in the yaw rates, reference unwrapped along the horizon.
  Eigen::MatrixXd yaw_normal = Eigen::MatrixXd::Zero(h, h);
  Eigen::VectorXd yaw_rhs = Eigen::VectorXd::Zero(h);
  double unwrapped = state.yaw;
  for (int k = 0; k < h; ++k) {
    unwrapped += core::wrap_angle(ref.yaws[static_cast<std::size_t>(k)] - unwrapped);
    // yaw_{k+1} = yaw_0 + dt sum_{j<=k} w_j.
    const double target = unwrapped - state.yaw;
    for (int a = 0; a <= k; ++a) {
      yaw_rhs(a) += config_.weight_yaw * dt * target;
      for (int b = 0; b <= k; ++b) yaw_normal(a, b) += config_.weight_yaw * dt * dt;
    }
    yaw_normal(k, k) += config_.weight_smooth;
    if (k == 0) {
      yaw_rhs(0) += config_.weight_smooth * state.yaw_rate;
    } else {
      yaw_normal(k - 1, k - 1) += config_.weight_smooth;
      yaw_normal(k, k - 1) -= config_.weight_smooth;
      yaw_normal(k - 1, k) -= config_.weight_smooth;
    }
  }
  Eigen::VectorXd w = yaw_normal.ldlt().solve(yaw_rhs);
  w = w.cwiseMax(-limits_.max_yaw_rate).cwiseMin(limits_.max_yaw_rate);

  predicted_.clear();
  for (int k = 0; k < h; ++k) {
    velocities_[static_cast<std::size_t>(k)] = x.segment<3>(3 * k);
    predicted_.push_back(position_at(x, k));
  }
  return VelocityCommand{velocities_.front(), w(0), CommandFrame::kWorld};
}

}  // namespace adit::agent
