#pragma once

#include <cstdint>
#include <span>

namespace adit::core {

/// 64-bit FNV-1a of `bytes`: detects corruption of maps in storage and in transfer (not a
/// cryptographic hash). Pure function; thread-safe.
[[nodiscard]] std::uint64_t checksum64(std::span<const std::uint8_t> bytes);

}  // namespace adit::core
