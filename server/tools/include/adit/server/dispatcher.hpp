#pragma once

#include "adit/core/mission.hpp"
#include "adit/wire/bus.hpp"

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace adit::server {

/// Farthest a progress sample's seq may lie beyond the highest one recorded for its
/// assignment (or beyond 0 before the first). The agent numbers samples from 0 without gaps
/// and re-sends all of them after a link loss, so a real gap is only what DDS dropped: at
/// most the progress writer's history (1000 samples, topic_qos.cpp) plus what was sent
/// during an undetected link loss. 2^20 samples is over a day of 10 Hz ticks; a seq beyond
/// it is a corrupt or hostile sample (it would make the assignment look incomplete forever).
inline constexpr std::uint64_t kMaxSeqJump = std::uint64_t{1} << 20;

/// Everything the dispatcher heard about one assignment.
struct AssignmentRecord {
  core::Assignment assignment;                             ///< as last published
  std::map<std::uint64_t, core::ProgressSample> progress;  ///< by seq, duplicates dropped
  std::uint64_t duplicates{0};                             ///< progress samples received again
  std::uint64_t seq_jumps{0};  ///< samples dropped: seq over kMaxSeqJump past the highest
  std::optional<core::TaskResult> result;
  std::vector<core::CommandAck> acks;
  std::optional<core::MapBlob> observed_map;
};

/// Seqs first..last (inclusive).
struct SeqRange {
  std::uint64_t first{0};
  std::uint64_t last{0};
};

/// Whether every progress sample of an assignment arrived. Its size is bounded whatever seqs
/// arrived: missing seqs are counted, and listed as at most kMaxListedRanges ranges.
struct SequenceCheck {
  static constexpr std::size_t kMaxListedRanges = 64;

  std::size_t received{0};  ///< distinct seqs
  std::uint64_t duplicates{0};
  std::uint64_t seq_jumps{0};            ///< samples dropped for a seq too far ahead (kMaxSeqJump)
  std::uint64_t missing{0};              ///< seqs below the highest one that never arrived
  std::vector<SeqRange> missing_ranges;  ///< the first kMaxListedRanges runs of them, in order
  bool final_received{false};            ///< the sample with phase kDone is here

  /// Final sample here and nothing missing.
  [[nodiscard]] bool complete() const { return final_received && missing == 0; }
};

/// Stands in for adit-server (until it exists; then a test tool): publishes maps and
/// assignments over the Bus, keeps each active assignment's lease fresh, sends commands and
/// records progress (de-duplicated by seq), acknowledgements, results, observed maps and
/// the robots that announced themselves (RobotInfo).
///
/// Thread-safe: Bus handlers record under a mutex; the waiting functions block the caller
/// (host time, bounded by their timeout).
class Dispatcher {
 public:
  /// Subscribes on `bus` (which must outlive the dispatcher).
  explicit Dispatcher(wire::Bus& bus);
  ~Dispatcher();
  Dispatcher(const Dispatcher&) = delete;
  Dispatcher& operator=(const Dispatcher&) = delete;

  /// Publishes a map version (latched).
  void publish_map(const core::MapBlob& map);
  /// Publishes an assignment and starts recording it; throws std::invalid_argument when an
  /// assignment with that id is already recorded with a newer epoch.
  void assign(const core::Assignment& assignment);
  /// Re-publishes every assignment that has no result yet (the agents' link lease). Call
  /// about once a second.
  void refresh();
  /// Takes an assignment away: re-publishes it with epoch + 1 and `revoked` set. Throws
  /// std::invalid_argument for an unknown id.
  void revoke(const std::string& assignment_id);
  /// Sends a command to a robot with the epoch of its assignment; returns the command id.
  std::uint64_t command(const std::string& assignment_id, core::CommandKind kind);

  /// Waits until the assignment has a result; false on timeout.
  [[nodiscard]] bool wait_for_result(const std::string& assignment_id,
                                     std::chrono::milliseconds timeout) const;
  /// Waits until the result is here and `check` is complete; false on timeout.
  [[nodiscard]] bool wait_for_all_progress(const std::string& assignment_id,
                                           std::chrono::milliseconds timeout) const;
  /// Waits until the map the robot observed during the assignment arrived; false on timeout.
  [[nodiscard]] bool wait_for_observed_map(const std::string& assignment_id,
                                           std::chrono::milliseconds timeout) const;
  /// Waits until an agent announced `robot_id` (its latched RobotInfo); nullopt on timeout.
  [[nodiscard]] std::optional<core::RobotInfo> wait_for_robot(
      const std::string& robot_id, std::chrono::milliseconds timeout) const;
  /// Waits until an acknowledgement of `command_id` arrived; nullopt on timeout.
  [[nodiscard]] std::optional<core::CommandAck> wait_for_ack(
      const std::string& assignment_id, std::uint64_t command_id,
      std::chrono::milliseconds timeout) const;
  /// A copy of what was recorded; throws std::invalid_argument for an unknown id.
  [[nodiscard]] AssignmentRecord record(const std::string& assignment_id) const;
  /// The sequence check of an assignment; throws std::invalid_argument for an unknown id.
  [[nodiscard]] SequenceCheck check(const std::string& assignment_id) const;

 private:
  [[nodiscard]] static SequenceCheck check_locked(const AssignmentRecord& r);

  wire::Bus& bus_;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::map<std::string, AssignmentRecord> records_;
  std::map<std::string, core::RobotInfo> robots_;  // by robot_id, as last announced
  std::uint64_t next_command_id_{1};
  std::vector<wire::Subscription> subscriptions_;  // last: reset first on destruction
};

}  // namespace adit::server
