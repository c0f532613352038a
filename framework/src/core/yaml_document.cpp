#include "osprey/core/yaml_document.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "osprey/check.hpp"
#include "osprey/core/text.hpp"
#include "osprey/core/yaml_value.hpp"
#include "osprey/format.hpp"

namespace osprey::yaml {
namespace fs = std::filesystem;

namespace {

std::string special_file_kind(fs::file_type type) {
  switch (type) {
    case fs::file_type::fifo: return "a FIFO";
    case fs::file_type::character: return "a character device";
    case fs::file_type::block: return "a block device";
    case fs::file_type::socket: return "a socket";
    default: return "not a regular file";
  }
}

/// Closes a file descriptor on scope exit.
class FileDescriptor {
 public:
  explicit FileDescriptor(int fd) : fd_(fd) {}
  ~FileDescriptor() {
    if (fd_ >= 0) ::close(fd_);
  }
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  int get() const { return fd_; }

 private:
  int fd_;
};

std::string too_large(const std::string& named, const Format& format) {
  return named + " is larger than " + std::to_string(kMaxFileBytes / (1024 * 1024)) + " MiB, too large for a " +
         format.name + " file";
}

/// An element of a list by index or, for lists of maps, by their `name:`.
Value* list_element(Value& list, const std::string& key, const SourceLocation& where) {
  auto& items = list.as_list();
  if (!key.empty() && std::all_of(key.begin(), key.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    const std::size_t i = key.size() > 9 ? items.size() : std::stoul(key);
    if (i >= items.size())
      throw InputError(where, "override index " + key + " is out of range: the list has " +
                                  std::to_string(items.size()) + " entries");
    return &items[i];
  }
  std::vector<std::string> names;
  for (Value& item : items)
    if (const Value* n = item.find("name"); n && n->is_string()) {
      if (n->as_string() == key) return &item;
      names.push_back(n->as_string());
    }
  throw InputError(where, "override names no list entry '" + key + "'" + text::did_you_mean(key, names) +
                              "; use an index or the entry's name");
}

/// Inside a plugin spec {plugin: NAME, params: {...}}, the params map (created if missing).
Value* plugin_params(Value& spec, const SourceLocation& where) {
  Value* params = spec.find("params");
  if (!params || params->is_null()) {
    Value m = Value::make_map();
    m.set_where(where);
    params = &spec.set("params", std::move(m));
  }
  return params;
}

}  // namespace

std::string read_input_file(const fs::path& file, const Format& format, const SourceLocation& referenced_at) {
  const auto error = [&](const std::string& message) {
    return referenced_at.known() ? InputError(referenced_at, message) : InputError(message);
  };
  const std::string named = "'" + file.string() + "'";
  std::error_code ec;
  const fs::file_status status = fs::status(file, ec);
  if (!fs::exists(status))
    throw error((referenced_at.known() ? "included file " : format.name + " file ") + named + " does not exist");
  if (fs::is_directory(status)) throw error(named + " is a directory, not a " + format.name + " file");
  if (!fs::is_regular_file(status))
    throw error(named + " is " + special_file_kind(status.type()) + ", not a " + format.name +
                " file (only regular files are read)");
  // O_NONBLOCK: should the path become a FIFO after the check above, opening it does not wait for
  // a writer; fstat below then refuses it.
  const FileDescriptor fd(::open(file.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC));
  if (fd.get() < 0) throw error("cannot read '" + file.string() + "': " + std::strerror(errno));
  struct stat info {};
  if (::fstat(fd.get(), &info) != 0 || !S_ISREG(info.st_mode))
    throw error(named + " is not a regular file, not a " + format.name + " file");
  if (static_cast<std::uintmax_t>(info.st_size) > kMaxFileBytes) throw error(too_large(named, format));
  std::string text;
  char buffer[65536];
  while (true) {
    const ssize_t n = ::read(fd.get(), buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw error("cannot read '" + file.string() + "': " + std::strerror(errno));
    if (n == 0) break;
    text.append(buffer, static_cast<std::size_t>(n));
    if (text.size() > kMaxFileBytes) throw error(too_large(named, format));
  }
  return text;
}

Value load_document(const fs::path& file, const Format& format, const SourceLocation& referenced_at) {
  Value root = load_yaml_string(read_input_file(file, format, referenced_at), file.string());
  if (root.is_null()) throw InputError(SourceLocation{file.string(), 1, 1}, "the " + format.name + " file is empty");
  if (!root.is_map()) throw InputError(root.where(), "a " + format.name + " file must be a map " + format.map_hint);
  return root;
}

namespace {

// OpenCV 4.6's YAML reader (cv::FileStorage, the one Debian 12 ships) misreads a mapping key that
// begins with ':' and follows a space, such as the indented `   :cols: 3` (a valid YAML plain
// scalar, which yaml-cpp accepts): looking for the key's end it scans back over the spaces before
// the ':' past the key's start, and constructs the key as a std::string of negative length
// (std::length_error escaped load_camera_model; fuzz/targets/camera.cpp). OpenCV's later releases
// check for the empty key first. No calibration field begins with ':': refuse such a key here,
// naming it and where it is, before OpenCV reads the file.
void check_opencv_keys(const Value& node, const std::string& field) {
  if (node.is_map()) {
    for (const auto& [key, value] : node.as_map()) {
      const std::string path = field.empty() ? key : field + "." + key;
      if (!key.empty() && key.front() == ':')
        throw InputError(value.key_where(), "field '" + path +
                                                "': a key may not begin with ':' (OpenCV's calibration reader "
                                                "cannot read it; write 'key: value')");
      check_opencv_keys(value, path);
    }
  } else if (node.is_list()) {
    const auto& items = node.as_list();
    for (std::size_t i = 0; i < items.size(); ++i) check_opencv_keys(items[i], field + "[" + std::to_string(i) + "]");
  }
}

}  // namespace

void check_calibration_file(const fs::path& file) {
  std::string text = read_input_file(file, Format{"camera calibration", ""});
  const std::size_t start = text.find_first_not_of(" \t\r\n");
  if (start != std::string::npos && text[start] == '<') return;  // OpenCV XML: FileStorage's own parser
  // OpenCV writes "%YAML:1.0", which is not a YAML 1.2 directive: blank it, keeping the lines.
  if (text.rfind("%YAML:", 0) == 0) text.replace(0, text.find('\n'), std::string());
  check_opencv_keys(load_yaml_string(text, file.string()), "");
}

Value IncludeStack::enter(const fs::path& file, const SourceLocation& included_at) {
  if (static_cast<int>(files_.size()) > kMaxIncludeDepth)
    throw InputError(included_at, "includes nest deeper than " + std::to_string(kMaxIncludeDepth) + " levels");
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(file, ec);
  if (std::find(files_.begin(), files_.end(), canonical) != files_.end()) {
    std::string chain;
    for (const auto& f : files_) chain += f.filename().string() + " -> ";
    throw InputError(included_at, "include cycle: " + chain + canonical.filename().string());
  }
  Value root = load_document(file, format_, included_at);
  files_.push_back(canonical);
  return root;
}

void IncludeStack::leave() {
  OSPREY_DEMAND(!files_.empty(), "IncludeStack::leave without a file entered");
  files_.pop_back();
}

fs::path IncludeStack::directory() const {
  OSPREY_DEMAND(!files_.empty(), "IncludeStack::directory without a file entered");
  return files_.back().parent_path();
}

fs::path IncludeStack::resolve(const Value& path, const std::string& what) const {
  fs::path target = require_string(path, what);
  if (target.is_relative()) target = directory() / target;
  return target;
}

std::vector<std::string> split_key_path(const std::string& key, const SourceLocation& where) {
  std::vector<std::string> path;
  std::size_t start = 0;
  while (true) {
    const auto dot = key.find('.', start);
    path.push_back(key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (path.back().empty()) throw InputError(where, "override key '" + key + "' has an empty component");
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return path;
}

std::vector<Override> parse_overrides(const std::vector<std::string>& texts, const std::string& example) {
  std::vector<Override> out;
  for (std::size_t i = 0; i < texts.size(); ++i) {
    const std::string& text = texts[i];
    Override o;
    o.where = SourceLocation{"--set #" + std::to_string(i + 1) + " '" + text + "'", 0, 0};
    const auto eq = text.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError(o.where, "override '" + text + "' must be KEY=VALUE, e.g. " + example);
    o.path = split_key_path(text.substr(0, eq), o.where);
    o.value = parse_yaml_scalar(text.substr(eq + 1), o.where.file);
    out.push_back(std::move(o));
  }
  return out;
}

void set_at_path(Value& root, const std::vector<std::string>& path, Value value, const SourceLocation& where) {
  OSPREY_DEMAND(!path.empty(), "set_at_path: an empty path");
  value.set_where(where);
  value.set_key_where(where);
  Value* cursor = &root;
  for (std::size_t i = 0; i < path.size(); ++i) {
    const bool last = i + 1 == path.size();
    if (cursor->is_map() && cursor->find("plugin") && path[i] != "plugin" && path[i] != "params")
      cursor = plugin_params(*cursor, where);
    if (cursor->is_list()) {
      Value* element = list_element(*cursor, path[i], where);
      if (last)
        *element = std::move(value);
      else
        cursor = element;
      continue;
    }
    if (!cursor->is_map())
      throw InputError(where, "override path component '" + path[i] + "' does not name a map or list entry");
    if (last) {
      cursor->set(path[i], std::move(value));
      break;
    }
    Value* next = cursor->find(path[i]);
    if (!next || next->is_null()) {
      Value m = Value::make_map();
      m.set_where(where);
      m.set_key_where(where);
      next = &cursor->set(path[i], std::move(m));
    }
    cursor = next;
  }
}

const Value* find_given(const Value& map, const std::string& key) {
  const Value* v = map.find(key);
  return v && !v->is_null() ? v : nullptr;
}

const Value& require_key(const Value& map, const std::string& key, const std::string& what) {
  const Value* v = find_given(map, key);
  if (!v) throw InputError(map.where(), what + " is missing required key '" + key + "'");
  return *v;
}

const Value& require_map(const Value& v, const std::string& what, const std::string& example) {
  if (!v.is_map()) throw InputError(v.where(), what + " must be a map " + example + ", got " + Value::a_kind(v.kind()));
  return v;
}

std::string require_string(const Value& v, const std::string& what) {
  if (!v.is_string()) throw InputError(v.where(), what + " must be a string, got " + Value::a_kind(v.kind()));
  return v.as_string();
}

double require_number(const Value& v, const std::string& what) {
  if (!v.is_number() || !std::isfinite(v.as_double()))
    throw InputError(v.where(), what + " must be a finite number, got " + to_display_string(v));
  return v.as_double();
}

double require_nonnegative(const Value& v, const std::string& what) {
  const double d = require_number(v, what);
  if (d < 0) throw InputError(v.where(), what + " must be >= 0, got " + to_display_string(v));
  return d;
}

double require_positive(const Value& v, const std::string& what) {
  if (!v.is_number() || !(v.as_double() > 0) || !std::isfinite(v.as_double()))
    throw InputError(v.where(), what + " must be a positive finite number, got " + to_display_string(v));
  return v.as_double();
}

double require_duration(const Value& v, const std::string& what) {
  const double d = require_positive(v, what);
  if (d > limits::kMaxRunSeconds)
    throw InputError(v.where(), what + " must be a duration in (0, " + format_significant(limits::kMaxRunSeconds) +
                                    "] s (one year), got " + to_display_string(v));
  return d;
}

std::int64_t require_integer(const Value& v, const std::string& what, std::int64_t lo, std::int64_t hi) {
  if (!v.is_int() || v.as_int() < lo || v.as_int() > hi)
    throw InputError(v.where(), what + " must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                    "], got " + to_display_string(v));
  return v.as_int();
}

bool require_bool(const Value& v, const std::string& what) {
  if (!v.is_bool()) throw InputError(v.where(), what + " must be true or false, got " + to_display_string(v));
  return v.as_bool();
}

void check_name(const std::string& name, const std::string& what, const SourceLocation& where) {
  if (const std::string problem = limits::name_problem(name); !problem.empty())
    throw InputError(where, what + " '" + limits::printable(name) + "' is not a valid name: " + problem +
                                "; a name is 1 to " + std::to_string(limits::kMaxNameLength) +
                                " letters, digits, '_' or '-' (not starting with '-')");
}

std::string require_name(const Value& v, const std::string& what) {
  std::string name = require_string(v, what);
  check_name(name, what, v.where());
  return name;
}

}  // namespace osprey::yaml
