#include "adit/wire/map_transfer.hpp"

#include "adit/core/checksum.hpp"
#include "log.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <utility>

namespace adit::wire {

namespace {

// A zeroed buffer of `size` bytes for a whole map. Its 2 MiB-aligned interior is advised to
// use transparent huge pages: first-touching a 20 MB map in 4 KiB pages cost 60-120 ms of
// page faults on the 2-core benchmark VM, ~15 ms in 2 MiB pages. Only advice: where THP is
// off (or the advice fails) the buffer is the same, in small pages.
std::vector<std::uint8_t> map_buffer(std::size_t size) {
  constexpr std::uintptr_t kHugePage = std::uintptr_t{2} << 20;
  std::vector<std::uint8_t> v;
  v.reserve(size);
  const auto begin = reinterpret_cast<std::uintptr_t>(v.data());
  const std::uintptr_t first = (begin + kHugePage - 1) & ~(kHugePage - 1);
  const std::uintptr_t last = (begin + size) & ~(kHugePage - 1);
  if (last > first) (void)::madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
  v.resize(size);
  return v;
}

}  // namespace

void BusOptions::validate() const {
  if (name.empty()) throw std::invalid_argument("BusOptions.name must not be empty");
  if (map_chunk_bytes < 1 || map_chunk_bytes > kMaxChunkBytes) {
    throw std::invalid_argument("BusOptions.map_chunk_bytes must be in 1.." +
                                std::to_string(kMaxChunkBytes) + ", got " +
                                std::to_string(map_chunk_bytes));
  }
  if (map_retry_interval.count() <= 0) {
    throw std::invalid_argument("BusOptions.map_retry_interval must be > 0 ms");
  }
  if (map_max_retries < 0) throw std::invalid_argument("BusOptions.map_max_retries must be >= 0");
  if (map_max_bytes == 0) throw std::invalid_argument("BusOptions.map_max_bytes must be > 0");
  const auto probability = [](double p, const char* field) {
    if (!(p >= 0.0 && p <= 1.0)) {
      throw std::invalid_argument(std::string("BusOptions.map_faults.") + field +
                                  " must be in [0, 1]");
    }
  };
  probability(map_faults.drop_probability, "drop_probability");
  probability(map_faults.duplicate_probability, "duplicate_probability");
}

MapSender::MapSender(std::string sender_id, const BusOptions& options, WriteChunk write)
    : sender_id_(std::move(sender_id)),
      options_(options),
      write_(std::move(write)),
      faults_rng_(options.map_faults.seed) {
  options_.validate();
}

std::uint32_t MapSender::chunk_count(std::uint64_t size) const {
  const std::uint64_t n = (size + options_.map_chunk_bytes - 1) / options_.map_chunk_bytes;
  return static_cast<std::uint32_t>(std::max<std::uint64_t>(n, 1));  // an empty map: 1 chunk
}

void MapSender::publish(const core::MapBlob& map) {
  if (map.map_id.empty()) throw std::invalid_argument("MapBlob.map_id must not be empty");
  if (map.format.empty()) throw std::invalid_argument("MapBlob.format must not be empty");
  if (map.bytes.size() > options_.map_max_bytes) {
    throw std::invalid_argument("MapBlob.bytes: " + std::to_string(map.bytes.size()) +
                                " bytes exceed map_max_bytes " +
                                std::to_string(options_.map_max_bytes));
  }
  if (map.checksum != core::checksum64(map.bytes)) {
    throw std::invalid_argument("MapBlob.checksum must be core::checksum64 of its bytes");
  }
  auto copy = std::make_shared<core::MapBlob>();
  copy->map_id = map.map_id;
  copy->version = map.version;
  copy->format = map.format;
  copy->checksum = map.checksum;
  copy->bytes = map_buffer(map.bytes.size());
  std::copy(map.bytes.begin(), map.bytes.end(), copy->bytes.begin());
  std::shared_ptr<const core::MapBlob> held = std::move(copy);
  std::vector<std::uint32_t> all(chunk_count(map.bytes.size()));
  for (std::uint32_t i = 0; i < all.size(); ++i) all[i] = i;
  {
    std::lock_guard lock(mutex_);
    current_[map.map_id] = held;
  }
  write_chunks(held, std::move(all));
}

std::size_t MapSender::answer(const MapRequest& request) {
  if (request.sender_id != sender_id_) return 0;
  std::shared_ptr<const core::MapBlob> held;
  {
    std::lock_guard lock(mutex_);
    const auto it = current_.find(request.map_id);
    if (it == current_.end() || it->second->version != request.version) return 0;
    held = it->second;
  }
  const std::uint32_t count = chunk_count(held->bytes.size());
  std::vector<std::uint32_t> indices;
  if (request.missing.empty()) {
    for (std::uint32_t i = 0; i < count; ++i) indices.push_back(i);
  } else {
    for (const auto i : request.missing) {
      if (i < count) indices.push_back(i);
    }
  }
  const std::size_t n = indices.size();
  write_chunks(held, std::move(indices));
  return n;
}

void MapSender::write_chunks(const std::shared_ptr<const core::MapBlob>& map,
                             std::vector<std::uint32_t> indices) {
  const ChunkFaults& faults = options_.map_faults;
  if (faults.reverse_order) std::reverse(indices.begin(), indices.end());
  const std::uint64_t total = map->bytes.size();
  const std::uint32_t count = chunk_count(total);
  MapChunk chunk;
  chunk.sender_id = sender_id_;
  chunk.map_id = map->map_id;
  chunk.version = map->version;
  chunk.format = map->format;
  chunk.count = count;
  chunk.total_size = total;
  chunk.checksum = map->checksum;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (const auto index : indices) {
    int copies = 1;
    {
      std::lock_guard lock(mutex_);  // the generator is shared by concurrent writers
      if (faults.drop_probability > 0.0 && uniform(faults_rng_) < faults.drop_probability) {
        copies = 0;
      } else if (faults.duplicate_probability > 0.0 &&
                 uniform(faults_rng_) < faults.duplicate_probability) {
        copies = 2;
      }
    }
    chunk.index = index;
    chunk.offset = std::uint64_t{index} * options_.map_chunk_bytes;
    const std::uint64_t end =
        std::min<std::uint64_t>(total, chunk.offset + options_.map_chunk_bytes);
    const auto first = map->bytes.begin() + static_cast<std::ptrdiff_t>(chunk.offset);
    chunk.bytes.assign(first, map->bytes.begin() + static_cast<std::ptrdiff_t>(end));
    for (int k = 0; k < copies; ++k) write_(chunk);
  }
}

MapAssembler::MapAssembler(std::string own_id, const BusOptions& options, Deliver deliver,
                           Request request)
    : own_id_(std::move(own_id)),
      options_(options),
      deliver_(std::move(deliver)),
      request_(std::move(request)) {
  options_.validate();
}

bool MapAssembler::consistent(const Transfer& t, const MapChunk& c) const {
  return t.count == c.count && t.total_size == c.total_size && t.checksum == c.checksum &&
         t.format == c.format;
}

MapRequest MapAssembler::request_for(const Key& key, const Transfer& t) const {
  MapRequest r;
  r.requester_id = own_id_;
  r.sender_id = std::get<0>(key);
  r.map_id = std::get<1>(key);
  r.version = std::get<2>(key);
  for (std::uint32_t i = 0; i < t.count && r.missing.size() < MapRequest::kMaxMissing; ++i) {
    if (!t.have[i]) r.missing.push_back(i);
  }
  if (r.missing.size() == t.count) r.missing.clear();  // everything: say so briefly
  return r;
}

void MapAssembler::on_chunk(const MapChunk& c, Clock::time_point now) {
  if (c.sender_id == own_id_) return;
  std::optional<core::MapBlob> complete;
  std::optional<MapRequest> again;
  {
    std::lock_guard lock(mutex_);
    ++stats_.map_chunks_received;
    const auto done = delivered_.find(c.map_id);
    if (done != delivered_.end() && c.version <= done->second) {
      ++stats_.map_chunks_duplicate;
      return;
    }
    const bool shape_ok = c.count > 0 && c.index < c.count &&
                          c.total_size <= options_.map_max_bytes && c.offset <= c.total_size &&
                          c.bytes.size() <= c.total_size - c.offset &&
                          c.total_size <= std::uint64_t{c.count} * BusOptions::kMaxChunkBytes;
    if (!shape_ok) {
      ++stats_.map_chunks_invalid;
      return;
    }
    const Key key{c.sender_id, c.map_id, c.version};
    auto it = transfers_.find(key);
    if (it != transfers_.end() && !consistent(it->second, c)) {
      // Same identity, different content: the sender restarted with new data. Start over.
      ++stats_.map_chunks_invalid;
      transfers_.erase(it);
      it = transfers_.end();
    }
    if (it == transfers_.end()) {
      // One transfer per (sender, map): a newer version supersedes an older incomplete one,
      // and a chunk older than the one in progress is stale (e.g. a late joiner's history).
      bool stale = false;
      for (auto i = transfers_.begin(); i != transfers_.end();) {
        const auto& [sender, id, version] = i->first;
        if (sender == c.sender_id && id == c.map_id) {
          if (version > c.version) stale = true;
          if (version < c.version) {
            i = transfers_.erase(i);
            continue;
          }
        }
        ++i;
      }
      if (stale) {
        ++stats_.map_chunks_duplicate;
        return;
      }
      Transfer t;
      t.format = c.format;
      t.count = c.count;
      t.total_size = c.total_size;
      t.checksum = c.checksum;
      t.bytes = map_buffer(c.total_size);
      t.have.assign(c.count, false);
      it = transfers_.emplace(key, std::move(t)).first;
    }
    Transfer& t = it->second;
    t.last_activity = now;
    if (t.have[c.index]) {
      ++stats_.map_chunks_duplicate;
      return;
    }
    std::copy(c.bytes.begin(), c.bytes.end(),
              t.bytes.begin() + static_cast<std::ptrdiff_t>(c.offset));
    t.have[c.index] = true;
    ++t.have_count;
    if (t.have_count < t.count) return;

    if (core::checksum64(t.bytes) != t.checksum) {
      ++stats_.map_checksum_failures;
      log_error("map '" + c.map_id + "' v" + std::to_string(c.version) + " from " + c.sender_id +
                ": checksum mismatch, asking for every chunk again");
      t.have.assign(t.count, false);
      t.have_count = 0;
      t.retries = 0;
      again = request_for(key, t);
      ++stats_.map_requests_sent;
    } else {
      complete.emplace();
      complete->map_id = c.map_id;
      complete->version = c.version;
      complete->format = t.format;
      complete->checksum = t.checksum;
      complete->bytes = std::move(t.bytes);
      delivered_[c.map_id] = c.version;
      ++stats_.maps_delivered;
      // Older or equal versions of this map are now useless.
      for (auto i = transfers_.begin(); i != transfers_.end();) {
        if (std::get<1>(i->first) == c.map_id && std::get<2>(i->first) <= c.version) {
          i = transfers_.erase(i);
        } else {
          ++i;
        }
      }
    }
  }
  if (again) request_(*again);
  if (complete) {
    std::lock_guard lock(deliver_mutex_);
    deliver_(*complete);
  }
}

void MapAssembler::poll(Clock::time_point now) {
  std::vector<MapRequest> requests;
  {
    std::lock_guard lock(mutex_);
    for (auto it = transfers_.begin(); it != transfers_.end();) {
      Transfer& t = it->second;
      if (now - t.last_activity < options_.map_retry_interval) {
        ++it;
        continue;
      }
      if (t.retries >= options_.map_max_retries) {
        ++stats_.map_transfers_abandoned;
        log_error("map '" + std::get<1>(it->first) + "' v" +
                  std::to_string(std::get<2>(it->first)) + " from " + std::get<0>(it->first) +
                  ": abandoned after " + std::to_string(t.retries) + " retries with " +
                  std::to_string(t.have_count) + "/" + std::to_string(t.count) + " chunks");
        it = transfers_.erase(it);
        continue;
      }
      ++t.retries;
      t.last_activity = now;
      requests.push_back(request_for(it->first, t));
      ++stats_.map_requests_sent;
      ++it;
    }
  }
  for (const auto& r : requests) request_(r);
}

BusStats MapAssembler::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

}  // namespace adit::wire
