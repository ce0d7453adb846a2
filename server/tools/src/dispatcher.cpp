#include "adit/server/dispatcher.hpp"

#include <cstdio>
#include <stdexcept>

namespace adit::server {
namespace {

// Reports carry the epoch they were made under: the current one, or the one a revoke ended.
bool current_epoch(const AssignmentRecord& r, std::uint64_t epoch) {
  return epoch == r.assignment.epoch || (r.assignment.revoked && epoch + 1 == r.assignment.epoch);
}

}  // namespace

Dispatcher::Dispatcher(wire::Bus& bus) : bus_(bus) {
  const auto with_record = [this](const std::string& id, auto&& fn) {
    {
      const std::lock_guard lock(mutex_);
      const auto it = records_.find(id);
      if (it == records_.end()) return;
      fn(it->second);
    }
    changed_.notify_all();
  };
  subscriptions_.push_back(bus_.subscribe_progress([=](const core::ProgressSample& s) {
    with_record(s.assignment_id, [&](AssignmentRecord& r) {
      if (!current_epoch(r, s.epoch)) return;  // fencing: an older epoch is ignored
      const std::uint64_t highest = r.progress.empty() ? 0 : r.progress.rbegin()->first;
      if (s.seq > highest && s.seq - highest > kMaxSeqJump) {
        if (r.seq_jumps++ == 0) {
          std::fprintf(stderr,
                       "adit-dispatch: dropped progress of '%s' with seq %llu: more than %llu "
                       "past the highest seq %llu (later ones are only counted)\n",
                       s.assignment_id.c_str(), static_cast<unsigned long long>(s.seq),
                       static_cast<unsigned long long>(kMaxSeqJump),
                       static_cast<unsigned long long>(highest));
        }
        return;
      }
      if (!r.progress.emplace(s.seq, s).second) ++r.duplicates;
    });
  }));
  subscriptions_.push_back(bus_.subscribe_task_result([=](const core::TaskResult& t) {
    with_record(t.assignment_id, [&](AssignmentRecord& r) {
      if (current_epoch(r, t.epoch)) r.result = t;
    });
  }));
  subscriptions_.push_back(bus_.subscribe_command_ack([=](const core::CommandAck& a) {
    with_record(a.assignment_id, [&](AssignmentRecord& r) { r.acks.push_back(a); });
  }));
  subscriptions_.push_back(bus_.subscribe_observed_map([=](const core::MapBlob& m) {
    const auto observed = core::parse_observed_map_id(m.map_id);
    if (!observed) return;
    with_record(observed->assignment_id, [&](AssignmentRecord& r) { r.observed_map = m; });
  }));
  subscriptions_.push_back(bus_.subscribe_robot_info([this](const core::RobotInfo& info) {
    {
      const std::lock_guard lock(mutex_);
      robots_[info.robot_id] = info;
    }
    changed_.notify_all();
  }));
}

Dispatcher::~Dispatcher() {
  for (auto& s : subscriptions_) s.reset();
}

void Dispatcher::publish_map(const core::MapBlob& map) { bus_.publish(map); }

void Dispatcher::assign(const core::Assignment& assignment) {
  {
    const std::lock_guard lock(mutex_);
    auto& r = records_[assignment.assignment_id];
    if (r.assignment.epoch > assignment.epoch) {
      throw std::invalid_argument("Dispatcher::assign: assignment '" + assignment.assignment_id +
                                  "' already has a newer epoch");
    }
    r = AssignmentRecord{};
    r.assignment = assignment;
  }
  bus_.publish(assignment);
}

void Dispatcher::refresh() {
  std::vector<core::Assignment> active;
  {
    const std::lock_guard lock(mutex_);
    for (const auto& [id, r] : records_) {
      if (!r.result && !r.assignment.revoked) active.push_back(r.assignment);
    }
  }
  for (const auto& a : active) bus_.publish(a);
}

void Dispatcher::revoke(const std::string& assignment_id) {
  core::Assignment a;
  {
    const std::lock_guard lock(mutex_);
    const auto it = records_.find(assignment_id);
    if (it == records_.end()) {
      throw std::invalid_argument("Dispatcher::revoke: unknown assignment '" + assignment_id + "'");
    }
    ++it->second.assignment.epoch;
    it->second.assignment.revoked = true;
    a = it->second.assignment;
  }
  bus_.publish(a);
}

std::uint64_t Dispatcher::command(const std::string& assignment_id, core::CommandKind kind) {
  core::Command c;
  {
    const std::lock_guard lock(mutex_);
    const auto it = records_.find(assignment_id);
    if (it == records_.end()) {
      throw std::invalid_argument("Dispatcher::command: unknown assignment '" + assignment_id +
                                  "'");
    }
    c.robot_id = it->second.assignment.robot_id;
    c.epoch = it->second.assignment.epoch;
    c.command_id = next_command_id_++;
    c.kind = kind;
  }
  bus_.publish(c);
  return c.command_id;
}

bool Dispatcher::wait_for_result(const std::string& assignment_id,
                                 std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  return changed_.wait_for(lock, timeout, [&] {
    const auto it = records_.find(assignment_id);
    return it != records_.end() && it->second.result.has_value();
  });
}

bool Dispatcher::wait_for_all_progress(const std::string& assignment_id,
                                       std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  return changed_.wait_for(lock, timeout, [&] {
    const auto it = records_.find(assignment_id);
    return it != records_.end() && it->second.result && check_locked(it->second).complete();
  });
}

bool Dispatcher::wait_for_observed_map(const std::string& assignment_id,
                                       std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  return changed_.wait_for(lock, timeout, [&] {
    const auto it = records_.find(assignment_id);
    return it != records_.end() && it->second.observed_map.has_value();
  });
}

std::optional<core::RobotInfo> Dispatcher::wait_for_robot(const std::string& robot_id,
                                                          std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  if (!changed_.wait_for(lock, timeout, [&] { return robots_.count(robot_id) > 0; })) {
    return std::nullopt;
  }
  return robots_.at(robot_id);
}

std::optional<core::CommandAck> Dispatcher::wait_for_ack(const std::string& assignment_id,
                                                         std::uint64_t command_id,
                                                         std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  std::optional<core::CommandAck> found;
  changed_.wait_for(lock, timeout, [&] {
    const auto it = records_.find(assignment_id);
    if (it == records_.end()) return false;
    for (const auto& a : it->second.acks) {
      if (a.command_id == command_id) found = a;
    }
    return found.has_value();
  });
  return found;
}

AssignmentRecord Dispatcher::record(const std::string& assignment_id) const {
  const std::lock_guard lock(mutex_);
  const auto it = records_.find(assignment_id);
  if (it == records_.end()) {
    throw std::invalid_argument("Dispatcher::record: unknown assignment '" + assignment_id + "'");
  }
  return it->second;
}

SequenceCheck Dispatcher::check(const std::string& assignment_id) const {
  const std::lock_guard lock(mutex_);
  const auto it = records_.find(assignment_id);
  if (it == records_.end()) {
    throw std::invalid_argument("Dispatcher::check: unknown assignment '" + assignment_id + "'");
  }
  return check_locked(it->second);
}

SequenceCheck Dispatcher::check_locked(const AssignmentRecord& r) {
  SequenceCheck c;
  c.received = r.progress.size();
  c.duplicates = r.duplicates;
  c.seq_jumps = r.seq_jumps;
  std::uint64_t expected = 0;
  for (const auto& [seq, sample] : r.progress) {
    if (seq > expected) {
      c.missing += seq - expected;
      if (c.missing_ranges.size() < SequenceCheck::kMaxListedRanges) {
        c.missing_ranges.push_back({expected, seq - 1});
      }
    }
    expected = seq + 1;
    if (sample.phase == core::TaskPhase::kDone) c.final_received = true;
  }
  return c;
}

}  // namespace adit::server
