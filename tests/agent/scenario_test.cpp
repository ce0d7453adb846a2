// Algorithm 1 end to end on the built-in simulator: one agent and the dispatcher in one
// process over an InMemoryBus, on the generated scenario worlds, on the simulated clock.

#include "mission_harness.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>

namespace {

using adit::agent::AgentMode;
using adit::core::ResultStatus;
using adit::core::TaskPhase;
using adit::core::TrackingMode;
using adit::server::AssignmentRecord;
using adit::test::HarnessOptions;
using adit::test::MissionHarness;
using adit::test::scenario_data;

// Runs robot 0 on task 0 of `scenario` to the end; every report must arrive.
AssignmentRecord run_mission(const std::string& scenario, AgentMode mode,
                             const std::function<void(MissionHarness&)>& per_tick = {},
                             double stall_timeout_s = 90.0) {
  HarnessOptions options;
  options.mode = mode;
  options.stall_timeout_s = stall_timeout_s;
  MissionHarness h(scenario_data(scenario), options);
  EXPECT_TRUE(h.start());
  h.run(400.0, [&] {
    if (per_tick) per_tick(h);
  });
  EXPECT_TRUE(h.wait_for_reports()) << "a result or progress sample never arrived";
  const auto check = h.dispatcher().check(h.assignment(0).assignment_id);
  EXPECT_TRUE(check.complete()) << check.missing.size() << " progress samples missing";
  return h.dispatcher().record(h.assignment(0).assignment_id);
}

// Inspecting samples only, in seq order.
std::vector<adit::core::ProgressSample> inspecting(const AssignmentRecord& r) {
  std::vector<adit::core::ProgressSample> out;
  for (const auto& [seq, s] : r.progress) {
    if (s.phase == TaskPhase::kInspecting) out.push_back(s);
  }
  return out;
}

TEST(Scenario, NominalCompletesOnTheGlobalPlan) {
  const AssignmentRecord r = run_mission("nominal", AgentMode::kAdaptive);
  ASSERT_TRUE(r.result);
  EXPECT_EQ(r.result->status, ResultStatus::kCompleted) << r.result->reason;
  EXPECT_EQ(r.result->views_visited, r.result->views_planned);
  EXPECT_EQ(r.result->views_planned, r.assignment.view_plan.size());
  EXPECT_GE(r.result->mean_utility, 0.71);
  EXPECT_LE(r.result->rms_distance_error, 0.15);
  EXPECT_EQ(r.result->adaptive_share, 0.0);
  const auto samples = inspecting(r);
  ASSERT_FALSE(samples.empty());
  for (const auto& s : samples) {
    EXPECT_EQ(s.mode, TrackingMode::kGlobal) << "at t = " << s.stamp_s;
    EXPECT_LT(s.gamma_s, 0.5) << "at t = " << s.stamp_s;
  }
  ASSERT_TRUE(r.observed_map);  // M_C came back
  std::printf("nominal: mean utility %.3f (min %.3f), RMS error %.3f m, %.1f s\n",
              r.result->mean_utility, r.result->min_utility, r.result->rms_distance_error,
              r.result->duration_s);
}

TEST(Scenario, RecedingSurfaceAdaptiveClosesTheGapBaselineDoesNot) {
  const AssignmentRecord adaptive = run_mission("receding", AgentMode::kAdaptive);
  const AssignmentRecord baseline = run_mission("receding", AgentMode::kBaseline);
  ASSERT_TRUE(adaptive.result && baseline.result);
  EXPECT_EQ(adaptive.result->status, ResultStatus::kCompleted) << adaptive.result->reason;
  EXPECT_EQ(baseline.result->status, ResultStatus::kCompleted) << baseline.result->reason;

  const auto a = inspecting(adaptive);
  ASSERT_FALSE(a.empty());
  EXPECT_GT(adaptive.result->adaptive_share, 0.5);
  EXPECT_EQ(a.front().mode, TrackingMode::kAdaptive) << "adaptive mode triggers at once";
  // Below 0.25 m within 15 s of inspection and stays there.
  const double start = a.front().stamp_s;
  std::optional<double> settled;
  for (const auto& s : a) {
    if (!(s.viewing_distance_error < 0.25))
      settled.reset();
    else if (!settled)
      settled = s.stamp_s - start;
  }
  ASSERT_TRUE(settled) << "the viewing-distance error never settled below 0.25 m";
  EXPECT_LE(*settled, 15.0);

  const auto b = inspecting(baseline);
  ASSERT_FALSE(b.empty());
  std::size_t off = 0;
  for (const auto& s : b) off += s.viewing_distance_error > 1.0 ? 1 : 0;
  EXPECT_GE(double(off), 0.95 * double(b.size())) << "baseline should stay > 1 m off";
  EXPECT_GT(baseline.result->rms_distance_error, 1.0);
  EXPECT_EQ(baseline.result->adaptive_share, 0.0);
  EXPECT_GT(adaptive.result->mean_utility, baseline.result->mean_utility);
  std::printf(
      "receding: adaptive settles in %.1f s, utility %.3f vs baseline %.3f, RMS error %.3f vs "
      "%.3f m\n",
      *settled, adaptive.result->mean_utility, baseline.result->mean_utility,
      adaptive.result->rms_distance_error, baseline.result->rms_distance_error);
}

TEST(Scenario, RockfallIsReplannedAround) {
  int replans = 0;
  const AssignmentRecord r = run_mission("rockfall", AgentMode::kAdaptive, [&](MissionHarness& h) {
    replans = h.robot(0).agent->executor().replans();
  });
  ASSERT_TRUE(r.result);
  EXPECT_EQ(r.result->status, ResultStatus::kCompleted) << r.result->reason;
  EXPECT_GE(replans, 1);
}

TEST(Scenario, RockfallWithoutBypassIsUnreachableWithReason) {
  const AssignmentRecord r = run_mission("rockfall_dead_end", AgentMode::kAdaptive);
  ASSERT_TRUE(r.result);
  EXPECT_EQ(r.result->status, ResultStatus::kUnreachable);
  EXPECT_NE(r.result->reason.find("blocked"), std::string::npos) << r.result->reason;
  EXPECT_EQ(r.result->views_visited, 0U);
}

TEST(Scenario, ObstacleInFrontOfTheRoiUnreachablePosesDroppedWithReasons) {
  std::size_t ticks = 0;
  std::size_t in_collision = 0;
  std::vector<adit::agent::PoseRepairNote> repairs;
  std::uint64_t contacts = 0;
  const AssignmentRecord r = run_mission(
      "obstacle", AgentMode::kAdaptive,
      [&](MissionHarness& h) {
        const auto& ex = h.robot(0).agent->executor();
        if (const auto& ref = ex.trace().reference) {
          ++ticks;
          if (h.world().in_collision(ref->position, h.robot(0).robot->limits())) ++in_collision;
        }
        repairs = ex.repairs();
        contacts = h.robot(0).robot->contacts();
      },
      30.0);
  ASSERT_TRUE(r.result);
  EXPECT_GT(ticks, 100U);
  EXPECT_EQ(in_collision, 0U) << "commanded poses in collision in the true world";
  EXPECT_EQ(contacts, 0U);
  ASSERT_FALSE(repairs.empty()) << "the obstacle should force UpdatePlan to act";
  for (const auto& n : repairs) EXPECT_FALSE(n.reason.empty());
  // The poses beside the object stay within the body's reach of what the LiDAR sees: they
  // are dropped with their reasons and the tour completes with the reachable ones.
  EXPECT_EQ(r.result->status, ResultStatus::kCompleted) << r.result->reason;
  std::set<std::size_t> dropped;
  for (const auto& n : repairs) {
    if (n.dropped) dropped.insert(n.index);
  }
  EXPECT_GT(dropped.size(), 0U);
  EXPECT_EQ(r.result->views_visited + dropped.size(), r.result->views_planned);
  EXPECT_NE(r.result->reason.find(std::to_string(dropped.size()) + " dropped"), std::string::npos)
      << r.result->reason;
  for (const std::size_t i : dropped) {
    std::string needle = "#";  // built piecewise: GCC 12 warns on "#" + to_string + ":"
    needle += std::to_string(i);
    const auto at = r.result->reason.find(needle);
    const bool listed =
        at != std::string::npos &&
        !std::isdigit(static_cast<unsigned char>(r.result->reason[at + needle.size()]));
    EXPECT_TRUE(listed) << "dropped pose " << i << " missing from: " << r.result->reason;
  }
  std::printf("obstacle: %zu repair notes, %zu poses dropped; %s\n", repairs.size(), dropped.size(),
              r.result->reason.c_str());

  // The same drops, machine-readable: the result lists each with its reason, and progress
  // counts them as they happen (the count never falls and ends at the result's).
  EXPECT_EQ(r.result->views_dropped, dropped.size());
  ASSERT_EQ(r.result->dropped.size(), dropped.size());
  std::size_t k = 0;
  for (const auto& n : repairs) {
    if (!n.dropped) continue;
    const auto& d = r.result->dropped[k++];
    EXPECT_EQ(d.plan_index, n.index);
    EXPECT_EQ(d.reason, n.cause);
    EXPECT_EQ(d.detail, n.reason.substr(0, 256));
  }
  std::uint32_t previous = 0;
  std::size_t live = 0;  // inspecting samples that count a drop
  for (const auto& [seq, s] : r.progress) {
    EXPECT_GE(s.views_dropped, previous) << "seq " << seq;
    EXPECT_LE(s.views_visited + s.views_dropped, s.views_planned) << "seq " << seq;
    previous = s.views_dropped;
    if (s.phase == TaskPhase::kInspecting && s.views_dropped > 0) ++live;
  }
  EXPECT_EQ(previous, r.result->views_dropped) << "the last sample's count is the result's";
  // Only the last drop can end the task in the same tick; earlier ones are seen live.
  if (dropped.size() > 1) {
    EXPECT_GT(live, 0U) << "no inspecting sample counted a dropped view";
  }
  std::printf("obstacle: %zu inspecting samples counted dropped views live\n", live);
}

}  // namespace
