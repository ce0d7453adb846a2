#pragma once

// Transport-independent map transfer, shared by DdsBus and InMemoryBus.
//
// Protocol: the sender splits a MapBlob into chunks of at most BusOptions::map_chunk_bytes,
// each carrying the whole map's identity (sender, map id, version, format, size, checksum)
// and its own index and byte offset, and writes them on the chunk topic (latched per
// (map_id, index) so a late joiner gets the newest version). The receiver reassembles per
// (sender, map id, version), ignores duplicates and chunks of versions not newer than the
// one it delivered, accepts any order, and hands the map to its handler only when every
// chunk is there and core::checksum64 matches: the version switch is atomic. A receiver
// whose incomplete transfer got no chunk for `map_retry_interval` sends a MapRequest listing
// the missing chunks to that sender, which re-writes them if it still holds that version;
// after `map_max_retries` unanswered requests the transfer is abandoned (counted). A
// checksum mismatch drops the assembled bytes and asks for every chunk again.
// Limit: a transfer of which no chunk at all arrives is not detected by the receiver (DDS
// reliability makes that happen only when the sender is gone).

#include "adit/core/mission.hpp"
#include "adit/wire/bus.hpp"

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <tuple>
#include <vector>

namespace adit::wire {

/// One piece of a map version on the wire.
struct MapChunk {
  std::string sender_id;  ///< the publishing bus
  std::string map_id;
  std::uint64_t version{0};
  std::string format;
  std::uint32_t index{0};
  std::uint32_t count{0};
  std::uint64_t offset{0};      ///< byte offset of `bytes` in the map
  std::uint64_t total_size{0};  ///< bytes of the whole map
  std::uint64_t checksum{0};    ///< core::checksum64 of the whole map
  std::vector<std::uint8_t> bytes;
};

/// A receiver asking a sender to re-write chunks of one map version.
struct MapRequest {
  /// Most indices listed in one request (the wire bound).
  static constexpr std::size_t kMaxMissing = 4096;

  std::string requester_id;
  std::string sender_id;  ///< the bus that published the map
  std::string map_id;
  std::uint64_t version{0};
  std::vector<std::uint32_t> missing;  ///< empty: every chunk
};

/// Splits maps into chunks, keeps the newest version per map id, answers requests.
/// Thread-safe; `write` may be called concurrently from publish() and answer().
class MapSender {
 public:
  /// Writes one chunk to the transport; throws std::runtime_error when it refuses.
  using WriteChunk = std::function<void(const MapChunk&)>;

  /// `options` must be valid (throws std::invalid_argument otherwise).
  MapSender(std::string sender_id, const BusOptions& options, WriteChunk write);

  /// Validates `map` (ids non-empty, checksum == checksum64(bytes), size <= map_max_bytes;
  /// std::invalid_argument otherwise), keeps it as the current version of its id, writes
  /// every chunk (through the injected faults).
  void publish(const core::MapBlob& map);
  /// Re-writes the requested chunks when the request is for this sender and the version it
  /// holds; returns the number of chunks written (0: not ours or no longer held).
  std::size_t answer(const MapRequest& request);
  /// Chunks a map of `size` bytes takes.
  [[nodiscard]] std::uint32_t chunk_count(std::uint64_t size) const;

 private:
  void write_chunks(const std::shared_ptr<const core::MapBlob>& map,
                    std::vector<std::uint32_t> indices);

  std::string sender_id_;
  BusOptions options_;
  WriteChunk write_;
  std::mutex mutex_;
  std::map<std::string, std::shared_ptr<const core::MapBlob>> current_;
  std::mt19937_64 faults_rng_;
};

/// Reassembles maps from chunks; delivers complete, verified versions; asks for retries.
/// Thread-safe; deliver and request are called without the internal lock held, and deliver
/// calls never overlap.
class MapAssembler {
 public:
  using Clock = std::chrono::steady_clock;
  /// Receives each complete, verified map version.
  using Deliver = std::function<void(const core::MapBlob&)>;
  /// Sends a request to the transport.
  using Request = std::function<void(const MapRequest&)>;

  /// `own_id`: chunks from this sender are ignored. `options` must be valid.
  MapAssembler(std::string own_id, const BusOptions& options, Deliver deliver, Request request);

  /// Takes one chunk received at `now`.
  void on_chunk(const MapChunk& chunk, Clock::time_point now);
  /// Sends requests for transfers stalled since `map_retry_interval`, abandons those past
  /// `map_max_retries`. Call periodically (the buses do, every ~100 ms).
  void poll(Clock::time_point now);
  /// Counters (the map_* fields of BusStats).
  [[nodiscard]] BusStats stats() const;

 private:
  struct Transfer {
    std::string format;
    std::uint32_t count{0};
    std::uint64_t total_size{0};
    std::uint64_t checksum{0};
    std::vector<std::uint8_t> bytes;
    std::vector<bool> have;
    std::uint32_t have_count{0};
    Clock::time_point last_activity;
    int retries{0};
  };
  using Key = std::tuple<std::string, std::string, std::uint64_t>;  // sender, map id, version

  [[nodiscard]] bool consistent(const Transfer& t, const MapChunk& c) const;
  [[nodiscard]] MapRequest request_for(const Key& key, const Transfer& t) const;

  std::string own_id_;
  BusOptions options_;
  Deliver deliver_;
  Request request_;
  std::mutex deliver_mutex_;
  mutable std::mutex mutex_;
  std::map<Key, Transfer> transfers_;
  std::map<std::string, std::uint64_t> delivered_;  // map id -> newest delivered version
  BusStats stats_;
};

}  // namespace adit::wire
