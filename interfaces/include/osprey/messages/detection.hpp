// Result of detecting a known object in a camera frame (vision family).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string_view>

#include "osprey/fields.hpp"
#include "osprey/time.hpp"

namespace osprey::msg {

/// What a vision node knows about its object in one frame.
enum class DetectionStatus : std::int32_t {
  kNotFound = 0,   ///< not in this frame, and no track (or a single-frame detect())
  kDetected = 1,   ///< measured in this frame
  kPredicted = 2,  ///< not measured in this frame; the track bridges the dropout
  kLost = 3,       ///< not measured for longer than the node's timeout: the track ended
};

/// Object pose in the camera frame (OpenCV axes: x right, y down, z forward) and, when the node
/// knows the camera's pose, in the world frame.
///
/// `stamp` is the frame's stamp (the middle of its exposure). Poses rotate object coordinates
/// into camera (world) coordinates; quaternions are (w, x, y, z) with w >= 0. Covariances are
/// of the error xi = (omega, nu): the true pose is (exp(hat(omega)) R, p + nu), omega and nu in
/// the axes of the frame the pose is given in (camera or world), ordered as DESIGN orders
/// tangent vectors. They are zero when `found` is false.
struct Detection {
  static constexpr std::string_view kTypeName = "osprey.msg.Detection";
  Time stamp = 0;
  DetectionStatus status = DetectionStatus::kNotFound;
  /// A pose is given (status kDetected or kPredicted).
  bool found = false;
  /// Whether the world pose below is valid (the vehicle pose was known at `stamp`).
  bool world_valid = false;
  Eigen::Vector3d position_camera = Eigen::Vector3d::Zero();
  Eigen::Vector4d orientation_camera = Eigen::Vector4d(1, 0, 0, 0);
  Eigen::Matrix<double, 6, 6> covariance_camera = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Vector3d position_world = Eigen::Vector3d::Zero();
  Eigen::Vector4d orientation_world = Eigen::Vector4d(1, 0, 0, 0);
  Eigen::Matrix<double, 6, 6> covariance_world = Eigen::Matrix<double, 6, 6>::Zero();
  /// RMS reprojection error of the LEDs used [px] (0 when not measured in this frame).
  double reprojection_error_px = 0.0;
  /// Markers (LEDs) matched and used for the pose.
  std::int32_t markers_used = 0;
  /// Candidate blobs found in the image (after the size and shape gates).
  std::int32_t blobs = 0;
  /// Time since the last measurement [s] (0 when measured in this frame).
  double age_s = 0.0;

  OSPREY_FIELDS(status, found, world_valid, position_camera, orientation_camera, covariance_camera, position_world,
                orientation_world, covariance_world, reprojection_error_px, markers_used, blobs, age_s)
};

/// "not_found", "detected", "predicted", "lost".
constexpr std::string_view detection_status_name(DetectionStatus s) {
  switch (s) {
    case DetectionStatus::kNotFound: return "not_found";
    case DetectionStatus::kDetected: return "detected";
    case DetectionStatus::kPredicted: return "predicted";
    case DetectionStatus::kLost: return "lost";
  }
  return "unknown";
}

}  // namespace osprey::msg
