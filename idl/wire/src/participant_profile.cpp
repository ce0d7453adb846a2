#include "adit/wire/dds_qos.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <arpa/inet.h>
#include <tinyxml2.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>

namespace adit::wire {

std::string_view to_string(NetworkProfile p) {
  switch (p) {
    case NetworkProfile::kLocal: return "local";
    case NetworkProfile::kSite: return "site";
    case NetworkProfile::kDiscoveryServer: return "discovery-server";
  }
  return "unknown";
}

NetworkProfile network_profile_from_string(std::string_view name) {
  if (name == "local") return NetworkProfile::kLocal;
  if (name == "site") return NetworkProfile::kSite;
  if (name == "discovery-server") return NetworkProfile::kDiscoveryServer;
  throw std::invalid_argument("unknown DDS profile '" + std::string(name) +
                              "'; accepted: local, site, discovery-server");
}

namespace {

bool is_ipv4(const std::string& s) {
  in_addr a{};
  return inet_pton(AF_INET, s.c_str(), &a) == 1;
}

// Splits "ip:port"; throws when malformed.
std::pair<std::string, int> parse_endpoint(const std::string& s) {
  const auto colon = s.rfind(':');
  const std::string what = "discovery server '" + s + "' must be IPv4:port, e.g. 127.0.0.1:11811";
  if (colon == std::string::npos) throw std::invalid_argument(what);
  const std::string ip = s.substr(0, colon);
  int port = 0;
  try {
    std::size_t used = 0;
    port = std::stoi(s.substr(colon + 1), &used);
    if (used != s.size() - colon - 1) throw std::invalid_argument(what);
  } catch (const std::exception&) {
    throw std::invalid_argument(what);
  }
  if (!is_ipv4(ip) || port < 1 || port > 65535) throw std::invalid_argument(what);
  return {ip, port};
}

}  // namespace

void ParticipantConfig::validate() const {
  if (domain_id < 0 || domain_id > kMaxDomainId) {
    throw std::invalid_argument("DDS domain id must be in 0.." + std::to_string(kMaxDomainId) +
                                ", got " + std::to_string(domain_id));
  }
  if (name.empty()) throw std::invalid_argument("DDS participant name must not be empty");
  const auto positive = [](std::chrono::milliseconds v, const char* field) {
    if (v.count() <= 0) {
      throw std::invalid_argument(std::string(field) + " must be > 0 ms, got " +
                                  std::to_string(v.count()));
    }
  };
  positive(announcement_period, "DDS announcement_period");
  positive(lease_duration, "DDS lease_duration");
  positive(heartbeat_period, "DDS heartbeat_period");
  if (lease_duration <= announcement_period) {
    throw std::invalid_argument("DDS lease_duration must exceed announcement_period");
  }
  if (profile == NetworkProfile::kSite && !is_ipv4(interface_address)) {
    throw std::invalid_argument(
        "DDS site profile needs interface_address, the IPv4 address of the network "
        "interface to use (got '" +
        interface_address + "')");
  }
  if (profile == NetworkProfile::kDiscoveryServer) {
    if (discovery_servers.empty()) {
      throw std::invalid_argument(
          "DDS discovery-server profile needs at least one server as IPv4:port");
    }
    for (const auto& s : discovery_servers) (void)parse_endpoint(s);
  }
}

namespace dds {

using eprosima::fastdds::dds::DomainParticipantQos;
using eprosima::fastdds::rtps::SharedMemTransportDescriptor;
using eprosima::fastdds::rtps::UDPv4TransportDescriptor;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;

namespace {

eprosima::fastrtps::Duration_t to_duration(std::chrono::milliseconds ms) {
  const auto s = static_cast<int32_t>(ms.count() / 1000);
  const auto ns = static_cast<uint32_t>((ms.count() % 1000) * 1000000);
  return {s, ns};
}

// Fast DDS only logs a broken or missing profile file and goes on with defaults (PLATFORM.md
// trap 8), so the file is checked here first and every refusal is an exception with a reason.
DomainParticipantQos qos_from_xml(const ParticipantConfig& config) {
  const std::string& path = config.profile_file;
  const std::string what = "DDS profile file '" + path + "'";
  {
    std::ifstream in(path);
    if (!in) throw std::invalid_argument(what + " cannot be read: " + std::strerror(errno));
  }
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS) {
    throw std::invalid_argument(what + " is not well-formed XML: " + doc.ErrorStr());
  }
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (root != nullptr && std::strcmp(root->Name(), "dds") == 0) {
    root = root->FirstChildElement("profiles");
  }
  if (root == nullptr || std::strcmp(root->Name(), "profiles") != 0) {
    throw std::invalid_argument(what + " has no <profiles> element (Fast DDS XML profiles)");
  }
  bool found = false;
  for (auto* e = root->FirstChildElement("participant"); e != nullptr;
       e = e->NextSiblingElement("participant")) {
    const char* name = e->Attribute("profile_name");
    if (name != nullptr && config.profile_name == name) found = true;
  }
  if (!found) {
    throw std::invalid_argument(what + " has no <participant profile_name=\"" +
                                config.profile_name + "\">");
  }
  auto* factory = eprosima::fastdds::dds::DomainParticipantFactory::get_instance();
  using eprosima::fastrtps::types::ReturnCode_t;
  if (factory->load_XML_profiles_file(path) != ReturnCode_t::RETCODE_OK) {
    throw std::invalid_argument(what + " was rejected by Fast DDS (see its log line above)");
  }
  DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(config.profile_name, qos) !=
      ReturnCode_t::RETCODE_OK) {
    throw std::invalid_argument(what + ": Fast DDS has no valid participant profile '" +
                                config.profile_name + "'");
  }
  return qos;
}

}  // namespace

DomainParticipantQos participant_qos(const ParticipantConfig& config) {
  config.validate();
  if (!config.profile_file.empty()) return qos_from_xml(config);
  DomainParticipantQos qos;
  qos.name(config.name);
  auto& builtin = qos.wire_protocol().builtin;
  builtin.discovery_config.leaseDuration = to_duration(config.lease_duration);
  builtin.discovery_config.leaseDuration_announcementperiod =
      to_duration(config.announcement_period);

  auto udp = std::make_shared<UDPv4TransportDescriptor>();
  udp->maxInitialPeersRange = 32;  // unicast discovery reaches more than 4 participants
  qos.transport().use_builtin_transports = false;

  switch (config.profile) {
    case NetworkProfile::kLocal: {
      udp->interfaceWhiteList.emplace_back("127.0.0.1");
      Locator_t peer;
      IPLocator::setIPv4(peer, 127, 0, 0, 1);
      builtin.initialPeersList.push_back(peer);
      if (config.shared_memory) {
        qos.transport().user_transports.push_back(std::make_shared<SharedMemTransportDescriptor>());
      }
      break;
    }
    case NetworkProfile::kSite:
      udp->interfaceWhiteList.emplace_back(config.interface_address);
      break;
    case NetworkProfile::kDiscoveryServer: {
      builtin.discovery_config.discoveryProtocol =
          eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT;
      for (const auto& s : config.discovery_servers) {
        const auto [ip, port] = parse_endpoint(s);
        eprosima::fastrtps::rtps::RemoteServerAttributes server;
        Locator_t loc;
        IPLocator::setIPv4(loc, ip);
        loc.port = static_cast<uint32_t>(port);
        server.metatrafficUnicastLocatorList.push_back(loc);
        // Fast DDS 2.9 default server GUID prefix; index by position in the list.
        eprosima::fastrtps::rtps::get_server_client_default_guidPrefix(
            static_cast<int>(&s - config.discovery_servers.data()), server.guidPrefix);
        builtin.discovery_config.m_DiscoveryServers.push_back(server);
      }
      break;
    }
  }
  qos.transport().user_transports.push_back(udp);
  return qos;
}

}  // namespace dds
}  // namespace adit::wire
