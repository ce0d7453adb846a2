#pragma once

// DDS settings from command-line flags and config files, for the executables:
//   flag:        --dds-domain=7            config line: dds-domain = 7
// Keys: dds-profile (local|site|discovery-server), dds-domain (0..232), dds-interface
// (IPv4), dds-discovery-server (IPv4:port, repeatable), dds-shm (true|false),
// dds-profile-file (Fast DDS XML, deploy/dds/*.xml), dds-profile-name, dds-announce-ms,
// dds-lease-ms, dds-heartbeat-ms. The result is checked by ParticipantConfig::validate()
// (DdsBus does that).

#include "adit/wire/participant_config.hpp"

#include <string>
#include <string_view>
#include <vector>

namespace adit::wire {

/// Sets one option; throws std::invalid_argument naming the key and what is accepted.
void apply_dds_option(ParticipantConfig& config, std::string_view key, std::string_view value);

/// Applies every `--dds-<key>=<value>` argument of argv[1..argc) and returns the others in
/// order. Throws std::invalid_argument for a bad one.
[[nodiscard]] std::vector<std::string> apply_dds_flags(ParticipantConfig& config, int argc,
                                                       const char* const* argv);

/// Applies the `dds-*` lines of a `key = value` file (`#` starts a comment; other keys are
/// left to the caller). Throws std::invalid_argument when the file cannot be read or a
/// line is malformed (with its line number).
void apply_dds_config_file(ParticipantConfig& config, const std::string& path);

}  // namespace adit::wire
