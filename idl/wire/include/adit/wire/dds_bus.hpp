#pragma once

// The Bus over Fast DDS 2.9: one DomainParticipant per DdsBus, one writer per topic, one
// reader per subscription (so each subscription gets the latched values as a late joiner).
// QoS per topic: dds_qos.hpp. Handlers run on Fast DDS listener threads (contract in
// bus.hpp); a background thread drives map-transfer retries every 100 ms.

#include "adit/wire/bus.hpp"
#include "adit/wire/participant_config.hpp"

#include <memory>

namespace adit::wire {

namespace internal {
class DdsCore;
}  // namespace internal

/// A Bus endpoint on one DDS domain. Thread-safe (contract in bus.hpp).
class DdsBus final : public Bus {
 public:
  /// Creates the participant, topics and writers. Throws std::invalid_argument for a bad
  /// `config`/`options` (domain id outside 0..232, unreadable or invalid XML profile, ...)
  /// and std::runtime_error, saying which step failed, when Fast DDS refuses an entity.
  explicit DdsBus(const ParticipantConfig& config, BusOptions options = {});
  /// Ends every subscription, deletes all entities and the participant (which removes its
  /// shared-memory files).
  ~DdsBus() override;
  DdsBus(const DdsBus&) = delete;
  DdsBus& operator=(const DdsBus&) = delete;

  void publish(const core::RobotInfo& info) override;
  void publish(const core::RobotState& state) override;
  void publish(const core::Assignment& assignment) override;
  void publish(const core::ProgressSample& progress) override;
  void publish(const core::TaskResult& result) override;
  void publish(const core::Command& command) override;
  void publish(const core::CommandAck& ack) override;
  void publish(const core::MapBlob& map) override;

  [[nodiscard]] Subscription subscribe_robot_info(Handler<core::RobotInfo> h) override;
  [[nodiscard]] Subscription subscribe_robot_state(Handler<core::RobotState> h) override;
  [[nodiscard]] Subscription subscribe_assignment(Handler<core::Assignment> h) override;
  [[nodiscard]] Subscription subscribe_progress(Handler<core::ProgressSample> h) override;
  [[nodiscard]] Subscription subscribe_task_result(Handler<core::TaskResult> h) override;
  [[nodiscard]] Subscription subscribe_command(Handler<core::Command> h) override;
  [[nodiscard]] Subscription subscribe_command_ack(Handler<core::CommandAck> h) override;
  [[nodiscard]] Subscription subscribe_map(Handler<core::MapBlob> h) override;
  [[nodiscard]] Subscription subscribe_observed_map(Handler<core::MapBlob> h) override;
  [[nodiscard]] Subscription subscribe_liveliness(Handler<LivelinessEvent> h) override;

  [[nodiscard]] BusStats stats() const override;

  /// Number of remote or local readers matched by this bus's writer of `topic_name`'s
  /// topic, for tests and tools that wait for discovery ("adit/task/assignment", ...);
  /// 0 for an unknown name.
  [[nodiscard]] int matched_readers(std::string_view topic_name) const;

 private:
  std::shared_ptr<internal::DdsCore> core_;
};

}  // namespace adit::wire
