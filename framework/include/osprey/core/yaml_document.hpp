// The YAML document layer that every user-input format is read through (graphs, problems,
// scenarios, marker sets): reading a file safely, includes, `--set KEY=VALUE` overrides and
// required / typed field access. One layer, so that every format gives the same error texts, limits
// and did-you-mean suggestions. Parsing itself (text -> Value) is yaml_value.hpp.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "osprey/core/limits.hpp"
#include "osprey/value.hpp"

namespace osprey::yaml {

/// The largest user-input file read [bytes] and the deepest include nesting (limits.hpp).
inline constexpr std::uintmax_t kMaxFileBytes = limits::kMaxFileBytes;
inline constexpr int kMaxIncludeDepth = limits::kMaxIncludeDepth;

/// A user-input format, for messages: "the graph file is empty", "a graph file must be a map with
/// keys 'nodes', ...".
struct Format {
  std::string name;      ///< "graph", "problem", "scenario", "marker set"
  std::string map_hint;  ///< what the top-level map holds, e.g. "with keys 'nodes', 'connections', ..."
};

/// The text of a user-input file of `format`. Regular files only: a directory, a FIFO, a device (such
/// as /dev/zero) or a socket is an InputError naming it, as is a file over kMaxFileBytes; nothing
/// blocks or reads without bound. `referenced_at` is where an include names the file ("included
/// file ..." errors are located there); unknown for a file given on the command line.
std::string read_input_file(const std::filesystem::path& file, const Format& format,
                            const SourceLocation& referenced_at = {});

/// read_input_file, parsed (load_yaml_string), and checked to be a non-empty map.
Value load_document(const std::filesystem::path& file, const Format& format, const SourceLocation& referenced_at = {});

/// The checks of this layer for a camera calibration, which OpenCV's cv::FileStorage then reads
/// (load_camera_model, osprey/messages/camera.hpp): a regular file within kMaxFileBytes and, for
/// OpenCV YAML (not XML), a document without duplicate keys, alias bombs or keys that OpenCV's
/// reader misreads (one that begins with ':'). Throws InputError naming the file (and line, and
/// the field).
void check_calibration_file(const std::filesystem::path& file);

/// The files being read, outermost first: include depth and cycle checks for formats with includes.
class IncludeStack {
 public:
  explicit IncludeStack(Format format) : format_(std::move(format)) {}

  /// Loads `file` (load_document) and enters it: throws when that nests deeper than
  /// kMaxIncludeDepth or includes a file being read ("include cycle: a.yaml -> b.yaml -> a.yaml").
  /// `included_at` is the include's location (unknown for the top-level file).
  Value enter(const std::filesystem::path& file, const SourceLocation& included_at = {});
  /// Leaves the innermost file.
  void leave();
  /// The directory of the innermost file: includes and relative paths resolve against it.
  std::filesystem::path directory() const;
  /// An include's target: the string `path` names, relative to directory().
  std::filesystem::path resolve(const Value& path, const std::string& what) const;
  const Format& format() const { return format_; }

 private:
  Format format_;
  std::vector<std::filesystem::path> files_;  ///< canonical
};

/// One `--set KEY=VALUE`: the dotted key split, the value parsed as YAML and located at
/// "--set #I 'TEXT'" (I counts from 1).
struct Override {
  std::vector<std::string> path;
  Value value;
  SourceLocation where;
};

/// Parses override texts. `example` completes "override 'X' must be KEY=VALUE, e.g. EXAMPLE".
std::vector<Override> parse_overrides(const std::vector<std::string>& texts, const std::string& example);
/// "a.b.c" -> {"a", "b", "c"}; an empty component is an error located at `where`.
std::vector<std::string> split_key_path(const std::string& key, const SourceLocation& where);
/// Sets `value` at `path` in the tree `root`: map entries by key (missing maps are created), list
/// entries by index or, in lists of maps, by their `name:`. Inside a plugin spec ({plugin: NAME,
/// params: {...}}) the 'params' level may be left out: solver.max_iterations.
void set_at_path(Value& root, const std::vector<std::string>& path, Value value, const SourceLocation& where);

// ---- field access: each error names the value's file:line:column and `what` ----------------------

/// The entry `key` of a map, or nullptr when it is missing or null.
const Value* find_given(const Value& map, const std::string& key);
/// The entry `key`; missing or null: "WHAT is missing required key 'KEY'", located at the map.
const Value& require_key(const Value& map, const std::string& key, const std::string& what);
/// `v` if it is a map: else "WHAT must be a map EXAMPLE, got a list".
const Value& require_map(const Value& v, const std::string& what, const std::string& example);
/// "WHAT must be a string, got a number".
std::string require_string(const Value& v, const std::string& what);
/// A finite number: "WHAT must be a finite number, got X".
double require_number(const Value& v, const std::string& what);
/// A finite number >= 0: "WHAT must be >= 0, got X".
double require_nonnegative(const Value& v, const std::string& what);
/// A finite number > 0: "WHAT must be a positive finite number, got X".
double require_positive(const Value& v, const std::string& what);
/// A run length in (0, limits::kMaxRunSeconds] [s]: "WHAT must be a duration in (0, 3.15576e+07] s (one
/// year), got X".
double require_duration(const Value& v, const std::string& what);
/// An integer in [lo, hi]: "WHAT must be an integer in [LO, HI], got X".
std::int64_t require_integer(const Value& v, const std::string& what, std::int64_t lo, std::int64_t hi);
/// A bool: "WHAT must be true or false, got X".
bool require_bool(const Value& v, const std::string& what);
/// A string that is a valid name (limits::name_problem): "WHAT 'a\tb' is not a valid name: character
/// 2 is a tab; a name is 1 to 64 letters, digits, '_' or '-'".
std::string require_name(const Value& v, const std::string& what);
/// The same check for a name that is not a Value (e.g. one half of NODE.PORT), located at `where`.
void check_name(const std::string& name, const std::string& what, const SourceLocation& where);

}  // namespace osprey::yaml
