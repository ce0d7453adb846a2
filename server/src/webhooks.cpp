#include "adit/server/webhooks.hpp"

#include <arpa/inet.h>
#include <httplib.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace adit::server {

namespace {

constexpr const char* kAcceptedUrl = "accepted: http://host[:port]/path (plain HTTP)";

[[noreturn]] void bad_url(std::string_view url, const std::string& what) {
  throw std::invalid_argument("webhook URL '" + std::string(url) + "': " + what + "; " +
                              kAcceptedUrl);
}

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

int parse_port(std::string_view url, std::string_view text) {
  if (text.empty() || text.size() > 5 ||
      !std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    bad_url(url, "port '" + std::string(text) + "' is not a number in 1..65535");
  }
  const int port = std::stoi(std::string(text));
  if (port < 1 || port > 65535) bad_url(url, "port " + std::string(text) + " is not in 1..65535");
  return port;
}

}  // namespace

HttpUrl parse_http_url(std::string_view url) {
  if (std::any_of(url.begin(), url.end(), [](unsigned char c) { return c <= ' ' || c == 0x7f; })) {
    bad_url(url, "spaces or control characters");
  }
  const auto scheme_end = url.find("://");
  if (scheme_end == std::string_view::npos) bad_url(url, "no scheme");
  const std::string scheme = lower(url.substr(0, scheme_end));
  if (scheme == "https") bad_url(url, "https is not supported");
  if (scheme != "http") bad_url(url, "scheme '" + scheme + "' is not supported");
  if (url.find('#') != std::string_view::npos) bad_url(url, "a fragment ('#') is not accepted");
  const std::string_view rest = url.substr(scheme_end + 3);
  const auto authority_end = rest.find_first_of("/?");
  const std::string_view authority = rest.substr(0, authority_end);
  HttpUrl out;
  out.path =
      authority_end == std::string_view::npos ? "/" : std::string(rest.substr(authority_end));
  if (out.path.front() == '?') out.path.insert(out.path.begin(), '/');
  if (authority.find('@') != std::string_view::npos)
    bad_url(url, "user info ('@') is not accepted");
  std::string_view port_text;
  if (!authority.empty() && authority.front() == '[') {
    const auto close = authority.find(']');
    if (close == std::string_view::npos) bad_url(url, "'[' of an IPv6 address without ']'");
    out.host = std::string(authority.substr(1, close - 1));
    in6_addr address{};
    if (inet_pton(AF_INET6, out.host.c_str(), &address) != 1) {
      bad_url(url, "'" + out.host + "' is not an IPv6 address");
    }
    const std::string_view after = authority.substr(close + 1);
    if (!after.empty() && after.front() != ':') bad_url(url, "text after the IPv6 address");
    if (!after.empty()) port_text = after.substr(1);
    if (!after.empty() && port_text.empty()) bad_url(url, "an empty port");
  } else {
    const auto colon = authority.find(':');
    out.host = std::string(authority.substr(0, colon));
    if (colon != std::string_view::npos) {
      port_text = authority.substr(colon + 1);
      if (port_text.empty()) bad_url(url, "an empty port");
    }
    const bool name_ok = std::all_of(out.host.begin(), out.host.end(), [](unsigned char c) {
      return std::isalnum(c) != 0 || c == '.' || c == '-' || c == '_';
    });
    if (!name_ok) bad_url(url, "host '" + out.host + "' is not a name or an IPv4 address");
  }
  if (out.host.empty()) bad_url(url, "no host");
  if (!port_text.empty()) out.port = parse_port(url, port_text);
  return out;
}

std::string loggable_url(const HttpUrl& url) {
  const std::string host =
      url.host.find(':') == std::string::npos ? url.host : "[" + url.host + "]";
  return "http://" + host + ":" + std::to_string(url.port) + url.path.substr(0, url.path.find('?'));
}

std::string hmac_sha256_hex(std::string_view key, std::string_view message) {
  static const unsigned char kNoKey = 0;
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  const void* key_data = key.empty() ? static_cast<const void*>(&kNoKey) : key.data();
  if (HMAC(EVP_sha256(), key_data, static_cast<int>(key.size()),
           reinterpret_cast<const unsigned char*>(message.data()), message.size(), digest,
           &length) == nullptr) {
    throw std::runtime_error("HMAC-SHA256 failed in OpenSSL");
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(2 * length);
  for (unsigned int i = 0; i < length; ++i) {
    out += kHex[digest[i] >> 4U];
    out += kHex[digest[i] & 0xFU];
  }
  return out;
}

std::string webhook_body(const LiveEvent& e) {
  const nlohmann::json body{
      {"id", e.id}, {"type", e.type}, {"stamp_s", e.stamp_s}, {"data", e.data}};
  return body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

struct WebhookDispatcher::Hook {
  WebhookConfig config;
  HttpUrl url;
  std::string log_url;
  std::shared_ptr<EventHub::Subscription> events;
  std::unique_ptr<httplib::Client> client;
  std::atomic<std::uint64_t> delivered{0};
  std::atomic<std::uint64_t> failed{0};
  std::atomic<std::uint64_t> attempts{0};
  std::uint64_t dropped_logged{0};  // the worker's only
};

WebhookDispatcher::WebhookDispatcher(EventHub& hub, std::vector<WebhookConfig> hooks)
    : WebhookDispatcher(hub, std::move(hooks), Options{}) {}

WebhookDispatcher::WebhookDispatcher(EventHub& hub, std::vector<WebhookConfig> hooks,
                                     Options options)
    : options_(options) {
  if (options_.queue_limit == 0) {
    throw std::invalid_argument("webhook queue_limit 0: accepted: at least 1 event");
  }
  if (!std::isfinite(options_.backoff_factor) || options_.backoff_factor < 1.0) {
    std::ostringstream os;
    os << "webhook backoff_factor " << options_.backoff_factor << ": accepted: a number >= 1";
    throw std::invalid_argument(os.str());
  }
  for (auto& config : hooks) config.validate();  // all checked before any is started
  const auto micros = [](double s) {
    return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::duration<double>(s));
  };
  for (auto& config : hooks) {
    auto h = std::make_unique<Hook>();
    h->url = parse_http_url(config.url);
    h->log_url = loggable_url(h->url);
    h->client = std::make_unique<httplib::Client>(h->url.host, h->url.port);
    h->client->set_connection_timeout(micros(config.timeout_s));
    h->client->set_read_timeout(micros(config.timeout_s));
    h->client->set_write_timeout(micros(config.timeout_s));
    h->events = hub.subscribe({config.events.begin(), config.events.end()}, std::nullopt,
                              options_.queue_limit);
    h->config = std::move(config);
    hooks_.push_back(std::move(h));
  }
  for (auto& h : hooks_) threads_.emplace_back([this, hook = h.get()] { run(*hook); });
}

WebhookDispatcher::~WebhookDispatcher() { stop(); }

void WebhookDispatcher::stop() {
  const std::lock_guard once(stop_mutex_);
  {
    const std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  stop_cv_.notify_all();
  for (auto& h : hooks_) {
    h->events->close();
    h->client->stop();  // cuts a request in flight short
  }
  for (auto& t : threads_) t.join();
  threads_.clear();
}

std::vector<WebhookStats> WebhookDispatcher::stats() const {
  std::vector<WebhookStats> out;
  for (const auto& h : hooks_) {
    out.push_back({h->log_url, h->delivered.load(), h->failed.load(), h->events->dropped(),
                   h->attempts.load()});
  }
  return out;
}

void WebhookDispatcher::run(Hook& hook) {
  while (true) {
    const auto e = hook.events->next(std::chrono::hours(1));
    if (!e) {
      if (hook.events->closed()) return;
      continue;
    }
    const std::uint64_t dropped = hook.events->dropped();
    if (dropped > hook.dropped_logged) {
      spdlog::warn("webhook {}: {} event(s) dropped unsent ({} in all): its queue of {} was full",
                   hook.log_url, dropped - hook.dropped_logged, dropped, options_.queue_limit);
      hook.dropped_logged = dropped;
    }
    try {
      deliver(hook, *e);
    } catch (const std::exception& ex) {  // nothing escapes the thread
      ++hook.failed;
      spdlog::warn("webhook {}: event {} ({}) not delivered: {}", hook.log_url, e->id, e->type,
                   ex.what());
    }
  }
}

void WebhookDispatcher::deliver(Hook& hook, const LiveEvent& e) {
  const std::string body = webhook_body(e);
  const httplib::Headers headers{
      {"X-Adit-Event", e.type},
      {"X-Adit-Delivery", std::to_string(e.id)},
      {"X-Adit-Signature", "sha256=" + hmac_sha256_hex(hook.config.secret, body)}};
  double wait_s = hook.config.backoff_s;
  std::string last;
  for (int attempt = 1;; ++attempt) {
    if (stopping()) return;
    ++hook.attempts;
    const httplib::Result result =
        hook.client->Post(hook.url.path, headers, body, "application/json");
    if (result && result->status >= 200 && result->status < 300) {
      ++hook.delivered;
      return;
    }
    last = result ? "HTTP " + std::to_string(result->status)
                  : "no answer (" + httplib::to_string(result.error()) + ")";
    if (stopping()) return;  // cut short by stop(): not the receiver's fault
    if (attempt >= hook.config.max_attempts) break;
    spdlog::debug("webhook {}: event {} ({}) try {} of {} failed: {}; next in {} s", hook.log_url,
                  e.id, e.type, attempt, hook.config.max_attempts, last, wait_s);
    if (!wait_unless_stopped(wait_s)) return;
    wait_s *= options_.backoff_factor;
  }
  ++hook.failed;
  spdlog::warn("webhook {}: gave up on event {} ({}) after {} attempt(s); last: {}", hook.log_url,
               e.id, e.type, hook.config.max_attempts, last);
}

bool WebhookDispatcher::stopping() {
  const std::lock_guard lock(mutex_);
  return stopping_;
}

bool WebhookDispatcher::wait_unless_stopped(double seconds) {
  std::unique_lock lock(mutex_);
  return !stop_cv_.wait_for(lock, std::chrono::duration<double>(seconds),
                            [&] { return stopping_; });
}

}  // namespace adit::server
