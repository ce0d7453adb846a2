#pragma once

// One subscription's handler behind the bus boundary: calls never overlap, exceptions are
// caught, logged the first time and counted, and close() waits for a running call.

#include "adit/wire/bus.hpp"
#include "log.hpp"

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <utility>

namespace adit::wire::internal {

/// A guarded handler; shared by the subscription and the transport callback.
template <class T>
class HandlerSlot {
 public:
  /// `errors` counts caught exceptions and must outlive the slot.
  HandlerSlot(Handler<T> handler, std::string topic, std::atomic<std::uint64_t>& errors)
      : handler_(std::move(handler)), topic_(std::move(topic)), errors_(errors) {}

  /// Calls the handler unless closed; never throws.
  void call(const T& value) noexcept {
    std::lock_guard lock(mutex_);
    if (!open_) return;
    try {
      handler_(value);
    } catch (const std::exception& e) {
      failed("exception: " + std::string(e.what()));
    } catch (...) {
      failed("unknown exception");
    }
  }
  /// No call runs after this returns (waits for a running one). Not from the handler.
  void close() {
    std::lock_guard lock(mutex_);
    open_ = false;
  }

 private:
  void failed(const std::string& what) noexcept {
    errors_.fetch_add(1, std::memory_order_relaxed);
    if (!logged_) {
      logged_ = true;
      log_error("handler of " + topic_ + " threw " + what +
                " (caught; later failures of this subscription are only counted)");
    }
  }

  Handler<T> handler_;
  std::string topic_;
  std::atomic<std::uint64_t>& errors_;
  std::mutex mutex_;
  bool open_{true};
  bool logged_{false};
};

/// Adds the map counters of `from` to `into`.
inline void add_map_stats(BusStats& into, const BusStats& from) {
  into.maps_delivered += from.maps_delivered;
  into.map_chunks_received += from.map_chunks_received;
  into.map_chunks_duplicate += from.map_chunks_duplicate;
  into.map_chunks_invalid += from.map_chunks_invalid;
  into.map_checksum_failures += from.map_checksum_failures;
  into.map_requests_sent += from.map_requests_sent;
  into.map_transfers_abandoned += from.map_transfers_abandoned;
}

}  // namespace adit::wire::internal
