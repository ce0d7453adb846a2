#pragma once

// Robot presence for the server. The decision is the application heartbeat: every
// RobotState is one, and a robot is lost only when none arrived for `timeout` (default 3 s)
// - never on one missed sample, never on one DDS "liveliness lost" or "participant gone"
// event. DDS liveliness is kept as evidence (`transport_alive`), shown to operators, and is
// robust to the Fast DDS 2.9 bug where a killed writer's liveliness loss shows only after
// the participant lease (PLATFORM.md trap 6), since nothing waits for it.

#include "adit/wire/bus.hpp"

#include <chrono>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace adit::wire {

/// Settings of a PresenceMonitor. Validated by `validate()`.
struct PresenceOptions {
  std::chrono::milliseconds timeout{3000};  ///< silence after which a robot is lost

  /// Throws std::invalid_argument unless timeout > 0.
  void validate() const;
};

/// What the monitor knows about one robot.
struct PresenceStatus {
  using Clock = std::chrono::steady_clock;
  std::string robot_id;
  bool present{true};            ///< false once lost (until its next heartbeat)
  Clock::time_point since;       ///< when it became present / was found lost (monitor clock)
  Clock::time_point last_heard;  ///< last heartbeat
  bool transport_alive{true};    ///< last DDS liveliness evidence (false: suspect)
};

/// Tracks robots' presence. Thread-safe; the clock is injectable for tests.
class PresenceMonitor {
 public:
  using Clock = std::chrono::steady_clock;
  using Now = std::function<Clock::time_point()>;

  /// Throws std::invalid_argument for bad options.
  explicit PresenceMonitor(PresenceOptions options = {}, Now now = &Clock::now);

  /// An application heartbeat from `robot_id` now (a RobotState arrived).
  void heartbeat(const std::string& robot_id);
  /// DDS liveliness evidence; recorded, never decides presence by itself.
  void liveliness(const LivelinessEvent& event);
  /// Changes since the last call, evaluated now: robots that appeared, came back or were
  /// lost (`present` false: silent for >= timeout). Call periodically (e.g. every 100 ms).
  [[nodiscard]] std::vector<PresenceStatus> poll();
  /// Current view of `robot_id`; nullopt when never heard.
  [[nodiscard]] std::optional<PresenceStatus> status(const std::string& robot_id) const;

  /// Feeds this monitor from `bus` (robot state = heartbeats, liveliness = evidence). The
  /// monitor must outlive the returned subscriptions.
  [[nodiscard]] std::vector<Subscription> attach(Bus& bus);

 private:
  struct Robot {
    PresenceStatus status;
    bool reported{false};  // the current `present` value was returned by poll()
  };

  PresenceOptions options_;
  Now now_;
  mutable std::mutex mutex_;
  std::map<std::string, Robot> robots_;
};

}  // namespace adit::wire
