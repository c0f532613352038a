// Liveliness message between the processes of one deployment (IDL: interfaces/idl/osprey/heartbeat.idl).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "osprey/fields.hpp"
#include "osprey/time.hpp"

namespace osprey::dds {

/// Sent periodically by every process of a deployment, both ways (vehicle <-> ground).
struct Heartbeat {
  static constexpr std::string_view kTypeName = "osprey.msg.Heartbeat";
  static constexpr std::int32_t kNormal = 0;
  static constexpr std::int32_t kHold = 1;  ///< the sender holds on board (failsafe)
  Time stamp = 0;
  std::string process;      ///< the deploy process that sent it
  std::uint64_t count = 0;  ///< increments with every heartbeat of one sender
  std::int32_t mode = kNormal;
  /// The system clock (CLOCK_REALTIME, ns since 1970) at the sender's executor time 0: a process
  /// that adopts the deployment's clock (`deploy: {clock: PROCESS}`) starts its clock there.
  std::int64_t epoch = 0;

  OSPREY_FIELDS(process, count, mode, epoch)
};

}  // namespace osprey::dds
