// Drones end to end: the scenario's aerial robot on each aerial task, adaptive and baseline,
// over an InMemoryBus on the simulated clock (mission_harness.hpp), then home on command.

#include "mission_harness.hpp"

#include "adit/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace {

using adit::agent::AgentMode;
using adit::core::CommandKind;
using adit::core::ErrorCode;
using adit::core::PlatformKind;
using adit::core::TaskPhase;
using adit::test::HarnessOptions;
using adit::test::MissionHarness;
using adit::test::scenario_data;

// Every aerial task of the generated scenarios, as (scenario, task); the test below keeps the
// list complete.
const std::vector<std::pair<std::string, std::string>> kAerialTasks{{"mine", "M-north-high"},
                                                                    {"mine", "M-south-high"}};

TEST(AerialScenarios, EveryAerialTaskHasAnEndToEndTest) {
  std::vector<std::pair<std::string, std::string>> found;
  for (const std::string& name : adit::sim::scenario_names()) {
    const adit::sim::Scenario s = adit::sim::generate_scenario(name, 1);
    bool drone = false;
    for (const auto& r : s.robots) drone = drone || r.limits.kind == PlatformKind::kAerial;
    for (const auto& t : s.tasks) {
      if (t.platform != PlatformKind::kAerial) continue;
      EXPECT_TRUE(drone) << name << " has aerial task " << t.name << " but no aerial robot";
      found.emplace_back(name, t.name);
    }
  }
  EXPECT_EQ(found, kAerialTasks);
}

struct AerialCase {
  std::string scenario;
  std::string task;
  AgentMode mode;
};

class AerialMission : public ::testing::TestWithParam<AerialCase> {};

// The aerial robot of the scenario on the task: completes with the scenario's expected status,
// every planned pose visited or dropped (few dropped), never a contact nor a commanded pose in
// collision in the true world; then a return-home command brings it back to its start.
TEST_P(AerialMission, CompletesAndReturnsHome) {
  const AerialCase& c = GetParam();
  const auto& data = scenario_data(c.scenario);
  const auto& s = data.scenario;
  std::optional<std::size_t> robot;
  std::optional<std::size_t> task;
  for (std::size_t i = 0; i < s.robots.size(); ++i) {
    if (s.robots[i].limits.kind == PlatformKind::kAerial) robot = i;
  }
  for (std::size_t i = 0; i < s.tasks.size(); ++i) {
    if (s.tasks[i].name == c.task) task = i;
  }
  ASSERT_TRUE(robot && task);
  ASSERT_EQ(s.tasks[*task].platform, PlatformKind::kAerial);
  HarnessOptions options;
  options.mode = c.mode;
  options.robot_tasks = {{*robot, *task}};
  MissionHarness h(data, options);
  ASSERT_TRUE(h.start());
  auto& r = h.robot(0);
  std::size_t commanded = 0;
  std::size_t in_collision = 0;
  const auto watch = [&] {
    if (const auto& ref = r.agent->executor().trace().reference) {
      ++commanded;
      if (h.world().in_collision(ref->position, r.robot->limits())) ++in_collision;
    }
  };
  h.run(600.0, watch);
  ASSERT_TRUE(h.wait_for_reports()) << "a result or progress sample never arrived";
  const auto& a = h.assignment(0);
  const auto record = h.dispatcher().record(a.assignment_id);
  ASSERT_TRUE(record.result);
  const auto& result = *record.result;
  EXPECT_EQ(result.status, s.tasks[*task].expected) << result.reason;
  EXPECT_EQ(result.views_planned, a.view_plan.size());
  EXPECT_EQ(result.views_visited + result.views_dropped, result.views_planned) << result.reason;
  EXPECT_EQ(result.views_dropped, result.dropped.size());
  // The aerial ROIs are unchanged walls within a drone's reach: hardly any pose is lost.
  EXPECT_LE(10 * result.views_dropped, result.views_planned) << "over a tenth dropped";
  EXPECT_GT(commanded, 100U);
  EXPECT_EQ(in_collision, 0U) << "commanded poses in collision in the true world";
  EXPECT_EQ(r.robot->contacts(), 0U);
  std::printf("%s %s %s: %u/%u views (%u dropped) in %.1f s, path %.1f m, utility %.3f; %s\n",
              c.scenario.c_str(), c.task.c_str(), std::string(to_string(c.mode)).c_str(),
              result.views_visited, result.views_planned, result.views_dropped, result.duration_s,
              result.path_length, result.mean_utility, result.reason.c_str());

  // Home on command, over the current map, without touching anything.
  const std::uint64_t id = h.dispatcher().command(a.assignment_id, CommandKind::kReturnHome);
  std::optional<adit::core::CommandAck> ack;
  for (int i = 0; i < 50 && !ack; ++i) {
    (void)r.agent->wait_for_input(std::chrono::milliseconds(100));
    h.step();
    ack = h.dispatcher().wait_for_ack(a.assignment_id, id, std::chrono::milliseconds(0));
  }
  ASSERT_TRUE(ack) << "no acknowledgement of the return-home command";
  ASSERT_EQ(ack->code, ErrorCode::kOk) << ack->message;
  const double limit = h.now() + 600.0;
  while (r.agent->executor().phase() == TaskPhase::kReturning && h.now() < limit) {
    h.step();
    watch();
  }
  EXPECT_EQ(r.agent->executor().phase(), TaskPhase::kDone);
  const adit::core::Vec3 home = s.robots[*robot].start.position;
  EXPECT_LT((r.robot->odometry().position - home).norm(),
            r.agent->executor().config().waypoint_tolerance)
      << "not home";
  EXPECT_EQ(in_collision, 0U) << "commanded poses in collision in the true world on the way home";
  EXPECT_EQ(r.robot->contacts(), 0U);
}

std::vector<AerialCase> aerial_cases() {
  std::vector<AerialCase> out;
  for (const auto& [scenario, task] : kAerialTasks) {
    for (const AgentMode mode : {AgentMode::kAdaptive, AgentMode::kBaseline}) {
      out.push_back({scenario, task, mode});
    }
  }
  return out;
}

INSTANTIATE_TEST_SUITE_P(Drone, AerialMission, ::testing::ValuesIn(aerial_cases()),
                         [](const ::testing::TestParamInfo<AerialCase>& info) {
                           std::string name = info.param.scenario + "_" + info.param.task + "_" +
                                              std::string(adit::agent::to_string(info.param.mode));
                           for (char& ch : name) {
                             if (ch == '-') ch = '_';
                           }
                           return name;
                         });

}  // namespace
