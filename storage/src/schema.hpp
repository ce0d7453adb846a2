#pragma once

#include "sqlite.hpp"

#include <cstddef>

namespace adit::storage::internal {

/// application_id of an adit database ("ADIT").
inline constexpr int kApplicationId = 0x41444954;

/// Most samples of one assignment in one spatial-index segment (also in migration 2's SQL).
inline constexpr std::size_t kSegmentRows = 64;

/// Checks the open writer connection's file (application id, integrity, schema version),
/// switches it to WAL when `wal`, and upgrades it to SqliteStore::kSchemaVersion, one
/// transaction per migration. Throws StorageError (kCorrupt, kNewerSchema, kIo) saying why.
void open_schema(Connection& writer, bool wal);

}  // namespace adit::storage::internal
