// Plugin family 'controller': low-level tracking: references in, actuator commands out.
#pragma once

#include "osprey/component.hpp"

namespace osprey {

/// Nodes of family 'controller' (low-level tracking: references in, actuator commands out). They are Components; the family tags them for tooling
/// (`osprey plugins`, deploy checks) and fixes the conventions their ports follow, which the
/// message types in osprey/messages/ carry.
class Controller : public Component {
 public:
  static constexpr const char* kInterfaceName = "osprey.Controller";
  static constexpr std::uint32_t kInterfaceVersion = 1;
  static constexpr PluginFamily kFamily = PluginFamily::Controller;
};

}  // namespace osprey
