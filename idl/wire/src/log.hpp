#pragma once

// The wire layer's one log sink (stderr, one line per message).

#include <string_view>

namespace adit::wire::internal {

/// Writes "adit-wire: error: <message>" to stderr. Thread-safe.
void log_error(std::string_view message);
/// Writes "adit-wire: warning: <message>" to stderr. Thread-safe.
void log_warning(std::string_view message);

}  // namespace adit::wire::internal

namespace adit::wire {
using internal::log_error;
using internal::log_warning;
}  // namespace adit::wire
