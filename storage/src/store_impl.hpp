#pragma once

#include "adit/storage/sqlite_store.hpp"
#include "keyset.hpp"
#include "sqlite.hpp"

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace adit::storage {

namespace internal {

/// Read-only connections handed out first come, first served: a query waits its turn while
/// all are busy (never overtaken by later ones, so no query starves under load).
class ReaderPool {
 public:
  /// Takes ownership of the connections.
  void add(std::unique_ptr<Connection> connection);
  [[nodiscard]] bool empty() const { return all_.empty(); }

  /// A connection held for the lifetime of the lease.
  class Lease {
   public:
    explicit Lease(ReaderPool& pool);
    ~Lease();
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    [[nodiscard]] Connection& connection() const { return *connection_; }

   private:
    ReaderPool& pool_;
    Connection* connection_;
  };

 private:
  // A caller waiting for a connection: handed one directly by the lease that frees it.
  struct Waiter {
    std::condition_variable handed;
    Connection* connection{nullptr};
  };
  std::vector<std::unique_ptr<Connection>> all_;
  std::mutex mutex_;
  std::vector<Connection*> idle_;
  std::deque<Waiter*> waiters_;  // in arrival order
};

}  // namespace internal

/// State behind SqliteStore: the writer connection, the read pool, options and clock.
struct SqliteStore::Impl {
  StoreOptions options;
  std::mutex write_mutex;
  std::unique_ptr<internal::Connection> writer;
  internal::ReaderPool readers;  // empty for ":memory:"

  /// Now on the configured clock, s.
  [[nodiscard]] double now() const;

  /// Runs `f(connection)` in one BEGIN IMMEDIATE transaction on the writer; commits when
  /// it returns an ok Result (or anything that is not a Result), rolls back otherwise.
  template <typename F>
  auto write(F&& f) {
    const std::lock_guard lock(write_mutex);
    internal::Transaction tx(*writer);
    auto result = f(*writer);
    if constexpr (requires { result.ok(); }) {
      if (!result.ok()) return result;
    }
    tx.commit();
    return result;
  }

  /// Runs `f(connection)` in one read transaction (every statement of it sees the same
  /// committed state) on a read connection, in turn, or on the writer for ":memory:".
  template <typename F>
  auto read(F&& f) {
    if (readers.empty()) {
      const std::lock_guard lock(write_mutex);
      return read_on(*writer, f);
    }
    const internal::ReaderPool::Lease lease(readers);
    return read_on(lease.connection(), f);
  }

  template <typename F>
  static auto read_on(internal::Connection& c, F& f) {
    internal::Transaction tx(c, internal::Transaction::Mode::kRead);
    auto result = f(c);
    tx.commit();
    return result;
  }

  /// Appends an audit event inside the current write transaction; returns its id.
  std::int64_t event(internal::Connection& c, std::string_view actor, std::string_view action,
                     std::string_view subject, std::string_view detail) const;
  /// kTooLarge result when `size` exceeds max_blob_bytes.
  [[nodiscard]] std::optional<std::string> blob_too_large(std::string_view what,
                                                          std::size_t size) const;
};

namespace internal {

/// Throws std::invalid_argument naming `field` when `value` is empty.
void require_text(std::string_view value, std::string_view field);

/// Throws std::invalid_argument naming `what` when a time bound is NaN or from_s > to_s.
void check_times(double from_s, double to_s, std::string_view what);

/// A failure result with a reason.
template <typename T = std::monostate>
Result<T> refuse(Outcome outcome, std::string reason) {
  Result<T> r;
  r.outcome = outcome;
  r.reason = std::move(reason);
  return r;
}

/// Packs doubles little-endian into a BLOB.
[[nodiscard]] std::vector<std::uint8_t> pack(std::span<const double> values);
/// Unpacks a BLOB of doubles in groups of `stride`; StorageError(kCorrupt) naming `what`.
[[nodiscard]] std::vector<double> unpack(const std::vector<std::uint8_t>& blob, std::size_t stride,
                                         std::string_view what);
[[nodiscard]] std::vector<std::uint8_t> pack_points(const std::vector<core::Vec3>& points);
[[nodiscard]] std::vector<core::Vec3> unpack_points(const std::vector<std::uint8_t>& blob);
[[nodiscard]] std::vector<std::uint8_t> pack_poses(const core::PoseSequence& poses);
[[nodiscard]] core::PoseSequence unpack_poses(const std::vector<std::uint8_t>& blob);
[[nodiscard]] std::vector<std::uint8_t> pack_boxes(const std::vector<Box>& boxes);
[[nodiscard]] std::vector<Box> unpack_boxes(const std::vector<std::uint8_t>& blob);

/// Reads an enum stored as its integer value; StorageError(kCorrupt) outside [0, count).
template <typename E>
E enum_column(const Query& q, int col, int count) {
  const int v = q.integer(col);
  if (v < 0 || v >= count) {
    throw StorageError(StorageErrorKind::kCorrupt,
                       "stored enum value " + std::to_string(v) + " out of range");
  }
  return static_cast<E>(v);
}

/// A nullable REAL column as double: NULL reads as NaN (SQLite stores NaN as NULL).
[[nodiscard]] double nan_column(const Query& q, int col);

/// Column list and reader of an assignment row (alias `a`, 12 columns from `first`).
inline constexpr const char* kAssignmentColumns =
    "a.assignment_id, a.mission_id, a.task_id, a.robot_id, a.epoch, a.rank, a.distance, "
    "a.status, a.created_s, a.started_s, a.ended_s, a.reason";
[[nodiscard]] AssignmentRecord assignment_row(const Query& q, int first);

/// Column list and reader of a progress row (alias `p`, joined with assignments `a`).
inline constexpr const char* kProgressColumns =
    "a.robot_id, a.assignment_id, p.epoch, p.seq, p.stamp_s, p.phase, p.x, p.y, p.z, p.yaw, "
    "p.mode, p.gamma_s, p.viewing_distance, p.viewing_distance_error, p.utility, "
    "p.rmse_before, p.rmse_after, p.views_visited, p.views_planned, p.path_length, "
    "p.views_dropped, p.taking_view, p.coverage, p.gsd_mm";
[[nodiscard]] core::ProgressSample progress_row(const Query& q, int first);

/// Column list and reader of a result row (alias `r`; NULL status column: no result).
inline constexpr const char* kResultColumns =
    "r.status, r.epoch, r.reason, r.duration_s, r.path_length, r.views_visited, "
    "r.views_planned, r.mean_utility, r.min_utility, r.rms_distance_error, r.adaptive_share, "
    "r.views_dropped, r.coverage_at_spec, r.mean_gsd_mm, r.max_gsd_mm, r.settle_time_s, "
    "r.steady_rms_error";
/// The result's dropped views are not read here: see dropped_views().
[[nodiscard]] std::optional<core::TaskResult> result_row(const Query& q, int first,
                                                         const AssignmentRecord& a);

/// The dropped views of the result of an assignment (its row id), in the order dropped.
[[nodiscard]] std::vector<core::DroppedView> dropped_views(Connection& c,
                                                           std::int64_t assignment_row);

}  // namespace internal
}  // namespace adit::storage
