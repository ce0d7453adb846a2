#include "adit/agent/agent_config.hpp"

#include "adit/mapping/occupancy_map.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace adit::agent {
namespace {

void require_positive(double v, const char* field) {
  if (!std::isfinite(v) || v <= 0.0) {
    throw std::invalid_argument(std::string("AgentConfig.") + field + " must be finite and > 0");
  }
}

}  // namespace

std::string_view to_string(AgentMode mode) {
  return mode == AgentMode::kAdaptive ? "adaptive" : "baseline";
}

std::string_view to_string(LinkLossPolicy policy) {
  return policy == LinkLossPolicy::kFinish ? "finish" : "hold";
}

AgentMode agent_mode_from_string(std::string_view name) {
  if (name == "adaptive") return AgentMode::kAdaptive;
  if (name == "baseline") return AgentMode::kBaseline;
  throw std::invalid_argument("mode '" + std::string(name) +
                              "' is not known; accepted: adaptive, baseline");
}

LinkLossPolicy link_loss_policy_from_string(std::string_view name) {
  if (name == "finish") return LinkLossPolicy::kFinish;
  if (name == "hold") return LinkLossPolicy::kHold;
  throw std::invalid_argument("link-loss policy '" + std::string(name) +
                              "' is not known; accepted: finish, hold");
}

void AgentConfig::validate() const {
  if (robot_id.empty()) throw std::invalid_argument("AgentConfig.robot_id must not be empty");
  require_positive(tick_hz, "tick_hz");
  require_positive(map_update_hz, "map_update_hz");
  require_positive(map_max_range, "map_max_range");
  if (map_scan_stride < 1) throw std::invalid_argument("AgentConfig.map_scan_stride must be >= 1");
  try {
    mapping::SensorModel{map_hit_probability, map_miss_probability, map_clamp_min, map_clamp_max}
        .validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("AgentConfig.map_*: ") + e.what());
  }
  require_positive(segment_length, "segment_length");
  require_positive(waypoint_tolerance, "waypoint_tolerance");
  require_positive(navigation_speed, "navigation_speed");
  require_positive(inspection_speed, "inspection_speed");
  require_positive(visit_tolerance, "visit_tolerance");
  if (planner_iterations == 0) {
    throw std::invalid_argument("AgentConfig.planner_iterations must be >= 1");
  }
  if (route_tries < 1) throw std::invalid_argument("AgentConfig.route_tries must be >= 1");
  require_positive(planner_time_cap_s, "planner_time_cap_s");
  require_positive(task_timeout_s, "task_timeout_s");
  require_positive(stall_timeout_s, "stall_timeout_s");
  require_positive(hold_timeout_s, "hold_timeout_s");
  if (progress_every < 1) throw std::invalid_argument("AgentConfig.progress_every must be >= 1");
  require_positive(state_hz, "state_hz");
  require_positive(heartbeat_stall_s, "heartbeat_stall_s");
  require_positive(link_timeout_s, "link_timeout_s");
  require_positive(map_wait_s, "map_wait_s");
  tracking.validate();
}

}  // namespace adit::agent
