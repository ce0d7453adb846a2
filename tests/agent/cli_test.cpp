// The adit-agent command line in-process (run_agent_cli): help, usage errors naming the flag
// and what is accepted, an unknown robot refused listing the scenario's robots. None of
// these reaches the bus.

#include "adit/agent/agent_cli.hpp"
#include "adit/sim/scenario.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

namespace adit::agent {
namespace {

struct Outcome {
  int rc{-1};
  std::string out;
  std::string err;
};

Outcome agent_cli(const std::vector<std::string>& args) {
  std::ostringstream out;
  std::ostringstream err;
  const int rc = run_agent_cli(args, out, err);
  return {rc, out.str(), err.str()};
}

TEST(AgentCli, HelpListsEveryOptionWithDefaultsAndAcceptedValues) {
  const Outcome o = agent_cli({"--help"});
  EXPECT_EQ(o.rc, 0) << o.err;
  for (const char* word :
       {"--scenario", "--robot ", "--robot-id", "--domain", "--mode", "--speed", "--on-link-loss",
        "--seed", "--shm", "accepted: 0..232; default: 0",
        "accepted: one of adaptive, baseline; default: adaptive",
        "accepted: one of finish, hold; default: finish", "accepted: number >= 0; default: 1"}) {
    EXPECT_NE(o.out.find(word), std::string::npos) << word << "\n" << o.out;
  }
}

TEST(AgentCli, BadValuesAndUnknownOptionsAreUsageErrorsNamingTheFlag) {
  const test::TempDir tmp;
  const std::string dir = (tmp / "nominal").string();
  const auto expect_usage = [&](std::vector<std::string> extra, const std::string& message) {
    std::vector<std::string> args = {"--scenario", dir};
    args.insert(args.end(), extra.begin(), extra.end());
    const Outcome o = agent_cli(args);
    EXPECT_EQ(o.rc, 2) << o.err;
    EXPECT_NE(o.err.find(message), std::string::npos) << o.err;
  };
  expect_usage({"--domain", "x"}, "--domain: 'x' is not an integer in 0..232");
  expect_usage({"--domain", "500"}, "--domain: '500' is not an integer in 0..232");
  expect_usage({"--speed", "fast"}, "--speed: 'fast' is not a number >= 0");
  expect_usage({"--speed", "-2"}, "--speed: '-2' is not a number >= 0");
  expect_usage({"--speed", "nan"}, "--speed: 'nan' is not a number >= 0");
  expect_usage({"--seed", "-3"}, "--seed: '-3' is not an integer in 0..4294967295");
  expect_usage({"--mode", "fancy"}, "--mode: 'fancy' is not one of adaptive, baseline");
  expect_usage({"--on-link-loss", "panic"}, "--on-link-loss: 'panic' is not one of finish, hold");
  expect_usage({"--shm", "1"}, "unexpected argument '1'");
  expect_usage({"--bogus"}, "unknown option '--bogus'");
  const Outcome missing = agent_cli({"--domain", "3"});
  EXPECT_EQ(missing.rc, 2);
  EXPECT_NE(missing.err.find("--scenario is required"), std::string::npos) << missing.err;
  const Outcome absent = agent_cli({"--scenario", dir});  // parses; the folder is missing
  EXPECT_EQ(absent.rc, 1);
  EXPECT_NE(absent.err.find("scenario.json"), std::string::npos) << absent.err;
}

TEST(AgentCli, UnknownRobotIsRefusedListingTheScenariosRobots) {
  const test::TempDir tmp;
  sim::Scenario s = sim::generate_scenario("nominal", 1);
  sim::write_scenario(s, tmp / "nominal");
  const Outcome o = agent_cli({"--scenario", (tmp / "nominal").string(), "--robot", "spot-9"});
  EXPECT_EQ(o.rc, 2);
  EXPECT_NE(o.err.find("--robot: no robot 'spot-9' in scenario 'nominal'; accepted: quadruped-1"),
            std::string::npos)
      << o.err;
}

}  // namespace
}  // namespace adit::agent
