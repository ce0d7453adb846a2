#include "adit/wire/in_memory_bus.hpp"

#include "adit/wire/map_transfer.hpp"
#include "handler_slot.hpp"
#include "wire_limits.hpp"

#include <condition_variable>
#include <deque>
#include <map>
#include <optional>
#include <set>
#include <thread>
#include <variant>

namespace adit::wire {
namespace internal {

namespace {

using Sample = std::variant<core::RobotInfo, core::RobotState, core::Assignment,
                            core::ProgressSample, core::TaskResult, core::Command, core::CommandAck,
                            MapChunk, MapRequest, LivelinessEvent>;
using SamplePtr = std::shared_ptr<const Sample>;

constexpr auto kPollPeriod = std::chrono::milliseconds(100);

// Key of a latched sample within its topic; nullopt for topics that are not latched.
std::optional<std::string> latch_key(const Sample& s) {
  if (const auto* v = std::get_if<core::RobotInfo>(&s)) return v->robot_id;
  if (const auto* v = std::get_if<core::Assignment>(&s)) return v->robot_id;
  if (const auto* v = std::get_if<core::TaskResult>(&s)) {
    return v->robot_id + '\n' + v->assignment_id;
  }
  if (const auto* v = std::get_if<MapChunk>(&s)) {
    return v->map_id + '\n' + std::to_string(v->index);
  }
  return std::nullopt;
}

}  // namespace

// The network: every endpoint, for broadcast and late-joiner replay.
class InMemoryHub {
 public:
  void attach(const std::shared_ptr<InMemoryEndpoint>& e) {
    std::lock_guard lock(mutex_);
    endpoints_.push_back(e);
  }
  std::vector<std::shared_ptr<InMemoryEndpoint>> endpoints() {
    std::lock_guard lock(mutex_);
    std::vector<std::shared_ptr<InMemoryEndpoint>> live;
    for (auto it = endpoints_.begin(); it != endpoints_.end();) {
      if (auto e = it->lock()) {
        live.push_back(std::move(e));
        ++it;
      } else {
        it = endpoints_.erase(it);
      }
    }
    return live;
  }
  void broadcast(const SamplePtr& s);

 private:
  std::mutex mutex_;
  std::vector<std::weak_ptr<InMemoryEndpoint>> endpoints_;
};

// One bus's state: subscriptions, latched samples, map sender, delivery thread.
class InMemoryEndpoint : public std::enable_shared_from_this<InMemoryEndpoint> {
 public:
  InMemoryEndpoint(std::shared_ptr<InMemoryHub> hub, BusOptions options)
      : hub_(std::move(hub)),
        options_(std::move(options)),
        id_(options_.name + "#" + std::to_string(next_id_.fetch_add(1))),
        sender_(id_, options_, [this](const MapChunk& c) { write(Sample(c)); }) {}

  void start() {
    hub_->attach(shared_from_this());
    thread_ = std::thread([this] { run(); });
  }

  void stop() {
    {
      std::lock_guard lock(mutex_);
      if (stopping_) return;
      stopping_ = true;
    }
    wake_.notify_all();
    if (thread_.joinable()) thread_.join();
    std::set<std::string> robots;
    {
      std::lock_guard lock(mutex_);
      latched_.clear();
      robots.swap(state_robots_);
    }
    for (const auto& r : robots) {
      hub_->broadcast(std::make_shared<const Sample>(LivelinessEvent{r, false}));
    }
  }

  // Publishes `s` to every endpoint (this one included) and latches it when its topic is.
  void write(Sample s) {
    auto p = std::make_shared<const Sample>(std::move(s));
    if (const auto key = latch_key(*p)) {
      std::lock_guard lock(mutex_);
      latched_[{p->index(), *key}] = p;
    }
    hub_->broadcast(p);
  }

  void publish_state(const core::RobotState& v) {
    bool first = false;
    {
      std::lock_guard lock(mutex_);
      first = state_robots_.insert(v.robot_id).second;
    }
    if (first) write(Sample(LivelinessEvent{v.robot_id, true}));
    write(Sample(v));
  }

  // Then drops the latched chunks of other versions of this map, so that a late joiner
  // never sees a stale mixture.
  void publish_map(const core::MapBlob& map) {
    sender_.publish(map);
    std::lock_guard lock(mutex_);
    const auto topic = Sample(MapChunk{}).index();
    std::erase_if(latched_, [&](const auto& entry) {
      if (entry.first.first != topic) return false;
      const auto& c = std::get<MapChunk>(*entry.second);
      return c.map_id == map.map_id && c.version != map.version;
    });
  }

  // Queues `s` for this endpoint's subscriptions (called by the hub).
  void receive(const SamplePtr& s) {
    std::lock_guard lock(mutex_);
    if (stopping_) return;
    queue_.push_back({s, nullptr});
    wake_.notify_one();
  }

  template <class T>
  Subscription subscribe(Handler<T> h, const char* topic) {
    auto slot = std::make_shared<HandlerSlot<T>>(std::move(h), topic, handler_errors_);
    auto sink = std::make_shared<Sink>();
    sink->deliver = [slot](const Sample& s) {
      if (const auto* v = std::get_if<T>(&s)) slot->call(*v);
    };
    sink->close = [slot] { slot->close(); };
    add_sink(sink, Sample(T{}).index());
    return make_subscription(sink);
  }

  // `observed`: maps robots observed only, else every other map.
  Subscription subscribe_map(Handler<core::MapBlob> h, bool observed) {
    auto slot = std::make_shared<HandlerSlot<core::MapBlob>>(std::move(h), "map", handler_errors_);
    std::weak_ptr<InMemoryEndpoint> self = weak_from_this();
    auto assembler = std::make_shared<MapAssembler>(
        id_, options_, [slot](const core::MapBlob& m) { slot->call(m); },
        [self](const MapRequest& r) {
          if (auto e = self.lock()) e->hub_->broadcast(std::make_shared<const Sample>(r));
        });
    auto sink = std::make_shared<Sink>();
    sink->deliver = [assembler, observed](const Sample& s) {
      const auto* c = std::get_if<MapChunk>(&s);
      if (c && core::parse_observed_map_id(c->map_id).has_value() == observed) {
        assembler->on_chunk(*c, MapAssembler::Clock::now());
      }
    };
    sink->poll = [assembler](MapAssembler::Clock::time_point now) { assembler->poll(now); };
    sink->close = [slot] { slot->close(); };
    sink->assembler = assembler;
    add_sink(sink, Sample(MapChunk{}).index());
    return make_subscription(sink);
  }

  BusStats stats() const {
    BusStats s;
    std::lock_guard lock(mutex_);
    s = retired_;
    for (const auto& [topic, sinks] : sinks_) {
      for (const auto& sink : sinks) {
        if (sink->assembler) add_map_stats(s, sink->assembler->stats());
      }
    }
    s.handler_errors = handler_errors_.load();
    s.map_requests_served = requests_served_;
    return s;
  }

 private:
  struct Sink {
    std::function<void(const Sample&)> deliver;
    std::function<void(MapAssembler::Clock::time_point)> poll;
    std::function<void()> close;
    std::shared_ptr<MapAssembler> assembler;
  };
  struct Task {
    SamplePtr sample;
    std::shared_ptr<Sink> only;  // null: every sink of the sample's topic
  };

  void add_sink(const std::shared_ptr<Sink>& sink, std::size_t topic) {
    {
      std::lock_guard lock(mutex_);
      sinks_[topic].push_back(sink);
    }
    // Late joiner: every endpoint's latched samples of this topic, to this sink only.
    std::vector<SamplePtr> replay;
    for (const auto& e : hub_->endpoints()) {
      std::lock_guard lock(e->mutex_);
      for (const auto& [key, sample] : e->latched_) {
        if (key.first == topic) replay.push_back(sample);
      }
    }
    std::lock_guard lock(mutex_);
    for (auto& s : replay) queue_.push_back({std::move(s), sink});
    wake_.notify_one();
  }

  Subscription make_subscription(const std::shared_ptr<Sink>& sink) {
    std::weak_ptr<InMemoryEndpoint> self = weak_from_this();
    return Subscription([self, sink] {
      sink->close();
      if (auto e = self.lock()) e->remove_sink(sink);
    });
  }

  void remove_sink(const std::shared_ptr<Sink>& sink) {
    std::lock_guard lock(mutex_);
    for (auto& [topic, sinks] : sinks_) {
      std::erase(sinks, sink);
    }
    if (sink->assembler) add_map_stats(retired_, sink->assembler->stats());
  }

  void run() {
    auto next_poll = MapAssembler::Clock::now() + kPollPeriod;
    std::unique_lock lock(mutex_);
    while (!stopping_) {
      if (queue_.empty()) wake_.wait_until(lock, next_poll);
      if (stopping_) break;
      if (MapAssembler::Clock::now() >= next_poll) {
        const auto sinks = sinks_;
        lock.unlock();
        const auto now = MapAssembler::Clock::now();
        for (const auto& [topic, list] : sinks) {
          for (const auto& s : list) {
            if (s->poll) s->poll(now);
          }
        }
        next_poll = now + kPollPeriod;
        lock.lock();
        continue;
      }
      if (queue_.empty()) continue;
      Task task = std::move(queue_.front());
      queue_.pop_front();
      std::vector<std::shared_ptr<Sink>> targets;
      if (task.only) {
        targets.push_back(task.only);
      } else if (const auto it = sinks_.find(task.sample->index()); it != sinks_.end()) {
        targets = it->second;
      }
      lock.unlock();
      if (const auto* r = std::get_if<MapRequest>(task.sample.get())) {
        if (sender_.answer(*r) > 0) {
          std::lock_guard l(mutex_);
          ++requests_served_;
        }
      }
      for (const auto& t : targets) t->deliver(*task.sample);
      lock.lock();
    }
  }

  static inline std::atomic<std::uint64_t> next_id_{1};

  std::shared_ptr<InMemoryHub> hub_;
  BusOptions options_;
  std::string id_;
  MapSender sender_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Task> queue_;
  std::map<std::size_t, std::vector<std::shared_ptr<Sink>>> sinks_;
  std::map<std::pair<std::size_t, std::string>, SamplePtr> latched_;
  std::set<std::string> state_robots_;
  std::atomic<std::uint64_t> handler_errors_{0};
  std::uint64_t requests_served_{0};
  BusStats retired_;
  bool stopping_{false};
  std::thread thread_;
};

void InMemoryHub::broadcast(const SamplePtr& s) {
  for (const auto& e : endpoints()) e->receive(s);
}

}  // namespace internal

InMemoryNetwork::InMemoryNetwork() : hub_(std::make_shared<internal::InMemoryHub>()) {}
InMemoryNetwork::~InMemoryNetwork() = default;

InMemoryBus::InMemoryBus(BusOptions options) : own_network_(std::make_unique<InMemoryNetwork>()) {
  options.validate();
  endpoint_ = std::make_shared<internal::InMemoryEndpoint>(own_network_->hub_, std::move(options));
  endpoint_->start();
}

InMemoryBus::InMemoryBus(InMemoryNetwork& network, BusOptions options) {
  options.validate();
  endpoint_ = std::make_shared<internal::InMemoryEndpoint>(network.hub_, std::move(options));
  endpoint_->start();
}

InMemoryBus::~InMemoryBus() { endpoint_->stop(); }

void InMemoryBus::publish(const core::RobotInfo& v) {
  internal::check_fits(v);
  endpoint_->write(v);
}
void InMemoryBus::publish(const core::RobotState& v) {
  internal::check_fits(v);
  endpoint_->publish_state(v);
}
void InMemoryBus::publish(const core::Assignment& v) {
  internal::check_fits(v);
  endpoint_->write(v);
}
void InMemoryBus::publish(const core::ProgressSample& v) {
  internal::check_fits(v);
  endpoint_->write(v);
}
void InMemoryBus::publish(const core::TaskResult& v) {
  internal::check_fits(v);
  endpoint_->write(v);
}
void InMemoryBus::publish(const core::Command& v) {
  internal::check_fits(v);
  endpoint_->write(v);
}
void InMemoryBus::publish(const core::CommandAck& v) {
  internal::check_fits(v);
  endpoint_->write(v);
}
void InMemoryBus::publish(const core::MapBlob& map) { endpoint_->publish_map(map); }

Subscription InMemoryBus::subscribe_robot_info(Handler<core::RobotInfo> h) {
  return endpoint_->subscribe(std::move(h), "robot info");
}
Subscription InMemoryBus::subscribe_robot_state(Handler<core::RobotState> h) {
  return endpoint_->subscribe(std::move(h), "robot state");
}
Subscription InMemoryBus::subscribe_assignment(Handler<core::Assignment> h) {
  return endpoint_->subscribe(std::move(h), "assignment");
}
Subscription InMemoryBus::subscribe_progress(Handler<core::ProgressSample> h) {
  return endpoint_->subscribe(std::move(h), "progress");
}
Subscription InMemoryBus::subscribe_task_result(Handler<core::TaskResult> h) {
  return endpoint_->subscribe(std::move(h), "task result");
}
Subscription InMemoryBus::subscribe_command(Handler<core::Command> h) {
  return endpoint_->subscribe(std::move(h), "command");
}
Subscription InMemoryBus::subscribe_command_ack(Handler<core::CommandAck> h) {
  return endpoint_->subscribe(std::move(h), "command ack");
}
Subscription InMemoryBus::subscribe_map(Handler<core::MapBlob> h) {
  return endpoint_->subscribe_map(std::move(h), false);
}

Subscription InMemoryBus::subscribe_observed_map(Handler<core::MapBlob> h) {
  return endpoint_->subscribe_map(std::move(h), true);
}
Subscription InMemoryBus::subscribe_liveliness(Handler<LivelinessEvent> h) {
  return endpoint_->subscribe(std::move(h), "liveliness");
}

BusStats InMemoryBus::stats() const { return endpoint_->stats(); }

}  // namespace adit::wire
