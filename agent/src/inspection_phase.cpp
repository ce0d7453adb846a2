#include "inspection_phase.hpp"

#include "adit/core/tour.hpp"
#include "adit/mapping/pose_repair.hpp"

#include <algorithm>
#include <utility>

namespace adit::agent::internal {

InspectionPhase::InspectionPhase(const core::Assignment& assignment,
                                 const core::Vec3& view_direction)
    : assignment_(assignment), view_direction_(view_direction) {}

std::vector<bool> InspectionPhase::visited() const {
  if (!planner_) return {};
  return planner_->visited();
}

InspectionStatus InspectionPhase::begin(TaskContext& ctx, const Odometry& odom) {
  std::vector<std::size_t> all(assignment_.view_plan.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  progress_s_ = odom.stamp_s;
  return plan_views(ctx, odom, all) ? InspectionStatus::kHolding : InspectionStatus::kNoneFree;
}

bool InspectionPhase::plan_views(TaskContext& ctx, const Odometry& odom,
                                 const std::vector<std::size_t>& plan_indices) {
  const core::Assignment& a = assignment_;
  const core::PlatformLimits& limits = ctx.robot.limits();
  core::PoseSequence input;
  for (const std::size_t i : plan_indices) input.push_back(a.view_plan[i]);
  // A ground robot's Pi_LVP has no vertical step (METHOD.md §5.2), so a prediction can never
  // reach a pose that differs from the robot only in camera height, and the aligned
  // counterparts of CheckThreshold would sit at heights the robot does not hold. The agent
  // therefore inspects at one camera height per task - the median of the plan's (already
  // clamped) heights, commanded throughout and repaired at - and poses that differ only in
  // height are visited together.
  if (ctx.ground()) {
    if (!camera_z_) {
      std::vector<double> heights;
      for (const auto& p : input) heights.push_back(p.position.z());
      std::nth_element(heights.begin(), heights.begin() + heights.size() / 2, heights.end());
      camera_z_ = heights[heights.size() / 2];
      if (const auto floor = ctx.map.body_point(odom.position)) {
        camera_z_ = std::clamp(*camera_z_, floor->z() + limits.camera_z_min,
                               floor->z() + limits.camera_z_max);
      }
    }
    for (auto& p : input) p.position.z() = *camera_z_;
  }
  // With the body grown by the sweep's reach (and half a voxel: the checker measures to voxel
  // centres): a pose nearer a surface would never be commandable.
  core::Path region = core::positions(input);
  region.push_back(odom.position);
  const mapping::RepairResult repaired =
      mapping::update_plan(input, -view_direction_, a.camera.d_view(),
                           ctx.map.reach_checker(region, kSweepReach + 0.5 * ctx.map.resolution()));
  detour_.end();
  std::vector<std::size_t> kept;  // plan index of each repaired pose
  for (const auto& d : repaired.details) {
    const std::size_t index = plan_indices[d.index];
    if (d.fix != mapping::PoseFix::kDropped) kept.push_back(index);
    if (d.fix == mapping::PoseFix::kUnchanged) continue;
    repairs_.push_back(
        PoseRepairNote{index, d.fix == mapping::PoseFix::kDropped, d.moved_m,
                       d.fix == mapping::PoseFix::kDropped
                           ? d.reason + " in the current map"
                           : "moved " + std::to_string(d.moved_m) + " m out of collision"});
  }
  if (repaired.poses.empty()) return false;
  core::PoseSequence poses = repaired.poses;
  if (ctx.ground()) {
    for (auto& p : poses) p.position.z() = *camera_z_;
  }
  core::TourOptions tour_options;
  tour_options.seed = ctx.config.seed;
  tour_options.max_iterations = 200'000;
  const core::Tour tour =
      core::plan_visiting_tour(odom.position, core::positions(poses), tour_options);
  tour_.clear();
  tour_plan_index_.clear();
  for (const std::size_t i : tour.order) {
    tour_.push_back(poses[i]);
    tour_plan_index_.push_back(kept[i]);
  }
  core::AdaptiveOptions options;
  options.horizon = a.horizon;
  options.deviation_threshold = a.deviation_threshold;
  options.visit_tolerance = ctx.config.visit_tolerance;
  planner_ =
      std::make_unique<core::AdaptivePlanner>(tour_, a.camera, limits, view_direction_, options);
  visited_before_ = views_visited_;
  ctx.controller.reset();
  return true;
}

std::string InspectionPhase::drop_reason() const {
  std::vector<std::pair<std::string, std::string>> groups;  // (why, "#i #j") in first order
  std::size_t dropped = 0;
  for (const auto& n : repairs_) {
    if (!n.dropped) continue;
    ++dropped;
    auto it = std::find_if(groups.begin(), groups.end(),
                           [&](const auto& g) { return g.first == n.reason; });
    if (it == groups.end()) it = groups.insert(groups.end(), {n.reason, ""});
    it->second += (it->second.empty() ? "#" : " #") + std::to_string(n.index);
  }
  if (dropped == 0) return {};
  std::string reason = std::to_string(views_visited_) + " of " +
                       std::to_string(assignment_.view_plan.size()) + " view poses visited, " +
                       std::to_string(dropped) + " dropped:";
  for (const auto& [why, which] : groups) reason += " " + which + ": " + why + ";";
  // The wire carries at most 1024 bytes of reason (every index is in `repairs()`).
  constexpr std::size_t kMaxReason = 1000;
  if (reason.size() > kMaxReason) reason = reason.substr(0, kMaxReason - 3) + "...";
  return reason;
}

InspectionStatus InspectionPhase::drop_next(TaskContext& ctx, const Odometry& odom,
                                            core::DropReason cause, std::string reason) {
  const core::Vec3 at = tour_[planner_->progress()].position;
  progress_s_ = odom.stamp_s;
  held_s_ = 0.0;
  // The poses the robot would visit together with it (ground: those differing only in
  // height) share its fate.
  std::vector<std::size_t> rest;
  const std::vector<bool>& visited = planner_->visited();
  for (std::size_t i = 0; i < tour_.size(); ++i) {
    if (visited[i]) continue;
    if ((tour_[i].position - at).norm() < ctx.config.visit_tolerance) {
      repairs_.push_back(PoseRepairNote{tour_plan_index_[i], true, 0.0, reason, cause});
    } else {
      rest.push_back(tour_plan_index_[i]);
    }
  }
  ctx.robot.stop();
  if (rest.empty()) return InspectionStatus::kNoneLeft;
  return plan_views(ctx, odom, rest) ? InspectionStatus::kHolding : InspectionStatus::kNoneFree;
}

bool InspectionPhase::observe(TaskContext& ctx, const Odometry& odom) {
  if (!ctx.sweep.refresh(ctx.robot)) {
    ctx.robot.stop();
    return false;
  }
  if (ctx.ground()) {
    if (const auto floor = ctx.map.body_point(odom.position)) ctx.sweep.feet_z = floor->z();
  }
  tick_ = planner_->tick(odom.pose(), ctx.sweep.feet_z, *ctx.sweep.cloud);
  if (visited_before_ + tick_.views_visited > views_visited_) {
    progress_s_ = odom.stamp_s;
    held_s_ = 0.0;
  }
  views_visited_ = visited_before_ + tick_.views_visited;
  mode_ = ctx.config.mode == AgentMode::kBaseline ? core::TrackingMode::kGlobal : tick_.mode;
  return true;
}

InspectionStatus InspectionPhase::act(TaskContext& ctx, const Odometry& odom) {
  const core::TickResult& r = tick_;
  if (r.complete) return InspectionStatus::kComplete;
  // A pose the robot cannot get to safely is dropped with its reason, and the tour goes on.
  if (odom.stamp_s - progress_s_ > ctx.config.stall_timeout_s) {
    return drop_next(ctx, odom, core::DropReason::kNoProgress,
                     "no progress toward it for " + one_decimal(ctx.config.stall_timeout_s) + " s");
  }

  // A detour ends at its pose (visited), or when the pose turns out not commandable (repaired
  // below, over the newest sweep).
  if (const auto to = detour_.target();
      to && (planner_->visited()[*to] || !ctx.commandable(tour_[*to]))) {
    detour_.end();
  }
  if (detour_.target()) {
    ctx.trace.activity = TickActivity::kDetour;
    return after_detour(ctx, odom, detour_.follow(ctx, odom));
  }

  // The first pose of the chosen path goes to the tracker (METHOD.md §5.7); never a pose in
  // collision in M_C: else the next tour pose, else a detour to it, else hold.
  std::optional<core::ViewPose> target;
  const bool baseline = ctx.config.mode == AgentMode::kBaseline;
  const core::PoseSequence& chosen = baseline ? r.global_segment : r.path;
  if (!chosen.empty()) target = chosen.front();
  if (target && ctx.ground()) target->position.z() = tour_.front().position.z();  // one height
  // Clear = commandable and a free straight line to it in M_C: the inside of a new object is
  // free in M_C (its prior M_H had nothing there and the scans only see its surface), so a
  // pose deep inside it can be commandable.
  const auto here = ctx.map.body_point(odom.position);
  const auto clear = [&](const core::ViewPose& p) {
    if (!ctx.commandable(p)) return false;
    const auto there = ctx.map.body_point(p.position);
    if (!here) return true;
    if (!there) return false;
    const core::Path line{*here, *there};
    return !ctx.map.checker_for(line).first_blocked_segment(line);
  };
  if (target && !clear(*target)) target.reset();
  if (!target && !r.global_segment.empty()) {
    const core::ViewPose& next = r.global_segment.front();
    if (clear(next)) {
      target = next;
    } else if (ctx.commandable(next) && detour_.due(ctx.map)) {
      // Only the way to it is blocked (a new object in between): a route around over M_C.
      ctx.trace.activity = TickActivity::kDetour;
      return after_detour(ctx, odom, detour_.begin(ctx, odom, next, r.segment_indices.front()));
    }
  }
  if (!target) return hold(ctx, odom);
  const core::PoseSequence safe{*target};
  ctx.robot.command_velocity(
      ctx.controller.solve(odom, safe, ctx.config.inspection_speed, ctx.sweep_obstacles()));
  ctx.trace.mode = mode_;
  ctx.trace.reference = safe.front();
  return InspectionStatus::kTracking;
}

InspectionStatus InspectionPhase::after_detour(TaskContext& ctx, const Odometry& odom,
                                               const DetourStep& step) {
  switch (step.status) {
    case DetourStatus::kFollowing: ctx.trace.mode = mode_; return InspectionStatus::kTracking;
    case DetourStatus::kRetry:
    case DetourStatus::kReplanned: return InspectionStatus::kHolding;
    case DetourStatus::kHeld:
      held_s_ += 1.0 / ctx.config.tick_hz;
      if (held_s_ <= ctx.config.hold_timeout_s) return InspectionStatus::kHolding;
      return drop_next(
          ctx, odom, core::DropReason::kUnreachable,
          "no collision-free route in the current map: the route around stayed blocked (held " +
              one_decimal(ctx.config.hold_timeout_s) + " s)");
    case DetourStatus::kNoRoute: break;
  }
  return drop_next(ctx, odom, core::DropReason::kUnreachable,
                   "no collision-free route in the current map: " + step.detail);
}

InspectionStatus InspectionPhase::hold(TaskContext& ctx, const Odometry& odom) {
  // What the robot sees has changed since UpdatePlan: with the newest sweep in M_C, repair
  // the poses still to visit and plan a new tour (once per map update; else hold).
  ctx.robot.stop();
  held_s_ += 1.0 / ctx.config.tick_hz;
  if (held_s_ > ctx.config.hold_timeout_s) {
    const core::ViewPose& next = tour_[planner_->progress()];
    const bool valid = mapping::pose_valid(next, ctx.map.checker_for({next.position}));
    return drop_next(
        ctx, odom, valid ? core::DropReason::kUnreachable : core::DropReason::kInCollision,
        (valid ? "not reachable safely: it and its repairs stay within the body's reach of "
                 "the LiDAR sweep"
               : "in collision in the current map, and so are its repairs") +
            std::string(" (held ") + one_decimal(ctx.config.hold_timeout_s) + " s)");
  }
  if (repaired_at_s_ == ctx.map.last_update_s()) return InspectionStatus::kHolding;
  ctx.map.update_now(odom, ctx.robot);
  repaired_at_s_ = ctx.map.last_update_s();
  std::vector<std::size_t> unvisited;
  const std::vector<bool>& visited = planner_->visited();
  for (std::size_t i = 0; i < tour_.size(); ++i) {
    if (!visited[i]) unvisited.push_back(tour_plan_index_[i]);
  }
  return plan_views(ctx, odom, unvisited) ? InspectionStatus::kHolding
                                          : InspectionStatus::kNoneFree;
}

}  // namespace adit::agent::internal
