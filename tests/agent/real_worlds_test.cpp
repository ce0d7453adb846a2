// The scenarios built from real geometry (agent/sim/SCENARIOS.md) end to end: one agent and
// the dispatcher in one process on the simulated clock, its first task reached and inspected.
// Skip when ../shared/data is absent.

#include "mission_harness.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <string>

namespace {

using adit::core::ResultStatus;
using adit::core::TaskPhase;
using adit::test::HarnessOptions;
using adit::test::MissionHarness;
using adit::test::scenario_data;

// Runs robot 0 on task 0 of `scenario` to its end (at most `max_sim_s`); every report arrives.
adit::server::AssignmentRecord first_task(const std::string& scenario, double max_sim_s) {
  MissionHarness h(scenario_data(scenario), HarnessOptions{});
  EXPECT_TRUE(h.start());
  h.run(max_sim_s);
  EXPECT_TRUE(h.wait_for_reports()) << "a result or progress sample never arrived";
  EXPECT_EQ(h.robot(0).robot->contacts(), 0U) << "the body touched the world";
  return h.dispatcher().record(h.assignment(0).assignment_id);
}

TEST(RealWorlds, SubtCaveFirstTaskIsReachedAndInspected) {
  ADIT_REQUIRE_DATA(tile, "maps/subt_cave/straight.obj");
  const auto r = first_task("subt_cave", 150.0);
  ASSERT_TRUE(r.result) << "no result within 150 simulated seconds";
  EXPECT_EQ(r.result->status, ResultStatus::kCompleted) << r.result->reason;
  EXPECT_GT(r.result->views_visited, 0U);
  EXPECT_EQ(r.result->views_visited + r.result->dropped.size(), r.result->views_planned);
  std::size_t inspecting = 0;
  for (const auto& [seq, s] : r.progress) inspecting += s.phase == TaskPhase::kInspecting;
  EXPECT_GT(inspecting, 0U);
}

// The rough procedural drift: stepped until the first view is taken (the whole 6 x 2 m ROI
// would take twice as long); the progress samples say so while inspecting.
TEST(RealWorlds, MineRoughFirstViewIsTaken) {
  MissionHarness h(scenario_data("mine_rough"), HarnessOptions{});
  ASSERT_TRUE(h.start());
  const auto first_view = [&] {
    for (const auto& [seq, s] : h.dispatcher().record(h.assignment(0).assignment_id).progress) {
      if (s.phase == TaskPhase::kInspecting && s.views_visited >= 1) return true;
    }
    return false;
  };
  while (h.now() < 120.0 && !first_view()) h.step();
  EXPECT_TRUE(first_view()) << "no view taken within 120 simulated seconds";
  EXPECT_EQ(h.robot(0).robot->contacts(), 0U) << "the body touched the world";
}

}  // namespace
