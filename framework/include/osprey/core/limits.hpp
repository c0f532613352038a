// The bounds on user input (docs/limits.md): every file, document, name and number a user hands
// the host is refused above these with a message naming it, so a hostile or mistaken input can
// neither exhaust the machine nor hang or crash the host.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace osprey::limits {

/// The largest user-input file read [bytes] (graphs, includes, problems, scenarios, marker sets,
/// models, URDFs, calibrations): a document is a few kilobytes; a larger file is a wrong path.
inline constexpr std::uintmax_t kMaxFileBytes = 16u * 1024u * 1024u;
/// The deepest include nesting of any format (the top-level file is depth 0).
inline constexpr int kMaxIncludeDepth = 16;
/// The most values one YAML document may expand to, aliases counted at every use ("billion laughs").
inline constexpr std::size_t kMaxYamlValues = 1000000;
/// The deepest nesting of maps and lists in one YAML document.
inline constexpr int kMaxYamlNesting = 200;
/// The longest name (node, port, process, scenario, variant, summary key) [characters].
inline constexpr std::size_t kMaxNameLength = 64;
/// The most links of one URDF, and the most joints between its root and any link.
inline constexpr std::size_t kMaxUrdfLinks = 1024;
inline constexpr int kMaxUrdfDepth = 256;
/// The longest run [s]: one year of sim or wall time (the clock's int64 nanoseconds reach 292 years).
inline constexpr double kMaxRunSeconds = 365.25 * 24 * 3600;
/// The longest wait of a command for a peer on the network [s]: one day.
inline constexpr double kMaxWaitSeconds = 24 * 3600;

/// Empty when `name` may name a node, port, process, scenario, variant or summary key: 1 to
/// kMaxNameLength letters, digits, '_' or '-', not starting with '-'. Else why not ("character 3
/// is a tab"), for a message. Such names are safe as file names, CSV cells and DDS topic parts.
std::string name_problem(std::string_view name);
/// `text` with control characters, quotes and bytes above 0x7e escaped (\t, \n, \0, \x7f), for
/// showing a rejected name in a message.
std::string printable(std::string_view text);

}  // namespace osprey::limits
