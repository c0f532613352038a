// What runs on a DDS domain, from Cyclone's builtin topics DCPSPublication and DCPSSubscription
// (`osprey topics`, `osprey echo`).
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "osprey/dds/entities.hpp"
#include "osprey/dds/qos_spec.hpp"

namespace osprey::dds {

struct EndpointInfo {
  std::string participant;  ///< the participant's GUID, hex
  QosSpec qos;
};

struct TopicInfo {
  std::string name;
  std::string dds_type;      ///< e.g. "osprey::msg::Pose"
  std::string message_type;  ///< osprey's name ("osprey.msg.Pose"), empty if not an osprey type
  std::vector<EndpointInfo> writers;
  std::vector<EndpointInfo> readers;
};

/// Every topic with a live writer or reader on the participant's domain, other than the
/// participant's own, sorted by name. Waits `discovery_time` first so that remote endpoints are
/// discovered.
std::vector<TopicInfo> discover_topics(const Participant& participant, std::chrono::nanoseconds discovery_time);

}  // namespace osprey::dds
