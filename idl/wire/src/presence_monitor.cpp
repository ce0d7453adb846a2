#include "adit/wire/presence_monitor.hpp"

#include <stdexcept>

namespace adit::wire {

void PresenceOptions::validate() const {
  if (timeout.count() <= 0) {
    throw std::invalid_argument("PresenceOptions.timeout must be > 0 ms, got " +
                                std::to_string(timeout.count()));
  }
}

PresenceMonitor::PresenceMonitor(PresenceOptions options, Now now)
    : options_(options), now_(std::move(now)) {
  options_.validate();
  if (!now_) throw std::invalid_argument("PresenceMonitor clock must not be empty");
}

void PresenceMonitor::heartbeat(const std::string& robot_id) {
  const auto t = now_();
  std::lock_guard lock(mutex_);
  auto [it, inserted] = robots_.try_emplace(robot_id);
  PresenceStatus& s = it->second.status;
  if (inserted || !s.present) {
    s.robot_id = robot_id;
    s.present = true;
    s.since = t;
    it->second.reported = false;
  }
  s.last_heard = t;
}

void PresenceMonitor::liveliness(const LivelinessEvent& event) {
  std::lock_guard lock(mutex_);
  const auto it = robots_.find(event.robot_id);
  if (it != robots_.end()) it->second.status.transport_alive = event.alive;
}

std::vector<PresenceStatus> PresenceMonitor::poll() {
  const auto t = now_();
  std::vector<PresenceStatus> changes;
  std::lock_guard lock(mutex_);
  for (auto& [id, robot] : robots_) {
    PresenceStatus& s = robot.status;
    if (s.present && t - s.last_heard >= options_.timeout) {
      s.present = false;
      s.since = t;
      robot.reported = false;
    }
    if (!robot.reported) {
      robot.reported = true;
      changes.push_back(s);
    }
  }
  return changes;
}

std::optional<PresenceStatus> PresenceMonitor::status(const std::string& robot_id) const {
  std::lock_guard lock(mutex_);
  const auto it = robots_.find(robot_id);
  if (it == robots_.end()) return std::nullopt;
  return it->second.status;
}

std::vector<Subscription> PresenceMonitor::attach(Bus& bus) {
  std::vector<Subscription> subs;
  subs.push_back(
      bus.subscribe_robot_state([this](const core::RobotState& s) { heartbeat(s.robot_id); }));
  subs.push_back(bus.subscribe_liveliness([this](const LivelinessEvent& e) { liveliness(e); }));
  return subs;
}

}  // namespace adit::wire
