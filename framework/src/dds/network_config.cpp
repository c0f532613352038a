#include "osprey/dds/network_config.hpp"

#include <algorithm>
#include <cctype>

#include "osprey/core/text.hpp"
#include "osprey/core/yaml_value.hpp"
#include "osprey/value.hpp"
#include "security_events.hpp"

namespace osprey::dds {
namespace {

// Cyclone's writer history high watermark (see to_cyclone_xml).
constexpr const char* kWhcHigh = "8 MB";
// The largest sample a reader accepts (docs/limits.md): a peer's sample above it is dropped by
// Cyclone before it is reassembled, so a hostile or broken writer cannot make a reader allocate
// without bound. osprey's largest message, a 100-stage reference trajectory, is about 18.5 kB.
constexpr const char* kMaxSampleSize = "4 MB";

bool is_ipv4(const std::string& s) {
  int parts = 0;
  std::size_t i = 0;
  while (i <= s.size()) {
    std::size_t j = i;
    int value = 0;
    while (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j]))) {
      value = value * 10 + (s[j] - '0');
      if (value > 255 || j - i >= 3) return false;
      ++j;
    }
    if (j == i) return false;
    ++parts;
    if (j == s.size()) break;
    if (s[j] != '.') return false;
    i = j + 1;
  }
  return parts == 4;
}

bool is_interface_name(const std::string& s) {
  return !s.empty() && s.size() <= 15 && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
  });
}

std::vector<std::string> string_list(const Value& v, const std::string& what) {
  std::vector<std::string> out;
  const auto add = [&](const Value& e) {
    if (!e.is_string()) throw InputError(e.where(), what + " entries must be strings, got " + to_display_string(e));
    out.push_back(e.as_string());
  };
  if (v.is_list()) {
    for (const Value& e : v.as_list()) add(e);
  } else {
    add(v);
  }
  return out;
}

}  // namespace

NetworkConfig loopback_config() { return NetworkConfig{}; }

NetworkConfig network_config_or_loopback(const std::filesystem::path& file) {
  return file.empty() ? loopback_config() : load_network_config(file);
}

NetworkConfig load_network_config(const std::filesystem::path& file) {
  const Value root = load_yaml_file(file);
  if (!root.is_map())
    throw InputError(root.where().known() ? root.where() : SourceLocation{file.string(), 1, 1},
                     "a DDS deploy config must be a map with 'interfaces' and 'peers'");
  static const std::vector<std::string> keys = {"osprey_dds", "description",     "interfaces",
                                                "peers",      "allow_multicast", "max_auto_participant_index"};
  check_keys(root, keys, "a DDS deploy config");
  NetworkConfig c;
  c.source = file.string();
  const Value* interfaces = root.find("interfaces");
  const Value* peers = root.find("peers");
  if (!interfaces || !peers)
    throw InputError(root.where(), "a DDS deploy config must name its 'interfaces' and 'peers' explicitly");
  c.interfaces = string_list(*interfaces, "'interfaces'");
  c.peers = string_list(*peers, "'peers'");
  if (c.interfaces.empty()) throw InputError(interfaces->where(), "'interfaces' must name at least one interface");
  for (std::size_t i = 0; i < c.interfaces.size(); ++i)
    if (!is_ipv4(c.interfaces[i]) && !is_interface_name(c.interfaces[i]))
      throw InputError(interfaces->is_list() ? interfaces->as_list()[i].where() : interfaces->where(),
                       "interface '" + c.interfaces[i] + "' is neither an IPv4 address nor an interface name");
  for (std::size_t i = 0; i < c.peers.size(); ++i)
    if (!is_ipv4(c.peers[i]))
      throw InputError(peers->is_list() ? peers->as_list()[i].where() : peers->where(),
                       "peer '" + c.peers[i] + "' must be an IPv4 address, e.g. 198.18.0.2");
  if (const Value* m = root.find("allow_multicast")) {
    if (!m->is_bool()) throw InputError(m->where(), "'allow_multicast' must be true or false");
    c.allow_multicast = m->as_bool();
  }
  if (const Value* m = root.find("max_auto_participant_index")) {
    if (!m->is_int() || m->as_int() < 1 || m->as_int() > 120)
      throw InputError(m->where(), "'max_auto_participant_index' must be an integer in [1, 120]");
    c.max_auto_participant_index = static_cast<int>(m->as_int());
  }
  return c;
}

std::string to_cyclone_xml(const NetworkConfig& c) {
  if (c.interfaces.empty()) throw InputError("DDS network config '" + c.source + "' names no interface");
  std::string xml = "<CycloneDDS><Domain Id=\"any\"><General><Interfaces>";
  for (const std::string& i : c.interfaces) {
    if (is_ipv4(i)) {
      xml += "<NetworkInterface address=\"" + i + "\"/>";
    } else if (is_interface_name(i)) {
      xml += "<NetworkInterface name=\"" + i + "\"/>";
    } else {
      throw InputError("DDS network config '" + c.source + "': interface '" + i +
                       "' is neither an IPv4 address nor a name");
    }
  }
  xml += "</Interfaces><AllowMulticast>";
  xml += c.allow_multicast ? "true" : "false";
  xml += "</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>";
  xml += std::to_string(c.max_auto_participant_index);
  xml += "</MaxAutoParticipantIndex><Peers>";
  for (const std::string& p : c.peers) {
    if (!is_ipv4(p)) throw InputError("DDS network config '" + c.source + "': peer '" + p + "' is not an IPv4 address");
    xml += "<Peer Address=\"" + p + "\"/>";
  }
  xml += "</Peers></Discovery>";
  // A reliable writer blocks (up to its max_blocking_time) once its unacknowledged data passes the
  // high watermark, which adapts up from 30 kB by default: a few 18.5 kB references to a slow
  // reader made dds_write time out. osprey's writers never block (qos.cpp): above the watermark a
  // write fails at once. So the watermark sits above what a keep-last writer can hold unacked.
  xml += "<Internal><Watermarks><WhcHigh>" + std::string(kWhcHigh) + "</WhcHigh><WhcHighInit>" + std::string(kWhcHigh) +
         "</WhcHighInit></Watermarks><MaxSampleSize>" + std::string(kMaxSampleSize) + "</MaxSampleSize></Internal>";
  // A secured domain traces discovery into the sink of security_events.cpp: that is where Cyclone
  // says it refused an unauthenticated participant.
  if (c.security) xml += security_xml(*c.security) + security_trace_xml();
  xml += "</Domain></CycloneDDS>";
  return xml;
}

}  // namespace osprey::dds
