#pragma once

#include "adit/core/geometry.hpp"
#include "adit/core/mission.hpp"

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace adit::server {

/// Why a robot is not offered tasks.
enum class RobotAvailability {
  kAvailable,   ///< present, announced, battery above the reserve
  kUnknown,     ///< states arrive but no RobotInfo yet (platform unknown)
  kLost,        ///< silent past the lease
  kLowBattery,  ///< sent home: battery below the reserve
  kConflict,    ///< two live agents claim its id
  kHeld,        ///< an operator sent it home; offered tasks again after a resume
};

/// Stable lower-case name ("available", "unknown", "lost", "low_battery", "conflict", "held").
[[nodiscard]] std::string_view to_string(RobotAvailability v);

/// What the server knows about one robot now.
struct FleetRobot {
  std::string robot_id;
  std::optional<core::RobotInfo> info;    ///< last announcement; nullopt before the first
  std::optional<core::RobotState> state;  ///< last state; nullopt before the first
  std::optional<core::ViewPose> home;     ///< the first pose it ever reported (where it returns)
  double last_heard_s{0.0};               ///< server clock of the last state, s
  bool present{false};                    ///< a state arrived within the lease
  bool conflict{false};                   ///< two live agents claim the id (until it is lost)
  bool sent_home{false};                  ///< battery fell below the reserve; cleared on recharge
  bool held{false};                       ///< an operator sent it home; cleared by a resume
  RobotAvailability availability{RobotAvailability::kUnknown};
};

/// What changed in the fleet at one evaluation.
struct FleetChange {
  std::string robot_id;
  enum class Kind { kJoined, kLost, kReturned } kind{Kind::kJoined};
};

/// The robot registry: announcements, states and presence by lease (the server clock is
/// passed in: no clock inside). Not thread-safe: owned by the Coordinator's thread.
class Fleet {
 public:
  /// `lease_s`: silence after which a robot is lost (> 0, else std::invalid_argument).
  explicit Fleet(double lease_s);

  /// A robot announced itself.
  void announce(const core::RobotInfo& info);
  /// A state arrived at server time `now_s`; returns kJoined / kReturned when it made the
  /// robot present.
  std::optional<FleetChange> heard(const core::RobotState& state, double now_s);
  /// Two live agents claim `robot_id`: it gets no task until it was lost and came back.
  void conflict(const std::string& robot_id);
  /// Marks a robot sent home (or recharged: false).
  void set_sent_home(const std::string& robot_id, bool sent_home);
  /// Marks a robot held by an operator (or resumed: false).
  void set_held(const std::string& robot_id, bool held);
  /// Robots silent for >= lease at `now_s`, made not present (each reported once).
  std::vector<FleetChange> expire(double now_s);
  /// Restores the home pose of a robot known from the database (restart).
  void restore_home(const std::string& robot_id, const core::ViewPose& home);

  /// nullptr when never heard of.
  [[nodiscard]] const FleetRobot* find(const std::string& robot_id) const;
  /// Every robot, by id.
  [[nodiscard]] const std::map<std::string, FleetRobot>& robots() const { return robots_; }
  /// Robots that may be given tasks, by id.
  [[nodiscard]] std::vector<const FleetRobot*> available() const;

 private:
  FleetRobot& entry(const std::string& robot_id);
  static void update(FleetRobot& r);

  double lease_s_;
  std::map<std::string, FleetRobot> robots_;
};

}  // namespace adit::server
