#pragma once

#include "adit/agent/mission_executor.hpp"
#include "adit/core/adaptive_planner.hpp"
#include "adit/core/mission.hpp"
#include "detour_phase.hpp"
#include "task_context.hpp"

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace adit::agent::internal {

/// Where the inspection stands after a tick.
enum class InspectionStatus {
  kTracking,  ///< a view pose (or a detour waypoint) went to the tracker
  kHolding,   ///< the robot holds: no sweep yet, no clear target, a re-plan this tick
  kComplete,  ///< CheckThreshold: every tour pose visited
  kNoneLeft,  ///< every pose still to visit was dropped
  kNoneFree,  ///< UpdatePlan kept no pose (every one in collision in M_C)
};

/// The inspection of one assignment (METHOD.md §5): UpdatePlan over M_C for the body grown by
/// the sweep's reach, ComputeVisitingTour from the robot, and the adaptive loop: each tick the
/// core decision over the newest sweep (`observe`), then the tracker on the chosen path, never
/// on a pose that is not commandable; a detour (DetourPhase) when only the straight line to
/// the next tour pose is blocked; a re-repair and a new tour over the newest sweep when nothing
/// is clear; and the next tour pose (with those within `visit_tolerance`) dropped with its
/// reason after `hold_timeout_s` held or `stall_timeout_s` without progress (`act`). A ground
/// robot inspects at one camera height. `assignment` must outlive it. Not thread-safe.
class InspectionPhase {
 public:
  /// `view_direction`: toward the ROI (core::viewing_direction of the assignment).
  InspectionPhase(const core::Assignment& assignment, const core::Vec3& view_direction);

  /// UpdatePlan and the tour over every view pose, from the robot: kHolding (planned) or
  /// kNoneFree.
  [[nodiscard]] InspectionStatus begin(TaskContext& ctx, const Odometry& odom);
  /// The adaptive planner's tick over the newest sweep; false while the robot has no sweep
  /// (it holds).
  [[nodiscard]] bool observe(TaskContext& ctx, const Odometry& odom);
  /// After `observe`: completes, drops, detours, re-plans or commands the tracker.
  [[nodiscard]] InspectionStatus act(TaskContext& ctx, const Odometry& odom);

  /// The last `observe`'s result of the adaptive planner.
  [[nodiscard]] const core::TickResult& last_tick() const { return tick_; }
  /// True while a detour toward a tour pose is under way (its ticks take no view).
  [[nodiscard]] bool detouring() const { return detour_.target().has_value(); }
  /// The mode tracked (kGlobal in baseline mode).
  [[nodiscard]] core::TrackingMode mode() const { return mode_; }
  /// View poses visited so far, under every tour of the task.
  [[nodiscard]] std::size_t views_visited() const { return views_visited_; }
  /// UpdatePlan's notes and the drops, in order.
  [[nodiscard]] const std::vector<PoseRepairNote>& repairs() const { return repairs_; }
  /// The visiting tour Z* (empty before `begin`).
  [[nodiscard]] const core::PoseSequence& tour() const { return tour_; }
  /// Visited flags of the tour poses (empty before `begin`).
  [[nodiscard]] std::vector<bool> visited() const;
  /// "v of p view poses visited, d dropped: #i why; ..." for the result, empty when none was
  /// dropped (at most 1000 bytes).
  [[nodiscard]] std::string drop_reason() const;

 private:
  // UpdatePlan over M_C for these view-plan poses, then ComputeVisitingTour from the robot
  // and a new adaptive planner; false when it kept none.
  [[nodiscard]] bool plan_views(TaskContext& ctx, const Odometry& odom,
                                const std::vector<std::size_t>& plan_indices);
  // Drops the next tour pose (and those within visit_tolerance of it) with `cause` and
  // `reason`, and plans the tour over the rest.
  [[nodiscard]] InspectionStatus drop_next(TaskContext& ctx, const Odometry& odom,
                                           core::DropReason cause, std::string reason);
  // What a detour's tick comes to for the inspection.
  [[nodiscard]] InspectionStatus after_detour(TaskContext& ctx, const Odometry& odom,
                                              const DetourStep& step);
  // No clear target: hold, drop after hold_timeout_s, else re-repair once per map update.
  [[nodiscard]] InspectionStatus hold(TaskContext& ctx, const Odometry& odom);

  const core::Assignment& assignment_;
  core::Vec3 view_direction_;
  std::unique_ptr<core::AdaptivePlanner> planner_;
  core::PoseSequence tour_;
  std::vector<std::size_t> tour_plan_index_;  // view-plan index of each tour pose
  std::size_t visited_before_{0};             // visited under earlier tours of this task
  std::size_t views_visited_{0};
  std::optional<double> camera_z_;  // ground: the one inspection camera height
  double repaired_at_s_{-1.0};      // map update the last re-repair used
  double progress_s_{0.0};          // last view pose visited or dropped
  double held_s_{0.0};              // time held (no clear target) since then
  std::vector<PoseRepairNote> repairs_;
  DetourPhase detour_;
  core::TickResult tick_;
  core::TrackingMode mode_{core::TrackingMode::kGlobal};
};

}  // namespace adit::agent::internal
