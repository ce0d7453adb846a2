#pragma once

// Live events of the server (robot.state, progress, decision, task.finished, robot.lost,
// mission.ended, map.changed) published in process to their subscribers: the HTTP API's
// Server-Sent Events stream and the webhooks. A publisher never waits for a subscriber: each
// subscription has a bounded queue that drops its oldest events, counted, when it is full.

#include <nlohmann/json.hpp>

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace adit::server {

/// The types the server publishes: robot.state, progress, decision, task.finished,
/// robot.lost, mission.ended, map.changed (what webhooks may name).
[[nodiscard]] const std::vector<std::string>& server_event_types();

/// Whether `type` can name events: not empty, only letters, digits, '.', '_', '-'.
[[nodiscard]] bool is_event_type(std::string_view type);

/// One live event. `id` is given by the hub: 1, 2, 3, ... in publishing order (per hub, so
/// they restart with the server); `stamp_s` is Unix seconds; `data` is the event's JSON.
struct LiveEvent {
  std::uint64_t id{0};
  std::string type;
  nlohmann::json data;
  double stamp_s{0};
};

/// Publish/subscribe of live events with a ring of the most recent ones, replayed to a
/// subscriber that names the last event it saw (SSE `Last-Event-ID`). Thread-safe. A
/// subscription may outlive its hub (it is then closed).
class EventHub {
 public:
  class Subscription;

  /// Keeps the last `replay` events for replay (0: none kept).
  explicit EventHub(std::size_t replay = 1024);
  ~EventHub();
  EventHub(const EventHub&) = delete;
  EventHub& operator=(const EventHub&) = delete;

  /// Gives the event the next id, keeps it in the ring and queues it to every open
  /// subscription whose types include it; returns the id. Never blocks on a subscriber
  /// (O(subscribers)); after close() events are still numbered and kept but go to no one.
  /// Throws std::invalid_argument for a `type` that is not is_event_type (it becomes the SSE
  /// `event:` line).
  std::uint64_t publish(std::string type, nlohmann::json data, double stamp_s);

  /// A new subscription to the events of `types` (empty: every type) published from now on,
  /// queueing at most `queue_limit` (>= 1) of them. With `last_event_id`, first the kept
  /// events that followed it (of those types) are queued: when the ring no longer holds all
  /// that followed it, those kept are queued and Subscription::missed() counts the others;
  /// an id this hub never gave (from an earlier run of the server) replays the whole ring.
  /// After close() the subscription is closed at once. Throws std::invalid_argument for a
  /// `queue_limit` of 0.
  [[nodiscard]] std::shared_ptr<Subscription> subscribe(
      std::set<std::string> types = {}, std::optional<std::uint64_t> last_event_id = std::nullopt,
      std::size_t queue_limit = 4096);

  /// Closes every subscription (waking every next()) and those subscribed later: shutdown.
  void close();

  /// The id the last publish gave, 0 before the first.
  [[nodiscard]] std::uint64_t last_id() const;
  /// Open subscriptions.
  [[nodiscard]] std::size_t subscribers() const;

 private:
  struct Core;
  std::shared_ptr<Core> core_;
};

/// One subscriber's queue of events. Thread-safe; next() is meant for one consumer thread.
/// Unsubscribes on close() or destruction.
class EventHub::Subscription {
 public:
  struct Key;  // only the hub makes subscriptions
  Subscription(const Key&, std::weak_ptr<Core> core, std::set<std::string> types,
               std::size_t queue_limit);
  ~Subscription();
  Subscription(const Subscription&) = delete;
  Subscription& operator=(const Subscription&) = delete;

  /// The oldest queued event, waiting up to `wait` for one; nullopt when none came in time or
  /// the subscription is closed (closed() tells which).
  [[nodiscard]] std::optional<LiveEvent> next(std::chrono::milliseconds wait);
  /// Events dropped from this queue because it was full (the oldest go first).
  [[nodiscard]] std::uint64_t dropped() const;
  /// Events after the subscription's `last_event_id` that the ring no longer held.
  [[nodiscard]] std::uint64_t missed() const;
  /// Whether close() was called here or on the hub (or the hub is gone).
  [[nodiscard]] bool closed() const;
  /// Unsubscribes and wakes a waiting next(); queued events are discarded. Idempotent.
  void close();

 private:
  friend class EventHub;
  /// Queues `e` if its type is wanted, dropping the oldest when full (the hub's lock held).
  void offer(const std::shared_ptr<const LiveEvent>& e);
  void close_queue();

  const std::weak_ptr<Core> core_;
  const std::set<std::string> types_;
  const std::size_t queue_limit_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::shared_ptr<const LiveEvent>> queue_;
  std::uint64_t dropped_{0};
  std::uint64_t missed_{0};
  bool closed_{false};
};

/// The event as one SSE message: "id: N\nevent: TYPE\ndata: <one-line JSON>\n\n" (invalid
/// UTF-8 in the data replaced by U+FFFD).
[[nodiscard]] std::string sse_frame(const LiveEvent& e);

/// An SSE comment (": text\n\n"), ignored by clients: keeps an idle connection alive. Line
/// breaks in `text` become spaces.
[[nodiscard]] std::string sse_comment(std::string_view text);

}  // namespace adit::server
