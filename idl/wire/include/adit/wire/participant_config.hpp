#pragma once

#include <chrono>
#include <string>
#include <string_view>
#include <vector>

namespace adit::wire {

/// Which network a participant may use.
enum class NetworkProfile {
  kLocal,            ///< default: UDPv4 on 127.0.0.1 only (+ optional SHM); nothing leaves the host
  kSite,             ///< multi-host UDPv4 with multicast discovery on one named interface
  kDiscoveryServer,  ///< client of a Fast DDS Discovery Server (`fastdds discovery`)
};

/// Stable name ("local", "site", "discovery-server").
[[nodiscard]] std::string_view to_string(NetworkProfile p);
/// Parses a profile name; throws std::invalid_argument listing the accepted names.
[[nodiscard]] NetworkProfile network_profile_from_string(std::string_view name);

/// How to build a DDS participant. Plain value; validated by `validate()`.
struct ParticipantConfig {
  /// Largest domain id Fast DDS 2.9 accepts (above it the process exits inside Fast DDS).
  static constexpr int kMaxDomainId = 232;

  NetworkProfile profile{NetworkProfile::kLocal};
  int domain_id{0};
  std::string name{"adit"};
  bool shared_memory{false};      ///< add the SHM transport (local profile)
  std::string interface_address;  ///< site profile: IPv4 address of the interface to use
  std::vector<std::string> discovery_servers;  ///< "ip:port" (discovery-server profile)
  std::chrono::milliseconds announcement_period{500};
  std::chrono::milliseconds lease_duration{3000};
  std::chrono::milliseconds heartbeat_period{200};  ///< reliable writers' heartbeat
  /// Fast DDS XML profile file (deploy/dds/*.xml); when set, the participant QoS (transports,
  /// discovery, lease) comes from its profile `profile_name` instead of the fields above,
  /// except `domain_id` and `heartbeat_period`.
  std::string profile_file;
  std::string profile_name{"adit_participant"};  ///< participant profile in `profile_file`

  /// Throws std::invalid_argument naming the bad field and what is accepted.
  void validate() const;
};

}  // namespace adit::wire
