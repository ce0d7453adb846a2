#include "mission_harness.hpp"

#include "adit/mapping/occupancy_map.hpp"
#include "adit/server/view_planning.hpp"
#include "test_support.hpp"

#include <octomap/OcTree.h>

#include <chrono>
#include <cstdlib>
#include <map>
#include <mutex>
#include <utility>

namespace adit::test {

const ScenarioData& scenario_data(const std::string& name) {
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<ScenarioData>> cache;
  const std::lock_guard lock(mutex);
  auto& slot = cache[name];
  if (!slot) {
    slot = std::make_unique<ScenarioData>();
    slot->scenario = sim::generate_scenario(name, 1, data_dir().value_or(""));
    mapping::OccupancyMap map(sim::build_historical_octree(
        slot->scenario.historical, slot->scenario.survey, slot->scenario.map_resolution));
    slot->historical = map.to_blob(name, 1);
  }
  return *slot;
}

std::vector<std::pair<std::size_t, std::size_t>> ground_fleet(const ScenarioData& data,
                                                              std::size_t n) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  const auto& robots = data.scenario.robots;
  const auto& tasks = data.scenario.tasks;
  std::size_t task = 0;
  for (std::size_t r = 0; r < robots.size() && out.size() < n; ++r) {
    if (robots[r].limits.kind != core::PlatformKind::kGround) continue;
    while (task < tasks.size() && tasks[task].platform != core::PlatformKind::kGround) ++task;
    if (task == tasks.size()) break;
    out.emplace_back(r, task++);
  }
  return out;
}

LockstepThreads::LockstepThreads(std::size_t n, std::function<void(std::size_t)> work)
    : work_(std::move(work)),
      start_(static_cast<std::ptrdiff_t>(n + 1)),
      done_(static_cast<std::ptrdiff_t>(n + 1)),
      errors_(n) {
  for (std::size_t i = 0; i < n; ++i) {
    threads_.emplace_back([this, i] {
      for (;;) {
        start_.arrive_and_wait();
        if (stop_) return;
        try {
          work_(i);
        } catch (...) {
          errors_[i] = std::current_exception();
        }
        done_.arrive_and_wait();
      }
    });
  }
}

LockstepThreads::~LockstepThreads() {
  stop_ = true;  // published to the workers by the barrier
  start_.arrive_and_wait();
}

void LockstepThreads::run() {
  start_.arrive_and_wait();
  done_.arrive_and_wait();
  for (auto& e : errors_) {
    if (e) std::rethrow_exception(std::exchange(e, nullptr));
  }
}

MissionHarness::MissionHarness(const ScenarioData& data, HarnessOptions options)
    : data_(data),
      server_bus_(std::make_unique<wire::InMemoryBus>(network_, options.bus)),
      dispatcher_(std::make_unique<server::Dispatcher>(*server_bus_)),
      world_(std::make_shared<const sim::World>(data.scenario.truth)) {
  const auto historical = mapping::OccupancyMap::from_blob(data.historical);
  for (const auto& [robot_index, task_index] : options.robot_tasks) {
    const sim::ScenarioRobot& r = data.scenario.robots.at(robot_index);
    const sim::ScenarioTask& t = data.scenario.tasks.at(task_index);
    HarnessRobot h;
    sim::SimulationConfig sim_config;
    sim_config.seed = options.seed + robot_index;
    data.scenario.sensors.apply(sim_config.camera);
    h.robot = std::make_unique<sim::SimulatedRobot>(world_, r.limits, r.start, sim_config);
    h.bus = std::make_unique<wire::InMemoryBus>(network_, options.bus);
    agent::AgentConfig config;
    config.robot_id = r.name;
    config.mode = options.mode;
    config.on_link_loss = options.on_link_loss;
    config.seed = options.seed;
    config.stall_timeout_s = options.stall_timeout_s;
    config.map_wait_s = options.map_wait_s;
    if (const char* hz = std::getenv("ADIT_MAP_HZ")) config.map_update_hz = std::stod(hz);
    if (options.configure) options.configure(config);
    sim::SimulatedRobot* clock = h.robot.get();
    h.agent =
        std::make_unique<agent::Agent>(*h.bus, *h.robot, config, [clock] { return clock->now(); });
    h.assignment = server::plan_assignment(historical, t.roi, t.camera, r.limits);
    h.assignment.robot_id = r.name;
    h.assignment.assignment_id = data.scenario.name + "-" + t.name + "-" + r.name;
    h.assignment.epoch = 1;
    h.assignment.task_id = static_cast<std::int64_t>(task_index) + 1;
    h.assignment.task_name = t.name;
    h.assignment.map_id = data.historical.map_id;
    h.assignment.map_version = data.historical.version;
    robots_.push_back(std::move(h));
  }
  tick_times_.resize(robots_.size());
  if (robots_.size() > 1 && options.threads) {
    threads_ =
        std::make_unique<LockstepThreads>(robots_.size(), [this](std::size_t i) { step_robot(i); });
  }
}

MissionHarness::~MissionHarness() {
  threads_.reset();
  for (auto& r : robots_) r.agent.reset();
}

void MissionHarness::step_robot(std::size_t i) {
  HarnessRobot& r = robots_[i];
  r.agent->step();
  tick_times_[i].push_back(r.agent->executor().trace().planning_s);
  r.robot->wait_until(next_step_s_);
}

std::vector<double> MissionHarness::tick_times() const {
  std::vector<double> all;
  for (const auto& t : tick_times_) all.insert(all.end(), t.begin(), t.end());
  return all;
}

bool MissionHarness::start() {
  dispatcher_->publish_map(data_.historical);
  for (const auto& r : robots_) dispatcher_->assign(r.assignment);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  for (auto& r : robots_) {
    while (!r.agent->executor().busy() && !r.agent->executor().assignment()) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      (void)r.agent->wait_for_input(std::chrono::milliseconds(50));
      r.agent->step();  // the robot clock does not move
    }
  }
  return true;
}

void MissionHarness::step() {
  const double period = 1.0 / robots_.front().agent->executor().config().tick_hz;
  next_step_s_ = now() + period;
  if (threads_) {
    threads_->run();
  } else {
    for (std::size_t i = 0; i < robots_.size(); ++i) step_robot(i);
  }
  if (refreshing_ && now() >= next_refresh_s_) {
    next_refresh_s_ = now() + 1.0;
    dispatcher_->refresh();
    // The refresh is the agents' link evidence: let it land before the clock moves on.
    for (auto& r : robots_) {
      if (r.agent->executor().busy()) (void)r.agent->wait_for_input(std::chrono::seconds(2));
    }
  }
}

double MissionHarness::run(double max_sim_s, const std::function<void()>& per_tick) {
  const auto busy = [&] {
    for (const auto& r : robots_) {
      if (r.agent->executor().busy()) return true;
    }
    return false;
  };
  while (busy() && now() < max_sim_s) {
    step();
    if (per_tick) per_tick();
  }
  step();  // sends what the last tick produced
  return now();
}

bool MissionHarness::wait_for_reports() const {
  for (const auto& r : robots_) {
    if (!dispatcher_->wait_for_all_progress(r.assignment.assignment_id, std::chrono::seconds(10)) ||
        !dispatcher_->wait_for_observed_map(r.assignment.assignment_id, std::chrono::seconds(10))) {
      return false;
    }
  }
  return true;
}

}  // namespace adit::test
