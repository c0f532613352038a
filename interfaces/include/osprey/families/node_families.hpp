// Plugin families 'controller', 'estimator' and 'hardware_driver': node families that add nothing
// to Component but their tag.
//
// They are Components; the family tags them for tooling (`osprey plugins`, deploy checks) and fixes
// the conventions their ports follow, which the message types in osprey/messages/ carry. (The
// 'vision' family, osprey/families/vision.hpp, adds single-frame detection.)
#pragma once

#include "osprey/component.hpp"

namespace osprey {

/// Low-level tracking: references in, actuator commands out.
class Controller : public Component {
 public:
  static constexpr const char* kInterfaceName = "osprey.Controller";
  static constexpr std::uint32_t kInterfaceVersion = 1;
  static constexpr PluginFamily kFamily = PluginFamily::Controller;
};

/// State from sensors.
class Estimator : public Component {
 public:
  static constexpr const char* kInterfaceName = "osprey.Estimator";
  static constexpr std::uint32_t kInterfaceVersion = 1;
  static constexpr PluginFamily kFamily = PluginFamily::Estimator;
};

/// Sensors and actuators, real or simulated.
class HardwareDriver : public Component {
 public:
  static constexpr const char* kInterfaceName = "osprey.HardwareDriver";
  static constexpr std::uint32_t kInterfaceVersion = 1;
  static constexpr PluginFamily kFamily = PluginFamily::HardwareDriver;
};

}  // namespace osprey
