#include "urdf_text.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <map>
#include <string_view>
#include <unordered_map>
#include <vector>

#include <tinyxml.h>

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

void check_urdf_tree(const std::string& text, const std::string& file) {
  TiXmlDocument document;
  document.Parse(text.c_str());
  if (document.Error()) return;  // urdfdom refuses it before it links any link
  const TiXmlElement* robot = document.FirstChildElement("robot");
  if (!robot) return;
  struct Edge {
    std::string parent, joint;
    int line = 0;
  };
  std::unordered_map<std::string, Edge> parent_of;  // child link -> its joint
  const auto where = [&file](int line, const std::string& joint) {
    return file + (line > 0 ? ":" + std::to_string(line) : "") + ": joint '" + joint + "': ";
  };
  for (const TiXmlElement* joint = robot->FirstChildElement("joint"); joint;
       joint = joint->NextSiblingElement("joint")) {
    const char* name = joint->Attribute("name");
    const TiXmlElement* parent = joint->FirstChildElement("parent");
    const TiXmlElement* child = joint->FirstChildElement("child");
    const char* parent_link = parent ? parent->Attribute("link") : nullptr;
    const char* child_link = child ? child->Attribute("link") : nullptr;
    if (!name || !parent_link || !child_link) continue;  // urdfdom names what is missing
    Edge edge{parent_link, name, joint->Row()};
    if (edge.parent == child_link)
      throw ModelError(where(edge.line, edge.joint) + "its parent and its child are the same link '" + edge.parent +
                       "' (the joints must make the links a tree)");
    const auto [it, inserted] = parent_of.emplace(child_link, edge);
    if (!inserted)
      throw ModelError(where(edge.line, edge.joint) + "link '" + std::string(child_link) +
                       "' is already the child of joint '" + it->second.joint +
                       "' (a link has one parent: the joints must make the links a tree)");
  }
  // Every chain of parents must end at a link that is no joint's child. Each link is walked once:
  // `state` is false for the links of the chain being walked, true for those whose chain ends.
  std::unordered_map<std::string, bool> state;
  std::vector<std::string> path;
  for (const auto& entry : parent_of) {
    path.clear();
    std::string at = entry.first;
    while (true) {
      if (const auto seen = state.find(at); seen != state.end()) {
        if (!seen->second) {
          const Edge& edge = parent_of.at(path.back());
          throw ModelError(where(edge.line, edge.joint) + "the joints form a loop through link '" + at +
                           "' (the joints must make the links a tree)");
        }
        break;
      }
      const auto it = parent_of.find(at);
      if (it == parent_of.end()) break;  // a root
      state.emplace(at, false);
      path.push_back(at);
      at = it->second.parent;
    }
    for (const std::string& link : path) state[link] = true;
  }
}

}  // namespace osprey::multibody::detail
