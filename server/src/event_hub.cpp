#include "adit/server/event_hub.hpp"

#include <algorithm>
#include <cctype>
#include <stdexcept>
#include <utility>
#include <vector>

namespace adit::server {

struct EventHub::Subscription::Key {};

// What the hub and its subscriptions share: one lock orders numbering, the ring and delivery,
// so every subscriber sees ids strictly increasing and a replay joins the live events with no
// gap and no repeat.
struct EventHub::Core {
  explicit Core(std::size_t replay) : replay_limit(replay) {}

  const std::size_t replay_limit;
  mutable std::mutex mutex;
  std::uint64_t last_id{0};
  std::deque<std::shared_ptr<const LiveEvent>> ring;
  std::vector<Subscription*> subscribers;
  bool closed{false};

  void remove(const Subscription* s) {
    const std::lock_guard lock(mutex);
    subscribers.erase(std::remove(subscribers.begin(), subscribers.end(), s), subscribers.end());
  }
};

namespace {

void check_type(const std::string& type) {
  if (!is_event_type(type)) {
    throw std::invalid_argument("event type '" + type +
                                "': accepted: a non-empty name of letters, digits, '.', '_', '-'");
  }
}

}  // namespace

const std::vector<std::string>& server_event_types() {
  static const std::vector<std::string> types{"robot.state",   "progress",   "decision",
                                              "task.finished", "robot.lost", "mission.ended",
                                              "map.changed"};
  return types;
}

bool is_event_type(std::string_view type) {
  return !type.empty() && std::all_of(type.begin(), type.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '.' || c == '_' || c == '-';
  });
}

EventHub::EventHub(std::size_t replay) : core_(std::make_shared<Core>(replay)) {}

EventHub::~EventHub() { close(); }

std::uint64_t EventHub::publish(std::string type, nlohmann::json data, double stamp_s) {
  check_type(type);
  auto event = std::make_shared<LiveEvent>();
  event->type = std::move(type);
  event->data = std::move(data);
  event->stamp_s = stamp_s;
  const std::lock_guard lock(core_->mutex);
  event->id = ++core_->last_id;
  const std::shared_ptr<const LiveEvent> shared = std::move(event);
  if (core_->replay_limit > 0) {
    if (core_->ring.size() == core_->replay_limit) core_->ring.pop_front();
    core_->ring.push_back(shared);
  }
  for (auto* s : core_->subscribers) s->offer(shared);
  return shared->id;
}

std::shared_ptr<EventHub::Subscription> EventHub::subscribe(
    std::set<std::string> types, std::optional<std::uint64_t> last_event_id,
    std::size_t queue_limit) {
  if (queue_limit == 0) {
    throw std::invalid_argument("subscription queue_limit 0: accepted: at least 1 event");
  }
  auto s =
      std::make_shared<Subscription>(Subscription::Key{}, core_, std::move(types), queue_limit);
  const std::lock_guard lock(core_->mutex);
  if (core_->closed) {
    s->close_queue();
    return s;
  }
  if (last_event_id) {
    // An id above the last one given comes from an earlier run of the server (ids restart):
    // all that is kept is new to that client.
    const std::uint64_t after = *last_event_id > core_->last_id ? 0 : *last_event_id;
    const std::uint64_t first_kept =
        core_->ring.empty() ? core_->last_id + 1 : core_->ring.front()->id;
    if (first_kept > after + 1) s->missed_ = first_kept - after - 1;
    for (const auto& e : core_->ring) {
      if (e->id > after) s->offer(e);
    }
  }
  core_->subscribers.push_back(s.get());
  return s;
}

void EventHub::close() {
  const std::lock_guard lock(core_->mutex);
  core_->closed = true;
  for (auto* s : core_->subscribers) s->close_queue();
  core_->subscribers.clear();
}

std::uint64_t EventHub::last_id() const {
  const std::lock_guard lock(core_->mutex);
  return core_->last_id;
}

std::size_t EventHub::subscribers() const {
  const std::lock_guard lock(core_->mutex);
  return core_->subscribers.size();
}

EventHub::Subscription::Subscription(const Key&, std::weak_ptr<Core> core,
                                     std::set<std::string> types, std::size_t queue_limit)
    : core_(std::move(core)), types_(std::move(types)), queue_limit_(queue_limit) {}

EventHub::Subscription::~Subscription() { close(); }

std::optional<LiveEvent> EventHub::Subscription::next(std::chrono::milliseconds wait) {
  std::shared_ptr<const LiveEvent> e;
  {
    std::unique_lock lock(mutex_);
    if (!ready_.wait_for(lock, wait, [&] { return closed_ || !queue_.empty(); })) {
      return std::nullopt;
    }
    if (closed_) return std::nullopt;
    e = std::move(queue_.front());
    queue_.pop_front();
  }
  return *e;  // the copy outside the lock: a publisher never waits for it
}

std::uint64_t EventHub::Subscription::dropped() const {
  const std::lock_guard lock(mutex_);
  return dropped_;
}

std::uint64_t EventHub::Subscription::missed() const {
  const std::lock_guard lock(mutex_);
  return missed_;
}

bool EventHub::Subscription::closed() const {
  const std::lock_guard lock(mutex_);
  return closed_;
}

void EventHub::Subscription::close() {
  if (const auto core = core_.lock()) core->remove(this);
  close_queue();
}

void EventHub::Subscription::offer(const std::shared_ptr<const LiveEvent>& e) {
  if (!types_.empty() && types_.count(e->type) == 0) return;
  {
    const std::lock_guard lock(mutex_);
    if (closed_) return;
    if (queue_.size() == queue_limit_) {
      queue_.pop_front();
      ++dropped_;
    }
    queue_.push_back(e);
  }
  ready_.notify_one();
}

void EventHub::Subscription::close_queue() {
  {
    const std::lock_guard lock(mutex_);
    closed_ = true;
    queue_.clear();
  }
  ready_.notify_all();
}

std::string sse_frame(const LiveEvent& e) {
  return "id: " + std::to_string(e.id) + "\nevent: " + e.type +
         "\ndata: " + e.data.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) +
         "\n\n";
}

std::string sse_comment(std::string_view text) {
  std::string line(text);
  std::replace_if(
      line.begin(), line.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  return ": " + line + "\n\n";
}

}  // namespace adit::server
