#include "adit/wire/participant_options.hpp"

#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace adit::wire {

namespace {

std::string_view trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

long long integer(std::string_view key, std::string_view value) {
  long long v = 0;
  const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), v);
  if (ec != std::errc() || end != value.data() + value.size()) {
    throw std::invalid_argument(std::string(key) + " must be an integer, got '" +
                                std::string(value) + "'");
  }
  return v;
}

}  // namespace

void apply_dds_option(ParticipantConfig& c, std::string_view key, std::string_view value) {
  const std::string v(value);
  if (key == "dds-profile") {
    c.profile = network_profile_from_string(value);
  } else if (key == "dds-domain") {
    c.domain_id = static_cast<int>(integer(key, value));
  } else if (key == "dds-interface") {
    c.interface_address = v;
  } else if (key == "dds-discovery-server") {
    c.discovery_servers.push_back(v);
  } else if (key == "dds-shm") {
    if (value != "true" && value != "false") {
      throw std::invalid_argument("dds-shm must be true or false, got '" + v + "'");
    }
    c.shared_memory = value == "true";
  } else if (key == "dds-profile-file") {
    c.profile_file = v;
  } else if (key == "dds-profile-name") {
    c.profile_name = v;
  } else if (key == "dds-announce-ms") {
    c.announcement_period = std::chrono::milliseconds(integer(key, value));
  } else if (key == "dds-lease-ms") {
    c.lease_duration = std::chrono::milliseconds(integer(key, value));
  } else if (key == "dds-heartbeat-ms") {
    c.heartbeat_period = std::chrono::milliseconds(integer(key, value));
  } else {
    throw std::invalid_argument(
        "unknown DDS option '" + std::string(key) +
        "'; accepted: dds-profile, dds-domain, dds-interface, dds-discovery-server, dds-shm, "
        "dds-profile-file, dds-profile-name, dds-announce-ms, dds-lease-ms, dds-heartbeat-ms");
  }
}

std::vector<std::string> apply_dds_flags(ParticipantConfig& c, int argc, const char* const* argv) {
  std::vector<std::string> rest;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg(argv[i]);
    if (arg.rfind("--dds-", 0) != 0) {
      rest.emplace_back(arg);
      continue;
    }
    const auto eq = arg.find('=');
    if (eq == std::string_view::npos) {
      throw std::invalid_argument("DDS flag '" + std::string(arg) + "' needs =value");
    }
    apply_dds_option(c, arg.substr(2, eq - 2), arg.substr(eq + 1));
  }
  return rest;
}

void apply_dds_config_file(ParticipantConfig& c, const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw std::invalid_argument("DDS config file '" + path +
                                "' cannot be read: " + std::strerror(errno));
  }
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    std::string_view s = line;
    s = trim(s.substr(0, s.find('#')));
    if (s.empty()) continue;
    const auto eq = s.find('=');
    if (eq == std::string_view::npos) {
      throw std::invalid_argument(path + ":" + std::to_string(n) + ": expected key = value");
    }
    const auto key = trim(s.substr(0, eq));
    if (key.rfind("dds-", 0) != 0) continue;
    try {
      apply_dds_option(c, key, trim(s.substr(eq + 1)));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(path + ":" + std::to_string(n) + ": " + e.what());
    }
  }
}

}  // namespace adit::wire
