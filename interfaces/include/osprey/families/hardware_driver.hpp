// Plugin family 'hardware_driver': sensors and actuators, real or simulated.
#pragma once

#include "osprey/component.hpp"

namespace osprey {

/// Nodes of family 'hardware_driver' (sensors and actuators, real or simulated). They are Components; the family tags them for tooling
/// (`osprey plugins`, deploy checks) and fixes the conventions their ports follow, which the
/// message types in osprey/messages/ carry.
class HardwareDriver : public Component {
 public:
  static constexpr const char* kInterfaceName = "osprey.HardwareDriver";
  static constexpr std::uint32_t kInterfaceVersion = 1;
  static constexpr PluginFamily kFamily = PluginFamily::HardwareDriver;
};

}  // namespace osprey
