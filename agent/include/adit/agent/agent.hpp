#pragma once

#include "adit/agent/agent_config.hpp"
#include "adit/agent/mission_executor.hpp"
#include "adit/agent/robot_backend.hpp"
#include "adit/wire/bus.hpp"

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <stop_token>
#include <variant>
#include <vector>

namespace adit::agent {

/// Monotonic clock of the link supervision, seconds. Default: the host's steady clock (the
/// network runs on wall time even when the simulator runs faster).
using LinkClock = std::function<double()>;

/// The steady clock in seconds.
[[nodiscard]] LinkClock steady_link_clock();

/// One robot's agent: the MissionExecutor between the Bus and the robot backend.
///
/// Protocol with the server (the dispatcher today, adit-server later):
/// - server -> agent: maps (M_H versions), the latched Assignment of this robot, Commands.
///   The server re-publishes each active assignment about once a second: that refresh is
///   the agent's evidence of the link ("lease"). No refresh for `link_timeout_s` of the link
///   clock = link lost.
/// - agent -> server: RobotInfo (latched, at start), RobotState (at `state_hz` of the robot
///   clock; under `run` also at `state_hz` of the host clock while a period takes long, the
///   last state again, for at most `heartbeat_stall_s` without the loop moving on), CommandAck
///   for every assignment and command, ProgressSample (seq from 0 per assignment, no gaps;
///   the last one has phase kDone), TaskResult, and the observed map M_C at the end.
/// - Link lost: with kFinish the task goes on, with kHold the robot holds still; nothing is
///   sent but RobotState. On the first refresh after the loss every progress sample of the
///   current (or last) assignment, its result and observed map are sent again: the server
///   de-duplicates by (assignment, seq), so none is missing whatever was lost in flight.
/// - An assignment whose map version has not arrived waits `map_wait_s` for it, then is
///   refused (kUnknownMap).
/// - Another live agent announcing this robot id (LivelinessEvent::duplicate) stops this
///   one: `step` (and so `run`) throws std::runtime_error saying so, the robot stopped.
///
/// Threading: Bus handlers only queue what arrives (thread-safe); one thread calls `step`
/// or `run` and everything else. Lifetime: `bus` and `robot` outlive the agent.
class Agent {
 public:
  /// Subscribes to the bus and publishes RobotInfo. Throws std::invalid_argument on an
  /// invalid config.
  Agent(wire::Bus& bus, RobotBackend& robot, AgentConfig config,
        LinkClock link_clock = steady_link_clock());
  ~Agent();
  Agent(const Agent&) = delete;
  Agent& operator=(const Agent&) = delete;

  /// One period at the robot's current time: handles what arrived, supervises the link, runs
  /// one executor tick and sends (or buffers) its output. Does not advance the robot clock.
  void step();
  /// Repeats `step` and `RobotBackend::wait_until(next period)` until `stop()` is true, then
  /// prints the bus's rejected-sample counts to stderr (wire::describe_rejections). Meanwhile a
  /// second thread keeps the heartbeat going while a period takes long (see the protocol).
  void run(const std::function<bool()>& stop);
  /// Waits (host time, at most `timeout`) until a received record is queued; true if one is.
  [[nodiscard]] bool wait_for_input(std::chrono::milliseconds timeout);

  /// True while the link is considered up.
  [[nodiscard]] bool link_up() const { return link_up_; }
  /// Records waiting to be sent (buffered while the link is down).
  [[nodiscard]] std::size_t buffered() const { return outbox_.size(); }
  [[nodiscard]] const MissionExecutor& executor() const { return executor_; }

 private:
  using Inbound = std::variant<core::Assignment, core::Command, core::MapBlob>;
  using Outbound =
      std::variant<core::CommandAck, core::ProgressSample, core::TaskResult, core::MapBlob>;

  void receive(Inbound record);
  void dispatch(ExecutorOutput out);
  void flush();
  void publish_state(const core::RobotState& state);
  // run()'s second thread: the last state again while the loop is slow (see the protocol).
  void beat(std::stop_token stop);
  // Host-clock marks of run()'s loop for beat().
  void mark_loop();

  wire::Bus& bus_;
  RobotBackend& robot_;
  AgentConfig config_;
  LinkClock link_clock_;
  MissionExecutor executor_;

  std::mutex inbox_mutex_;
  std::condition_variable inbox_cv_;
  std::deque<Inbound> inbox_;
  bool duplicate_id_{false};  // another live agent announces this robot id

  // With the link-clock time since when each waits (its arrival, or the last map chunk the
  // bus received while it waited).
  std::vector<std::pair<core::Assignment, double>> waiting_for_map_;
  std::uint64_t map_chunks_seen_{0};  // BusStats::map_chunks_received at the last step
  double last_refresh_{0.0};
  bool link_up_{true};
  double next_state_s_{0.0};
  std::deque<Outbound> outbox_;
  std::vector<core::ProgressSample> history_;  // of the current (or last) assignment
  std::optional<core::TaskResult> last_result_;
  std::optional<core::MapBlob> last_map_;

  // The heartbeat of run(): the last state sent and when (host clock), when the loop last
  // moved on (began or ended a step or a wait).
  std::mutex beat_mutex_;
  std::condition_variable_any beat_cv_;
  std::optional<core::RobotState> last_state_;
  std::chrono::steady_clock::time_point last_state_sent_{};
  std::chrono::steady_clock::time_point loop_moved_{};

  std::vector<wire::Subscription> subscriptions_;  // last: reset first on destruction
};

}  // namespace adit::agent
