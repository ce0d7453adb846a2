#pragma once

// In-process Bus for tests of server + agents in one process. Several InMemoryBus objects
// on one InMemoryNetwork behave like DDS participants on one domain: latched topics are
// held by the publishing bus (gone when it is destroyed, like a DDS writer's history),
// handlers run on each receiving bus's own delivery thread, maps travel as chunks through
// the same MapSender/MapAssembler as DdsBus (so chunk faults can be injected).

#include "adit/wire/bus.hpp"

#include <memory>

namespace adit::wire {

namespace internal {
class InMemoryHub;
class InMemoryEndpoint;
}  // namespace internal

/// The shared medium of a set of InMemoryBus objects (the "domain"). Thread-safe.
class InMemoryNetwork {
 public:
  InMemoryNetwork();
  ~InMemoryNetwork();
  InMemoryNetwork(const InMemoryNetwork&) = delete;
  InMemoryNetwork& operator=(const InMemoryNetwork&) = delete;

 private:
  friend class InMemoryBus;
  std::shared_ptr<internal::InMemoryHub> hub_;
};

/// A Bus endpoint on an InMemoryNetwork. Thread-safe (contract in bus.hpp).
class InMemoryBus final : public Bus {
 public:
  /// A bus on its own private network (a single endpoint that talks to itself).
  explicit InMemoryBus(BusOptions options = {});
  /// A bus on `network`, which must outlive it. Throws std::invalid_argument on bad options.
  InMemoryBus(InMemoryNetwork& network, BusOptions options = {});
  /// Stops delivery; peers see liveliness lost for robots whose state this bus published.
  ~InMemoryBus() override;
  InMemoryBus(const InMemoryBus&) = delete;
  InMemoryBus& operator=(const InMemoryBus&) = delete;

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

 private:
  std::unique_ptr<InMemoryNetwork> own_network_;
  std::shared_ptr<internal::InMemoryEndpoint> endpoint_;
};

}  // namespace adit::wire
