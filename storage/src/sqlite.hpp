#pragma once

#include "adit/storage/sqlite_store.hpp"

#include <sqlite3.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

// Thin RAII layer over the SQLite C API: every result code is checked here and turned into
// a StorageError naming the database file; nothing of it leaves the storage library.

namespace adit::storage::internal {

/// Throws StorageError for `rc` (not SQLITE_OK/ROW/DONE) with `what` and the engine message.
[[noreturn]] void fail(sqlite3* db, int rc, std::string_view what);

/// Maps an SQLite result code to the public error kind.
[[nodiscard]] StorageErrorKind error_kind(int rc);

/// A prepared statement owned by its Connection; use through Query, which resets it.
class Statement {
 public:
  Statement(sqlite3* db, std::string_view sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  [[nodiscard]] sqlite3_stmt* get() const { return stmt_; }
  [[nodiscard]] sqlite3* db() const { return db_; }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_{nullptr};
};

/// One use of a prepared statement: binds by position from 1, steps, reads columns; resets
/// and clears bindings on destruction. Text and BLOBs are bound as transient copies.
class Query {
 public:
  explicit Query(Statement& statement);
  ~Query();
  Query(const Query&) = delete;
  Query& operator=(const Query&) = delete;

  Query& bind(int index, std::int64_t v);
  Query& bind(int index, std::uint64_t v);
  Query& bind(int index, int v) { return bind(index, static_cast<std::int64_t>(v)); }
  Query& bind(int index, double v);
  Query& bind(int index, std::string_view v);
  Query& bind(int index, std::span<const std::uint8_t> v);
  Query& bind(int index, std::nullopt_t);
  template <typename T>
  Query& bind(int index, const std::optional<T>& v) {
    return v ? bind(index, *v) : bind(index, std::nullopt);
  }

  /// Steps once: true when a row is available, false when done.
  bool step();
  /// Steps a statement that returns no row (throws if it does).
  void run();

  /// Columns of the result rows.
  [[nodiscard]] int columns() const { return sqlite3_column_count(stmt_); }
  [[nodiscard]] bool is_null(int col) const;
  [[nodiscard]] std::int64_t int64(int col) const;
  [[nodiscard]] std::uint64_t uint64(int col) const {
    return static_cast<std::uint64_t>(int64(col));
  }
  [[nodiscard]] int integer(int col) const;
  [[nodiscard]] double real(int col) const;
  [[nodiscard]] std::optional<double> opt_real(int col) const;
  [[nodiscard]] std::string text(int col) const;
  [[nodiscard]] std::vector<std::uint8_t> blob(int col) const;

 private:
  sqlite3_stmt* stmt_;
  sqlite3* db_;
};

/// One database connection with its cache of prepared statements. Not thread-safe: the
/// store guards each connection with its own mutex.
class Connection {
 public:
  /// Opens `path` (read-write-create, or read-only) and applies the session pragmas.
  Connection(const std::filesystem::path& path, bool read_only, int busy_timeout_ms);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  /// Runs SQL without parameters (pragmas, DDL, transaction control).
  void exec(std::string_view sql);
  /// A cached prepared statement for `sql` (a string literal: cached by its address).
  Statement& prepare(const char* sql);
  /// The single value of a one-row, one-column query without parameters.
  [[nodiscard]] std::int64_t scalar(const char* sql);
  /// Rowid of the last insert.
  [[nodiscard]] std::int64_t last_insert_id() const;
  /// Rows changed by the last statement.
  [[nodiscard]] int changes() const;
  [[nodiscard]] sqlite3* get() const { return db_; }

 private:
  sqlite3* db_{nullptr};
  std::map<const char*, std::unique_ptr<Statement>> statements_;
};

/// Bytes of the database file a read-only connection maps into memory (PRAGMA mmap_size;
/// SQLite caps it at its compile-time limit, Debian's 2 GiB).
inline constexpr std::int64_t kReaderMmapBytes = std::int64_t{1} << 30;

/// A transaction: BEGIN IMMEDIATE (write) or BEGIN (read: one snapshot for every statement
/// until commit) on construction, ROLLBACK unless commit() ran.
class Transaction {
 public:
  enum class Mode { kWrite, kRead };
  explicit Transaction(Connection& connection, Mode mode = Mode::kWrite);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();

 private:
  Connection& connection_;
  bool done_{false};
};

}  // namespace adit::storage::internal
