// Participants that try to command a secured deployment as someone they are not (docs/security.md,
// tests/integration/dds_security_test.cpp and dds_mission_split_test.cpp): no identity, an
// identity of another CA, an identity whose permissions lack the topic, and a forged one whose
// own permissions grant it the topic but are signed by another permissions CA.
#pragma once

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "../support/cli.hpp"
#include "osprey/dds/error.hpp"
#include "osprey/dds/message_endpoint.hpp"
#include "osprey/dds/network_config.hpp"
#include "osprey/dds/qos_spec.hpp"
#include "osprey/dds/security.hpp"
#include "security_files.hpp"

namespace osprey::test {

/// What one intrusion got: its writer (its own participant may refuse to create it) and the
/// readers that matched it (a secured reader never matches a participant it refused).
struct Intrusion {
  bool writer_created = false;
  std::uint32_t matched = 0;
  std::string refusal;  ///< the DdsError of a refused writer
};

/// Writes `count` copies of `message` on `topic` of `domain` as `identity` (nullopt: an unsecured
/// participant), after waiting up to `wait` for a reader to match.
template <class M>
Intrusion intrude(std::uint32_t domain, const std::string& topic, const std::optional<dds::SecurityFiles>& identity,
                  const M& message, const dds::QosSpec& qos, std::chrono::milliseconds wait = std::chrono::seconds(3),
                  int count = 50) {
  dds::NetworkConfig config = dds::loopback_config();
  config.security = identity;
  const dds::Participant participant(domain, config);
  Intrusion r;
  try {
    const dds::MessageWriter writer(participant, topic, M::kTypeName, qos);
    r.writer_created = true;
    writer.writer().wait_for_readers(1, wait);
    r.matched = writer.writer().matched_readers();
    for (int i = 0; i < count; ++i) {
      writer.write(&message);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  } catch (const dds::DdsError& e) {
    r.refusal = e.what();
  }
  return r;
}

/// A forged identity `name` in `out`: its real certificate and key from `certs` (issued by the
/// deployment's identity CA), but permissions that also let it publish `topics`, signed (as is a
/// copy of the governance) by the permissions CA of `rogue`, which it names as its own. Its own
/// participant accepts that; the deployment's processes check permissions against theirs.
inline CommandResult forge_permissions(const std::filesystem::path& certs, const std::filesystem::path& rogue,
                                       const std::string& name, const std::vector<std::string>& topics,
                                       const std::filesystem::path& out) {
  namespace fs = std::filesystem;
  fs::create_directories(out);
  for (const std::string& f : std::vector<std::string>{"identity_ca.pem", name + ".cert.pem", name + ".key.pem"})
    fs::copy_file(certs / f, out / f, fs::copy_options::overwrite_existing);
  for (const std::string& f : std::vector<std::string>{"permissions_ca.pem", "governance.p7s"})
    fs::copy_file(rogue / f, out / f, fs::copy_options::overwrite_existing);
  std::string xml = read_file(certs / "ca" / (name + ".permissions.xml"));
  std::string publish = "<publish><topics>";
  for (const std::string& t : topics) publish += "<topic>" + t + "</topic>";
  publish += "</topics></publish>";
  xml.insert(xml.find("<subscribe>"), publish);
  const fs::path forged_xml = out / (name + ".permissions.xml");
  std::ofstream(forged_xml) << xml;
  return sign_with_permissions_ca(rogue, forged_xml, out / (name + ".permissions.p7s"));
}

}  // namespace osprey::test
