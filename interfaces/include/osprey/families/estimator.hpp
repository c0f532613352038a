// Plugin family 'estimator': state from sensors.
#pragma once

#include "osprey/component.hpp"

namespace osprey {

/// Nodes of family 'estimator' (state from sensors). They are Components; the family tags them for tooling
/// (`osprey plugins`, deploy checks) and fixes the conventions their ports follow, which the
/// message types in osprey/messages/ carry.
class Estimator : public Component {
 public:
  static constexpr const char* kInterfaceName = "osprey.Estimator";
  static constexpr std::uint32_t kInterfaceVersion = 1;
  static constexpr PluginFamily kFamily = PluginFamily::Estimator;
};

}  // namespace osprey
