#pragma once

// Server-Sent Events frames (the WHATWG event-stream format) parsed from arbitrary chunks of
// the byte stream, as `adit status --watch` reads GET /api/v1/events.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace adit::cli_client {

/// One dispatched event.
struct SseEvent {
  std::string id;               ///< the last `id:` seen on the stream (kept across events)
  std::string type{"message"};  ///< `event:`; "message" when the frame has none
  std::string data;             ///< the `data:` lines joined by '\n'
};

/// Incremental parser: feed it bytes as they arrive (a frame may be split anywhere, lines may
/// end in LF, CRLF or CR); it returns the events completed by each chunk. Comment lines
/// (":...") are ignored, unknown fields too; a frame without data dispatches nothing.
/// Not thread-safe (one per stream).
class SseParser {
 public:
  /// The events that `chunk` completed, in stream order.
  std::vector<SseEvent> feed(std::string_view chunk);
  /// The stream's last event id (sent back as Last-Event-ID on reconnecting); empty if none.
  [[nodiscard]] const std::string& last_event_id() const { return last_id_; }
  /// The reconnection delay the server asked for (`retry:`, ms); nullopt if it did not.
  [[nodiscard]] std::optional<long> retry_ms() const { return retry_ms_; }
  /// Forgets a partial line and frame (a new connection starts clean; the id is kept).
  void reset();

 private:
  void line(std::string_view text, std::vector<SseEvent>& out);

  std::string pending_;   // bytes of an unfinished line
  bool after_cr_{false};  // the last chunk ended in CR: an LF first in the next one is its pair
  std::string last_id_;
  std::optional<long> retry_ms_;
  std::string type_;
  std::string data_;
  bool has_data_{false};
};

}  // namespace adit::cli_client
