#pragma once

// The message bus between adit-server and adit-agent, in core types only. Implementations:
// DdsBus (Fast DDS, between processes and hosts) and InMemoryBus (one process, for tests of
// server + agents together). Both pass the same contract suite (tests/wire).
//
// Threading contract (both implementations):
// - Every member function of Bus is thread-safe.
// - Handlers run on a thread owned by the bus (a Fast DDS listener thread for DdsBus, the
//   bus's delivery thread for InMemoryBus), never inside publish(). Calls of one
//   subscription's handler never overlap; different subscriptions may run concurrently.
// - A handler may publish and subscribe. It must not destroy its own Subscription (that
//   waits for the handler to return: deadlock). It should return quickly.
// - An exception thrown by a handler is caught at the bus boundary, logged (first time per
//   subscription) and counted in BusStats::handler_errors; it never reaches the transport.
// - Latched topics (robot info, assignment, task result, map) deliver the current value of
//   every key to a subscription made after it was published ("late joiner").
// - A record published on a bus is delivered to that bus's own subscriptions too, except
//   maps: a bus never delivers a map it published itself.

#include "adit/core/mission.hpp"

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>

namespace adit::wire {

/// Callback invoked with each received record (see the threading contract above).
template <class T>
using Handler = std::function<void(const T&)>;

/// What the transport knows about a robot's state writer (DDS liveliness; for InMemoryBus
/// the destruction of the bus that published the robot's state). Evidence only: presence is
/// decided by PresenceMonitor, never by a single event.
struct LivelinessEvent {
  std::string robot_id;
  bool alive{true};  ///< false: the writer lost liveliness or its participant went away
  /// True (once per pair of writers; DdsBus only): a second state writer announces
  /// `robot_id` while the first still does, i.e. both keep sending states for it: two live
  /// agents claim one id.
  bool duplicate{false};
};

/// Keeps a subscription active; destroying it (or reset()) ends it. Movable, not copyable.
/// After the destructor returns the handler is not running and will not be called again.
/// Safe to destroy after the bus that made it (then it does nothing).
class Subscription {
 public:
  Subscription() = default;
  /// Wraps the function that ends the subscription (called at most once).
  explicit Subscription(std::function<void()> cancel) : cancel_(std::move(cancel)) {}
  ~Subscription() { reset(); }
  Subscription(Subscription&& other) noexcept : cancel_(std::move(other.cancel_)) {
    other.cancel_ = nullptr;
  }
  Subscription& operator=(Subscription&& other) noexcept {
    if (this != &other) {
      reset();
      cancel_ = std::move(other.cancel_);
      other.cancel_ = nullptr;
    }
    return *this;
  }
  Subscription(const Subscription&) = delete;
  Subscription& operator=(const Subscription&) = delete;

  /// Ends the subscription now; no-op when already ended. Not from the handler itself.
  void reset() {
    if (cancel_) {
      auto cancel = std::move(cancel_);
      cancel_ = nullptr;
      cancel();
    }
  }
  /// True until reset() or move-from.
  [[nodiscard]] bool active() const { return static_cast<bool>(cancel_); }

 private:
  std::function<void()> cancel_;
};

/// Received samples rejected per topic: they failed conversion or their record's validate()
/// and no handler saw them. Each reader counts what it rejects (two subscriptions of a topic
/// count one bad sample twice). InMemoryBus validates on publish, so it rejects none.
struct RejectedSamples {
  std::uint64_t robot_info{0};
  std::uint64_t robot_state{0};
  std::uint64_t assignment{0};
  std::uint64_t progress{0};
  std::uint64_t task_result{0};
  std::uint64_t command{0};
  std::uint64_t command_ack{0};
  std::uint64_t map_chunk{0};
  std::uint64_t map_request{0};
  std::uint64_t observed_map_chunk{0};

  /// Sum over the topics.
  [[nodiscard]] std::uint64_t total() const;
};

/// Counters of one bus since construction (monotonic).
struct BusStats {
  std::uint64_t handler_errors{0};  ///< exceptions caught from handlers
  RejectedSamples rejected;         ///< received samples rejected, per topic
  /// Robot ids announced by two live state writers at once (LivelinessEvent::duplicate;
  /// counted by liveliness subscriptions).
  std::uint64_t duplicate_robot_ids{0};
  std::uint64_t maps_delivered{0};  ///< complete, verified maps handed to handlers
  std::uint64_t map_chunks_received{0};
  std::uint64_t map_chunks_duplicate{0};     ///< chunks already held (or of a delivered version)
  std::uint64_t map_chunks_invalid{0};       ///< inconsistent chunks dropped
  std::uint64_t map_checksum_failures{0};    ///< assembled maps whose checksum did not match
  std::uint64_t map_requests_sent{0};        ///< retries asked for by this bus's receivers
  std::uint64_t map_requests_served{0};      ///< retries answered by this bus's sender
  std::uint64_t map_transfers_abandoned{0};  ///< transfers given up after the last retry
};

/// One line for a log at exit, e.g. "rejected received samples: 3 (progress 2, assignment
/// 1); duplicate robot ids: 0".
[[nodiscard]] std::string describe_rejections(const BusStats& stats);

/// Injected faults on outgoing map chunks (tests only; all off by default).
struct ChunkFaults {
  double drop_probability{0.0};       ///< each chunk write is skipped with this probability
  double duplicate_probability{0.0};  ///< each chunk is written twice with this probability
  bool reverse_order{false};          ///< write the chunks of each batch last to first
  std::uint64_t seed{1};              ///< seeds the fault generator (deterministic)
};

/// Settings shared by every Bus implementation. Validated by `validate()`.
struct BusOptions {
  /// Largest chunk size the wire type allows (1 MiB).
  static constexpr std::size_t kMaxChunkBytes = std::size_t{1} << 20;

  std::string name{"adit"};                     ///< for logs and the sender id of maps
  std::size_t map_chunk_bytes{kMaxChunkBytes};  ///< bytes per map chunk, 1..kMaxChunkBytes
  /// A receiver whose incomplete map got no chunk for this long asks the sender for the
  /// missing chunks.
  std::chrono::milliseconds map_retry_interval{500};
  int map_max_retries{20};                              ///< then the transfer is abandoned
  std::uint64_t map_max_bytes{std::uint64_t{1} << 31};  ///< larger announced maps are refused
  ChunkFaults map_faults;                               ///< tests only

  /// Throws std::invalid_argument naming the bad field and what is accepted.
  void validate() const;
};

/// Typed publish/subscribe between server and agents, in core types.
///
/// publish() throws std::invalid_argument when a record does not fit the wire (a string or
/// sequence over its bound, a non-finite number where one is required, a MapBlob whose
/// checksum is not core::checksum64 of its bytes), and std::runtime_error when the transport
/// refuses the sample. Thread-safe (see the contract at the top of this header).
class Bus {
 public:
  virtual ~Bus() = default;

  /// Latched per robot_id (agent -> server).
  virtual void publish(const core::RobotInfo& info) = 0;
  /// Periodic, best effort (agent -> server); also the application heartbeat.
  virtual void publish(const core::RobotState& state) = 0;
  /// Latched per robot_id (server -> agent).
  virtual void publish(const core::Assignment& assignment) = 0;
  /// Reliable, not latched (agent -> server).
  virtual void publish(const core::ProgressSample& progress) = 0;
  /// Latched per (robot_id, assignment_id) (agent -> server).
  virtual void publish(const core::TaskResult& result) = 0;
  /// Reliable, not latched (server -> agent).
  virtual void publish(const core::Command& command) = 0;
  /// Reliable, not latched (agent -> server).
  virtual void publish(const core::CommandAck& ack) = 0;
  /// Splits the map into chunks and sends them; latched per map_id (newest version). Both
  /// directions. Receivers get the map only complete and verified, versions increasing.
  virtual void publish(const core::MapBlob& map) = 0;

  /// Handler for every robot's info.
  [[nodiscard]] virtual Subscription subscribe_robot_info(Handler<core::RobotInfo> h) = 0;
  /// Handler for every robot's state.
  [[nodiscard]] virtual Subscription subscribe_robot_state(Handler<core::RobotState> h) = 0;
  /// Handler for every assignment (filter on robot_id in the handler).
  [[nodiscard]] virtual Subscription subscribe_assignment(Handler<core::Assignment> h) = 0;
  /// Handler for every progress sample.
  [[nodiscard]] virtual Subscription subscribe_progress(Handler<core::ProgressSample> h) = 0;
  /// Handler for every task result.
  [[nodiscard]] virtual Subscription subscribe_task_result(Handler<core::TaskResult> h) = 0;
  /// Handler for every command (filter on robot_id in the handler).
  [[nodiscard]] virtual Subscription subscribe_command(Handler<core::Command> h) = 0;
  /// Handler for every command acknowledgement.
  [[nodiscard]] virtual Subscription subscribe_command_ack(Handler<core::CommandAck> h) = 0;
  /// Handler for each complete, verified map version from another bus, except maps robots
  /// observed (ids of core::observed_map_id): robots never receive each other's.
  [[nodiscard]] virtual Subscription subscribe_map(Handler<core::MapBlob> h) = 0;
  /// Handler for each complete, verified map a robot observed (agent -> server; over DDS on
  /// a topic of its own, adit/map/observed).
  [[nodiscard]] virtual Subscription subscribe_observed_map(Handler<core::MapBlob> h) = 0;
  /// Handler for liveliness evidence about robots' state writers.
  [[nodiscard]] virtual Subscription subscribe_liveliness(Handler<LivelinessEvent> h) = 0;

  /// Counters since construction.
  [[nodiscard]] virtual BusStats stats() const = 0;
};

}  // namespace adit::wire
