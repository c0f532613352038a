// DDS Security's configuration and document checks without OpenSSL files (docs/security.md): the
// <Security> element of the Cyclone config, identity arguments, and what `osprey check` reads in
// governance and permissions documents. Files and signatures: tests/integration/dds_security_test.cpp.
#include <gtest/gtest.h>

#include "../../framework/src/dds/security_documents.hpp"
#include "../../framework/src/dds/security_events.hpp"
#include "osprey/dds/network_config.hpp"
#include "osprey/dds/security.hpp"
#include "osprey/value.hpp"

namespace osprey {
namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(DdsSecurityConfig, SecuredDomainNamesThePluginsAndTheIdentitysFiles) {
  dds::NetworkConfig c = dds::loopback_config();
  c.security = dds::identity_files("/etc/osprey/certs", "air");
  const std::string xml = dds::to_cyclone_xml(c);
  EXPECT_TRUE(contains(xml,
                       "<Library initFunction=\"init_authentication\" finalizeFunction=\"finalize_authentication\" "
                       "path=\"dds_security_auth\"/>"))
      << xml;
  EXPECT_TRUE(contains(xml, "path=\"dds_security_crypto\"/>"));
  EXPECT_TRUE(contains(xml, "path=\"dds_security_ac\"/>"));
  EXPECT_TRUE(contains(xml, "<IdentityCA>file:/etc/osprey/certs/identity_ca.pem</IdentityCA>"));
  EXPECT_TRUE(contains(xml, "<IdentityCertificate>file:/etc/osprey/certs/air.cert.pem</IdentityCertificate>"));
  EXPECT_TRUE(contains(xml, "<PrivateKey>file:/etc/osprey/certs/air.key.pem</PrivateKey>"));
  EXPECT_TRUE(contains(xml, "<Governance>file:/etc/osprey/certs/governance.p7s</Governance>"));
  EXPECT_TRUE(contains(xml, "<Permissions>file:/etc/osprey/certs/air.permissions.p7s</Permissions>"));
  // Still loopback only.
  EXPECT_TRUE(contains(xml, "<Peers><Peer Address=\"127.0.0.1\"/></Peers>"));
  EXPECT_FALSE(contains(dds::to_cyclone_xml(dds::loopback_config()), "<Security>"));
}

TEST(DdsSecurityConfig, RefusesPathsAndNamesThatWouldChangeTheXml) {
  dds::NetworkConfig c = dds::loopback_config();
  c.security = dds::identity_files("/tmp/a</IdentityCA><x>", "air");
  EXPECT_THROW(dds::to_cyclone_xml(c), InputError);
  EXPECT_THROW(dds::identity_files("/tmp", "air\"/>"), InputError);
  try {
    dds::identity_from_argument("/tmp/");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), "must be DIR/NAME")) << e.what();
  }
}

const char* kGovernance = R"(<dds><domain_access_rules><domain_rule>
  <domains><id_range><min>0</min><max>10</max></id_range></domains>
  <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
  <enable_join_access_control>true</enable_join_access_control>
  <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
  <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
  <rtps_protection_kind>SIGN</rtps_protection_kind>
  <topic_access_rules><topic_rule><topic_expression>*</topic_expression>
    <enable_read_access_control>true</enable_read_access_control>
    <enable_write_access_control>true</enable_write_access_control>
    <!-- <data_protection_kind>NONE</data_protection_kind> -->
    <data_protection_kind>ENCRYPT</data_protection_kind>
  </topic_rule></topic_access_rules></domain_rule></domain_access_rules></dds>)";

TEST(DdsSecurityDocuments, GovernanceMustProtectAsTheDeploySays) {
  dds::IdentityNeeds needs;
  needs.domain = 3;
  EXPECT_TRUE(dds::check_governance(kGovernance, needs).empty());
  needs.protection = "sign";
  const auto sign = dds::check_governance(kGovernance, needs);
  ASSERT_EQ(sign.size(), 3u);
  EXPECT_TRUE(contains(sign[0], "<discovery_protection_kind> is 'ENCRYPT'; deploy.security protection 'sign'"))
      << sign[0];
  needs.domain = 11;
  EXPECT_TRUE(contains(dds::check_governance(kGovernance, needs).at(0), "no <domain_rule> covers DDS domain 11"));
  std::string open = kGovernance;
  open.replace(open.find("false"), 5, "true");
  needs.domain = 0;
  needs.protection = "encrypt";
  EXPECT_TRUE(contains(dds::check_governance(open, needs).at(0), "allows unauthenticated participants"));
}

const char* kPermissions = R"(<dds><permissions>
  <grant name="ground"><subject_name>CN=ground,O=osprey test,C=NL</subject_name>
    <validity><not_before>2000-01-01T00:00:00</not_before><not_after>2999-01-01T00:00:00</not_after></validity>
    <allow_rule><domains><id>0</id></domains>
      <publish><topics><topic>osprey/g/v/planner/*</topic></topics></publish>
      <subscribe><topics><topic>*</topic></topics></subscribe>
    </allow_rule><default>DENY</default></grant>
  <grant name="air"><subject_name>CN=air,O=osprey test,C=NL</subject_name>
    <validity><not_before>2000-01-01T00:00:00</not_before><not_after>2001-01-01T00:00:00</not_after></validity>
    <allow_rule><domains><id>0</id></domains></allow_rule><default>DENY</default></grant>
</permissions></dds>)";

TEST(DdsSecurityDocuments, PermissionsMustGrantExactlyWhatTheProcessWrites) {
  dds::IdentityNeeds needs;
  needs.publish = {"osprey/g/v/planner/reference"};
  needs.subscribe = {"osprey/g/v/estimator/state"};
  // The subject's parts in another order (openssl's default order) name the same grant.
  EXPECT_TRUE(dds::check_permissions(kPermissions, "C=NL, O=osprey test, CN=ground", needs).empty());
  needs.publish.push_back("osprey/g/v/mission/vehicle_command");
  needs.not_publish = {"osprey/g/v/planner/status"};
  const auto p = dds::check_permissions(kPermissions, "CN=ground,O=osprey test,C=NL", needs);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0], "grant 'ground' does not allow publishing 'osprey/g/v/mission/vehicle_command', which it writes");
  EXPECT_EQ(p[1],
            "grant 'ground' allows publishing 'osprey/g/v/planner/status', which only another process of the "
            "deployment writes");
  EXPECT_TRUE(contains(dds::check_permissions(kPermissions, "CN=air,O=osprey test,C=NL", {}).at(0),
                       "grant 'air' expired at 2001-01-01T00:00:00"));
  EXPECT_TRUE(contains(dds::check_permissions(kPermissions, "CN=bob,O=osprey test,C=NL", {}).at(0),
                       "no <grant> for the certificate's subject 'CN=bob,O=osprey test,C=NL'"));
  needs.domain = 5;
  EXPECT_TRUE(contains(dds::check_permissions(kPermissions, "CN=ground,O=osprey test,C=NL", needs).at(0),
                       "has no <allow_rule> for DDS domain 5"));
}

// Cyclone 0.10.2's discovery trace of a secured participant (lines as Cyclone wrote them when an
// unsecured participant and one whose permissions another CA signed tried to join): one refusal
// each, naming the participant by what its SPDP announced; repeats are not logged again.
TEST(DdsSecurityEvents, RefusalsInCyclonesTraceBecomeOneLinePerParticipant) {
  dds::SecurityEventParser p;
  EXPECT_FALSE(
      p.line("SPDP ST0 110584a:3331086e:62a89615:1c1 bes fc3f NEW (0x00000000-0x0000002c-0x00000000-"
             "0x00000000-0x00000000 vm/0.10.2/Linux/Linux) (data udp/127.0.0.1:44913@1 meta "
             "udp/127.0.0.1:44912@1) QOS={property_list={1:\"__ProcessName\":\"intruder\",1:\"__Pid\":"
             "\"10438\",1:\"__Hostname\":\"vm\"}:{}}\n"));
  const auto plain = p.line(
      "Non secure remote writer 110584a:3331086e:62a89615:3c2 is not allowed.connect_proxy_writer_with_reader "
      "(pwr 110584a:3331086e:62a89615:3c2) with (rd e6d22d2b:b189e5e9:2076dbf2:3c7) not allowed by security");
  ASSERT_TRUE(plain);
  EXPECT_TRUE(contains(*plain,
                       "DDS Security refused participant 110584a:3331086e:62a89615 (process 'intruder', pid 10438, "
                       "host 'vm'): it is not authenticated"))
      << *plain;
  EXPECT_FALSE(
      p.line("Non secure remote reader 110584a:3331086e:62a89615:4c7 is not allowed.connect_writer_with_"
             "proxy_reader (wr e6d22d2b:b189e5e9:2076dbf2:4c2) with (prd 110584a:3331086e:62a89615:4c7) "
             "not allowed by security"));
  const auto permissions = p.line(
      "Could not get remote participant f46ab8c6:436f6484:b27259ee:1c1 permissions from plugin: Failed to parse "
      "PKCS7 SMIME document: C0465DCFC87F0000:error:10800075:PKCS7 routines:PKCS7_verify:certificate verify "
      "error:../crypto/pkcs7/pk7_smime.c:291:Verify error: self-signed certificate\n");
  ASSERT_TRUE(permissions);
  EXPECT_TRUE(contains(*permissions,
                       "DDS Security refused participant f46ab8c6:436f6484:b27259ee: its permissions "
                       "document does not verify"))
      << *permissions;
  EXPECT_TRUE(contains(*permissions, "Verify error: self-signed certificate")) << *permissions;
  const auto certificate = p.line(
      "Begin handshake reply failed: Certificate not valid: error: certificate signature failure; subject: "
      "/C=NL/O=osprey test/CN=b(code: 200)");
  ASSERT_TRUE(certificate);
  EXPECT_TRUE(contains(*certificate,
                       "refused a participant's identity (handshake failed, it is never matched): "
                       "Certificate not valid"))
      << *certificate;
  EXPECT_FALSE(
      p.line("handshake (lguid=e6d22d2b:b189e5e9:2076dbf2:1c1 rguid=f46ab8c6:436f6484:b27259ee:1c1) "
             "processed"));
  EXPECT_FALSE(p.line("broadcasted SPDP packet -> answering"));
}

TEST(DdsSecurityEvents, ASecuredDomainTracesDiscoveryOnly) {
  dds::NetworkConfig c = dds::loopback_config();
  EXPECT_FALSE(contains(dds::to_cyclone_xml(c), "<Tracing>"));
  c.security = dds::identity_files("/etc/osprey/certs", "air");
  EXPECT_TRUE(contains(dds::to_cyclone_xml(c),
                       "<Tracing><Category>discovery</Category><OutputFile>/dev/null</OutputFile></Tracing>"));
}

}  // namespace
}  // namespace osprey
