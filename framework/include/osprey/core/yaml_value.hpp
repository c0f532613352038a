// YAML text to osprey::Value trees that remember file, line and column. Files, includes,
// overrides and typed field access: yaml_document.hpp.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "osprey/value.hpp"

namespace osprey {

/// Parses a YAML file into a Value. Scalars become bool / int / double / null where YAML's core
/// schema says so (quoted scalars stay strings); `${VAR}` and `${VAR:-default}` in scalars are
/// replaced from the environment. Throws InputError naming file:line:column on a syntax error, an
/// undefined variable, a duplicate map key or aliases that expand to more than a million values.
/// The file is read as yaml::read_input_file reads it (regular files only, at most 16 MiB); formats
/// with their own rules (graphs, problems, ...) use yaml::load_document (yaml_document.hpp).
Value load_yaml_file(const std::filesystem::path& file);
/// Parses YAML text; `origin` names it in messages (a file name, "--set", ...).
Value load_yaml_string(std::string_view text, const std::string& origin);
/// A YAML scalar or flow value given on the command line (--set k=v).
Value parse_yaml_scalar(std::string_view text, const std::string& origin);

/// Throws InputError at the first key of map `map` not in `allowed`: "unknown key 'K' in WHAT
/// (did you mean ...?); expected one of ...".
void check_keys(const Value& map, const std::vector<std::string>& allowed, const std::string& what);

/// Writes a Value as YAML flow / JSON-like text (for messages and `osprey plugins`).
std::string to_display_string(const Value& v);

}  // namespace osprey
