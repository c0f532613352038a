// Per-connection DDS QoS as written in a graph's YAML (`qos:` of a connection). Plain data: this
// header does not include Cyclone; osprey/dds/entities.hpp turns it into a dds_qos_t.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "osprey/value.hpp"

namespace osprey::dds {

struct QosSpec {
  enum class Reliability { kReliable, kBestEffort };
  enum class Durability { kVolatile, kTransientLocal };

  Reliability reliability = Reliability::kReliable;
  /// KEEP_LAST depth (>= 1); 0 means KEEP_ALL.
  std::int32_t history_depth = 1;
  /// Maximum period between samples [s] that a writer offers / a reader requests; none: infinite.
  std::optional<double> deadline_s;
  /// How long a sample stays valid after it was written [s]; none: infinite.
  std::optional<double> lifespan_s;
  Durability durability = Durability::kVolatile;

  bool operator==(const QosSpec&) const = default;
};

/// Parses {reliability: reliable|best_effort, history: N|all, deadline: S, lifespan: S,
/// durability: volatile|transient_local}; absent keys keep `defaults`. Throws InputError with the
/// YAML location, the expected values and the nearest valid key.
QosSpec parse_qos(const Value& value, const QosSpec& defaults = {});

/// "reliable, keep_last 1, volatile, deadline 0.1 s, lifespan inf"
std::string to_string(const QosSpec& qos);

}  // namespace osprey::dds
