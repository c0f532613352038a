// Network configuration of every Cyclone DDS domain osprey creates.
//
// The default is loopback only and is built into the code: interface 127.0.0.1, multicast off,
// unicast discovery to the peer 127.0.0.1, ParticipantIndex auto, MaxAutoParticipantIndex 32.
// osprey passes the XML it generates here to dds_create_domain for every domain it uses, so
// Cyclone's own defaults and CYCLONEDDS_URI are never used; a real multi-host setup must name
// its interfaces and peers in an osprey deploy config (configs/dds/*.yaml, docs/dds.md).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "osprey/dds/security.hpp"

namespace osprey::dds {

struct NetworkConfig {
  /// Local interfaces: an IPv4 address ("127.0.0.1") or an interface name ("eth0").
  std::vector<std::string> interfaces = {"127.0.0.1"};
  /// Unicast discovery peers (IPv4 addresses); nothing else is ever contacted for discovery.
  std::vector<std::string> peers = {"127.0.0.1"};
  bool allow_multicast = false;
  int max_auto_participant_index = 32;
  /// Where it came from: "built-in loopback" or the deploy config file.
  std::string source = "built-in loopback";
  /// DDS Security (docs/security.md): the participant's identity, permissions and governance.
  /// None: an unsecured domain.
  std::optional<SecurityFiles> security;

  bool operator==(const NetworkConfig&) const = default;
};

/// The built-in default: loopback only.
NetworkConfig loopback_config();

/// Reads an osprey deploy config (YAML: interfaces, peers, allow_multicast,
/// max_auto_participant_index). Throws InputError naming the file, line and field.
NetworkConfig load_network_config(const std::filesystem::path& file);

/// `file`'s config (load_network_config), or loopback_config() when `file` is empty.
NetworkConfig network_config_or_loopback(const std::filesystem::path& file);

/// The Cyclone XML configuration for `config` (<CycloneDDS><Domain Id="any">...). Validates every
/// address and name first (no XML metacharacters can reach Cyclone); throws InputError.
std::string to_cyclone_xml(const NetworkConfig& config);

}  // namespace osprey::dds
