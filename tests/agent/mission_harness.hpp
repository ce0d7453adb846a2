#pragma once

// One or more agents and the dispatcher in one process over an InMemoryBus, on simulated
// robots in a generated scenario, stepped in lockstep on the simulated clock (as fast as the
// CPU allows; no host-time sleeps). With several robots each robot's agent tick and
// simulation step run on a thread of its own (unless HarnessOptions::threads is off) - as
// each adit-agent process would - and the threads meet at a barrier every period. Shared by
// test_agent and bench_agent.

#include "adit/agent/agent.hpp"
#include "adit/server/dispatcher.hpp"
#include "adit/sim/scenario.hpp"
#include "adit/sim/simulated_robot.hpp"
#include "adit/sim/world.hpp"
#include "adit/wire/in_memory_bus.hpp"

#include <barrier>
#include <exception>
#include <functional>
#include <memory>
#include <thread>
#include <string>
#include <vector>

namespace adit::test {

/// A generated scenario with its historical map as a MapBlob (cached per name; the data
/// scenarios read from `data_dir()`).
struct ScenarioData {
  sim::Scenario scenario;
  core::MapBlob historical;
};
[[nodiscard]] const ScenarioData& scenario_data(const std::string& name);

/// One robot of a harness: its backend, bus endpoint, agent and the assignment it got.
struct HarnessRobot {
  std::unique_ptr<sim::SimulatedRobot> robot;
  std::unique_ptr<wire::InMemoryBus> bus;
  std::unique_ptr<agent::Agent> agent;
  core::Assignment assignment;
};

/// Which robots take which tasks, and how the agents run.
struct HarnessOptions {
  agent::AgentMode mode{agent::AgentMode::kAdaptive};
  agent::LinkLossPolicy on_link_loss{agent::LinkLossPolicy::kFinish};
  std::vector<std::pair<std::size_t, std::size_t>> robot_tasks{{0, 0}};  ///< (robot, task)
  std::uint64_t seed{1};
  double stall_timeout_s{90.0};  ///< AgentConfig::stall_timeout_s
  bool threads{true};            ///< each robot on a thread of its own (else all on the caller's)
  double map_wait_s{10.0};       ///< AgentConfig::map_wait_s
  wire::BusOptions bus;          ///< every bus's (map chunk size, retries, injected faults)
  std::function<void(agent::AgentConfig&)> configure;  ///< last word on each agent's config
};

/// Runs `work(i)` for i in [0, n) on n threads of their own, all at once, each time `run()` is
/// called; `run()` returns when every one has finished and rethrows the first exception.
/// Not thread-safe: one caller.
class LockstepThreads {
 public:
  LockstepThreads(std::size_t n, std::function<void(std::size_t)> work);
  ~LockstepThreads();
  LockstepThreads(const LockstepThreads&) = delete;
  LockstepThreads& operator=(const LockstepThreads&) = delete;
  void run();

 private:
  std::function<void(std::size_t)> work_;
  std::barrier<> start_;
  std::barrier<> done_;
  bool stop_{false};
  std::vector<std::exception_ptr> errors_;
  std::vector<std::jthread> threads_;
};

/// (robot, task) pairs for up to `n` ground robots of the scenario, each on the next ground
/// task in scenario order.
[[nodiscard]] std::vector<std::pair<std::size_t, std::size_t>> ground_fleet(
    const ScenarioData& data, std::size_t n);

class MissionHarness {
 public:
  MissionHarness(const ScenarioData& data, HarnessOptions options);
  ~MissionHarness();

  /// The assignment robot `i` gets (its global view plan over M_H).
  [[nodiscard]] const core::Assignment& assignment(std::size_t i) const {
    return robots_[i].assignment;
  }
  /// Publishes the map and every assignment and steps the agents (clock held) until each has
  /// taken its assignment; false when that took over 10 s of host time.
  [[nodiscard]] bool start();
  /// One period of every agent, then the clocks advance by it. Refreshes the assignments
  /// once per simulated second while `refreshing` is set.
  void step();
  /// Steps until every agent is idle again or `max_sim_s` passed; `per_tick` runs after each
  /// step. Returns the simulated time reached.
  double run(double max_sim_s, const std::function<void()>& per_tick = {});
  /// Waits (host time, bounded) until every result, progress sample and observed map arrived.
  [[nodiscard]] bool wait_for_reports() const;

  void set_refreshing(bool on) { refreshing_ = on; }
  [[nodiscard]] double now() const { return robots_.front().robot->now(); }
  [[nodiscard]] std::size_t size() const { return robots_.size(); }
  [[nodiscard]] HarnessRobot& robot(std::size_t i) { return robots_[i]; }
  [[nodiscard]] server::Dispatcher& dispatcher() { return *dispatcher_; }
  [[nodiscard]] wire::InMemoryBus& server_bus() { return *server_bus_; }
  [[nodiscard]] const sim::World& world() const { return *world_; }
  [[nodiscard]] const ScenarioData& data() const { return data_; }
  /// Wall time the agents' ticks took, s, one entry per agent tick.
  [[nodiscard]] std::vector<double> tick_times() const;

 private:
  void step_robot(std::size_t i);  // agent tick, then the robot's clock to next_step_s_

  const ScenarioData& data_;
  wire::InMemoryNetwork network_;
  std::unique_ptr<wire::InMemoryBus> server_bus_;
  std::unique_ptr<server::Dispatcher> dispatcher_;
  std::shared_ptr<const sim::World> world_;
  std::vector<HarnessRobot> robots_;
  bool refreshing_{true};
  double next_refresh_s_{1.0};
  double next_step_s_{0.0};
  std::vector<std::vector<double>> tick_times_;  // per robot
  std::unique_ptr<LockstepThreads> threads_;     // with two robots or more
};

}  // namespace adit::test
