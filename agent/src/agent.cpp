#include "adit/agent/agent.hpp"

#include <algorithm>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <thread>
#include <utility>

namespace adit::agent {
namespace {

void log_error(const char* what, const std::exception& e) {
  std::fprintf(stderr, "adit-agent: %s: %s\n", what, e.what());
}

}  // namespace

LinkClock steady_link_clock() {
  return [] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  };
}

Agent::Agent(wire::Bus& bus, RobotBackend& robot, AgentConfig config, LinkClock link_clock)
    : bus_(bus),
      robot_(robot),
      config_(std::move(config)),
      link_clock_(std::move(link_clock)),
      executor_(robot, config_) {
  if (!link_clock_) throw std::invalid_argument("Agent: link_clock must be set");
  last_refresh_ = link_clock_();
  subscriptions_.push_back(
      bus_.subscribe_assignment([this](const core::Assignment& a) { receive(a); }));
  subscriptions_.push_back(bus_.subscribe_command([this](const core::Command& c) { receive(c); }));
  subscriptions_.push_back(bus_.subscribe_map([this](const core::MapBlob& m) { receive(m); }));
  subscriptions_.push_back(bus_.subscribe_liveliness([this](const wire::LivelinessEvent& e) {
    if (!e.duplicate || e.robot_id != config_.robot_id) return;
    {
      const std::lock_guard lock(inbox_mutex_);
      duplicate_id_ = true;
    }
    inbox_cv_.notify_all();
  }));
  core::RobotInfo info;
  info.robot_id = config_.robot_id;
  info.limits = robot_.limits();
  info.sensors = "lidar depth";
  info.software_version = "0.1.0";
  bus_.publish(info);
}

Agent::~Agent() {
  for (auto& s : subscriptions_) s.reset();
}

void Agent::receive(Inbound record) {
  const bool mine = std::visit(
      [&](const auto& r) {
        if constexpr (std::is_same_v<std::decay_t<decltype(r)>, core::MapBlob>) {
          return true;
        } else {
          return r.robot_id == config_.robot_id;
        }
      },
      record);
  if (!mine) return;
  {
    const std::lock_guard lock(inbox_mutex_);
    inbox_.push_back(std::move(record));
  }
  inbox_cv_.notify_all();
}

bool Agent::wait_for_input(std::chrono::milliseconds timeout) {
  std::unique_lock lock(inbox_mutex_);
  return inbox_cv_.wait_for(lock, timeout, [&] { return !inbox_.empty() || duplicate_id_; });
}

void Agent::step() {
  std::deque<Inbound> inbox;
  {
    const std::lock_guard lock(inbox_mutex_);
    if (duplicate_id_) {
      robot_.stop();
      throw std::runtime_error("another live agent announces robot id '" + config_.robot_id +
                               "' on this domain; one robot id is one agent: stopped");
    }
    inbox.swap(inbox_);
  }
  const double now = link_clock_();
  ExecutorOutput out;
  for (auto& record : inbox) {
    try {
      if (auto* map = std::get_if<core::MapBlob>(&record)) {
        executor_.add_map(*map);
      } else if (auto* command = std::get_if<core::Command>(&record)) {
        out.append(executor_.handle(*command));
      } else {
        last_refresh_ = now;
        waiting_for_map_.emplace_back(std::get<core::Assignment>(record), now);
      }
    } catch (const std::exception& e) {
      log_error("dropped an invalid record", e);
    }
  }
  // Assignments are handled in arrival order once their map is here (or the wait is over).
  // While map chunks keep arriving the wait goes on: a large map on a slow link.
  if (!waiting_for_map_.empty()) {
    const std::uint64_t chunks = bus_.stats().map_chunks_received;
    if (chunks != map_chunks_seen_) {
      for (auto& w : waiting_for_map_) w.second = now;
    }
    map_chunks_seen_ = chunks;
  }
  while (!waiting_for_map_.empty()) {
    const auto& [a, arrived] = waiting_for_map_.front();
    if (!a.revoked && !executor_.has_map(a.map_id, a.map_version) &&
        now - arrived < config_.map_wait_s) {
      break;
    }
    out.append(executor_.handle(a));
    waiting_for_map_.erase(waiting_for_map_.begin());
  }

  const bool up = now - last_refresh_ < config_.link_timeout_s;
  if (up && !link_up_) {
    // Reconnected: everything of the current (or last) assignment again; the server dedups.
    for (const auto& s : history_) outbox_.emplace_back(s);
    if (last_result_) outbox_.emplace_back(*last_result_);
    if (last_map_) outbox_.emplace_back(*last_map_);
  }
  link_up_ = up;
  executor_.set_hold(!up && config_.on_link_loss == LinkLossPolicy::kHold);

  out.append(executor_.tick());
  dispatch(std::move(out));
  if (link_up_) flush();

  const double stamp = robot_.now();
  if (stamp >= next_state_s_) {
    next_state_s_ = stamp + 1.0 / config_.state_hz;
    publish_state(executor_.state());
  }
}

void Agent::publish_state(const core::RobotState& state) {
  try {
    bus_.publish(state);
  } catch (const std::exception& e) {
    log_error("robot state not sent", e);
    return;
  }
  const std::lock_guard lock(beat_mutex_);
  last_state_ = state;
  last_state_sent_ = std::chrono::steady_clock::now();
}

void Agent::mark_loop() {
  const std::lock_guard lock(beat_mutex_);
  loop_moved_ = std::chrono::steady_clock::now();
}

void Agent::beat(std::stop_token stop) {
  using Clock = std::chrono::steady_clock;
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(1.0 / config_.state_hz));
  const auto stall = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(config_.heartbeat_stall_s));
  std::unique_lock lock(beat_mutex_);
  while (!stop.stop_requested()) {
    // Nothing notifies beat_cv_: it waits for the period or the stop.
    const Clock::time_point due = last_state_ ? last_state_sent_ + period : Clock::now() + period;
    (void)beat_cv_.wait_until(lock, stop, due, [] { return false; });
    if (stop.stop_requested()) break;
    const Clock::time_point now = Clock::now();
    if (!last_state_ || now < last_state_sent_ + period) continue;
    if (now - loop_moved_ >= stall) {
      // The loop is stuck: fall silent so that the server takes the task back at its lease
      // (the next look a period later).
      last_state_sent_ = now;
      continue;
    }
    const core::RobotState state = *last_state_;
    lock.unlock();
    publish_state(state);  // takes the lock to note the time
    lock.lock();
  }
}

void Agent::dispatch(ExecutorOutput out) {
  for (auto& ack : out.acks) outbox_.emplace_back(std::move(ack));
  for (auto& sample : out.progress) {
    if (!history_.empty() && history_.front().assignment_id != sample.assignment_id) {
      history_.clear();
      last_result_.reset();
      last_map_.reset();
    }
    history_.push_back(sample);
    outbox_.emplace_back(std::move(sample));
  }
  if (out.result) {
    last_result_ = out.result;
    outbox_.emplace_back(std::move(*out.result));
  }
  if (out.observed_map) {
    last_map_ = out.observed_map;
    outbox_.emplace_back(std::move(*out.observed_map));
  }
}

void Agent::flush() {
  while (!outbox_.empty()) {
    try {
      std::visit([&](const auto& record) { bus_.publish(record); }, outbox_.front());
    } catch (const std::invalid_argument& e) {
      log_error("record does not fit the wire, dropped", e);
    } catch (const std::exception& e) {
      log_error("transport refused a record, retrying next period", e);
      return;
    }
    outbox_.pop_front();
  }
}

void Agent::run(const std::function<bool()>& stop) {
  const double period = 1.0 / config_.tick_hz;
  double next = robot_.now();
  mark_loop();
  std::jthread heartbeat([this](std::stop_token t) { beat(std::move(t)); });
  while (!stop()) {
    step();
    mark_loop();
    next += period;
    // Idle: wait for the server on the host clock rather than spin the robot clock.
    if (!executor_.busy()) (void)wait_for_input(std::chrono::milliseconds(100));
    robot_.wait_until(std::max(next, robot_.now()));
    mark_loop();
    next = std::max(next, robot_.now());
  }
  heartbeat.request_stop();
  heartbeat.join();
  robot_.stop();
  std::fprintf(stderr, "adit-agent %s: %s\n", config_.robot_id.c_str(),
               wire::describe_rejections(bus_.stats()).c_str());
}

}  // namespace adit::agent
