// Renders what a camera sees of an LED marker set: the forward model of the led_markers detector.
// Used by camera_synthetic (in a graph), by the tests (images with known poses) and the benchmark.
//
// Model, per exposure sample: every LED is a disc of the marker set's diameter; its image is a
// Gaussian spot at the LED centre projected with the full camera model (pinhole + distortion),
// sigma^2 = psf_sigma^2 + (projected radius)^2 / 4 (a disc's second moment), carrying the flux
// led_flux * exposure / z^2 * cos(view angle), only within the LED's view half-angle, in front of
// the camera and not hidden behind an occluder capsule (the arm's links). Reflections are mirror
// images of the LEDs in a plane of the object frame, dimmer and wider. Background lights are
// spheres in the camera frame. Motion blur: the spots of several samples across the exposure,
// each with its share of the flux. Then ambient level, shot and read noise, 8-bit saturation.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "osprey/geometry/lie.hpp"
#include "osprey/messages/camera.hpp"
#include "osprey/vision/marker_set.hpp"

namespace osprey::led_markers {

/// A capsule (segment a-b with a radius), camera frame: blocks the LEDs behind it.
struct Capsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

/// A light that is not a marker (a lamp, a window, another LED), camera frame.
struct BackgroundLight {
  Eigen::Vector3d position = Eigen::Vector3d(0, 0, 1);
  double radius_m = 0.005;
  /// Flux relative to an LED's at the same distance.
  double relative_flux = 1.0;
};

/// The scene at one instant of the exposure.
struct SceneSample {
  geometry::Pose object_in_camera;  ///< rotates object coordinates into camera coordinates
  std::vector<Capsule> occluders;
  std::vector<BackgroundLight> lights;
};

struct RenderOptions {
  double exposure_s = 0.002;
  /// Image flux of one LED seen face-on from 1 m, per second of exposure [DN px^2 / s].
  double led_flux = 2.0e6;
  /// Point-spread function (optics, focus) [px].
  double psf_sigma_px = 0.9;
  /// Ambient level [DN].
  double background = 12.0;
  /// Read noise [DN], and photo-electrons per DN for shot noise (0: none).
  double read_noise = 1.5;
  double electrons_per_dn = 4.0;
  /// Reflections: mirror plane in the object frame (n . x = d), flux factor (0: none), widening.
  Eigen::Vector3d reflection_normal = Eigen::Vector3d::UnitZ();
  double reflection_offset = 0.0;
  double reflection_gain = 0.0;
  double reflection_blur_px = 1.5;
};

/// Renders one 8-bit mono frame (CV_8UC1, camera.width x camera.height) from `samples` spread
/// evenly over the exposure (one sample: no motion blur). `rng` draws the noise.
cv::Mat render_frame(const MarkerSet& markers, const CameraModel& camera, const std::vector<SceneSample>& samples,
                     const RenderOptions& options, std::mt19937_64& rng);

/// Squared distance between segments p0-p1 and q0-q1.
double segment_distance_squared(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                                const Eigen::Vector3d& q1);

}  // namespace osprey::led_markers
