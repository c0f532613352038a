#include "security_events.hpp"

#include <dds/dds.h>

#include <algorithm>
#include <cctype>
#include <mutex>

namespace osprey::dds {
namespace {

/// The GUID ("1105b7d:b87786de:ba420dd2:3c2") that starts `s`, or "".
std::string_view guid_at(std::string_view s) {
  std::size_t n = 0;
  int colons = 0;
  while (n < s.size() && (std::isxdigit(static_cast<unsigned char>(s[n])) || (s[n] == ':' && colons < 3))) {
    if (s[n] == ':') ++colons;
    ++n;
  }
  return colons == 3 ? s.substr(0, n) : std::string_view{};
}

/// A participant's GUID prefix: the GUID without its entity id.
std::string prefix_of(std::string_view guid) { return std::string(guid.substr(0, guid.rfind(':'))); }

/// The GUID after `marker` in `line`, or "".
std::string_view guid_after(std::string_view line, std::string_view marker) {
  const auto at = line.find(marker);
  return at == std::string_view::npos ? std::string_view{} : guid_at(line.substr(at + marker.size()));
}

/// Text a remote participant chose (its SPDP properties): printable ASCII only, and short.
std::string untrusted(std::string_view s, std::size_t max = 64) {
  std::string out;
  for (char c : s.substr(0, max)) out += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  return out;
}

/// The value of SPDP property `name` in `line` (`1:"__Pid":"10438"`), or "".
std::string property(std::string_view line, std::string_view name) {
  const std::string key = "\"" + std::string(name) + "\":\"";
  const auto at = line.find(key);
  if (at == std::string_view::npos) return {};
  const auto begin = at + key.size(), end = line.find('"', begin);
  return end == std::string_view::npos ? std::string() : untrusted(line.substr(begin, end - begin));
}

std::string_view trimmed(std::string_view s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.remove_suffix(1);
  return s;
}

}  // namespace

std::string SecurityEventParser::describe(const std::string& prefix) const {
  const auto it = described_.find(prefix);
  return "participant " + prefix + (it == described_.end() ? std::string() : " (" + it->second + ")");
}

std::optional<std::string> SecurityEventParser::line(std::string_view text) {
  text = trimmed(text);
  if (const std::string_view guid = guid_after(text, "SPDP ST0 "); !guid.empty()) {
    if (text.find(" NEW ") == std::string_view::npos) return std::nullopt;
    if (described_.size() >= kMaxRemembered) described_.clear();
    const std::string process = property(text, "__ProcessName"), pid = property(text, "__Pid"),
                      host = property(text, "__Hostname");
    std::string d = "process '" + process + "'";
    if (!pid.empty()) d += ", pid " + pid;
    if (!host.empty()) d += ", host '" + host + "'";
    described_[prefix_of(guid)] = d;
    return std::nullopt;
  }
  std::string prefix, kind, why;
  std::string_view unsecured = guid_after(text, "Non secure remote writer ");
  if (unsecured.empty()) unsecured = guid_after(text, "Non secure remote reader ");
  const std::string_view permissions = guid_after(text, "Could not get remote participant ");
  std::size_t handshake = text.find("handshake reply failed: ");
  if (handshake == std::string_view::npos) handshake = text.find("handshake request failed: ");
  if (!unsecured.empty()) {
    prefix = prefix_of(unsecured);
    kind = "unauthenticated";
  } else if (!permissions.empty()) {
    prefix = prefix_of(permissions);
    kind = "permissions";
    const auto colon = text.find(": ", text.find(permissions));
    why = colon == std::string_view::npos ? std::string() : untrusted(text.substr(colon + 2), 200);
  } else if (handshake != std::string_view::npos) {
    // No GUID in this line: the certificate's subject (in the reason) names the participant.
    kind = "certificate";
    why = untrusted(text.substr(text.find("failed: ", handshake) + 8), 200);
    prefix = why;
  } else {
    return std::nullopt;
  }
  if (!reported_.emplace(prefix, kind).second) return std::nullopt;
  if (reported_.size() > 4 * kMaxRemembered) reported_.clear();
  if (kind == "unauthenticated")
    return "DDS Security refused " + describe(prefix) +
           ": it is not authenticated (no identity: it runs without DDS Security), so none of its writers or readers "
           "is matched and none of its samples is taken";
  if (kind == "permissions")
    return "DDS Security refused " + describe(prefix) +
           ": its permissions document does not verify with this process's permissions CA (signed by another CA, "
           "or tampered with), so it is never matched: " +
           why;
  return "DDS Security refused a participant's identity (handshake failed, it is never matched): " + why;
}

std::string security_trace_xml() {
  return "<Tracing><Category>discovery</Category><OutputFile>/dev/null</OutputFile></Tracing>";
}

namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::size_t, SecurityEventLog::Log> logs;
  std::size_t next = 0;
  SecurityEventParser parser;
};

Registry& registry() {
  static auto* r = new Registry;  // never destroyed: Cyclone's threads may trace until exit
  return *r;
}

// Called by Cyclone for every line of every domain's trace (only secured domains trace, and only
// discovery); must not throw into C.
void on_trace(void*, const dds_log_data_t* data) noexcept {
  try {
    Registry& r = registry();
    std::lock_guard lock(r.mutex);
    if (r.logs.empty()) return;
    if (auto message = r.parser.line(std::string_view(data->message, data->size)))
      for (const auto& [id, log] : r.logs) log(*message);
  } catch (...) {
    // A log that fails must not take Cyclone's receive thread down; the refusal stays in effect.
  }
}

}  // namespace

SecurityEventLog::SecurityEventLog(Log log) {
  static std::once_flag installed;
  std::call_once(installed, [] { dds_set_trace_sink(on_trace, nullptr); });
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  id_ = r.next++;
  r.logs.emplace(id_, std::move(log));
}

SecurityEventLog::~SecurityEventLog() {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  r.logs.erase(id_);
}

}  // namespace osprey::dds
