#include "adit/server/api_events.hpp"

#include "adit/server/event_hub.hpp"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>

namespace adit::server {

namespace {

constexpr std::chrono::milliseconds kPoll{500};  // a stream looks at its connection this often
constexpr double kKeepAlive_s = 15.0;

std::set<std::string> types_of(const ApiRequest& req) {
  std::set<std::string> out;
  const auto text = req.query_value("types");
  if (!text || text->empty()) return out;
  const auto& known = server_event_types();
  std::size_t i = 0;
  while (i <= text->size()) {
    const std::size_t j = std::min(text->find(',', i), text->size());
    const std::string type = text->substr(i, j - i);
    if (std::find(known.begin(), known.end(), type) == known.end()) {
      std::string accepted;
      for (const auto& k : known) accepted += (accepted.empty() ? "" : ", ") + k;
      throw ApiError::bad_request(
          "types: '" + type + "' is not an event type; accepted: " + accepted, "types");
    }
    out.insert(type);
    i = j + 1;
  }
  return out;
}

std::optional<std::uint64_t> last_event_id(const ApiRequest& req) {
  auto text = req.header("last-event-id");
  std::string field = "Last-Event-ID";
  if (!text) {
    text = req.query_value("last_event_id");
    field = "last_event_id";
  }
  if (!text || text->empty()) return std::nullopt;
  std::uint64_t v = 0;
  const auto [p, ec] = std::from_chars(text->data(), text->data() + text->size(), v);
  if (ec != std::errc() || p != text->data() + text->size()) {
    throw ApiError::bad_request(field + ": '" + *text + "' is not an event id", field);
  }
  return v;
}

}  // namespace

void add_event_routes(HttpApi& api, EventHub& hub, std::size_t max_streams) {
  if (max_streams == 0) throw std::invalid_argument("add_event_routes: max_streams must be >= 1");
  auto open = std::make_shared<std::atomic<std::size_t>>(0);
  api.route("GET", "/api/v1/events", [&hub, open, max_streams](const ApiRequest& req) {
    const auto types = types_of(req);
    const auto after = last_event_id(req);
    if (open->fetch_add(1) >= max_streams) {
      open->fetch_sub(1);
      throw ApiError::unavailable("already " + std::to_string(max_streams) +
                                  " live event streams open (a stream holds a request thread; "
                                  "raise [api] threads)");
    }
    // Closes the stream's share when the response is done with it.
    struct Stream {
      std::shared_ptr<EventHub::Subscription> subscription;
      std::shared_ptr<std::atomic<std::size_t>> open;
      bool started{false};
      std::chrono::steady_clock::time_point last_sent{std::chrono::steady_clock::now()};
      ~Stream() {
        subscription->close();
        open->fetch_sub(1);
      }
    };
    auto stream = std::make_shared<Stream>();
    stream->open = open;
    try {
      stream->subscription = hub.subscribe(types, after);
    } catch (...) {
      open->fetch_sub(1);
      throw;
    }
    ApiResponse r;
    r.content_type = "text/event-stream";
    r.headers.emplace_back("Cache-Control", "no-cache");
    r.stream = [stream](std::string& out) {
      if (!stream->started) {
        stream->started = true;
        out += "retry: 2000\n";
        out += sse_comment("adit live events");
        return true;
      }
      // Everything queued now goes in one chunk, then the connection is looked at again.
      for (int n = 0; n < 256; ++n) {
        auto e = stream->subscription->next(n == 0 ? kPoll : std::chrono::milliseconds(0));
        if (!e) break;
        out += sse_frame(*e);
      }
      const auto now = std::chrono::steady_clock::now();
      if (!out.empty()) {
        stream->last_sent = now;
      } else if (std::chrono::duration<double>(now - stream->last_sent).count() > kKeepAlive_s) {
        out += sse_comment("keep-alive");
        stream->last_sent = now;
      }
      return !stream->subscription->closed();
    };
    return r;
  });
}

}  // namespace adit::server
