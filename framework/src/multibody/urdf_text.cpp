#include "urdf_text.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <map>
#include <string_view>
#include <vector>

#include "osprey/multibody/model_error.hpp"

namespace osprey::multibody::detail {
namespace {

/// The numeric attributes of the elements that carry a robot's numbers.
const std::map<std::string, std::vector<std::string>, std::less<>>& numeric_attributes() {
  static const std::map<std::string, std::vector<std::string>, std::less<>> attributes = {
      {"mass", {"value"}}, {"inertia", {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"}}, {"origin", {"xyz", "rpy"}},
      {"axis", {"xyz"}},   {"limit", {"lower", "upper", "effort", "velocity"}},
  };
  return attributes;
}

/// The value of attribute `name` in the element text `element` ("<origin xyz='1 2 3'"), or npos.
std::string_view attribute(std::string_view element, std::string_view name, bool& found) {
  found = false;
  for (std::size_t at = element.find(name); at != std::string_view::npos; at = element.find(name, at + 1)) {
    const bool starts = at > 0 && (element[at - 1] == ' ' || element[at - 1] == '\t' || element[at - 1] == '\n' ||
                                   element[at - 1] == '\r');
    std::size_t i = at + name.size();
    while (i < element.size() && (element[i] == ' ' || element[i] == '\t')) ++i;
    if (!starts || i >= element.size() || element[i] != '=') continue;
    ++i;
    while (i < element.size() && (element[i] == ' ' || element[i] == '\t')) ++i;
    if (i >= element.size() || (element[i] != '"' && element[i] != '\'')) continue;
    const std::size_t close = element.find(element[i], i + 1);
    if (close == std::string_view::npos) continue;
    found = true;
    return element.substr(i + 1, close - i - 1);
  }
  return {};
}

/// Whether `value` is one or more finite numbers separated by blanks.
bool finite_numbers(std::string_view value) {
  std::size_t i = 0, count = 0;
  while (true) {
    while (i < value.size() && (value[i] == ' ' || value[i] == '\t' || value[i] == '\n' || value[i] == '\r')) ++i;
    if (i == value.size()) return count > 0;
    std::size_t end = i;
    while (end < value.size() && value[end] != ' ' && value[end] != '\t' && value[end] != '\n' && value[end] != '\r')
      ++end;
    double d = 0;
    const char* first = value.data() + i + (value[i] == '+' ? 1 : 0);
    const auto [p, ec] = std::from_chars(first, value.data() + end, d);
    if (ec != std::errc() || p != value.data() + end || !std::isfinite(d)) return false;
    ++count;
    i = end;
  }
}

int line_at(const std::string& text, std::size_t at) {
  return static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n')) + 1;
}

}  // namespace

int line_of(const std::string& text, const std::string& tag, const std::string& name) {
  const std::string open = "<" + tag;
  for (std::size_t at = text.find(open); at != std::string::npos; at = text.find(open, at + 1)) {
    const std::size_t close = text.find('>', at);
    const std::string_view element = std::string_view(text).substr(at, close == std::string::npos ? close : close - at);
    bool found = false;
    if (attribute(element, "name", found) == name && found) return line_at(text, at);
  }
  return 0;
}

void check_urdf_numbers(const std::string& text, const std::string& file) {
  std::string owner;  // "link 'base_link'", the element the numbers belong to
  for (std::size_t at = text.find('<'); at != std::string::npos; at = text.find('<', at + 1)) {
    const std::size_t close = text.find('>', at);
    const std::string_view element = std::string_view(text).substr(at, close == std::string::npos ? close : close - at);
    std::size_t name_end = 1;
    while (name_end < element.size() &&
           (std::isalnum(static_cast<unsigned char>(element[name_end])) || element[name_end] == '_'))
      ++name_end;
    const std::string_view tag = element.substr(1, name_end - 1);
    bool found = false;
    if (tag == "link" || tag == "joint") {
      const std::string_view name = attribute(element, "name", found);
      owner = std::string(tag) + " '" + std::string(name) + "': ";
      continue;
    }
    const auto it = numeric_attributes().find(tag);
    if (it == numeric_attributes().end()) continue;
    for (const std::string& a : it->second) {
      const std::string_view value = attribute(element, a, found);
      if (found && !finite_numbers(value))
        throw ModelError(file + ":" + std::to_string(line_at(text, at)) + ": " + owner + "<" + std::string(tag) + " " +
                         a + "> must be finite numbers, got '" + std::string(value) + "'");
    }
  }
}

}  // namespace osprey::multibody::detail
