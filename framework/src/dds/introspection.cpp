#include "osprey/dds/introspection.hpp"

#include <algorithm>
#include <cstring>
#include <map>
#include <thread>

#include "osprey/dds/codec.hpp"
#include "osprey/dds/error.hpp"

namespace osprey::dds {
namespace {

std::string hex(const dds_guid_t& guid) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (unsigned char b : guid.v) {
    out += digits[b >> 4];
    out += digits[b & 15];
  }
  return out;
}

std::string osprey_type_of(const std::string& dds_type) {
  std::string name;
  for (std::size_t i = 0; i < dds_type.size(); ++i) {
    if (dds_type.compare(i, 2, "::") == 0) {
      name += '.';
      ++i;
    } else {
      name += dds_type[i];
    }
  }
  return find_codec(name) ? name : std::string();
}

/// Reads every live endpoint of a builtin topic into `topics`.
void collect(const Participant& participant, dds_entity_t builtin, bool writers, const dds_guid_t& own,
             std::map<std::string, TopicInfo>& topics) {
  const dds_entity_t reader =
      check(dds_create_reader(participant.handle(), builtin, nullptr, nullptr), "dds_create_reader(builtin topic)");
  constexpr std::size_t kBatch = 64;
  int n = 0;
  do {
    void* samples[kBatch] = {};
    dds_sample_info_t infos[kBatch];
    n = dds_take_mask(reader, samples, infos, kBatch, kBatch,
                      DDS_ANY_SAMPLE_STATE | DDS_ANY_VIEW_STATE | DDS_ALIVE_INSTANCE_STATE);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
      if (std::memcmp(e->participant_key.v, own.v, sizeof own.v) == 0) continue;
      const std::string name = e->topic_name ? e->topic_name : "";
      if (name.rfind("DCPS", 0) == 0) continue;  // builtin topics themselves
      TopicInfo& t = topics[name];
      t.name = name;
      t.dds_type = e->type_name ? e->type_name : "";
      t.message_type = osprey_type_of(t.dds_type);
      (writers ? t.writers : t.readers).push_back(EndpointInfo{hex(e->participant_key), to_qos_spec(e->qos)});
    }
    if (n > 0) dds_return_loan(reader, samples, n);
  } while (n == static_cast<int>(kBatch));
  dds_delete(reader);
  check(n, "dds_take(builtin topic)");
}

}  // namespace

std::vector<TopicInfo> discover_topics(const Participant& participant, std::chrono::nanoseconds discovery_time) {
  // Builtin readers see what was discovered before they were created, so waiting first is enough.
  std::this_thread::sleep_for(discovery_time);
  dds_guid_t own;
  check(dds_get_guid(participant.handle(), &own), "dds_get_guid");
  std::map<std::string, TopicInfo> topics;
  collect(participant, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, true, own, topics);
  collect(participant, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, false, own, topics);
  std::vector<TopicInfo> out;
  for (auto& [name, t] : topics) out.push_back(std::move(t));
  return out;
}

}  // namespace osprey::dds
