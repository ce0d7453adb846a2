#include "adit/wire/dds_qos.hpp"
#include "adit/wire/participant_config.hpp"

#include "adit/wire/dds_bus.hpp"
#include "test_support.hpp"
#include "wire_test_util.hpp"

#include <gtest/gtest.h>

#include <fstream>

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

std::string error_of(const ParticipantConfig& c) {
  try {
    DdsBus bus(c);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ParticipantConfig, BadDomainAndBadProfileFilesAreClearErrorsNotExits) {
  adit::test::TempDir dir;
  ParticipantConfig c;
  c.domain_id = 233;
  EXPECT_NE(error_of(c).find("0..232"), std::string::npos);
  c.domain_id = 0;
  c.profile_file = (dir / "missing.xml").string();
  EXPECT_NE(error_of(c).find("cannot be read"), std::string::npos) << error_of(c);
  { std::ofstream(dir / "broken.xml") << "<dds><profiles><participant profile_name=\"x\">"; }
  c.profile_file = (dir / "broken.xml").string();
  EXPECT_NE(error_of(c).find("not well-formed XML"), std::string::npos) << error_of(c);
  {
    std::ofstream(dir / "other.xml") << "<dds><profiles><participant profile_name=\"other\"/>"
                                        "</profiles></dds>";
  }
  c.profile_file = (dir / "other.xml").string();
  EXPECT_NE(error_of(c).find("no <participant profile_name=\"adit_participant\">"),
            std::string::npos)
      << error_of(c);
}

TEST(ParticipantConfig, TheDeployedLocalXmlProfileCarriesAnExchange) {
  adit::test::DdsDomain domain;
  ParticipantConfig c;
  c.domain_id = domain.id();
  c.profile_file = std::string(ADIT_SOURCE_DIR) + "/deploy/dds/local.xml";
  DdsBus a(c);
  DdsBus b(c);
  test::Inbox<core::Assignment> got;
  auto sub = b.subscribe_assignment(got.handler());
  a.publish(test::sample_assignment("x1", 5));
  ASSERT_TRUE(got.wait_count(1));
  EXPECT_EQ(got.items()[0].epoch, 5u);
}

}  // namespace
}  // namespace adit::wire
