// The network config: loopback only by default, built into the code; CYCLONEDDS_URI is never
// used; deploy configs in configs/dds/ are validated.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>

#include "../dds/dds_test_support.hpp"
#include "osprey/dds/entities.hpp"
#include "osprey/dds/error.hpp"
#include "osprey/dds/network_config.hpp"
#include "osprey/dds/topic_name.hpp"
#include "osprey/value.hpp"

namespace osprey {
namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(DdsConfig, DefaultIsLoopbackOnlyWithoutMulticast) {
  const std::string xml = dds::to_cyclone_xml(dds::loopback_config());
  EXPECT_TRUE(contains(xml, "<Domain Id=\"any\">"));
  EXPECT_TRUE(contains(xml, "<Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces>"));
  EXPECT_TRUE(contains(xml, "<AllowMulticast>false</AllowMulticast>"));
  EXPECT_TRUE(contains(xml, "<ParticipantIndex>auto</ParticipantIndex>"));
  EXPECT_TRUE(contains(xml, "<MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>"));
  EXPECT_TRUE(contains(xml, "<Peers><Peer Address=\"127.0.0.1\"/></Peers>"));
  // Nothing but loopback addresses anywhere in it.
  for (std::size_t at = xml.find("ddress=\""); at != std::string::npos; at = xml.find("ddress=\"", at + 1))
    EXPECT_EQ(xml.compare(at + 8, 4, "127."), 0) << xml;
}

TEST(DdsConfig, ParticipantsIgnoreCycloneDdsUri) {
  // Cyclone would fail to create a domain from this; osprey never hands it the variable.
  ASSERT_EQ(setenv("CYCLONEDDS_URI", "<CycloneDDS><Domain><Bogus>1</Bogus></Domain></CycloneDDS>", 1), 0);
  const dds::Participant participant(test::kDomainConfig);
  EXPECT_GT(participant.handle(), 0);
  EXPECT_EQ(participant.config_xml(), dds::to_cyclone_xml(dds::loopback_config()));
  unsetenv("CYCLONEDDS_URI");
}

TEST(DdsConfig, ParticipantsOfOneDomainShareItsConfig) {
  const dds::Participant a(test::kDomainConfig);
  const dds::Participant b(test::kDomainConfig);
  EXPECT_NE(a.handle(), b.handle());
  dds::NetworkConfig other = dds::loopback_config();
  other.max_auto_participant_index = 8;
  try {
    dds::Participant c(test::kDomainConfig, other);
    FAIL() << "joined a domain with another config";
  } catch (const dds::DdsError& e) {
    EXPECT_TRUE(contains(e.what(), "already runs in this process with another network config")) << e.what();
  }
}

TEST(DdsConfig, DomainIsRecreatedAfterItsLastParticipant) {
  for (int i = 0; i < 3; ++i) {
    const dds::Participant p(test::kDomainConfig + 1);
    EXPECT_GT(p.handle(), 0);
  }
}

TEST(DdsConfig, ShippedTwoHostConfigNamesInterfacesAndPeers) {
  const dds::NetworkConfig c =
      dds::load_network_config(std::string(OSPREY_SOURCE_DIR) + "/configs/dds/two_host_air.yaml");
  ASSERT_EQ(c.interfaces.size(), 1u);
  EXPECT_EQ(c.interfaces[0], "198.18.0.1");
  // The ground, and the vehicle itself (for osprey mission resume / topics / echo on the vehicle).
  ASSERT_EQ(c.peers.size(), 2u);
  EXPECT_EQ(c.peers[0], "198.18.0.2");
  EXPECT_EQ(c.peers[1], "198.18.0.1");
  EXPECT_FALSE(c.allow_multicast);
  const std::string xml = dds::to_cyclone_xml(c);
  EXPECT_TRUE(contains(xml, "<NetworkInterface address=\"198.18.0.1\"/>"));
  EXPECT_TRUE(contains(xml, "<Peer Address=\"198.18.0.2\"/>"));
  EXPECT_TRUE(contains(xml, "<Peer Address=\"198.18.0.1\"/>"));
  EXPECT_NO_THROW(dds::load_network_config(std::string(OSPREY_SOURCE_DIR) + "/configs/dds/two_host_ground.yaml"));
}

class DdsConfigFile : public ::testing::Test {
 protected:
  std::string error_of(const std::string& text) {
    const std::string path = testing::TempDir() + "/osprey_dds_config_" + std::to_string(::getpid()) + ".yaml";
    FILE* f = std::fopen(path.c_str(), "w");
    std::fputs(text.c_str(), f);
    std::fclose(f);
    std::string message;
    try {
      dds::load_network_config(path);
    } catch (const InputError& e) {
      message = e.what();
    }
    std::remove(path.c_str());
    return message;
  }
};

TEST_F(DdsConfigFile, RejectsMissingPeersBadAddressesAndTypos) {
  EXPECT_TRUE(contains(error_of("interfaces: [lo]\n"), "must name its 'interfaces' and 'peers' explicitly"));
  EXPECT_TRUE(
      contains(error_of("interfaces: [lo]\npeers: [198.18.0.300]\n"), "peer '198.18.0.300' must be an IPv4 address"));
  EXPECT_TRUE(contains(error_of("interfaces: ['eth0\"/><x']\npeers: []\n"),
                       "is neither an IPv4 address nor an interface name"));
  EXPECT_TRUE(contains(error_of("interfaces: [lo]\npeers: [127.0.0.1]\nallow_multicst: false\n"),
                       "(did you mean 'allow_multicast'?)"));
  EXPECT_EQ(error_of("interfaces: [lo]\npeers: [127.0.0.1]\n"), "");
}

}  // namespace
}  // namespace osprey

namespace osprey {
namespace {

TEST(DdsTopicName, ConnectionTopicsAreValidCycloneNames) {
  EXPECT_EQ(dds::connection_topic("pick-and-place", "uav.1", "estimator", "state"),
            "osprey/pick_and_place/uav_1/estimator/state");
  EXPECT_TRUE(dds::valid_topic_name(dds::connection_topic("g", "", "n", "p")));
  EXPECT_FALSE(dds::valid_topic_name("a.b"));
  EXPECT_FALSE(dds::valid_topic_name(""));
}

}  // namespace
}  // namespace osprey
