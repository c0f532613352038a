// Plugin family 'vision': detection and pose from images.
#pragma once

#include <stdexcept>

#include "osprey/component.hpp"
#include "osprey/messages/detection.hpp"

namespace osprey {

namespace msg {
struct CameraFrame;  // osprey/messages/camera.hpp (OpenCV): included only where images are handled
}  // namespace msg

/// Nodes of family 'vision' (detection and pose from images). They are Components; the family tags
/// them for tooling (`osprey plugins`, deploy checks) and fixes the conventions their ports follow,
/// which the message types in osprey/messages/ carry.
///
/// A vision plugin may also offer single-frame detection outside a graph (`osprey vision detect`,
/// tests, benchmarks): configure() it, then call detect() per frame. detect() is stateless across
/// calls as far as the result goes (no tracking); a node's step typically runs the same detection
/// and then tracks.
///
/// Version 2 added detect().
class Vision : public Component {
 public:
  static constexpr const char* kInterfaceName = "osprey.Vision";
  static constexpr std::uint32_t kInterfaceVersion = 2;
  static constexpr PluginFamily kFamily = PluginFamily::Vision;

  /// Detects the object in one frame. The plugin must be configured; status is kDetected or
  /// kNotFound, and world fields are not set. Throws std::logic_error when the plugin has no
  /// single-frame detection, osprey::InputError when the frame is unusable (e.g. empty image).
  msg::Detection detect(const msg::CameraFrame& frame) {
    if (state() == State::Created) throw std::logic_error("Vision::detect() before configure()");
    return DoDetect(frame);
  }

 protected:
  virtual msg::Detection DoDetect(const msg::CameraFrame& frame) {
    (void)frame;
    throw std::logic_error("this vision plugin has no single-frame detection (Vision::detect)");
  }
};

}  // namespace osprey
