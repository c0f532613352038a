// Plugin family 'vision': detection and pose from images.
#pragma once

#include "osprey/component.hpp"

namespace osprey {

/// Nodes of family 'vision' (detection and pose from images). They are Components; the family tags them for tooling
/// (`osprey plugins`, deploy checks) and fixes the conventions their ports follow, which the
/// message types in osprey/messages/ carry.
class Vision : public Component {
 public:
  static constexpr const char* kInterfaceName = "osprey.Vision";
  static constexpr std::uint32_t kInterfaceVersion = 1;
  static constexpr PluginFamily kFamily = PluginFamily::Vision;
};

}  // namespace osprey
