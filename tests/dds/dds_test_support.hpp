// Helpers for the DDS tests: unique topic names (parallel ctest runs never share a topic),
// distinct domain ids per test file, and exact message comparison through the field lists.
#pragma once

#include <unistd.h>

#include <atomic>
#include <string>

#include "osprey/dds/topic_name.hpp"
#include "osprey/message.hpp"

namespace osprey::test {

/// Domain ids of the DDS tests; each test file takes its own.
inline constexpr std::uint32_t kDomainCodec = 101;
inline constexpr std::uint32_t kDomainQos = 102;
inline constexpr std::uint32_t kDomainPubSub = 103;
inline constexpr std::uint32_t kDomainConfig = 104;
inline constexpr std::uint32_t kDomainXcdr = 105;
inline constexpr std::uint32_t kDomainIntegration = 121;
inline constexpr std::uint32_t kDomainDeploy = 122;
inline constexpr std::uint32_t kDomainMissionSplit = 123;
inline constexpr std::uint32_t kDomainMissionFailsafe = 124;
inline constexpr std::uint32_t kDomainMissionNetns = 125;
inline constexpr std::uint32_t kDomainSecurity = 126;
inline constexpr std::uint32_t kDomainMissionSecure = 127;

/// "osprey_test/<pid>/<n>/<name>": unique per process and call (name sanitized for Cyclone).
/// A vehicle id of this test process: parallel runs share a domain without crosstalk.
inline std::string unique_vehicle(const std::string& name) { return name + "_" + std::to_string(::getpid()); }

inline std::string unique_topic(const std::string& name) {
  static std::atomic<int> counter{0};
  return "osprey_test/" + std::to_string(::getpid()) + "/" + std::to_string(counter++) + "/" +
         dds::topic_component(name);
}

/// Every field of a message, exactly (shortest round-trip decimal text of each number).
template <Message T>
std::string fields_text(const T& m) {
  std::string out = std::to_string(m.stamp);
  message_type<T>().csv_row(&m, out);
  return out;
}

}  // namespace osprey::test
