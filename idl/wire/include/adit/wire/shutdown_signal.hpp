#pragma once

// Clean shutdown of the executables on SIGINT/SIGTERM: main() creates one ShutdownSignal
// before its DdsBus, waits on it, then returns so the bus is destroyed - which deletes the
// participants and with them their shared-memory files (PLATFORM.md trap 11).

#include <chrono>

namespace adit::wire {

/// Catches SIGINT and SIGTERM for the life of the object (one at a time per process).
/// The handler only records the signal; waiting happens on the caller's thread.
class ShutdownSignal {
 public:
  /// Installs the handlers; throws std::logic_error when another ShutdownSignal exists and
  /// std::runtime_error when the system refuses.
  ShutdownSignal();
  /// Restores the previous handlers.
  ~ShutdownSignal();
  ShutdownSignal(const ShutdownSignal&) = delete;
  ShutdownSignal& operator=(const ShutdownSignal&) = delete;

  /// Whether SIGINT or SIGTERM arrived. Thread-safe.
  [[nodiscard]] bool requested() const;
  /// The signal that arrived (SIGINT or SIGTERM), 0 if none yet. Thread-safe.
  [[nodiscard]] int signal_number() const;
  /// Blocks until a signal arrived or `timeout` passed; returns requested(). Thread-safe.
  bool wait_for(std::chrono::milliseconds timeout) const;
  /// Blocks until a signal arrives.
  void wait() const;
};

}  // namespace adit::wire
