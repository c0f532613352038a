// What DDS Security refuses, from Cyclone's discovery trace (docs/security.md, "What the vehicle
// logs"). Cyclone 0.10.2 refuses an unauthenticated participant silently (only its discovery trace
// says "Non secure remote writer ... is not allowed"), so a secured domain traces discovery into
// a sink that this file installs, and the lines that report a refusal become one log line per
// remote participant and reason. Private to the framework.
#pragma once

#include <cstddef>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>

namespace osprey::dds {

/// Reads Cyclone's trace lines, one at a time; pure (no Cyclone), so that tests feed it lines.
class SecurityEventParser {
 public:
  /// At most this many remote participants' descriptions are kept (the SPDP of a hostile network
  /// could name any number of GUIDs); past it the table starts over.
  static constexpr std::size_t kMaxRemembered = 256;

  /// A refusal to log for `line`, once per remote participant and reason; nullopt otherwise.
  /// Remembers the process name, pid and host that a participant's SPDP announces, to name it.
  std::optional<std::string> line(std::string_view line);

 private:
  std::string describe(const std::string& prefix) const;
  std::map<std::string, std::string> described_;            // GUID prefix -> "process 'p', pid 1, host 'h'"
  std::set<std::pair<std::string, std::string>> reported_;  // (GUID prefix, reason kind)
};

/// The <Tracing> element a secured domain's config gets: discovery, to the sink below (the file
/// Cyclone opens anyway is /dev/null).
std::string security_trace_xml();

/// While it lives, the refusals that DDS Security reports on this process's secured domains go to
/// `log` (one line each). Installs Cyclone's trace sink on first use; several may live at once.
class SecurityEventLog {
 public:
  using Log = std::function<void(const std::string&)>;
  explicit SecurityEventLog(Log log);
  ~SecurityEventLog();
  SecurityEventLog(const SecurityEventLog&) = delete;
  SecurityEventLog& operator=(const SecurityEventLog&) = delete;

 private:
  std::size_t id_;
};

}  // namespace osprey::dds
