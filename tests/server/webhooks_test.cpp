// WebhookDispatcher against a real HTTP receiver (httplib::Server on 127.0.0.1, any free port):
// signed delivery, filtering by type, retry with back-off, giving up, a blocked receiver that
// never blocks publishing, prompt stop; URL rules and HMAC-SHA256 (RFC 4231).

#include "adit/server/webhooks.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <httplib.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <functional>
#include <future>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace {

using adit::server::EventHub;
using adit::server::WebhookConfig;
using adit::server::WebhookDispatcher;
using adit::server::WebhookStats;
using namespace std::chrono_literals;

// Generous: only a broken dispatcher waits this long.
constexpr auto kWait = 60s;

/// Polls `done` until it holds or kWait passes.
template <typename F>
bool eventually(F&& done) {
  const auto deadline = std::chrono::steady_clock::now() + kWait;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(1ms);  // poll period, not a wait for the outcome
  }
  return true;
}

struct Received {
  std::string path;
  std::string site;  // the ?site= query parameter
  std::string body;
  std::string content_type;
  std::string event;
  std::string delivery;
  std::string signature;
};

/// An HTTP server on 127.0.0.1 that records each POST to /hook and answers `status(n)` for the
/// n-th (1-based); with `hold`, each request waits in the handler until release().
class Receiver {
 public:
  explicit Receiver(
      std::function<int(std::size_t)> status = [](std::size_t) { return 200; }, bool hold = false)
      : status_(std::move(status)), hold_(hold) {
    server_.Post("/hook", [this](const httplib::Request& req, httplib::Response& res) {
      std::unique_lock lock(mutex_);
      got_.push_back({req.path, req.get_param_value("site"), req.body,
                      req.get_header_value("Content-Type"), req.get_header_value("X-Adit-Event"),
                      req.get_header_value("X-Adit-Delivery"),
                      req.get_header_value("X-Adit-Signature")});
      const std::size_t n = got_.size();
      changed_.notify_all();
      changed_.wait(lock, [&] { return !hold_ || released_; });
      res.status = status_(n);
    });
    port_ = server_.bind_to_any_port("127.0.0.1");
    if (port_ <= 0) throw std::runtime_error("receiver: cannot bind 127.0.0.1");
    thread_ = std::thread([this] { server_.listen_after_bind(); });
    // Server::stop() before the thread runs would be ignored (httplib) and join hang.
    EXPECT_TRUE(eventually([&] { return server_.is_running(); })) << "receiver not listening";
  }
  ~Receiver() {
    release();
    server_.stop();
    thread_.join();
  }
  Receiver(const Receiver&) = delete;
  Receiver& operator=(const Receiver&) = delete;

  [[nodiscard]] std::string url(const std::string& query = "") const {
    return "http://127.0.0.1:" + std::to_string(port_) + "/hook" + query;
  }
  /// Waits until `n` requests came (kWait at most); false if they did not.
  bool wait_for(std::size_t n) {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, kWait, [&] { return got_.size() >= n; });
  }
  std::vector<Received> got() {
    const std::lock_guard lock(mutex_);
    return got_;
  }
  void release() {
    const std::lock_guard lock(mutex_);
    released_ = true;
    changed_.notify_all();
  }

 private:
  std::function<int(std::size_t)> status_;
  const bool hold_;
  httplib::Server server_;
  int port_{0};
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<Received> got_;
  bool released_{false};
};

/// A loopback port bound but not listening: every connection to it is refused, and no other
/// process can take it while this lives.
class RefusingPort {
 public:
  RefusingPort() : fd_(::socket(AF_INET, SOCK_STREAM, 0)) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t size = sizeof a;
    if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&a), size) != 0 ||
        ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &size) != 0) {
      throw std::runtime_error("cannot bind a loopback port");
    }
    port_ = ntohs(a.sin_port);
  }
  ~RefusingPort() { ::close(fd_); }
  RefusingPort(const RefusingPort&) = delete;
  RefusingPort& operator=(const RefusingPort&) = delete;
  [[nodiscard]] std::string url() const {
    return "http://127.0.0.1:" + std::to_string(port_) + "/hook";
  }

 private:
  int fd_;
  int port_{0};
};

WebhookConfig hook(const std::string& url, std::vector<std::string> events = {}) {
  WebhookConfig w;
  w.url = url;
  w.secret = "s3cret-of-the-mine";
  if (!events.empty()) w.events = std::move(events);
  w.backoff_s = 0.001;
  w.timeout_s = 30;  // a loaded machine is no failure
  return w;
}

WebhookStats stats_of(const WebhookDispatcher& d) { return d.stats().at(0); }

TEST(Webhooks, HmacSha256MatchesRfc4231) {
  using adit::server::hmac_sha256_hex;
  // Test case 1: key 0x0b x 20, "Hi There".
  EXPECT_EQ(hmac_sha256_hex(std::string(20, '\x0b'), "Hi There"),
            "b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7");
  // Test case 2: key "Jefe".
  EXPECT_EQ(hmac_sha256_hex("Jefe", "what do ya want for nothing?"),
            "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843");
  // Test case 6: a key longer than the block (131 x 0xaa).
  EXPECT_EQ(hmac_sha256_hex(std::string(131, '\xaa'),
                            "Test Using Larger Than Block-Size Key - Hash Key First"),
            "60e431591ee0b67f0d8a26aacbf5b77f8e0bc6213728c5140546040f0ee37f54");
}

TEST(Webhooks, DeliversEachEventSignedWithItsHeaders) {
  Receiver receiver;
  EventHub hub;
  WebhookDispatcher dispatcher(hub, {hook(receiver.url("?site=north"))});
  const std::uint64_t id =
      hub.publish("task.finished", {{"task_id", 7}, {"status", "completed"}, {"robot_id", "r1"}},
                  1765951200.25);
  ASSERT_TRUE(receiver.wait_for(1));
  ASSERT_TRUE(eventually([&] { return stats_of(dispatcher).delivered == 1; }));
  const Received r = receiver.got().at(0);
  EXPECT_EQ(r.path, "/hook");
  EXPECT_EQ(r.site, "north");
  EXPECT_EQ(r.content_type, "application/json");
  EXPECT_EQ(r.event, "task.finished");
  EXPECT_EQ(r.delivery, std::to_string(id));
  EXPECT_EQ(r.signature, "sha256=" + adit::server::hmac_sha256_hex("s3cret-of-the-mine", r.body));
  EXPECT_NE(r.signature, "sha256=" + adit::server::hmac_sha256_hex("another secret", r.body));
  const auto body = nlohmann::json::parse(r.body);
  EXPECT_EQ(body.at("id"), id);
  EXPECT_EQ(body.at("type"), "task.finished");
  EXPECT_DOUBLE_EQ(body.at("stamp_s").get<double>(), 1765951200.25);
  EXPECT_EQ(body.at("data").at("task_id"), 7);
  EXPECT_EQ(body.at("data").at("status"), "completed");
  const WebhookStats s = stats_of(dispatcher);
  EXPECT_EQ(s.url, receiver.url());  // the query left out
  EXPECT_EQ(s.attempts, 1U);
  EXPECT_EQ(s.failed, 0U);
  EXPECT_EQ(s.dropped, 0U);
}

TEST(Webhooks, AHookGetsOnlyItsTypesInOrder) {
  Receiver lost_receiver;
  Receiver default_receiver;
  EventHub hub;
  WebhookDispatcher dispatcher(
      hub, {hook(lost_receiver.url(), {"robot.lost"}), hook(default_receiver.url())});
  for (const char* type : {"progress", "task.finished", "robot.lost", "robot.state", "decision",
                           "map.changed", "robot.lost", "mission.ended"}) {
    hub.publish(type, {}, 0);
  }
  // Each hook sends in order: once the last wanted event came, nothing else is on its way.
  ASSERT_TRUE(lost_receiver.wait_for(2));
  ASSERT_TRUE(default_receiver.wait_for(5));
  ASSERT_TRUE(eventually([&] {
    const auto s = dispatcher.stats();
    return s[0].delivered == 2 && s[1].delivered == 5;
  }));
  std::vector<std::string> lost;
  for (const auto& r : lost_receiver.got()) lost.push_back(r.event + " " + r.delivery);
  EXPECT_EQ(lost, (std::vector<std::string>{"robot.lost 3", "robot.lost 7"}));
  std::vector<std::string> defaults;
  for (const auto& r : default_receiver.got()) defaults.push_back(r.event + " " + r.delivery);
  EXPECT_EQ(defaults, (std::vector<std::string>{"task.finished 2", "robot.lost 3", "map.changed 6",
                                                "robot.lost 7", "mission.ended 8"}));
}

TEST(Webhooks, ANon2xxAnswerIsRetriedUntilDelivered) {
  Receiver receiver([](std::size_t n) { return n <= 2 ? 500 : 200; });
  EventHub hub;
  WebhookDispatcher dispatcher(hub, {hook(receiver.url())});
  const std::uint64_t id = hub.publish("mission.ended", {{"mission_id", 3}}, 0);
  ASSERT_TRUE(eventually([&] { return stats_of(dispatcher).delivered == 1; }));
  const WebhookStats s = stats_of(dispatcher);
  EXPECT_EQ(s.attempts, 3U);
  EXPECT_EQ(s.failed, 0U);
  const auto got = receiver.got();
  ASSERT_EQ(got.size(), 3U);
  for (const auto& r : got) {
    EXPECT_EQ(r.delivery, std::to_string(id));  // one delivery, three tries
    EXPECT_EQ(r.body, got[0].body);
    EXPECT_EQ(r.signature, got[0].signature);
  }
}

TEST(Webhooks, AnEventIsGivenUpAfterMaxAttempts) {
  RefusingPort refusing;
  Receiver not_found([](std::size_t) { return 404; });
  EventHub hub;
  auto unreachable = hook(refusing.url());
  unreachable.max_attempts = 3;
  auto answering = hook(not_found.url());
  answering.max_attempts = 2;
  WebhookDispatcher dispatcher(hub, {unreachable, answering});
  hub.publish("robot.lost", {{"robot_id", "r2"}}, 0);
  ASSERT_TRUE(eventually([&] {
    const auto s = dispatcher.stats();
    return s[0].failed == 1 && s[1].failed == 1;
  }));
  const auto s = dispatcher.stats();
  EXPECT_EQ(s[0].attempts, 3U);
  EXPECT_EQ(s[0].delivered, 0U);
  EXPECT_EQ(s[1].attempts, 2U);
  EXPECT_EQ(s[1].delivered, 0U);
  EXPECT_EQ(not_found.got().size(), 2U);
  // The next event is tried afresh.
  hub.publish("robot.lost", {{"robot_id", "r3"}}, 0);
  ASSERT_TRUE(eventually([&] { return dispatcher.stats()[1].failed == 2; }));
  EXPECT_EQ(not_found.got().size(), 4U);
}

TEST(Webhooks, ABlockedReceiverNeverBlocksPublishingAndTheOldestAreDropped) {
  Receiver receiver([](std::size_t) { return 204; }, /*hold=*/true);
  EventHub hub;
  WebhookDispatcher::Options options;
  options.queue_limit = 4;
  WebhookDispatcher dispatcher(hub, {hook(receiver.url())}, options);
  hub.publish("task.finished", {{"n", 1}}, 0);
  ASSERT_TRUE(receiver.wait_for(1));  // the worker is inside its request, held
  // This thread publishes while the receiver holds the only worker: returning at all shows
  // publish does not wait; the queue keeps the newest 4 of these 10.
  for (int n = 2; n <= 11; ++n) hub.publish("task.finished", {{"n", n}}, 0);
  EXPECT_EQ(stats_of(dispatcher).dropped, 6U);
  EXPECT_EQ(stats_of(dispatcher).delivered, 0U);
  receiver.release();
  ASSERT_TRUE(receiver.wait_for(5));
  ASSERT_TRUE(eventually([&] { return stats_of(dispatcher).delivered == 5; }));
  std::vector<std::string> ids;
  for (const auto& r : receiver.got()) ids.push_back(r.delivery);
  EXPECT_EQ(ids, (std::vector<std::string>{"1", "8", "9", "10", "11"}));
}

TEST(Webhooks, StopCutsABackoffWaitAndARequestInFlightShort) {
  RefusingPort refusing;
  Receiver held([](std::size_t) { return 200; }, /*hold=*/true);
  EventHub hub;
  auto patient = hook(refusing.url());
  patient.backoff_s = 3600;  // stop() must not wait for it
  auto slow = hook(held.url());
  slow.timeout_s = 600;  // nor for this
  WebhookDispatcher dispatcher(hub, {patient, slow});
  hub.publish("map.changed", {}, 0);
  ASSERT_TRUE(eventually([&] { return dispatcher.stats()[0].attempts == 1; }));
  ASSERT_TRUE(held.wait_for(1));
  auto stopped = std::async(std::launch::async, [&] { dispatcher.stop(); });
  ASSERT_EQ(stopped.wait_for(kWait), std::future_status::ready);
  const auto s = dispatcher.stats();
  EXPECT_EQ(s[0].attempts, 1U);
  EXPECT_EQ(s[0].failed, 0U);  // stopped, not given up
  EXPECT_EQ(s[1].delivered, 0U);
  dispatcher.stop();                  // idempotent
  hub.publish("map.changed", {}, 0);  // no one listens any more
  EXPECT_EQ(dispatcher.stats()[1].attempts, 1U);
}

TEST(Webhooks, UrlsArePlainHttpOnly) {
  using adit::server::parse_http_url;
  const auto u = parse_http_url("http://scada.mine.local:8080/hooks/adit?site=north");
  EXPECT_EQ(u.host, "scada.mine.local");
  EXPECT_EQ(u.port, 8080);
  EXPECT_EQ(u.path, "/hooks/adit?site=north");
  EXPECT_EQ(adit::server::loggable_url(u), "http://scada.mine.local:8080/hooks/adit");
  const auto v6 = parse_http_url("http://[::1]:9000/x");
  EXPECT_EQ(v6.host, "::1");
  EXPECT_EQ(v6.port, 9000);
  EXPECT_EQ(adit::server::loggable_url(v6), "http://[::1]:9000/x");
  const auto bare = parse_http_url("HTTP://10.0.0.5");
  EXPECT_EQ(bare.port, 80);
  EXPECT_EQ(bare.path, "/");
  EXPECT_EQ(parse_http_url("http://h?x=1").path, "/?x=1");
  const std::string accepted = "accepted: http://host[:port]/path (plain HTTP)";
  for (const auto& [url, what] : std::vector<std::pair<std::string, std::string>>{
           {"https://orbit.mine.local/hook", "https is not supported"},
           {"ftp://h/x", "scheme 'ftp' is not supported"},
           {"orbit.mine.local/hook", "no scheme"},
           {"http://user:pw@h/x", "user info"},
           {"http://h:0/x", "port 0 is not in 1..65535"},
           {"http://h:99999/x", "port 99999 is not in 1..65535"},
           {"http://h:80a/x", "port '80a' is not a number"},
           {"http://h:/x", "an empty port"},
           {"http://h/x#top", "a fragment"},
           {"http:///x", "no host"},
           {"http://h x/", "spaces"},
           {"http://[::g]/x", "'::g' is not an IPv6 address"},
           {"http://ho$t/x", "host 'ho$t' is not a name"}}) {
    adit::test::expect_invalid([&] { (void)parse_http_url(url); },
                               "webhook URL '" + url + "': " + what);
    adit::test::expect_invalid([&] { (void)parse_http_url(url); }, accepted);
  }
}

TEST(Webhooks, ABadHookIsRefusedBeforeAnyIsStarted) {
  Receiver receiver;
  EventHub hub;
  const auto refused = [&](WebhookConfig bad, const std::string& needle) {
    adit::test::expect_invalid(
        [&] {
          WebhookDispatcher d(hub, {hook(receiver.url()), bad});
        },
        needle);
    EXPECT_EQ(hub.subscribers(), 0U) << needle;
  };
  refused(hook("https://orbit.mine.local/hook"),
          "[[webhooks]] url = 'https://orbit.mine.local/hook': webhook URL "
          "'https://orbit.mine.local/hook': https is not supported; accepted: "
          "http://host[:port]/path");
  auto no_secret = hook(receiver.url());
  no_secret.secret.clear();
  refused(no_secret, "[[webhooks]] secret = '': accepted: a non-empty string");
  refused(hook(receiver.url(), {"task.finshed"}),
          "[[webhooks]] events = 'task.finshed': unknown event type; accepted: robot.state, ");
  auto zero = hook(receiver.url());
  zero.max_attempts = 0;
  refused(zero, "[[webhooks]] max_attempts = 0: accepted: an integer in 1..100");
  WebhookDispatcher::Options options;
  options.backoff_factor = 0.5;
  adit::test::expect_invalid([&] { WebhookDispatcher d(hub, {}, options); }, "backoff_factor 0.5");
  EXPECT_TRUE(receiver.got().empty());
}

}  // namespace
