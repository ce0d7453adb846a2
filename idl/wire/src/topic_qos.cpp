#include "adit/wire/dds_qos.hpp"

namespace adit::wire::dds {

namespace fdds = eprosima::fastdds::dds;

namespace {

constexpr int kProgressDepth = 1000;  // per writer: ~100 s of 10 Hz progress
constexpr int kCommandDepth = 100;
constexpr int kRequestDepth = 64;
constexpr int kMaxInstances = 4096;
constexpr int kReaderSamplesPerInstance = 64;

bool latched(Topic t) {
  return t == Topic::kRobotInfo || t == Topic::kAssignment || t == Topic::kTaskResult ||
         t == Topic::kMapChunk || t == Topic::kObservedMapChunk;
}

int depth(Topic t) {
  switch (t) {
    case Topic::kProgress: return kProgressDepth;
    case Topic::kCommand:
    case Topic::kCommandAck: return kCommandDepth;
    case Topic::kMapRequest: return kRequestDepth;
    default: return 1;
  }
}

eprosima::fastrtps::Duration_t duration(std::chrono::milliseconds ms) {
  return {static_cast<int32_t>(ms.count() / 1000),
          static_cast<uint32_t>((ms.count() % 1000) * 1000000)};
}

template <class Qos>
void common(Qos& q, Topic t) {
  q.reliability().kind =
      t == Topic::kRobotState ? fdds::BEST_EFFORT_RELIABILITY_QOS : fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind =
      latched(t) ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = depth(t);
  // Finite, generous limits: one instance per robot / map chunk (4096 chunks = 4 GiB).
  q.resource_limits().max_instances = kMaxInstances;
  q.resource_limits().max_samples_per_instance = depth(t);
  q.resource_limits().max_samples = kMaxInstances * depth(t);
  q.resource_limits().allocated_samples = 1;
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  q.data_sharing().off();  // no /dev/shm segments unless the SHM transport is asked for
}

}  // namespace

std::string_view topic_name(Topic t) {
  switch (t) {
    case Topic::kRobotInfo: return "adit/robot/info";
    case Topic::kRobotState: return "adit/robot/state";
    case Topic::kAssignment: return "adit/task/assignment";
    case Topic::kProgress: return "adit/task/progress";
    case Topic::kTaskResult: return "adit/task/result";
    case Topic::kCommand: return "adit/robot/command";
    case Topic::kCommandAck: return "adit/robot/command_ack";
    case Topic::kMapChunk: return "adit/map/chunk";
    case Topic::kMapRequest: return "adit/map/request";
    case Topic::kObservedMapChunk: return "adit/map/observed";
  }
  return "adit/unknown";
}

fdds::DataWriterQos writer_qos(Topic t, const ParticipantConfig& config) {
  fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
  common(q, t);
  q.reliable_writer_qos().times.heartbeatPeriod = duration(config.heartbeat_period);
  if (t == Topic::kRobotState) {
    q.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
    q.liveliness().lease_duration = duration(config.lease_duration);
    q.liveliness().announcement_period = duration(config.announcement_period);
  }
  return q;
}

fdds::DataReaderQos reader_qos(Topic t) {
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  common(q, t);
  if (t == Topic::kRobotState) {
    q.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
  } else {
    // Reliable readers keep all (the bus takes every sample at once): a KEEP_LAST reader
    // replacing an untaken sample of an instance - a re-sent map chunk - hit a Fast DDS 2.9
    // assertion (DataReaderHistory::update_instance_nts) in the 5-agent benchmark.
    q.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    q.resource_limits().max_samples_per_instance = kReaderSamplesPerInstance;
    q.resource_limits().max_samples = kMaxInstances * kReaderSamplesPerInstance;
  }
  return q;
}

}  // namespace adit::wire::dds
