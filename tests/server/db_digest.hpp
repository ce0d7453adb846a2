#pragma once

// A digest of a database file read behind the store (its own read-only connection): what the
// tests compare to show that a refused request or import stored nothing and changed nothing.

#include <sqlite3.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace adit::test {

// Every row of every table of the database file, per table: (rows, FNV-1a of their bytes).
inline std::map<std::string, std::pair<long long, std::uint64_t>> digest(
    const std::filesystem::path& db_file) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(db_file.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    sqlite3_close(db);
    throw std::runtime_error("cannot open " + db_file.string());
  }
  const auto query = [&](const std::string& sql, auto&& row) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) != SQLITE_OK) {
      throw std::runtime_error(sqlite3_errmsg(db));
    }
    int rc = 0;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) row(st);
    sqlite3_finalize(st);
    if (rc != SQLITE_DONE) throw std::runtime_error(sqlite3_errmsg(db));
  };
  std::vector<std::string> tables;
  query("SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name", [&](sqlite3_stmt* st) {
    tables.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)));
  });
  std::map<std::string, std::pair<long long, std::uint64_t>> out;
  for (const auto& t : tables) {
    auto& [rows, hash] = out[t];
    hash = 1469598103934665603ULL;
    query("SELECT * FROM \"" + t + "\"", [&](sqlite3_stmt* st) {
      ++rows;
      for (int c = 0; c < sqlite3_column_count(st); ++c) {
        hash = (hash ^ static_cast<unsigned>(sqlite3_column_type(st, c))) * 1099511628211ULL;
        const auto* bytes = static_cast<const unsigned char*>(sqlite3_column_blob(st, c));
        const int n = sqlite3_column_bytes(st, c);
        for (int i = 0; i < n; ++i) hash = (hash ^ bytes[i]) * 1099511628211ULL;
      }
    });
  }
  sqlite3_close(db);
  return out;
}

}  // namespace adit::test
