#include "adit/wire/dds_bus.hpp"

#include "adit/wire/dds_qos.hpp"
#include "adit/wire/map_transfer.hpp"
#include "adit_msgPubSubTypes.h"
#include "convert.hpp"
#include "handler_slot.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include <unistd.h>

#include <array>
#include <condition_variable>
#include <algorithm>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <tuple>

namespace adit::wire {
namespace internal {

namespace fdds = eprosima::fastdds::dds;
using dds::Topic;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

constexpr auto kPollPeriod = std::chrono::milliseconds(100);
constexpr std::size_t kTopicCount = 10;

void check(const ReturnCode_t& rc, const std::string& what) {
  if (rc != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("Fast DDS: " + what + " failed (return code " + std::to_string(rc()) +
                             ")");
  }
}

template <class T>
T* require(T* p, const std::string& what) {
  if (p == nullptr) throw std::runtime_error("Fast DDS: " + what + " failed (null)");
  return p;
}

// The IDL type and topic of each record carried by the bus.
template <class Core>
struct Wire;
template <>
struct Wire<core::RobotInfo> {
  using Idl = msg::RobotInfo;
  using Type = msg::RobotInfoPubSubType;
  static constexpr Topic kTopic = Topic::kRobotInfo;
};
template <>
struct Wire<core::RobotState> {
  using Idl = msg::RobotState;
  using Type = msg::RobotStatePubSubType;
  static constexpr Topic kTopic = Topic::kRobotState;
};
template <>
struct Wire<core::Assignment> {
  using Idl = msg::Assignment;
  using Type = msg::AssignmentPubSubType;
  static constexpr Topic kTopic = Topic::kAssignment;
};
template <>
struct Wire<core::ProgressSample> {
  using Idl = msg::Progress;
  using Type = msg::ProgressPubSubType;
  static constexpr Topic kTopic = Topic::kProgress;
};
template <>
struct Wire<core::TaskResult> {
  using Idl = msg::TaskResult;
  using Type = msg::TaskResultPubSubType;
  static constexpr Topic kTopic = Topic::kTaskResult;
};
template <>
struct Wire<core::Command> {
  using Idl = msg::Command;
  using Type = msg::CommandPubSubType;
  static constexpr Topic kTopic = Topic::kCommand;
};
template <>
struct Wire<core::CommandAck> {
  using Idl = msg::CommandAck;
  using Type = msg::CommandAckPubSubType;
  static constexpr Topic kTopic = Topic::kCommandAck;
};
template <>
struct Wire<MapChunk> {
  using Idl = msg::MapChunk;
  using Type = msg::MapChunkPubSubType;
  static constexpr Topic kTopic = Topic::kMapChunk;
};
template <>
struct Wire<MapRequest> {
  using Idl = msg::MapRequest;
  using Type = msg::MapRequestPubSubType;
  static constexpr Topic kTopic = Topic::kMapRequest;
};

std::size_t slot_of(Topic t) { return static_cast<std::size_t>(t); }

// A rejected sample is logged the first time and then once per kRejectLogEvery on its topic,
// with the running count: a peer flooding bad samples cannot flood the log.
constexpr std::uint64_t kRejectLogEvery = 100;

// Takes every sample, converts (and so validates) it and passes it on; rejections are
// counted per topic and logged rate-limited, never thrown into Fast DDS.
template <class Core>
class ReaderListener : public fdds::DataReaderListener {
 public:
  using OnSample = std::function<void(const Core&, const fdds::SampleInfo&)>;
  ReaderListener(OnSample on_sample, Topic topic, std::atomic<std::uint64_t>& rejected)
      : on_sample_(std::move(on_sample)), topic_(topic), rejected_(rejected) {}

  void on_data_available(fdds::DataReader* reader) override {
    typename Wire<Core>::Idl sample;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      try {
        on_sample_(from_idl(std::move(sample)), info);  // moves only what it can (map bytes)
      } catch (const std::exception& e) {
        reject(e.what());
      } catch (...) {
        reject("unknown exception");
      }
    }
  }

 private:
  void reject(const std::string& why) noexcept {
    const std::uint64_t n = rejected_.fetch_add(1) + 1;
    if (n == 1 || n % kRejectLogEvery == 0) {
      log_warning("rejected a received " + std::string(dds::topic_name(topic_)) + " sample: " +
                  why + " (" + std::to_string(n) + " rejected on this topic so far; one line per " +
                  std::to_string(kRejectLogEvery) + ")");
    }
  }

  OnSample on_sample_;
  Topic topic_;
  std::atomic<std::uint64_t>& rejected_;
};

std::string writer_name(const fdds::InstanceHandle_t& writer) {
  std::ostringstream out;
  out << eprosima::fastrtps::rtps::iHandle2GUID(writer);
  return out.str();
}

// Liveliness evidence from the robot-state topic: which robots each writer carries, what DDS
// says about that writer, and robot ids two writers keep announcing at once.
class LivelinessListener : public ReaderListener<core::RobotState> {
 public:
  LivelinessListener(std::shared_ptr<HandlerSlot<LivelinessEvent>> slot,
                     std::atomic<std::uint64_t>& rejected, std::atomic<std::uint64_t>& duplicates)
      : ReaderListener<core::RobotState>(
            [this](const core::RobotState& s, const fdds::SampleInfo& i) {
              seen(s.robot_id, i.publication_handle);
            },
            Topic::kRobotState, rejected),
        slot_(std::move(slot)),
        duplicates_(duplicates) {}

  void on_liveliness_changed(fdds::DataReader*,
                             const fdds::LivelinessChangedStatus& status) override {
    if (status.not_alive_count_change > 0) emit(status.last_publication_handle, false, false);
    if (status.alive_count_change > 0) emit(status.last_publication_handle, true, false);
  }
  void on_subscription_matched(fdds::DataReader*,
                               const fdds::SubscriptionMatchedStatus& status) override {
    if (status.current_count_change < 0) emit(status.last_publication_handle, false, true);
  }

 private:
  // Arrival numbers of a writer's first and latest state of one robot.
  struct Seen {
    std::uint64_t first{0};
    std::uint64_t last{0};
  };

  // Two writers claim one robot when each sent a state of it after the other's first one:
  // both are sending. A restarted agent's new writer is not flagged against its dead
  // predecessor, whose last state came before the new writer's first.
  void seen(const std::string& robot, const fdds::InstanceHandle_t& writer) {
    bool first = false;
    std::optional<fdds::InstanceHandle_t> rival;
    {
      std::lock_guard lock(mutex_);
      const std::uint64_t now = ++arrivals_;
      first = robots_[writer].insert(robot).second;
      auto& writers = writers_of_[robot];
      Seen& mine = writers.try_emplace(writer, Seen{now, now}).first->second;
      mine.last = now;
      for (const auto& [other, theirs] : writers) {
        if (other == writer || theirs.last < mine.first || mine.last < theirs.first) continue;
        const auto pair = std::minmax(other, writer);
        if (reported_.insert({robot, pair.first, pair.second}).second) rival = other;
      }
    }
    if (first) slot_->call({robot, true, false});
    if (rival) {
      duplicates_.fetch_add(1);
      log_error("robot id '" + robot +
                "' is announced by two live state writers: " + writer_name(*rival) + " and " +
                writer_name(writer) + " (two agents claim one robot id)");
      slot_->call({robot, true, true});
    }
  }
  void emit(const fdds::InstanceHandle_t& writer, bool alive, bool forget) {
    std::set<std::string> robots;
    {
      std::lock_guard lock(mutex_);
      const auto it = robots_.find(writer);
      if (it == robots_.end()) return;
      robots = it->second;
      if (forget) {
        robots_.erase(it);
        for (const auto& r : robots) writers_of_[r].erase(writer);
      }
    }
    for (const auto& r : robots) slot_->call({r, alive, false});
  }

  std::shared_ptr<HandlerSlot<LivelinessEvent>> slot_;
  std::atomic<std::uint64_t>& duplicates_;
  std::mutex mutex_;
  std::map<fdds::InstanceHandle_t, std::set<std::string>> robots_;
  std::map<std::string, std::map<fdds::InstanceHandle_t, Seen>> writers_of_;
  std::set<std::tuple<std::string, fdds::InstanceHandle_t, fdds::InstanceHandle_t>> reported_;
  std::uint64_t arrivals_{0};
};

// Fast DDS delivers to a reader of the same process inside write() unless intra-process
// delivery is off; the bus contract promises handlers never run inside publish(), so
// same-process participants talk over the (loopback) transport like separate processes.
void intraprocess_off() {
  static std::once_flag once;
  std::call_once(once, [] {
    auto settings = eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings();
    settings.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
    eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(settings);
  });
}

std::string unique_sender_id(const std::string& name) {
  static std::atomic<std::uint64_t> counter{0};
  return name.substr(0, 24) + "-" + std::to_string(::getpid()) + "-" +
         std::to_string(counter.fetch_add(1));
}

}  // namespace

// The participant and everything in it. Shared with subscriptions (weakly) so that a
// Subscription may outlive its bus.
class DdsCore : public std::enable_shared_from_this<DdsCore> {
 public:
  DdsCore(const ParticipantConfig& config, BusOptions options)
      : config_(config),
        options_(std::move(options)),
        sender_id_(unique_sender_id(options_.name)),
        sender_(sender_id_, options_, [this](const MapChunk& c) { write_chunk(c); }) {
    options_.validate();
    intraprocess_off();
    auto qos = dds::participant_qos(config_);  // validates; throws std::invalid_argument
    auto* factory = require(fdds::DomainParticipantFactory::get_instance(), "participant factory");
    participant_ = require(factory->create_participant(config_.domain_id, qos),
                           "create_participant on domain " + std::to_string(config_.domain_id));
    try {
      build();
    } catch (...) {
      teardown();
      throw;
    }
    poller_ = std::thread([this] { poll_loop(); });
  }

  ~DdsCore() {
    {
      std::lock_guard lock(poll_mutex_);
      stopping_ = true;
    }
    poll_cv_.notify_all();
    if (poller_.joinable()) poller_.join();
    teardown();
  }

  template <class Core>
  void write(const Core& v, Topic t = Wire<Core>::kTopic) {
    auto sample = to_idl(v);  // throws std::invalid_argument when it does not fit
    if (!writers_[slot_of(t)]->write(&sample)) {
      throw std::runtime_error("Fast DDS: write on " + std::string(dds::topic_name(t)) + " failed");
    }
  }

  void publish_map(const core::MapBlob& map) { sender_.publish(map); }

  // Chunks of maps robots observed go on their own topic: robots never receive them.
  void write_chunk(const MapChunk& c) {
    write(c, core::parse_observed_map_id(c.map_id) ? Topic::kObservedMapChunk : Topic::kMapChunk);
  }

  template <class Core>
  Subscription subscribe(Handler<Core> h, const char* what) {
    auto slot = std::make_shared<HandlerSlot<Core>>(std::move(h), what, handler_errors_);
    auto listener = std::make_shared<ReaderListener<Core>>(
        [slot](const Core& v, const fdds::SampleInfo&) { slot->call(v); }, Wire<Core>::kTopic,
        rejected(Wire<Core>::kTopic));
    return add_reader(
        Wire<Core>::kTopic, listener, fdds::StatusMask::data_available(), [slot] { slot->close(); },
        nullptr);
  }

  Subscription subscribe_liveliness(Handler<LivelinessEvent> h) {
    auto slot =
        std::make_shared<HandlerSlot<LivelinessEvent>>(std::move(h), "liveliness", handler_errors_);
    auto listener =
        std::make_shared<LivelinessListener>(slot, rejected(Topic::kRobotState), duplicates_);
    const auto mask = fdds::StatusMask::data_available()
                      << fdds::StatusMask::liveliness_changed()
                      << fdds::StatusMask::subscription_matched();
    return add_reader(
        Topic::kRobotState, listener, mask, [slot] { slot->close(); }, nullptr);
  }

  Subscription subscribe_map(Handler<core::MapBlob> h, Topic topic) {
    auto slot = std::make_shared<HandlerSlot<core::MapBlob>>(std::move(h), "map", handler_errors_);
    auto assembler = std::make_shared<MapAssembler>(
        sender_id_, options_, [slot](const core::MapBlob& m) { slot->call(m); },
        [this](const MapRequest& r) {
          try {
            write(r);
          } catch (const std::exception& e) {
            log_warning(std::string("map request not sent: ") + e.what());
          }
        });
    auto listener = std::make_shared<ReaderListener<MapChunk>>(
        [assembler](const MapChunk& c, const fdds::SampleInfo&) {
          assembler->on_chunk(c, MapAssembler::Clock::now());
        },
        topic, rejected(topic));
    return add_reader(
        topic, listener, fdds::StatusMask::data_available(), [slot] { slot->close(); }, assembler);
  }

  BusStats stats() const {
    std::lock_guard lock(readers_mutex_);
    BusStats s = retired_;
    for (const auto& [reader, entry] : readers_) {
      if (entry.assembler) add_map_stats(s, entry.assembler->stats());
    }
    s.handler_errors = handler_errors_.load();
    s.rejected.robot_info = rejected_[slot_of(Topic::kRobotInfo)].load();
    s.rejected.robot_state = rejected_[slot_of(Topic::kRobotState)].load();
    s.rejected.assignment = rejected_[slot_of(Topic::kAssignment)].load();
    s.rejected.progress = rejected_[slot_of(Topic::kProgress)].load();
    s.rejected.task_result = rejected_[slot_of(Topic::kTaskResult)].load();
    s.rejected.command = rejected_[slot_of(Topic::kCommand)].load();
    s.rejected.command_ack = rejected_[slot_of(Topic::kCommandAck)].load();
    s.rejected.map_chunk = rejected_[slot_of(Topic::kMapChunk)].load();
    s.rejected.map_request = rejected_[slot_of(Topic::kMapRequest)].load();
    s.rejected.observed_map_chunk = rejected_[slot_of(Topic::kObservedMapChunk)].load();
    s.duplicate_robot_ids = duplicates_.load();
    s.map_requests_served = requests_served_.load();
    return s;
  }

  int matched_readers(std::string_view name) const {
    for (std::size_t i = 0; i < kTopicCount; ++i) {
      if (dds::topic_name(static_cast<Topic>(i)) != name) continue;
      fdds::PublicationMatchedStatus st;
      if (writers_[i]->get_publication_matched_status(st) != ReturnCode_t::RETCODE_OK) return 0;
      return st.current_count;
    }
    return 0;
  }

 private:
  std::atomic<std::uint64_t>& rejected(Topic t) { return rejected_[slot_of(t)]; }

  struct ReaderEntry {
    std::shared_ptr<fdds::DataReaderListener> listener;
    std::function<void()> close;
    std::shared_ptr<MapAssembler> assembler;
  };

  template <class Core>
  void add_topic(Topic t = Wire<Core>::kTopic) {
    fdds::TypeSupport type(new typename Wire<Core>::Type());
    // No XTypes type objects on the wire: Fast DDS 2.9's TypeObjectFactory is not
    // thread-safe, and building a remote type during discovery while this process still
    // registers its own types crashed agents (SIGSEGV in TypeIdentifier::_d()). Both sides
    // use the same generated types; names and keys suffice to match.
    type->auto_fill_type_object(false);
    type->auto_fill_type_information(false);
    if (participant_->find_type(type.get_type_name()).empty()) {  // one type, two map topics
      check(type.register_type(participant_), "register_type " + type.get_type_name());
    }
    const std::string name(dds::topic_name(t));
    topics_[slot_of(t)] =
        require(participant_->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT),
                "create_topic " + name);
    writers_[slot_of(t)] =
        require(publisher_->create_datawriter(topics_[slot_of(t)], dds::writer_qos(t, config_)),
                "create_datawriter " + name);
  }

  void build() {
    publisher_ =
        require(participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT), "create_publisher");
    subscriber_ =
        require(participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT), "create_subscriber");
    add_topic<core::RobotInfo>();
    add_topic<core::RobotState>();
    add_topic<core::Assignment>();
    add_topic<core::ProgressSample>();
    add_topic<core::TaskResult>();
    add_topic<core::Command>();
    add_topic<core::CommandAck>();
    add_topic<MapChunk>();
    add_topic<MapRequest>();
    add_topic<MapChunk>(Topic::kObservedMapChunk);
    // This bus answers retry requests for the maps it published.
    request_listener_ = std::make_shared<ReaderListener<MapRequest>>(
        [this](const MapRequest& r, const fdds::SampleInfo&) {
          try {
            if (sender_.answer(r) > 0) requests_served_.fetch_add(1);
          } catch (const std::exception& e) {
            log_warning(std::string("map request not answered: ") + e.what());
          }
        },
        Topic::kMapRequest, rejected(Topic::kMapRequest));
    request_reader_ =
        require(subscriber_->create_datareader(
                    topics_[slot_of(Topic::kMapRequest)], dds::reader_qos(Topic::kMapRequest),
                    request_listener_.get(), fdds::StatusMask::data_available()),
                "create_datareader adit/map/request");
  }

  Subscription add_reader(Topic t, const std::shared_ptr<fdds::DataReaderListener>& listener,
                          const fdds::StatusMask& mask, std::function<void()> close,
                          std::shared_ptr<MapAssembler> assembler) {
    fdds::DataReader* reader =
        require(subscriber_->create_datareader(topics_[slot_of(t)], dds::reader_qos(t),
                                               listener.get(), mask),
                "create_datareader " + std::string(dds::topic_name(t)));
    {
      std::lock_guard lock(readers_mutex_);
      readers_[reader] = ReaderEntry{listener, std::move(close), std::move(assembler)};
    }
    std::weak_ptr<DdsCore> weak = weak_from_this();
    return Subscription([weak, reader] {
      if (auto core = weak.lock()) core->remove_reader(reader);
    });
  }

  void remove_reader(fdds::DataReader* reader) {
    ReaderEntry entry;
    {
      std::lock_guard lock(readers_mutex_);
      const auto it = readers_.find(reader);
      if (it == readers_.end()) return;
      entry = std::move(it->second);
      readers_.erase(it);
      if (entry.assembler) add_map_stats(retired_, entry.assembler->stats());
    }
    entry.close();  // waits for a running handler
    delete_reader(reader);
  }

  void delete_reader(fdds::DataReader* reader) {
    if (reader->set_listener(nullptr) != ReturnCode_t::RETCODE_OK) {
      log_warning("set_listener(nullptr) failed on a reader");
    }
    const ReturnCode_t rc = subscriber_->delete_datareader(reader);
    if (rc != ReturnCode_t::RETCODE_OK) {
      log_warning("delete_datareader failed (return code " + std::to_string(rc()) + ")");
    }
  }

  void teardown() noexcept {
    if (participant_ == nullptr) return;
    std::map<fdds::DataReader*, ReaderEntry> readers;
    {
      std::lock_guard lock(readers_mutex_);
      readers.swap(readers_);
    }
    for (auto& [reader, entry] : readers) {
      entry.close();
      delete_reader(reader);
    }
    if (request_reader_ != nullptr) delete_reader(request_reader_);
    ReturnCode_t rc = participant_->delete_contained_entities();
    if (rc != ReturnCode_t::RETCODE_OK) {
      log_error("delete_contained_entities failed (return code " + std::to_string(rc()) + ")");
    }
    rc = fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    if (rc != ReturnCode_t::RETCODE_OK) {
      log_error("delete_participant failed (return code " + std::to_string(rc()) + ")");
    }
    participant_ = nullptr;
  }

  void poll_loop() {
    std::unique_lock lock(poll_mutex_);
    while (!poll_cv_.wait_for(lock, kPollPeriod, [this] { return stopping_; })) {
      std::vector<std::shared_ptr<MapAssembler>> assemblers;
      {
        std::lock_guard l(readers_mutex_);
        for (const auto& [reader, entry] : readers_) {
          if (entry.assembler) assemblers.push_back(entry.assembler);
        }
      }
      lock.unlock();
      const auto now = MapAssembler::Clock::now();
      for (const auto& a : assemblers) a->poll(now);
      lock.lock();
    }
  }

  ParticipantConfig config_;
  BusOptions options_;
  std::string sender_id_;
  MapSender sender_;
  fdds::DomainParticipant* participant_{nullptr};
  fdds::Publisher* publisher_{nullptr};
  fdds::Subscriber* subscriber_{nullptr};
  std::array<fdds::Topic*, kTopicCount> topics_{};
  std::array<fdds::DataWriter*, kTopicCount> writers_{};
  std::shared_ptr<ReaderListener<MapRequest>> request_listener_;
  fdds::DataReader* request_reader_{nullptr};

  mutable std::mutex readers_mutex_;
  std::map<fdds::DataReader*, ReaderEntry> readers_;
  BusStats retired_;
  std::atomic<std::uint64_t> handler_errors_{0};
  std::array<std::atomic<std::uint64_t>, kTopicCount> rejected_{};  // per topic
  std::atomic<std::uint64_t> duplicates_{0};
  std::atomic<std::uint64_t> requests_served_{0};

  std::mutex poll_mutex_;
  std::condition_variable poll_cv_;
  bool stopping_{false};
  std::thread poller_;
};

}  // namespace internal

DdsBus::DdsBus(const ParticipantConfig& config, BusOptions options)
    : core_(std::make_shared<internal::DdsCore>(config, std::move(options))) {}

DdsBus::~DdsBus() = default;

void DdsBus::publish(const core::RobotInfo& v) { core_->write(v); }
void DdsBus::publish(const core::RobotState& v) { core_->write(v); }
void DdsBus::publish(const core::Assignment& v) { core_->write(v); }
void DdsBus::publish(const core::ProgressSample& v) { core_->write(v); }
void DdsBus::publish(const core::TaskResult& v) { core_->write(v); }
void DdsBus::publish(const core::Command& v) { core_->write(v); }
void DdsBus::publish(const core::CommandAck& v) { core_->write(v); }
void DdsBus::publish(const core::MapBlob& map) { core_->publish_map(map); }

Subscription DdsBus::subscribe_robot_info(Handler<core::RobotInfo> h) {
  return core_->subscribe(std::move(h), "robot info");
}
Subscription DdsBus::subscribe_robot_state(Handler<core::RobotState> h) {
  return core_->subscribe(std::move(h), "robot state");
}
Subscription DdsBus::subscribe_assignment(Handler<core::Assignment> h) {
  return core_->subscribe(std::move(h), "assignment");
}
Subscription DdsBus::subscribe_progress(Handler<core::ProgressSample> h) {
  return core_->subscribe(std::move(h), "progress");
}
Subscription DdsBus::subscribe_task_result(Handler<core::TaskResult> h) {
  return core_->subscribe(std::move(h), "task result");
}
Subscription DdsBus::subscribe_command(Handler<core::Command> h) {
  return core_->subscribe(std::move(h), "command");
}
Subscription DdsBus::subscribe_command_ack(Handler<core::CommandAck> h) {
  return core_->subscribe(std::move(h), "command ack");
}
Subscription DdsBus::subscribe_map(Handler<core::MapBlob> h) {
  return core_->subscribe_map(std::move(h), dds::Topic::kMapChunk);
}

Subscription DdsBus::subscribe_observed_map(Handler<core::MapBlob> h) {
  return core_->subscribe_map(std::move(h), dds::Topic::kObservedMapChunk);
}
Subscription DdsBus::subscribe_liveliness(Handler<LivelinessEvent> h) {
  return core_->subscribe_liveliness(std::move(h));
}

BusStats DdsBus::stats() const { return core_->stats(); }

int DdsBus::matched_readers(std::string_view topic_name) const {
  return core_->matched_readers(topic_name);
}

}  // namespace adit::wire
