// The marker-set file: LEDs of an object in its body frame, and the object's grasp point.
// Shared by the led_markers detector, the camera_synthetic renderer and the tests (docs/vision.md).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "osprey/geometry/lie.hpp"

namespace osprey::led_markers {

/// One LED: a small emitting disc facing `normal`.
struct Led {
  std::string name;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< object frame [m]
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();   ///< unit, object frame
};

struct MarkerSet {
  std::string name;
  std::filesystem::path file;
  std::vector<Led> leds;
  /// Diameter of an LED's emitting disc [m].
  double led_diameter_m = 0.005;
  /// An LED is visible within this angle of its normal [rad].
  double view_half_angle_rad = 1.3;
  /// The grasp point: pose of the grasp frame in the object frame.
  geometry::Pose grasp;

  /// Smallest distance between two LEDs [m].
  double min_separation() const;
  /// Largest distance of an LED from the LEDs' centroid [m].
  double radius() const;
};

/// Reads and checks a marker-set YAML file (format in docs/vision.md). Throws InputError naming
/// the file, line and column and the field on anything missing or wrong, in particular fewer than
/// four LEDs (PnP needs four), coincident LEDs, or LEDs all on one line.
MarkerSet load_marker_set(const std::filesystem::path& file);

}  // namespace osprey::led_markers
