#include "adit/wire/dds_qos.hpp"
#include "adit/wire/participant_config.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace adit::wire {
namespace {

TEST(ParticipantConfig, DomainIdOutsideZeroTo232IsRejectedWithTheRange) {
  ParticipantConfig c;
  c.domain_id = 233;
  try {
    c.validate();
    FAIL() << "233 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("0..232"), std::string::npos) << e.what();
  }
  c.domain_id = -1;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c.domain_id = 232;
  EXPECT_NO_THROW(c.validate());
}

TEST(ParticipantConfig, LocalProfileWhitelistsLoopbackAndDisablesBuiltinTransports) {
  ParticipantConfig c;
  const auto qos = dds::participant_qos(c);
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  ASSERT_EQ(qos.transport().user_transports.size(), 1u);
}

TEST(ParticipantConfig, ProfileNamesParseAndUnknownNamesListTheAccepted) {
  EXPECT_EQ(network_profile_from_string("local"), NetworkProfile::kLocal);
  EXPECT_EQ(network_profile_from_string("discovery-server"), NetworkProfile::kDiscoveryServer);
  try {
    (void)network_profile_from_string("lan");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("local, site, discovery-server"), std::string::npos);
  }
}

TEST(ParticipantConfig, SiteNeedsAnInterfaceAndDiscoveryServerNeedsEndpoints) {
  ParticipantConfig c;
  c.profile = NetworkProfile::kSite;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c.interface_address = "192.168.1.20";
  EXPECT_NO_THROW(c.validate());
  c.profile = NetworkProfile::kDiscoveryServer;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c.discovery_servers = {"127.0.0.1:notaport"};
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c.discovery_servers = {"127.0.0.1:11811"};
  EXPECT_NO_THROW(c.validate());
}

}  // namespace
}  // namespace adit::wire
