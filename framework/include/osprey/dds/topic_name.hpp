// DDS topic names of a deployment. Cyclone accepts only [A-Za-z0-9_/] in topic names, so a
// connection's topic is osprey/<graph>/<vehicle_id>/<node>/<port>, each part with every other
// character replaced by '_'. Several vehicles share one domain without crosstalk because the
// vehicle id is part of every name.
#pragma once

#include <string>
#include <string_view>

namespace osprey::dds {

/// `part` with every character outside [A-Za-z0-9_] replaced by '_' ("" becomes "_").
std::string topic_component(std::string_view part);

/// "osprey/<graph>/<vehicle_id>/<node>/<port>".
std::string connection_topic(std::string_view graph, std::string_view vehicle_id, std::string_view node,
                             std::string_view port);

/// The deployment's own topics: the heartbeats of process `process`
/// ("osprey/<graph>/<vehicle_id>/_link/<process>": one topic per process, so that DDS Security's
/// permissions say which process may send which heartbeat) and the mission commands of
/// `osprey mission resume` (".../_mission/command", reliable, keep last kMissionCommandDepth).
std::string link_topic(std::string_view graph, std::string_view vehicle_id, std::string_view process);
std::string mission_command_topic(std::string_view graph, std::string_view vehicle_id);
inline constexpr int kMissionCommandDepth = 8;

/// Whether Cyclone accepts `name` as a topic name.
bool valid_topic_name(std::string_view name);

}  // namespace osprey::dds
