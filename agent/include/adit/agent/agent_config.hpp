#pragma once

#include "adit/agent/tracking_controller.hpp"

#include <cstdint>
#include <string>
#include <string_view>

namespace adit::agent {

/// Which plan the agent tracks while inspecting.
enum class AgentMode {
  kAdaptive,  ///< Algorithm 1: the adaptive decision each tick (METHOD.md §5)
  kBaseline,  ///< the paper's comparison: the global tour tracked directly, never replanned
};

/// What the agent does while the link to the server is lost mid-task.
enum class LinkLossPolicy {
  kFinish,  ///< carry on with the task, buffering progress (ARCHITECTURE.md)
  kHold,    ///< stop where it is and wait for the link, buffering progress
};

/// Stable names ("adaptive"/"baseline", "finish"/"hold").
[[nodiscard]] std::string_view to_string(AgentMode mode);
[[nodiscard]] std::string_view to_string(LinkLossPolicy policy);
/// Parse the names above; throw std::invalid_argument listing the accepted names.
[[nodiscard]] AgentMode agent_mode_from_string(std::string_view name);
[[nodiscard]] LinkLossPolicy link_loss_policy_from_string(std::string_view name);

/// Settings of one agent (SI units; times on the robot clock unless said otherwise).
/// Validated by `validate()`.
struct AgentConfig {
  std::string robot_id{"robot"};
  AgentMode mode{AgentMode::kAdaptive};
  LinkLossPolicy on_link_loss{LinkLossPolicy::kFinish};
  double tick_hz{10.0};        ///< planning and control rate, Hz (the tracker's step is 1/rate)
  double map_update_hz{1.0};   ///< LiDAR insertion into the current map M_C, Hz
  double map_max_range{12.0};  ///< rays inserted into M_C are capped at this range, m
  int map_scan_stride{4};      ///< insert every n-th LiDAR return into M_C (cost, PLATFORM.md)
  /// How a LiDAR scan updates M_C (mapping::SensorModel; M_H's voxels, read at OctoMap's
  /// clamps, are clamped to these first): each scan frees every voxel its rays pass through up
  /// to their returns (or map_max_range) and marks the voxels of the returns. With the
  /// defaults a surface that is gone is free after 4 scans whose rays pass through it
  /// (SensorModel::misses_to_clear), a free voxel where a surface appeared is occupied after
  /// 3 returns.
  double map_hit_probability{0.7};    ///< P(occupied) a return gives its voxel, (0.5, 1)
  double map_miss_probability{0.35};  ///< P(occupied) a ray passing through gives, (0, 0.5)
  double map_clamp_min{0.12};         ///< M_C's probabilities stay >= this, (0, 0.5)
  double map_clamp_max{0.9};          ///< and <= this, (0.5, 1)
  double segment_length{4.0};         ///< NavigateToTask: route pieces checked against M_C, m
  double waypoint_tolerance{0.4};     ///< a route waypoint counts as reached within this, m
  double navigation_speed{0.8};       ///< cruise speed on the route, m/s (capped by the platform)
  double inspection_speed{0.4};       ///< cruise speed along view poses, m/s
  double visit_tolerance{0.3};        ///< a tour pose is visited within this distance, m
  /// RRT-Connect iterations of a route's first planning try; each retry of the same route (once
  /// per map update) doubles it. Work, not time: the same map gives the same route on any load.
  std::uint64_t planner_iterations{10'000};
  /// Planning tries of one route whose budget ran out (or whose start was too tight to plan
  /// from) before the route is given up (the task reports unreachable, saying so), >= 1.
  int route_tries{5};
  double planner_time_cap_s{30.0};  ///< wall-clock safety cap of one planning try, s (wall)
  double task_timeout_s{900.0};     ///< whole task, s
  double stall_timeout_s{90.0};  ///< no pose visited or dropped this long: the next one dropped, s
  double hold_timeout_s{3.0};  ///< held this long in all since the last visit: next pose dropped, s
  std::uint32_t progress_every{1};  ///< one progress sample every n ticks (1: every tick)
  double state_hz{5.0};             ///< RobotState (heartbeat) rate, Hz
  /// Agent::run: while one period takes long on the host (a long planning tick, a loaded
  /// machine), the last RobotState is sent again at state_hz host time so the server does not
  /// judge a busy robot lost; after this long without the loop moving on it is not, and the
  /// server takes the task back at its lease. s (host clock), > 0.
  double heartbeat_stall_s{30.0};
  double link_timeout_s{3.0};  ///< no assignment refresh for this long = link lost, s (link clock)
  /// An assignment whose map is not here is refused (unknown map) after this long without a
  /// map chunk arriving, s (link clock).
  double map_wait_s{10.0};
  std::uint64_t seed{1};    ///< seeds the tour search and the route planner
  TrackingConfig tracking;  ///< step_s is set from tick_hz

  /// Throws std::invalid_argument naming the first bad field and the accepted range.
  void validate() const;
};

}  // namespace adit::agent
