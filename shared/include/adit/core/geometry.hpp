#pragma once

#include <Eigen/Core>

#include <string_view>
#include <vector>

namespace adit::core {

/// A point or direction in the world frame, metres (x east, y north, z up).
using Vec3 = Eigen::Vector3d;

/// A path as a sequence of positions in the world frame, metres.
using Path = std::vector<Vec3>;

/// A view pose `[x, y, z, yaw]`: camera position (m) and heading (rad, about +z, from +x).
struct ViewPose {
  Vec3 position{Vec3::Zero()};
  double yaw{0.0};

  /// Unit vector of the heading in the horizontal plane.
  [[nodiscard]] Vec3 heading() const;
};

/// A sequence of view poses, e.g. a global view plan or its visiting order.
using PoseSequence = std::vector<ViewPose>;

/// Throws std::invalid_argument naming `field` when `v` is NaN or infinite.
void require_finite(double v, std::string_view field);
/// Throws std::invalid_argument naming `field` when any coordinate of `v` is NaN or infinite.
void require_finite(const Vec3& v, std::string_view field);
/// Throws std::invalid_argument naming `field` when the path is empty or has a non-finite point.
void require_valid_path(const Path& path, std::string_view field);

/// Positions of a pose sequence, in order.
[[nodiscard]] Path positions(const PoseSequence& poses);

/// Sum of segment lengths of `path`, metres (0 for fewer than two points).
[[nodiscard]] double path_length(const Path& path);

/// Wraps an angle to (-pi, pi].
[[nodiscard]] double wrap_angle(double rad);

}  // namespace adit::core
