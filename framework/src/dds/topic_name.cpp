#include "osprey/dds/topic_name.hpp"

#include <algorithm>
#include <cctype>

namespace osprey::dds {
namespace {
bool allowed(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }
}  // namespace

std::string topic_component(std::string_view part) {
  if (part.empty()) return "_";
  std::string out(part);
  std::replace_if(
      out.begin(), out.end(), [](char c) { return !allowed(c); }, '_');
  return out;
}

std::string connection_topic(std::string_view graph, std::string_view vehicle_id, std::string_view node,
                             std::string_view port) {
  return "osprey/" + topic_component(graph) + "/" + topic_component(vehicle_id) + "/" + topic_component(node) + "/" +
         topic_component(port);
}

std::string link_topic(std::string_view graph, std::string_view vehicle_id, std::string_view process) {
  return connection_topic(graph, vehicle_id, "_link", process);
}

std::string mission_command_topic(std::string_view graph, std::string_view vehicle_id) {
  return connection_topic(graph, vehicle_id, "_mission", "command");
}

bool valid_topic_name(std::string_view name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char c) { return allowed(c) || c == '/'; });
}

}  // namespace osprey::dds
