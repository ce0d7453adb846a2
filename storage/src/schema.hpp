#pragma once

#include "sqlite.hpp"

#include <filesystem>

namespace adit::storage::internal {

/// application_id of an adit database ("ADIT").
inline constexpr int kApplicationId = 0x41444954;

/// Checks the open writer connection's file (application id, integrity, schema version),
/// switches it to WAL when `wal`, and upgrades it to SqliteStore::kSchemaVersion, one
/// transaction per migration. Throws StorageError (kCorrupt, kNewerSchema, kIo) with a
/// message naming `path`.
void open_schema(Connection& writer, const std::filesystem::path& path, bool wal);

}  // namespace adit::storage::internal
