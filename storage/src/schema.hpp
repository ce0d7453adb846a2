#pragma once

#include "sqlite.hpp"

namespace adit::storage::internal {

/// application_id of an adit database ("ADIT").
inline constexpr int kApplicationId = 0x41444954;

/// Checks the open writer connection's file (application id, integrity, schema version),
/// switches it to WAL when `wal`, and upgrades it to SqliteStore::kSchemaVersion, one
/// transaction per migration. Throws StorageError (kCorrupt, kNewerSchema, kIo) saying why.
void open_schema(Connection& writer, bool wal);

}  // namespace adit::storage::internal
