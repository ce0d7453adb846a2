#pragma once

// Fast DDS side of participant configuration. For adit::wire and its tests only: server and
// agent code uses ParticipantConfig and the Bus, never Fast DDS types.

#include "adit/wire/participant_config.hpp"

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

namespace adit::wire::dds {

/// Participant QoS for `config` (validated first; throws std::invalid_argument).
/// The local profile whitelists 127.0.0.1 and disables the builtin transports (PLATFORM.md
/// trap 1), so no packet leaves the machine.
[[nodiscard]] eprosima::fastdds::dds::DomainParticipantQos participant_qos(
    const ParticipantConfig& config);

}  // namespace adit::wire::dds
