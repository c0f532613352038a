// Helpers for the vision tests: the default camera and marker set, poses to view them from,
// rendering through osprey::vision, and the led_markers plugin created as the CLI creates it.
#pragma once

#include <cmath>
#include <filesystem>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/standalone_context.hpp"
#include "osprey/families/vision.hpp"
#include "osprey/geometry/lie.hpp"
#include "osprey/messages/camera.hpp"
#include "osprey/vision/led_renderer.hpp"
#include "osprey/vision/marker_set.hpp"

namespace osprey::test {

inline std::filesystem::path vision_source(const std::string& relative) {
  return std::filesystem::path(OSPREY_SOURCE_DIR) / relative;
}
inline std::filesystem::path default_camera_file() { return vision_source("configs/cameras/firefly_640x480.yaml"); }
inline std::filesystem::path default_markers_file() { return vision_source("configs/markers/paper_bottle.yaml"); }

/// The object facing the camera: object +x towards the camera, object z up (camera -y).
inline geometry::Matrix3 facing_camera() {
  geometry::Matrix3 R;
  R.col(0) = Eigen::Vector3d(0, 0, -1);
  R.col(1) = Eigen::Vector3d(1, 0, 0);
  R.col(2) = Eigen::Vector3d(0, -1, 0);
  return R;
}

inline geometry::Matrix3 axis_rotation(const Eigen::Vector3d& axis, double angle) {
  return geometry::so3_exp(axis.normalized() * angle);
}

/// A random view at range `d`: yaw within +-40 deg, pitch +-20, roll +-15 (object axes), the
/// pattern inside the image.
inline geometry::Pose random_view(double d, const CameraModel& cam, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double deg = std::numbers::pi / 180.0;
  geometry::Pose g;
  g.R = facing_camera() * axis_rotation(Eigen::Vector3d::UnitZ(), 40 * deg * u(rng)) *
        axis_rotation(Eigen::Vector3d::UnitY(), 20 * deg * u(rng)) *
        axis_rotation(Eigen::Vector3d::UnitX(), 15 * deg * u(rng));
  const double fx = cam.camera_matrix(0, 0), fy = cam.camera_matrix(1, 1);
  const double max_x = std::max(0.0, 0.6 * (0.5 * cam.width / fx * d - 0.16));
  const double max_y = std::max(0.0, 0.6 * (0.5 * cam.height / fy * d - 0.16));
  const double x = max_x * u(rng), y = max_y * u(rng);
  const double z = std::sqrt(std::max(0.01, d * d - x * x - y * y));
  g.p = Eigen::Vector3d(x, y, z);
  return g;
}

inline msg::CameraFrame make_frame(const cv::Mat& image, const CameraModel& cam, std::int64_t sequence = 0) {
  msg::CameraFrame f;
  f.stamp = sequence * 33'333'333;
  f.sequence = sequence;
  f.image = image;
  f.camera = cam;
  f.exposure_s = 0.002;
  return f;
}

/// The led_markers plugin, configured through the loader as `osprey vision detect` does.
class LedMarkersPlugin {
 public:
  LedMarkersPlugin() : loader_({::osprey::test::built_plugins()}), context_(loader_, "vision") {
    Value spec = Value::make_map();
    spec.set("plugin", Value::from_string("led_markers"));
    Value params = Value::make_map();
    params.set("markers", Value::from_string(default_markers_file().string()));
    spec.set("params", params);
    vision_ = context_.create<Vision>(spec);
  }
  Vision& operator*() { return *vision_; }
  Vision* operator->() { return vision_.get(); }

 private:
  PluginLoader loader_;
  StandaloneContext context_;
  PluginPtr<Vision> vision_;
};

inline double angle_deg(const geometry::Matrix3& a, const geometry::Matrix3& b) {
  return geometry::so3_angle(a.transpose() * b) * 180.0 / std::numbers::pi;
}

inline geometry::Matrix3 rotation_of(const Eigen::Vector4d& q) {
  return geometry::rotation_from_wxyz(q[0], q[1], q[2], q[3]);
}

}  // namespace osprey::test
