#pragma once

// Helpers of the wire tests: a thread-safe inbox that handlers push into and tests wait on,
// and sample records of every type.

#include "adit/core/checksum.hpp"
#include "adit/core/mission.hpp"

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <random>
#include <vector>

namespace adit::wire::test {

/// Collects values from bus handlers; tests wait on a condition with a timeout.
template <class T>
class Inbox {
 public:
  /// Appends (from any thread).
  void push(const T& v) {
    {
      std::lock_guard lock(mutex_);
      items_.push_back(v);
    }
    cv_.notify_all();
  }
  /// A handler that pushes into this inbox.
  [[nodiscard]] std::function<void(const T&)> handler() {
    return [this](const T& v) { push(v); };
  }
  /// Waits until `pred(items)` holds or `timeout` passes; returns whether it held.
  bool wait(const std::function<bool(const std::vector<T>&)>& pred,
            std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return pred(items_); });
  }
  /// Runs `action` (e.g. a best-effort publish) every 100 ms until `pred(items)` holds or
  /// `timeout` passes; returns whether it held.
  bool wait_repeating(const std::function<bool(const std::vector<T>&)>& pred,
                      const std::function<void()>& action,
                      std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      action();
      if (wait(pred, std::chrono::milliseconds(100))) return true;
    }
    return false;
  }
  /// Waits for at least `n` items.
  bool wait_count(std::size_t n, std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    return wait([n](const std::vector<T>& v) { return v.size() >= n; }, timeout);
  }
  /// A copy of what arrived so far.
  [[nodiscard]] std::vector<T> items() const {
    std::lock_guard lock(mutex_);
    return items_;
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<T> items_;
};

/// A map of `size` pseudo-random bytes with a valid checksum.
inline core::MapBlob make_map(const std::string& id, std::uint64_t version, std::size_t size,
                              std::uint64_t seed = 7) {
  core::MapBlob m;
  m.map_id = id;
  m.version = version;
  m.format = "bt";
  m.bytes.resize(size);
  std::mt19937_64 rng(seed + version);
  for (std::size_t i = 0; i < size; i += 8) {
    const std::uint64_t r = rng();
    for (std::size_t k = 0; k < 8 && i + k < size; ++k) {
      m.bytes[i + k] = static_cast<std::uint8_t>(r >> (8 * k));
    }
  }
  m.checksum = core::checksum64(m.bytes);
  return m;
}

inline core::RobotInfo sample_info(const std::string& robot) {
  core::RobotInfo v;
  v.robot_id = robot;
  v.limits = core::PlatformLimits::aerial();
  v.limits.max_speed = 1.75;
  v.sensors = "lidar:32x512 depth:80x50";
  v.software_version = "0.1.0";
  return v;
}

inline core::RobotState sample_state(const std::string& robot, double stamp) {
  core::RobotState v;
  v.robot_id = robot;
  v.stamp_s = stamp;
  v.pose.position = {1.5, -2.25, 0.75};
  v.pose.yaw = 0.5;
  v.phase = core::TaskPhase::kInspecting;
  v.mode = core::TrackingMode::kAdaptive;
  v.battery = 0.625;
  v.assignment_id = "a-1";
  v.epoch = 3;
  return v;
}

inline core::Assignment sample_assignment(const std::string& robot, std::uint64_t epoch) {
  core::Assignment v;
  v.robot_id = robot;
  v.assignment_id = "a-" + std::to_string(epoch);
  v.epoch = epoch;
  v.task_id = 42;
  v.task_name = "drift wall R1";
  v.map_id = "mine";
  v.map_version = 5;
  v.roi = {{0, 0, 0}, {4, 0, 0}, {4, 0, 3}, {0, 0, 3}};
  v.camera = core::CameraModel(60.0, 40.0, 2.5, 0.5, 0.4);
  for (int i = 0; i < 50; ++i) {
    core::ViewPose p;
    p.position = {0.1 * i, 2.0, 1.0 + 0.01 * i};
    p.yaw = -1.5;
    v.view_plan.push_back(p);
  }
  v.deviation_threshold = 0.35;
  v.horizon = 6;
  v.revoked = false;
  return v;
}

inline core::ProgressSample sample_progress(const std::string& robot, std::uint64_t seq) {
  core::ProgressSample v;
  v.robot_id = robot;
  v.assignment_id = "a-1";
  v.epoch = 3;
  v.seq = seq;
  v.stamp_s = 10.0 + static_cast<double>(seq);
  v.phase = core::TaskPhase::kInspecting;
  v.pose.position = {3, 2, 1};
  v.pose.yaw = 0.25;
  v.mode = core::TrackingMode::kAdaptive;
  v.gamma_s = 0.125;
  v.viewing_distance = 2.5;
  v.viewing_distance_error = 0.5;
  v.utility = 0.71;
  v.rmse_before = 0.3;
  v.rmse_after = 0.1;
  v.views_visited = 7;
  v.views_planned = 50;
  v.path_length = 12.5;
  v.views_dropped = 2;
  return v;
}

inline core::TaskResult sample_result(const std::string& robot) {
  core::TaskResult v;
  v.robot_id = robot;
  v.assignment_id = "a-1";
  v.epoch = 3;
  v.task_id = 42;
  v.status = core::ResultStatus::kUnreachable;
  v.reason = "rockfall blocks the drift";
  v.duration_s = 30.5;
  v.path_length = 40.25;
  v.views_visited = 10;
  v.views_planned = 50;
  v.mean_utility = 0.7;
  v.min_utility = 0.2;
  v.rms_distance_error = 0.15;
  v.adaptive_share = 0.4;
  v.dropped = {{17, core::DropReason::kInCollision, "in collision and no free position within 1 m"},
               {3, core::DropReason::kUnreachable, "not reachable safely: held 3.0 s"},
               {49, core::DropReason::kNoProgress, "no progress toward it for 90.0 s"},
               {0, core::DropReason::kOther, std::string(256, 'd')}};
  v.views_dropped = 4;
  return v;
}

inline core::Command sample_command(const std::string& robot) {
  core::Command v;
  v.robot_id = robot;
  v.command_id = 9;
  v.kind = core::CommandKind::kReturnHome;
  v.epoch = 3;
  return v;
}

inline core::CommandAck sample_ack(const std::string& robot) {
  core::CommandAck v;
  v.robot_id = robot;
  v.command_id = 9;
  v.assignment_id = "a-1";
  v.code = core::ErrorCode::kStaleEpoch;
  v.message = "epoch 2 < 3";
  return v;
}

}  // namespace adit::wire::test
