// The adit-dispatch command line in-process (run_dispatch_cli): help, usage errors naming the
// flag and what is accepted, refusals before the run (unknown robot or task, a task for
// another platform, an output folder that cannot be made), and over real Fast DDS on this
// test's own domain: the notice when no agent shows up, and an agent announcing another
// platform than the task's.

#include "adit/server/dispatch_cli.hpp"
#include "adit/sim/scenario.hpp"
#include "adit/wire/dds_bus.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

namespace adit::server {
namespace {

struct Outcome {
  int rc{-1};
  std::string out;
  std::string err;
};

using adit::test::slurp;

Outcome dispatch(const std::vector<std::string>& args) {
  std::ostringstream out;
  std::ostringstream err;
  const int rc = run_dispatch_cli(args, out, err);
  return {rc, out.str(), err.str()};
}

// One generated scenario per name for the whole suite (mine has ground and aerial tasks).
const std::filesystem::path& scenario(const std::string& name) {
  static test::TempDir dir;
  static std::map<std::string, std::filesystem::path> made;
  if (!made.count(name)) {
    sim::Scenario s = sim::generate_scenario(name, 1);
    sim::write_scenario(s, dir / name);
    made[name] = dir / name;
  }
  return made[name];
}

TEST(DispatchCli, HelpListsEveryOptionWithDefaultsAndAcceptedValues) {
  const Outcome top = dispatch({"--help"});
  EXPECT_EQ(top.rc, 0) << top.err;
  for (const char* option : {"run", "compare", "--scenario", "--out", "--label", "--domain",
                             "--task", "--robot", "--robot-id", "--timeout", "SUMMARY.json"}) {
    EXPECT_NE(top.out.find(option), std::string::npos) << option << "\n" << top.out;
  }
  const Outcome run = dispatch({"run", "--help"});
  EXPECT_EQ(run.rc, 0);
  EXPECT_NE(run.out.find("accepted: 0..232; default: 0"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("accepted: 1..86400; default: 600"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("Exit status"), std::string::npos) << run.out;
}

TEST(DispatchCli, BadValuesAndUnknownOptionsAreUsageErrorsNamingTheFlag) {
  const test::TempDir tmp;
  const std::string dir = scenario("nominal").string();
  const auto expect_usage = [&](std::vector<std::string> extra, const std::string& message) {
    std::vector<std::string> args = {"run", "--scenario", dir, "--out", (tmp / "out").string()};
    args.insert(args.end(), extra.begin(), extra.end());
    const Outcome o = dispatch(args);
    EXPECT_EQ(o.rc, 2) << o.err;
    EXPECT_NE(o.err.find(message), std::string::npos) << o.err;
  };
  expect_usage({"--domain", "x"}, "--domain: 'x' is not an integer in 0..232");
  expect_usage({"--domain", "233"}, "--domain: '233' is not an integer in 0..232");
  expect_usage({"--domain", "1.5"}, "--domain: '1.5' is not an integer in 0..232");
  expect_usage({"--timeout", "0"}, "--timeout: '0' is not an integer in 1..86400");
  expect_usage({"--bogus", "3"}, "unknown option '--bogus'");
  expect_usage({"stray"}, "unexpected argument 'stray'");
  const Outcome none = dispatch({});
  EXPECT_EQ(none.rc, 2);
  const Outcome missing = dispatch({"run", "--scenario", dir});
  EXPECT_EQ(missing.rc, 2);
  EXPECT_NE(missing.err.find("--out is required"), std::string::npos) << missing.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "out"));
}

TEST(DispatchCli, UnknownRobotOrTaskIsRefusedListingTheKnownOnes) {
  const test::TempDir tmp;
  const std::string dir = scenario("mine").string();
  const Outcome robot =
      dispatch({"run", "--scenario", dir, "--out", (tmp / "out").string(), "--robot", "spot-9"});
  EXPECT_EQ(robot.rc, 2);
  EXPECT_NE(robot.err.find("--robot: no robot 'spot-9' in scenario 'mine'; accepted: "
                           "quadruped-1, quadruped-2, quadruped-3, drone-1"),
            std::string::npos)
      << robot.err;
  const Outcome task =
      dispatch({"run", "--scenario", dir, "--out", (tmp / "out").string(), "--task", "C999"});
  EXPECT_EQ(task.rc, 2);
  EXPECT_NE(task.err.find("--task: no task 'C999'"), std::string::npos) << task.err;
  EXPECT_NE(task.err.find("M-north-high"), std::string::npos) << task.err;
  const Outcome index =
      dispatch({"run", "--scenario", dir, "--out", (tmp / "out").string(), "--task", "12"});
  EXPECT_EQ(index.rc, 2);
  EXPECT_NE(index.err.find("(or an index 0..11)"), std::string::npos) << index.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "out"));  // refused before anything is written
}

TEST(DispatchCli, TaskForAnotherPlatformThanTheRobotsIsRefused) {
  const test::TempDir tmp;
  const Outcome o =
      dispatch({"run", "--scenario", scenario("mine").string(), "--out", (tmp / "out").string(),
                "--task", "M-north-high", "--robot", "quadruped-1"});
  EXPECT_EQ(o.rc, 2);
  EXPECT_NE(o.err.find("task 'M-north-high' is for platform 'aerial', robot 'quadruped-1' is "
                       "'ground'; its robots of that platform: drone-1"),
            std::string::npos)
      << o.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "out"));
  // Without --robot the task's own platform picks the robot: a ground task on a scenario
  // without any ground robot is refused the same way.
  const std::filesystem::path aerial_only = tmp / "aerial";
  std::filesystem::copy(scenario("nominal"), aerial_only);
  sim::Scenario s = sim::load_scenario(aerial_only);
  s.robots.front().limits = core::PlatformLimits::aerial();
  sim::write_scenario(s, aerial_only);
  const Outcome none =
      dispatch({"run", "--scenario", aerial_only.string(), "--out", (tmp / "out").string()});
  EXPECT_EQ(none.rc, 2);
  EXPECT_NE(none.err.find("is for platform 'ground'; the scenario has no robot of that platform"),
            std::string::npos)
      << none.err;
}

TEST(DispatchCli, OutputFolderThatCannotBeMadeIsRefusedBeforeTheRun) {
  const test::TempDir tmp;
  const std::filesystem::path out = tmp / "missing" / "out";
  const Outcome o =
      dispatch({"run", "--scenario", scenario("nominal").string(), "--out", out.string()});
  EXPECT_EQ(o.rc, 2);
  EXPECT_NE(o.err.find("--out: cannot create folder " + out.string()), std::string::npos) << o.err;
  EXPECT_EQ(o.out.find("assigned"), std::string::npos) << o.out;  // no bus, nothing published
  // A label that makes a file name in a folder that does not exist: refused the same way.
  const Outcome label = dispatch({"run", "--scenario", scenario("nominal").string(), "--out",
                                  (tmp / "out").string(), "--label", "no/such"});
  EXPECT_EQ(label.rc, 2);
  EXPECT_NE(label.err.find("--out: cannot write " + (tmp / "out" / "no/such.csv").string()),
            std::string::npos)
      << label.err;
}

TEST(DispatchCli, SaysSoWhenNoAgentShowsUpAndGivesUpAtTheTimeout) {
  const test::TempDir tmp;
  const test::DdsDomain domain;
  const std::string dom = std::to_string(domain.id());
  const Outcome o =
      dispatch({"run", "--scenario", scenario("nominal").string(), "--out", (tmp / "out").string(),
                "--label", "alone", "--domain", dom, "--timeout", "7"});
  EXPECT_EQ(o.rc, 1);
  EXPECT_NE(o.out.find("no agent for robot 'quadruped-1' seen on domain " + dom + " after 5 s"),
            std::string::npos)
      << o.out;
  EXPECT_NE(o.out.find("--domain " + dom), std::string::npos) << o.out;  // the hint
  EXPECT_NE(o.err.find("no agent for robot 'quadruped-1' on domain " + dom + " within 7 s"),
            std::string::npos)
      << o.err;
  EXPECT_TRUE(std::filesystem::exists(tmp / "out" / "alone.json"));
  EXPECT_FALSE(std::filesystem::exists(tmp / "out" / "alone-observed.bt"));
}

TEST(DispatchCli, AgentAnnouncingAnotherPlatformGetsNoAssignment) {
  const test::TempDir tmp;
  const test::DdsDomain domain;
  wire::ParticipantConfig participant;
  participant.domain_id = domain.id();
  participant.name = "fake-agent";
  wire::DdsBus bus(participant, wire::BusOptions{});
  std::vector<core::Assignment> assignments;
  std::mutex mutex;
  const auto sub = bus.subscribe_assignment([&](const core::Assignment& a) {
    const std::lock_guard lock(mutex);
    assignments.push_back(a);
  });
  core::RobotInfo info;
  info.robot_id = "quadruped-1";
  info.limits = core::PlatformLimits::aerial();  // the nominal task is for a ground robot
  info.software_version = "test";
  bus.publish(info);  // latched: the dispatcher gets it when it joins
  const Outcome o =
      dispatch({"run", "--scenario", scenario("nominal").string(), "--out", (tmp / "out").string(),
                "--domain", std::to_string(domain.id()), "--timeout", "60"});
  EXPECT_EQ(o.rc, 1) << o.out << o.err;
  EXPECT_NE(o.err.find("the agent of robot 'quadruped-1' announces platform 'aerial'; task "
                       "'R1' is for platform 'ground': not assigned"),
            std::string::npos)
      << o.err;
  EXPECT_NE(slurp(tmp / "out" / "nominal-R1-quadruped-1.json").find("not assigned"),
            std::string::npos);
  const std::lock_guard lock(mutex);
  EXPECT_TRUE(assignments.empty());
}

}  // namespace
}  // namespace adit::server
