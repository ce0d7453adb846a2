#include "progress.hpp"

#include "adit/cli_client/table.hpp"

namespace adit::cli_client::internal {

namespace {
constexpr int kBarWidth = 30;
constexpr auto kFrame = std::chrono::milliseconds(200);  // redraw of the wait indicator
}  // namespace

UploadIndicator::UploadIndicator(std::ostream& err, bool enabled, std::string label)
    : err_(err), enabled_(enabled), label_(std::move(label)) {}

UploadIndicator::~UploadIndicator() {
  if (!enabled_) return;
  {
    const std::lock_guard lock(mutex_);
    done_ = true;
  }
  wake_.notify_all();
  if (waiting_.joinable()) waiting_.join();
  err_ << "\r\x1b[K" << std::flush;
}

void UploadIndicator::sent(std::uint64_t sent, std::uint64_t total) {
  if (!enabled_) return;
  const int percent = total == 0 ? 100 : static_cast<int>(sent * 100 / total);
  if (percent != drawn_percent_) {
    drawn_percent_ = percent;
    const int filled = percent * kBarWidth / 100;
    err_ << "\r\x1b[K" << label_ << ": uploading [" << std::string(filled, '#')
         << std::string(kBarWidth - filled, ' ') << "] " << percent << "% of "
         << format_bytes(total) << std::flush;
  }
  if (sent >= total && !waiting_.joinable()) waiting_ = std::thread([this] { wait_loop(); });
}

void UploadIndicator::wait_loop() {
  static constexpr char kSpin[] = {'|', '/', '-', '\\'};
  const auto start = std::chrono::steady_clock::now();
  std::unique_lock lock(mutex_);
  for (std::size_t frame = 0; !done_; ++frame) {
    const auto waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - start);
    err_ << "\r\x1b[K" << label_ << ": uploaded; the server is building graphs " << kSpin[frame % 4]
         << ' ' << static_cast<long>(waited.count()) << " s" << std::flush;
    wake_.wait_for(lock, kFrame, [this] { return done_; });
  }
}

}  // namespace adit::cli_client::internal
