#pragma once

#include "adit/mapping/collision_checker.hpp"

#include <string>
#include <vector>

namespace adit::mapping {

/// What happened to one view pose.
enum class PoseFix { kUnchanged, kMoved, kDropped };

/// Stable lower-case name ("unchanged", "moved", "dropped").
[[nodiscard]] std::string_view to_string(PoseFix fix);

/// One pose of a repaired plan.
struct RepairedPose {
  std::size_t index{0};  ///< index in the input sequence
  PoseFix fix{PoseFix::kUnchanged};
  core::ViewPose pose;  ///< repaired pose (input pose when dropped)
  double moved_m{0.0};  ///< displacement, metres
  std::string reason;   ///< why dropped; empty otherwise
};

/// Result of UpdatePlan: the kept poses in order plus a line per pose.
struct RepairResult {
  core::PoseSequence poses;           ///< unchanged and moved poses, input order
  std::vector<RepairedPose> details;  ///< one per input pose
  std::size_t moved{0};
  std::size_t dropped{0};
};

/// UpdatePlan (METHOD.md §1.7): a pose whose body collides is moved to the nearest free
/// position within `0.5 d_view`: first along the ROI normal `normal` (either sense, nearest
/// first), then sideways (in the plane normal to `normal`, combined with the normal offsets),
/// every candidate ordered by displacement, sampled at half a voxel; headings are kept. A pose
/// with no free candidate is dropped with a reason. Ground robots: the body stands on the floor
/// under the camera (within camera_z_max), and the camera point itself must be free.
/// Throws std::invalid_argument for a zero or non-finite normal, `d_view_m` not > 0, or a
/// non-finite pose. Thread-safe.
[[nodiscard]] RepairResult update_plan(const core::PoseSequence& poses, const Vec3& normal,
                                       double d_view_m, const CollisionChecker& checker);

/// True when a view pose is usable for the checker's platform (the rule of update_plan).
[[nodiscard]] bool pose_valid(const core::ViewPose& pose, const CollisionChecker& checker);

}  // namespace adit::mapping
