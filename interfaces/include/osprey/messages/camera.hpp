// Camera frames and the camera model they carry (vision family, hardware_driver cameras).
//
// The one SDK header that uses OpenCV: a frame's image is a cv::Mat (DESIGN: vision's image type).
// Include it only where images are handled; the family header osprey/families/vision.hpp only
// forward-declares CameraFrame, so the host and other plugins compile without OpenCV.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>
#include <string_view>

#include "osprey/time.hpp"
#include "osprey/value.hpp"

namespace osprey {

/// Pinhole camera with OpenCV's distortion model (k1, k2, p1, p2[, k3[, k4, k5, k6]]), as
/// cv::calibrateCamera estimates it. Pixel coordinates: origin at the centre of the top-left
/// pixel, u to the right, v down; the camera frame is OpenCV's (x right, y down, z forward).
struct CameraModel {
  int width = 0;
  int height = 0;
  /// K = [fx 0 cx; 0 fy cy; 0 0 1] [px].
  Eigen::Matrix3d camera_matrix = Eigen::Matrix3d::Identity();
  /// Distortion coefficients in OpenCV's order; empty or all zero: none.
  Eigen::VectorXd distortion;

  cv::Matx33d cv_camera_matrix() const {
    cv::Matx33d k;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) k(r, c) = camera_matrix(r, c);
    return k;
  }
  cv::Mat cv_distortion() const {
    cv::Mat d(1, static_cast<int>(distortion.size()), CV_64F);
    for (Eigen::Index i = 0; i < distortion.size(); ++i) d.at<double>(0, static_cast<int>(i)) = distortion[i];
    return d;
  }
};

/// Reads a calibration in the YAML (or XML) format OpenCV's calibration sample writes:
/// `image_width`, `image_height` (integers), `camera_matrix` (3x3 !!opencv-matrix) and
/// `distortion_coefficients` (4, 5, 8, 12 or 14 values, !!opencv-matrix). Other keys are ignored.
/// Throws InputError naming the file and the field that is missing or wrong.
inline CameraModel load_camera_model(const std::filesystem::path& file) {
  const std::string name = file.string();
  if (!std::filesystem::is_regular_file(file)) throw InputError(name + ": camera calibration file not found");
  cv::FileStorage fs;
  try {
    if (!fs.open(name, cv::FileStorage::READ))
      throw InputError(name + ": cannot read the camera calibration (expected OpenCV YAML, e.g. '%YAML:1.0')");
  } catch (const cv::Exception& e) {
    throw InputError(name + ": not a valid OpenCV calibration file (" + e.err + ")");
  } catch (const std::length_error&) {
    // OpenCV 4.6's YAML reader builds a key of negative length from a key that begins with ':'
    // after a space (`   :cols: 3`). osprey::yaml::check_calibration_file refuses that first,
    // naming the line; a caller that skipped it still gets an input error, not the bare exception.
    throw InputError(name +
                     ": not a valid OpenCV calibration file (OpenCV's reader failed on a key; does one begin "
                     "with ':'?)");
  }
  // fs[field] asserts (cv::Exception) on a document that is not a map (found by fuzz/targets/camera.cpp).
  if (!fs.root().isMap())
    throw InputError(name +
                     ": a camera calibration must be a map with fields image_width, image_height, "
                     "camera_matrix, distortion_coefficients");
  auto node = [&](const char* field) {
    cv::FileNode n = fs[field];
    if (n.empty() || n.isNone())
      throw InputError(name + ": field '" + field +
                       "' is missing (expected OpenCV calibration fields image_width, image_height, camera_matrix, "
                       "distortion_coefficients)");
    return n;
  };
  auto integer = [&](const char* field) {
    cv::FileNode n = node(field);
    if (!n.isInt()) throw InputError(name + ": field '" + field + "' must be an integer");
    const int v = static_cast<int>(n);
    if (v <= 0 || v > 100000)
      throw InputError(name + ": field '" + field + "' must be a positive image size in pixels");
    return v;
  };
  auto matrix = [&](const char* field) {
    // The shape is checked before OpenCV allocates rows x cols (a mangled 'cols' asked for 48 GB:
    // fuzz/targets/camera.cpp); the matrices read here are at most 16 x 16.
    const cv::FileNode n = node(field);
    const auto dimension = [&](const char* key) { return n[key].isInt() ? static_cast<int>(n[key]) : 0; };
    if (!n.isMap() || dimension("rows") < 1 || dimension("rows") > 16 || dimension("cols") < 1 ||
        dimension("cols") > 16 || !n["data"].isSeq() ||
        n["data"].size() != static_cast<std::size_t>(dimension("rows") * dimension("cols")))
      throw InputError(name + ": field '" + field +
                       "' is not an !!opencv-matrix with rows and cols (1 to 16), dt and rows x cols data values");
    cv::Mat m;
    try {
      n >> m;
    } catch (const cv::Exception& e) {
      throw InputError(name + ": field '" + field + "' is not an !!opencv-matrix (" + e.err + ")");
    }
    if (m.empty())
      throw InputError(name + ": field '" + field + "' is not an !!opencv-matrix with rows, cols, dt, data");
    m.convertTo(m, CV_64F);
    return m;
  };
  CameraModel model;
  model.width = integer("image_width");
  model.height = integer("image_height");
  const cv::Mat k = matrix("camera_matrix");
  if (k.rows != 3 || k.cols != 3) throw InputError(name + ": field 'camera_matrix' must be 3x3");
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) model.camera_matrix(r, c) = k.at<double>(r, c);
  const Eigen::Matrix3d& K = model.camera_matrix;
  if (!K.allFinite() || !(K(0, 0) > 0) || !(K(1, 1) > 0) || K(1, 0) != 0 || K(2, 0) != 0 || K(2, 1) != 0 ||
      K(2, 2) != 1)
    throw InputError(name + ": field 'camera_matrix' must be [fx s cx; 0 fy cy; 0 0 1] with fx, fy > 0");
  const cv::Mat d = matrix("distortion_coefficients");
  const int n = static_cast<int>(d.total());
  if ((d.rows != 1 && d.cols != 1) || (n != 4 && n != 5 && n != 8 && n != 12 && n != 14))
    throw InputError(name + ": field 'distortion_coefficients' must be a vector of 4, 5, 8, 12 or 14 values, has " +
                     std::to_string(n));
  model.distortion.resize(n);
  for (int i = 0; i < n; ++i) model.distortion[i] = d.at<double>(i);
  if (!model.distortion.allFinite()) throw InputError(name + ": field 'distortion_coefficients' must be finite");
  return model;
}

namespace msg {

/// One camera image with the model it was taken with.
///
/// `stamp` is the middle of the exposure on the executor's clock (the time the image shows; a
/// motion-blurred blob's centroid is the point's position at that time). The image is not
/// recorded to CSV nor carried by the field list (the recorder logs the metadata only).
struct CameraFrame {
  static constexpr std::string_view kTypeName = "osprey.msg.CameraFrame";
  Time stamp = 0;
  /// Frame counter of the camera, from 0.
  std::int64_t sequence = 0;
  /// CV_8UC1 (mono) or CV_8UC3 (BGR); shared, never modified after publication.
  cv::Mat image;
  /// The calibration of the camera that took it; width and height equal the image's.
  CameraModel camera;
  /// Exposure time [s] (0: unknown).
  double exposure_s = 0.0;

  template <class Self, class V>
  static void fields(Self& m, V&& v) {
    v("sequence", m.sequence);
    v("width", m.camera.width);
    v("height", m.camera.height);
    v("camera_matrix", m.camera.camera_matrix);
    v("distortion", m.camera.distortion);
    v("exposure_s", m.exposure_s);
  }
};

}  // namespace msg
}  // namespace osprey
