// camera_synthetic: the vehicle-mounted camera in simulation. Renders the object's LEDs (marker
// set) as the camera sees them (osprey::vision: pinhole + distortion, exposure, motion blur,
// sensor noise, reflections, background lights, occlusion by the arm's links) at each step.
//
// Scene: the vehicle's base pose (input vehicle_pose, or vehicle_state: sim_mujoco's truth_state,
// whose body-fixed velocity is used as is) and the object's pose (input object_pose), each
// extrapolated at its latest velocity across the exposure for the motion blur; without a
// connection, the fixed poses of the parameters. The arm: with `model`
// set and joint states on joint_state, one capsule per link (from each moving body's origin to
// the next, the last to the gripper tip), radius arm_link_radius. Frame stamp: the step time,
// which is the middle of the exposure.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "osprey/core/yaml_document.hpp"
#include "osprey/families/node_families.hpp"
#include "osprey/geometry/lie.hpp"
#include "osprey/message_pool.hpp"
#include "osprey/messages/camera.hpp"
#include "osprey/messages/joint_state.hpp"
#include "osprey/messages/pose.hpp"
#include "osprey/messages/state.hpp"
#include "osprey/multibody/model.hpp"
#include "osprey/multibody/model_param.hpp"
#include "osprey/plugin.hpp"
#include "osprey/state_view.hpp"
#include "osprey/vision/led_renderer.hpp"
#include "osprey/vision/marker_set.hpp"

namespace osprey::camera_synthetic {
namespace {

namespace lm = osprey::led_markers;
namespace mb = osprey::multibody;
using geometry::Pose;

Pose pose_param(const Params& p, const char* position, const char* orientation) {
  const std::vector<double> x = p.get_doubles(position), q = p.get_doubles(orientation);
  const Eigen::Vector4d w(q[0], q[1], q[2], q[3]);
  if (std::abs(w.norm() - 1.0) > 1e-3)
    throw InputError(p.where(orientation),
                     std::string("parameter '") + orientation + "' must be a unit quaternion (w, x, y, z)");
  const Eigen::Vector4d u = w.normalized();
  return Pose{geometry::rotation_from_wxyz(u[0], u[1], u[2], u[3]), Eigen::Vector3d(x[0], x[1], x[2])};
}

/// A pose stream: the latest pose and the velocity between the last two, for extrapolation.
struct Track {
  bool valid = false;
  Time stamp = 0;
  Pose pose;
  Eigen::Vector3d omega = Eigen::Vector3d::Zero(), velocity = Eigen::Vector3d::Zero();  // world axes

  void add(const msg::Pose& m) {
    if (!m.position.allFinite() || !m.orientation.allFinite() || m.orientation.norm() < 0.5) return;
    if (valid && m.stamp <= stamp) return;
    const Eigen::Vector4d q = m.orientation.normalized();
    const Pose g{geometry::rotation_from_wxyz(q[0], q[1], q[2], q[3]), m.position};
    if (valid) {
      const double dt = to_seconds(m.stamp - stamp);
      omega = geometry::so3_log(g.R * pose.R.transpose()) / dt;
      velocity = (g.p - pose.p) / dt;
    }
    valid = true;
    stamp = m.stamp;
    pose = g;
  }
  /// A multibody state x = (p, quat wxyz, r, omega, nu, r_dot) with V = (omega, nu) body-fixed at
  /// the base link: the pose and its velocity in world axes, no differencing.
  void add(const msg::MultibodyState& m) {
    if (!m.valid || !is_flat_state_size(m.x.size()) || !m.x.allFinite()) return;
    if (valid && m.stamp <= stamp) return;
    const ConstStateView x(m.x);
    const Eigen::Vector4d q = x.quaternion();
    if (q.norm() < 0.5) return;
    const Eigen::Vector4d u = q.normalized();
    pose = Pose{geometry::rotation_from_wxyz(u[0], u[1], u[2], u[3]), x.position()};
    omega = pose.R * x.angular_velocity();
    velocity = pose.R * x.linear_velocity();
    valid = true;
    stamp = m.stamp;
  }
  Pose at(Time t) const {
    const double dt = to_seconds(t - stamp);
    return Pose{geometry::so3_exp(omega * dt) * pose.R, pose.p + velocity * dt};
  }
};

class CameraSynthetic final : public osprey::HardwareDriver {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "camera_synthetic";
    d.version = "1.0.0";
    d.description =
        "Simulated vehicle camera: renders the object's LED markers with distortion, exposure, motion blur, "
        "noise, reflections, background lights and arm occlusion";
    d.default_rate_hz = 30.0;
    d.params = {
        ParamSpec::path("camera").describe("camera calibration (OpenCV YAML, configs/cameras/)"),
        ParamSpec::path("markers").describe("marker-set YAML of the object (configs/markers/)"),
        ParamSpec::reals("camera_position", std::vector<double>{0.12, 0.0, -0.03})
            .length(3)
            .range(-10, 10)
            .describe("camera origin in the base link frame [m]"),
        ParamSpec::reals("camera_orientation", std::vector<double>{0.5, -0.5, 0.5, -0.5})
            .length(4)
            .range(-1, 1)
            .describe("quaternion (w, x, y, z): camera axes (x right, y down, z forward) into base link axes"),
        ParamSpec::reals("vehicle_position", std::vector<double>{-1.0, 0.0, 0.9})
            .length(3)
            .range(-1e4, 1e4)
            .describe("base link position when vehicle_pose is not connected [m]"),
        ParamSpec::reals("vehicle_orientation", std::vector<double>{1, 0, 0, 0})
            .length(4)
            .range(-1, 1)
            .describe("base link orientation (w, x, y, z) when vehicle_pose is not connected"),
        ParamSpec::reals("object_position", std::vector<double>{0.0, 0.0, 0.9})
            .length(3)
            .range(-1e4, 1e4)
            .describe("object position when object_pose is not connected [m]"),
        ParamSpec::reals("object_orientation", std::vector<double>{0, 0, 0, 1})
            .length(4)
            .range(-1, 1)
            .describe("object orientation (w, x, y, z) when object_pose is not connected; the default turns its LEDs "
                      "(+x) to face -x"),
        ParamSpec::real("exposure_s", 0.002).range(1e-6, 0.1).describe("exposure time [s]"),
        ParamSpec::integer("blur_samples", 5)
            .range(1, 64)
            .describe("scene samples across the exposure (1: no motion blur)"),
        ParamSpec::real("led_flux", 2.0e6)
            .range(0, 1e12)
            .describe("image flux of an LED face-on at 1 m per second of exposure [DN px^2/s]"),
        ParamSpec::real("psf_sigma_px", 0.9).range(0.05, 50).describe("optics blur [px]"),
        ParamSpec::real("background", 12.0).range(0, 255).describe("ambient level [DN]"),
        ParamSpec::real("read_noise", 1.5).range(0, 100).describe("read noise [DN]"),
        ParamSpec::real("electrons_per_dn", 4.0).range(0, 1e4).describe("shot noise: photo-electrons per DN (0: none)"),
        ParamSpec::real("reflection_gain", 0.0)
            .range(0, 1)
            .describe("flux of the LEDs' mirror images in the stand's top (0: none)"),
        ParamSpec::real("reflection_height", -0.12).range(-10, 10).describe("mirror plane z = this, object frame [m]"),
        ParamSpec::reals("lights", std::vector<double>{})
            .range(-1e4, 1e4)
            .describe("background lights: x, y, z world positions [m], three numbers per light"),
        ParamSpec::real("light_radius", 0.01).range(1e-4, 10).describe("radius of the background lights [m]"),
        ParamSpec::real("light_relative_flux", 1.0).range(0, 1e6).describe("their flux per area relative to an LED's"),
        ParamSpec::string("model", "").describe("model YAML (URDF + rotors) for the arm's occlusion; empty: no arm"),
        ParamSpec::real("arm_link_radius", 0.015).range(0, 1).describe("radius of the arm's link capsules [m]"),
    };
    d.reports = {
        {"frames", "frames rendered and published"},
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    osprey::yaml::check_calibration_file(p.get_string("camera"));
    camera_ = load_camera_model(p.get_string("camera"));
    markers_ = lm::load_marker_set(p.get_string("markers"));
    camera_in_base_ = pose_param(p, "camera_position", "camera_orientation");
    fixed_vehicle_ = pose_param(p, "vehicle_position", "vehicle_orientation");
    fixed_object_ = pose_param(p, "object_position", "object_orientation");
    options_.exposure_s = p.get_double("exposure_s");
    options_.led_flux = p.get_double("led_flux");
    options_.psf_sigma_px = p.get_double("psf_sigma_px");
    options_.background = p.get_double("background");
    options_.read_noise = p.get_double("read_noise");
    options_.electrons_per_dn = p.get_double("electrons_per_dn");
    options_.reflection_gain = p.get_double("reflection_gain");
    options_.reflection_offset = p.get_double("reflection_height");
    blur_samples_ = static_cast<int>(p.get_int("blur_samples"));
    const std::vector<double> lights = p.get_doubles("lights");
    if (lights.size() % 3 != 0)
      throw InputError(p.where("lights"), "parameter 'lights' has " + std::to_string(lights.size()) +
                                              " numbers; expected x, y, z for each light (a multiple of 3)");
    for (std::size_t i = 0; i < lights.size(); i += 3) lights_.emplace_back(lights[i], lights[i + 1], lights[i + 2]);
    light_radius_ = p.get_double("light_radius");
    light_flux_ = p.get_double("light_relative_flux");
    if (!p.get_string("model").empty()) {
      model_.emplace(mb::model_from_param(p));
      data_.emplace(model_->create_data());
      arm_radius_ = p.get_double("arm_link_radius");
    }
    rng_.seed(context().seed());
    msg::CameraFrame proto;
    proto.camera = camera_;
    proto.exposure_s = options_.exposure_s;
    pool_.emplace(proto);
  }

  void DoStep(Time t) override {
    while (auto m = vehicle_in_.take()) vehicle_.add(*m);
    while (auto m = vehicle_state_in_.take()) vehicle_.add(*m);
    while (auto m = object_in_.take()) object_.add(*m);
    while (auto m = joints_in_.take()) joints_ = m;
    const bool vehicle_connected = vehicle_in_.connected() || vehicle_state_in_.connected();
    if (vehicle_connected && !vehicle_.valid) return;  // no scene yet
    if (object_in_.connected() && !object_.valid) return;

    std::vector<lm::SceneSample> samples;
    for (int s = 0; s < blur_samples_; ++s) {
      const double offset = blur_samples_ == 1 ? 0.0 : (static_cast<double>(s) / (blur_samples_ - 1) - 0.5);
      const Time ts = t + from_seconds(offset * options_.exposure_s);
      const Pose vehicle = vehicle_connected ? vehicle_.at(ts) : fixed_vehicle_;
      const Pose object = object_in_.connected() ? object_.at(ts) : fixed_object_;
      const Pose world_to_camera = (vehicle * camera_in_base_).inverse();
      lm::SceneSample sample;
      sample.object_in_camera = world_to_camera * object;
      for (const Eigen::Vector3d& l : lights_)
        sample.lights.push_back(lm::BackgroundLight{world_to_camera * l, light_radius_, light_flux_});
      add_arm(vehicle, world_to_camera, sample.occluders);
      samples.push_back(std::move(sample));
    }
    auto frame = pool_->acquire();
    frame->stamp = t;
    frame->sequence = sequence_++;
    // A new image each frame: readers may still hold the previous one.
    frame->image = lm::render_frame(markers_, camera_, samples, options_, rng_);
    frame_out_.publish(std::shared_ptr<const msg::CameraFrame>(std::move(frame)));
  }

  void DoDeactivate() override { context().report("frames", Value::from_int(sequence_)); }

 private:
  void add_arm(const Pose& vehicle, const Pose& world_to_camera, std::vector<lm::Capsule>& out) {
    if (!model_ || !joints_ || joints_->position.size() != model_->num_joints()) return;
    model_->forward_kinematics(*data_, vehicle, joints_->position);
    const int bodies = model_->num_bodies();
    for (int b = 1; b < bodies; ++b) {
      const Eigen::Vector3d a = world_to_camera * data_->body_pose(b).p;
      const Eigen::Vector3d e = b + 1 < bodies ? world_to_camera * data_->body_pose(b + 1).p
                                               : world_to_camera * model_->frame_pose(*data_, model_->tip_frame_id()).p;
      out.push_back(lm::Capsule{a, e, arm_radius_});
    }
  }

  osprey::InputPort<osprey::msg::Pose> vehicle_in_{*this, "vehicle_pose", "base link pose in the world (ground truth)"};
  osprey::InputPort<osprey::msg::MultibodyState> vehicle_state_in_{
      *this, "vehicle_state",
      "instead of vehicle_pose: the base link's state (ground truth, e.g. sim_mujoco's truth_state)"};
  osprey::InputPort<osprey::msg::Pose> object_in_{*this, "object_pose",
                                                  "object body frame pose in the world (ground truth)"};
  osprey::InputPort<osprey::msg::JointState> joints_in_{*this, "joint_state",
                                                        "arm joint angles, for the arm's occlusion"};
  osprey::OutputPort<osprey::msg::CameraFrame> frame_out_{
      *this, "frame", "8-bit mono frames with the camera model; stamp = mid-exposure"};

  CameraModel camera_;
  lm::MarkerSet markers_;
  lm::RenderOptions options_;
  Pose camera_in_base_, fixed_vehicle_, fixed_object_;
  int blur_samples_ = 1;
  std::vector<Eigen::Vector3d> lights_;
  double light_radius_ = 0.01, light_flux_ = 1.0, arm_radius_ = 0.015;
  std::optional<mb::Model> model_;
  std::optional<mb::Data> data_;
  Track vehicle_, object_;
  std::shared_ptr<const msg::JointState> joints_;
  std::mt19937_64 rng_;
  std::optional<MessagePool<msg::CameraFrame>> pool_;
  std::int64_t sequence_ = 0;
};

}  // namespace
}  // namespace osprey::camera_synthetic

OSPREY_PLUGIN(osprey::camera_synthetic::CameraSynthetic)
