#pragma once

// The upload indicator of `map import` / `site import` on a terminal: a progress bar while
// the file is sent, then "building graphs" with the seconds waited until the server answers.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <ostream>
#include <string>
#include <thread>

namespace adit::cli_client::internal {

/// Draws on `err` only when `enabled` (err is a terminal); otherwise does nothing. sent() is
/// called from the uploading thread; the waiting indicator runs on its own thread until
/// destruction, which clears the line.
class UploadIndicator {
 public:
  UploadIndicator(std::ostream& err, bool enabled, std::string label);
  ~UploadIndicator();
  UploadIndicator(const UploadIndicator&) = delete;
  UploadIndicator& operator=(const UploadIndicator&) = delete;

  /// `sent` of `total` bytes are on their way; at the last one the wait indicator starts.
  void sent(std::uint64_t sent, std::uint64_t total);

 private:
  void wait_loop();

  std::ostream& err_;
  const bool enabled_;
  const std::string label_;
  int drawn_percent_{-1};
  std::mutex mutex_;
  std::condition_variable wake_;
  bool done_{false};
  std::thread waiting_;
};

}  // namespace adit::cli_client::internal
