#include "adit/server/fleet.hpp"

#include <cmath>
#include <stdexcept>

namespace adit::server {

std::string_view to_string(RobotAvailability v) {
  switch (v) {
    case RobotAvailability::kAvailable: return "available";
    case RobotAvailability::kUnknown: return "unknown";
    case RobotAvailability::kLost: return "lost";
    case RobotAvailability::kLowBattery: return "low_battery";
    case RobotAvailability::kConflict: return "conflict";
    case RobotAvailability::kHeld: return "held";
  }
  return "unknown";
}

Fleet::Fleet(double lease_s) : lease_s_(lease_s) {
  if (!std::isfinite(lease_s) || lease_s <= 0.0) {
    throw std::invalid_argument("fleet lease_s: " + std::to_string(lease_s) +
                                " is not a positive number of seconds");
  }
}

FleetRobot& Fleet::entry(const std::string& robot_id) {
  auto [it, inserted] = robots_.try_emplace(robot_id);
  if (inserted) it->second.robot_id = robot_id;
  return it->second;
}

void Fleet::update(FleetRobot& r) {
  if (r.conflict) {
    r.availability = RobotAvailability::kConflict;
  } else if (!r.present) {
    r.availability = r.state ? RobotAvailability::kLost : RobotAvailability::kUnknown;
  } else if (!r.info) {
    r.availability = RobotAvailability::kUnknown;
  } else if (r.sent_home) {
    r.availability = RobotAvailability::kLowBattery;
  } else if (r.held) {
    r.availability = RobotAvailability::kHeld;
  } else {
    r.availability = RobotAvailability::kAvailable;
  }
}

void Fleet::announce(const core::RobotInfo& info) {
  FleetRobot& r = entry(info.robot_id);
  r.info = info;
  update(r);
}

std::optional<FleetChange> Fleet::heard(const core::RobotState& state, double now_s) {
  FleetRobot& r = entry(state.robot_id);
  const bool was_present = r.present;
  const bool known = r.state.has_value();
  r.state = state;
  if (!r.home) r.home = state.pose;
  r.last_heard_s = now_s;
  r.present = true;
  update(r);
  if (was_present) return std::nullopt;
  return FleetChange{state.robot_id,
                     known ? FleetChange::Kind::kReturned : FleetChange::Kind::kJoined};
}

void Fleet::conflict(const std::string& robot_id) {
  FleetRobot& r = entry(robot_id);
  r.conflict = true;
  update(r);
}

void Fleet::set_held(const std::string& robot_id, bool held) {
  FleetRobot& r = entry(robot_id);
  r.held = held;
  update(r);
}

void Fleet::set_sent_home(const std::string& robot_id, bool sent_home) {
  FleetRobot& r = entry(robot_id);
  r.sent_home = sent_home;
  update(r);
}

std::vector<FleetChange> Fleet::expire(double now_s) {
  std::vector<FleetChange> lost;
  for (auto& [id, r] : robots_) {
    if (r.present && now_s - r.last_heard_s >= lease_s_) {
      r.present = false;
      r.conflict = false;  // one of the two claimants may come back alone
      update(r);
      lost.push_back({id, FleetChange::Kind::kLost});
    }
  }
  return lost;
}

void Fleet::restore_home(const std::string& robot_id, const core::ViewPose& home) {
  entry(robot_id).home = home;
}

const FleetRobot* Fleet::find(const std::string& robot_id) const {
  const auto it = robots_.find(robot_id);
  return it == robots_.end() ? nullptr : &it->second;
}

std::vector<const FleetRobot*> Fleet::available() const {
  std::vector<const FleetRobot*> out;
  for (const auto& [id, r] : robots_) {
    if (r.availability == RobotAvailability::kAvailable) out.push_back(&r);
  }
  return out;
}

}  // namespace adit::server
