#pragma once

// Webhooks: the live events the mine's other systems ask for (task.finished, map.changed,
// robot.lost, mission.ended, or any other hub type), POSTed as JSON to their URLs and signed
// with HMAC-SHA256 of a shared secret. Delivery runs on its own threads: publishing an event
// never waits for a receiver.
//
//   POST /path  Content-Type: application/json
//               X-Adit-Event: TYPE
//               X-Adit-Delivery: <event id>          (the same on every retry)
//               X-Adit-Signature: sha256=<lower hex HMAC-SHA256(secret, body)>
//   {"data": {...}, "id": N, "stamp_s": S, "type": "TYPE"}
//
// A receiver checks the signature over the raw body bytes, answers 2xx, and treats a
// repeated X-Adit-Delivery as a repeat (a 2xx lost on the way is retried).

#include "adit/server/event_hub.hpp"
#include "adit/server/server_config.hpp"

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace adit::server {

/// A plain-HTTP URL split for httplib::Client.
struct HttpUrl {
  std::string host;  ///< a name or IPv4 address, or an IPv6 address (without its brackets)
  int port{80};
  std::string path;  ///< from the first '/', query included; "/" when the URL has none
};

/// Splits "http://host[:port][/path]". Throws std::invalid_argument naming the URL, what is
/// wrong (another scheme such as https, user info, a fragment, a bad port, spaces) and what
/// is accepted.
[[nodiscard]] HttpUrl parse_http_url(std::string_view url);

/// The URL without its query (which may carry a key), for logs: "http://host:port/path".
[[nodiscard]] std::string loggable_url(const HttpUrl& url);

/// Lower-case hex HMAC-SHA256 of `message` under `key` (OpenSSL libcrypto).
[[nodiscard]] std::string hmac_sha256_hex(std::string_view key, std::string_view message);

/// The webhook body of an event: {"data", "id", "stamp_s", "type"} as one line of JSON.
[[nodiscard]] std::string webhook_body(const LiveEvent& e);

/// What one webhook did since the dispatcher started.
struct WebhookStats {
  std::string url;             ///< loggable_url of the hook
  std::uint64_t delivered{0};  ///< events answered 2xx
  std::uint64_t failed{0};     ///< events given up after max_attempts
  std::uint64_t dropped{0};    ///< events dropped unsent: the hook's queue was full
  std::uint64_t attempts{0};   ///< requests sent (or tried), retries included
};

/// Delivers the hub's events to webhooks: one thread and one bounded queue (an EventHub
/// subscription to the hook's types) per hook. A failed try (no connection, timeout, a
/// status other than 2xx) is retried after backoff_s, then twice that, ... up to max_attempts,
/// then given up with a log line (spdlog warn). A full queue drops its oldest events, counted
/// and logged. Thread-safe; stop() (or destruction) ends every thread promptly.
class WebhookDispatcher {
 public:
  struct Options {
    std::size_t queue_limit{1024};  ///< events waiting per hook before the oldest are dropped
    double backoff_factor{2.0};     ///< the wait grows by this after each failed try; >= 1
  };

  /// Subscribes to `hub` for each hook and starts delivering. Throws std::invalid_argument
  /// for a bad hook (WebhookConfig rules: url, secret, events, max_attempts, backoff_s,
  /// timeout_s) or bad options, naming the hook and the value.
  WebhookDispatcher(EventHub& hub, std::vector<WebhookConfig> hooks);
  WebhookDispatcher(EventHub& hub, std::vector<WebhookConfig> hooks, Options options);
  ~WebhookDispatcher();
  WebhookDispatcher(const WebhookDispatcher&) = delete;
  WebhookDispatcher& operator=(const WebhookDispatcher&) = delete;

  /// Stops delivering: the queued events are discarded, a back-off wait and a request in
  /// flight are cut short, and every thread is joined. Idempotent.
  void stop();

  /// The counters of each hook, in the order given.
  [[nodiscard]] std::vector<WebhookStats> stats() const;

 private:
  struct Hook;
  void run(Hook& hook);
  void deliver(Hook& hook, const LiveEvent& e);
  [[nodiscard]] bool stopping();
  /// Waits `seconds` unless stop() comes first; false when stopped.
  bool wait_unless_stopped(double seconds);

  Options options_;
  std::vector<std::unique_ptr<Hook>> hooks_;
  std::mutex stop_mutex_;  // one stop() at a time
  std::mutex mutex_;
  std::condition_variable stop_cv_;
  bool stopping_{false};
  std::vector<std::thread> threads_;
};

}  // namespace adit::server
