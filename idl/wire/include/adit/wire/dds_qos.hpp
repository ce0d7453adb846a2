#pragma once

// Fast DDS side of participant configuration and per-topic QoS. For adit::wire and its
// tests only: server and agent code uses ParticipantConfig and the Bus, never Fast DDS types.

#include "adit/wire/participant_config.hpp"

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include <string_view>

namespace adit::wire::dds {

/// Participant QoS for `config` (validated first; throws std::invalid_argument). With
/// `profile_file` set, the QoS of profile `profile_name` from that XML file (checked first:
/// std::invalid_argument saying why when the file is unreadable, not well-formed XML, or
/// has no such participant profile). Otherwise built in code: the local profile whitelists
/// 127.0.0.1 and disables the builtin transports (PLATFORM.md trap 1), so no packet leaves
/// the machine. The XML profile is authoritative for what it sets (transports, discovery,
/// lease); the code-built QoS takes announcement period and lease from `config`.
[[nodiscard]] eprosima::fastdds::dds::DomainParticipantQos participant_qos(
    const ParticipantConfig& config);

/// The topics of the bus (ARCHITECTURE.md).
enum class Topic {
  kRobotInfo,
  kRobotState,
  kAssignment,
  kProgress,
  kTaskResult,
  kCommand,
  kCommandAck,
  kMapChunk,  ///< maps for the robots (historical maps M_H)
  kMapRequest,
  kObservedMapChunk,  ///< maps robots observed, for the server (core::observed_map_id)
};

/// DDS topic name, e.g. "adit/task/assignment".
[[nodiscard]] std::string_view topic_name(Topic t);

/// Writer QoS of `t`: latched topics (robot info, assignment, result, map chunks) are
/// RELIABLE + TRANSIENT_LOCAL + KEEP_LAST 1 per key so a late joiner gets the newest value
/// of every key; state is BEST_EFFORT with AUTOMATIC liveliness (lease = config's lease);
/// the rest RELIABLE + VOLATILE with bounded KEEP_LAST. Reliable writers use the config's
/// heartbeat period (PLATFORM.md trap 5). Dynamic history memory (no preallocation of
/// 1 MiB samples).
[[nodiscard]] eprosima::fastdds::dds::DataWriterQos writer_qos(Topic t,
                                                               const ParticipantConfig& config);
/// Reader QoS of `t`, compatible with writer_qos(t).
[[nodiscard]] eprosima::fastdds::dds::DataReaderQos reader_qos(Topic t);

}  // namespace adit::wire::dds
