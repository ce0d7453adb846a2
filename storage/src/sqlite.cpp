#include "sqlite.hpp"

#include <limits>
#include <string>

namespace adit::storage::internal {

StorageErrorKind error_kind(int rc) {
  switch (rc & 0xff) {
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
    case SQLITE_FORMAT: return StorageErrorKind::kCorrupt;
    case SQLITE_BUSY:
    case SQLITE_LOCKED: return StorageErrorKind::kBusy;
    case SQLITE_IOERR:
    case SQLITE_CANTOPEN:
    case SQLITE_FULL:
    case SQLITE_PERM:
    case SQLITE_READONLY: return StorageErrorKind::kIo;
    default: return StorageErrorKind::kInternal;
  }
}

void fail(sqlite3* db, int rc, std::string_view what) {
  std::string message(what);
  message += ": ";
  message += sqlite3_errstr(rc);
  if (db != nullptr) {
    const char* detail = sqlite3_errmsg(db);
    if (detail != nullptr && std::string_view(detail) != sqlite3_errstr(rc)) {
      message += " (";
      message += detail;
      message += ")";
    }
    if (const char* file = sqlite3_db_filename(db, "main"); file != nullptr && *file != '\0') {
      message += " [database ";
      message += file;
      message += "]";
    }
  }
  throw StorageError(error_kind(rc), message);
}

Statement::Statement(sqlite3* db, std::string_view sql) : db_(db) {
  const int rc = sqlite3_prepare_v3(db, sql.data(), static_cast<int>(sql.size()),
                                    SQLITE_PREPARE_PERSISTENT, &stmt_, nullptr);
  if (rc != SQLITE_OK) {
    sqlite3_finalize(stmt_);
    fail(db, rc, "preparing statement '" + std::string(sql.substr(0, 60)) + "'");
  }
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

Query::Query(Statement& statement) : stmt_(statement.get()), db_(statement.db()) {}

Query::~Query() {
  // Reset reports the error of the last step, which was checked there already.
  static_cast<void>(sqlite3_reset(stmt_));
  static_cast<void>(sqlite3_clear_bindings(stmt_));
}

namespace {
void check_bind(sqlite3* db, int rc) {
  if (rc != SQLITE_OK) fail(db, rc, "binding a parameter");
}
}  // namespace

Query& Query::bind(int index, std::int64_t v) {
  check_bind(db_, sqlite3_bind_int64(stmt_, index, v));
  return *this;
}

Query& Query::bind(int index, std::uint64_t v) {
  // Stored as the same 64 bits; read back with uint64().
  return bind(index, static_cast<std::int64_t>(v));
}

Query& Query::bind(int index, double v) {
  check_bind(db_, sqlite3_bind_double(stmt_, index, v));
  return *this;
}

Query& Query::bind(int index, std::string_view v) {
  check_bind(db_,
             sqlite3_bind_text64(stmt_, index, v.data(), v.size(), SQLITE_TRANSIENT, SQLITE_UTF8));
  return *this;
}

Query& Query::bind(int index, std::span<const std::uint8_t> v) {
  // A zero-length blob, not NULL, for empty spans.
  static constexpr std::uint8_t kEmpty = 0;
  const void* data = v.empty() ? &kEmpty : v.data();
  check_bind(db_, sqlite3_bind_blob64(stmt_, index, data, v.size(), SQLITE_TRANSIENT));
  return *this;
}

Query& Query::bind(int index, std::nullopt_t) {
  check_bind(db_, sqlite3_bind_null(stmt_, index));
  return *this;
}

bool Query::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  fail(db_, rc,
       "executing '" + std::string(std::string_view(sqlite3_sql(stmt_)).substr(0, 60)) + "'");
}

void Query::run() {
  if (step()) {
    throw StorageError(StorageErrorKind::kInternal,
                       std::string("statement returned a row unexpectedly: ") + sqlite3_sql(stmt_));
  }
}

bool Query::is_null(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }

std::int64_t Query::int64(int col) const { return sqlite3_column_int64(stmt_, col); }

int Query::integer(int col) const {
  const std::int64_t v = int64(col);
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
    throw StorageError(
        StorageErrorKind::kCorrupt,
        "stored integer out of range in column " + std::string(sqlite3_column_name(stmt_, col)));
  }
  return static_cast<int>(v);
}

double Query::real(int col) const { return sqlite3_column_double(stmt_, col); }

std::optional<double> Query::opt_real(int col) const {
  if (is_null(col)) return std::nullopt;
  return real(col);
}

std::string Query::text(int col) const {
  const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, col));
  const int n = sqlite3_column_bytes(stmt_, col);
  if (p == nullptr) {
    if (sqlite3_errcode(db_) == SQLITE_NOMEM) fail(db_, SQLITE_NOMEM, "reading text");
    return {};
  }
  return {p, static_cast<std::size_t>(n)};
}

std::vector<std::uint8_t> Query::blob(int col) const {
  const auto* p = static_cast<const std::uint8_t*>(sqlite3_column_blob(stmt_, col));
  const int n = sqlite3_column_bytes(stmt_, col);
  if (p == nullptr) {
    if (sqlite3_errcode(db_) == SQLITE_NOMEM) fail(db_, SQLITE_NOMEM, "reading blob");
    return {};
  }
  return {p, p + n};
}

namespace {

// Once per process, before the first connection: SQLite's memory statistics off. With them on
// (the default) every allocation of every connection takes one process-wide mutex, which the
// read connections of a busy server then queue on. Fails (SQLITE_MISUSE) only when SQLite was
// initialised already by other code of the process: harmless, the statistics stay on then.
void configure_sqlite_once() {
  static const int rc = sqlite3_config(SQLITE_CONFIG_MEMSTATUS, 0);
  if (rc != SQLITE_OK && rc != SQLITE_MISUSE) {
    throw StorageError(StorageErrorKind::kInternal,
                       std::string("configuring SQLite: ") + sqlite3_errstr(rc));
  }
}

}  // namespace

Connection::Connection(const std::filesystem::path& path, bool read_only, int busy_timeout_ms) {
  configure_sqlite_once();
  const int flags =
      (read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE) |
      SQLITE_OPEN_NOMUTEX | SQLITE_OPEN_EXRESCODE;
  const int rc = sqlite3_open_v2(path.c_str(), &db_, flags, nullptr);
  if (rc != SQLITE_OK) {
    const std::string what = "opening database " + path.string();
    try {
      fail(db_, rc, what);
    } catch (...) {
      sqlite3_close(db_);
      throw;
    }
  }
  try {
    if (const int brc = sqlite3_busy_timeout(db_, busy_timeout_ms); brc != SQLITE_OK) {
      fail(db_, brc, "setting busy_timeout");
    }
    exec("PRAGMA foreign_keys=ON");
    exec("PRAGMA synchronous=FULL");
    if (read_only) {
      // Queries read the file through one shared mapping (no copy into each connection's
      // cache): many readers cost no more memory than one.
      exec("PRAGMA mmap_size=" + std::to_string(kReaderMmapBytes));
      exec("PRAGMA cache_size=-8192");  // KiB
    } else {
      exec("PRAGMA cache_size=-65536");  // KiB: hot index pages stay in memory
    }
  } catch (...) {
    sqlite3_close(db_);
    throw;
  }
}

Connection::~Connection() {
  statements_.clear();
  sqlite3_close(db_);
}

void Connection::exec(std::string_view sql) {
  char* error = nullptr;
  const std::string text(sql);
  const int rc = sqlite3_exec(db_, text.c_str(), nullptr, nullptr, &error);
  if (rc != SQLITE_OK) {
    const std::string detail = error != nullptr ? error : "";
    sqlite3_free(error);
    fail(db_, rc, "executing '" + text.substr(0, 60) + "' " + detail);
  }
}

Statement& Connection::prepare(const char* sql) {
  auto& slot = statements_[sql];
  if (!slot) slot = std::make_unique<Statement>(db_, sql);
  return *slot;
}

std::int64_t Connection::scalar(const char* sql) {
  Query q(prepare(sql));
  if (!q.step()) {
    throw StorageError(StorageErrorKind::kInternal, std::string("no row from '") + sql + "'");
  }
  return q.int64(0);
}

std::int64_t Connection::last_insert_id() const { return sqlite3_last_insert_rowid(db_); }

int Connection::changes() const { return sqlite3_changes(db_); }

Transaction::Transaction(Connection& connection, Mode mode) : connection_(connection) {
  connection_.exec(mode == Mode::kWrite ? "BEGIN IMMEDIATE" : "BEGIN");
}

Transaction::~Transaction() {
  if (!done_) {
    // Nothing to report from a destructor: a failed rollback leaves SQLite to roll back
    // the journal on the next open.
    static_cast<void>(sqlite3_exec(connection_.get(), "ROLLBACK", nullptr, nullptr, nullptr));
  }
}

void Transaction::commit() {
  connection_.exec("COMMIT");
  done_ = true;
}

}  // namespace adit::storage::internal
