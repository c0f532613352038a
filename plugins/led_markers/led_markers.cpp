// led_markers: the object's pose from the LEDs on it (paper §IV: "objects are engineered with LED
// markers corresponding to known features", seen by the on-board monocular camera).
//
// Per frame: bright blobs (blob_detector.hpp), undistorted with the frame's camera model; which
// blob is which LED and the pose (pattern_pose.hpp); the reprojection-error gate; the covariance
// from the PnP Jacobian. In a graph the node then tracks the pose (pose_tracker.hpp) in the world
// frame, g_wo = g_wb g_bc g_co with the vehicle's base pose g_wb (input vehicle_pose, or the pose
// part of vehicle_state, e.g. mocap_ekf's estimate; interpolated to the frame's stamp) and the
// camera's extrinsics g_bc (parameters); without a vehicle pose it tracks in the camera frame.
// Vision::detect() runs the single-frame part only.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <deque>
#include <memory>
#include <opencv2/calib3d.hpp>
#include <optional>
#include <string>
#include <vector>

#include "blob_detector.hpp"
#include "osprey/families/vision.hpp"
#include "osprey/geometry/lie.hpp"
#include "osprey/messages/camera.hpp"
#include "osprey/messages/detection.hpp"
#include "osprey/messages/pose.hpp"
#include "osprey/messages/state.hpp"
#include "osprey/plugin.hpp"
#include "osprey/state_view.hpp"
#include "osprey/vision/marker_set.hpp"
#include "pattern_pose.hpp"
#include "pose_tracker.hpp"

namespace osprey::led_markers {
namespace {

using geometry::Pose;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

Eigen::Vector4d quaternion(const Eigen::Matrix3d& R) {
  Eigen::Vector4d q = geometry::wxyz_from_rotation(R);
  if (q[0] < 0) q = -q;
  return q;
}

/// Covariance of (omega, nu) re-expressed in axes rotated by R.
Matrix6 rotate_covariance(const Matrix6& C, const Eigen::Matrix3d& R) {
  Matrix6 T = Matrix6::Zero();
  T.topLeftCorner<3, 3>() = R;
  T.bottomRightCorner<3, 3>() = R;
  return T * C * T.transpose();
}

Pose interpolate(const Pose& a, const Pose& b, double s) {
  Pose g;
  g.R = geometry::so3_exp(s * geometry::so3_log(b.R * a.R.transpose())) * a.R;
  g.p = (1 - s) * a.p + s * b.p;
  return g;
}

class LedMarkers final : public osprey::Vision {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "led_markers";
    d.version = "1.0.0";
    d.description =
        "Pose of an object with LED markers from camera frames: blobs, correspondence to the marker set, PnP with "
        "reprojection gating and covariance, constant-velocity SE(3) tracking; camera and world frame";
    d.default_rate_hz = 60.0;
    d.params = {
        ParamSpec::path("markers").describe(
            "marker-set YAML file (docs/vision.md): LED positions in the object frame, grasp point"),
        ParamSpec::reals("camera_position", std::vector<double>{0.12, 0.0, -0.03})
            .length(3)
            .range(-10, 10)
            .describe("camera origin in the vehicle's base link frame [m]"),
        ParamSpec::reals("camera_orientation", std::vector<double>{0.5, -0.5, 0.5, -0.5})
            .length(4)
            .range(-1, 1)
            .describe("unit quaternion (w, x, y, z) rotating camera coordinates (x right, y down, z forward) into base "
                      "link coordinates; the default looks along the base's +x"),
        ParamSpec::integer("threshold", 40).range(1, 254).describe("blob threshold [DN, 8-bit]"),
        ParamSpec::integer("min_blob_area", 2).range(1, 1e6).describe("smallest blob [px]"),
        ParamSpec::integer("max_blob_area", 1500).range(1, 1e7).describe("largest blob [px]"),
        ParamSpec::real("max_elongation", 6.0)
            .range(1, 100)
            .describe("largest ratio of a blob's principal axes (motion blur elongates blobs)"),
        ParamSpec::real("min_fill", 0.25).range(0, 1).describe("smallest blob area / bounding-box area"),
        ParamSpec::integer("max_blobs", 12).range(4, 40).describe("brightest blobs considered"),
        ParamSpec::real("affine_tolerance", 0.4)
            .range(0.01, 1)
            .describe("correspondence hypotheses: vote radius as a fraction of the pattern's image radius"),
        ParamSpec::real("match_radius_px", 3.0).range(0.1, 100).describe("an LED projects this close to its blob [px]"),
        ParamSpec::real("max_reprojection_error_px", 1.0).range(0.01, 100).describe("RMS reprojection gate [px]"),
        ParamSpec::integer("max_missing_markers", 1)
            .range(0, 100)
            .describe("LEDs a pose predicts visible without a blob (occlusion) that still allow it"),
        ParamSpec::integer("min_markers", 4).range(4, 100).describe("fewest LEDs for a pose"),
        ParamSpec::integer("max_hypotheses", 20)
            .range(1, 1000)
            .describe("correspondence hypotheses verified per frame"),
        ParamSpec::real("pixel_noise_px", 0.1)
            .range(1e-4, 10)
            .describe("floor of the centroid noise in the covariance [px]"),
        ParamSpec::string("pnp_method", "sqpnp")
            .one_of({"sqpnp", "epnp", "ippe", "iterative"})
            .describe(
                "initial PnP of a hypothesis (cv::solvePnP); Levenberg-Marquardt refines it. ippe needs coplanar LEDs"),
        ParamSpec::real("angular_acceleration_std", 2.0).range(1e-6, 1e4).describe("tracker process noise [rad/s^2]"),
        ParamSpec::real("linear_acceleration_std", 2.0).range(1e-6, 1e4).describe("tracker process noise [m/s^2]"),
        ParamSpec::real("gate_chi2", 22.46)
            .range(0.1, 1e6)
            .describe("tracker outlier gate on the squared Mahalanobis distance (6 dof)"),
        ParamSpec::integer("reacquire_after", 3)
            .range(1, 1000)
            .describe("rejected measurements in a row that restart the track"),
        ParamSpec::real("lost_timeout_s", 0.5)
            .range(0.0, 60)
            .describe("the track is lost after this long without a measurement [s]"),
        ParamSpec::real("vehicle_pose_max_age_s", 0.1)
            .range(0.0, 10)
            .describe("a vehicle pose this much older than a frame still places it in the world [s]"),
    };
    d.reports = {
        {"frames", "frames processed"},
        {"detected", "frames with a pose from detection"},
        {"predicted", "frames with a pose from prediction only"},
        {"not_found", "frames without the pattern"},
        {"ambiguous", "frames whose pattern match was ambiguous"},
        {"lost_events", "times the track was lost"},
        {"rejected_measurements", "poses rejected by the tracker"},
        {"track_restarts", "times the track restarted"},
        {"frames_without_vehicle_pose", "frames that came before any vehicle pose"},
        {"bad_frames", "frames that were malformed"},
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    markers_ = load_marker_set(p.get_string("markers"));
    const std::vector<double> cp = p.get_doubles("camera_position"), cq = p.get_doubles("camera_orientation");
    const Eigen::Vector4d q(cq[0], cq[1], cq[2], cq[3]);
    if (std::abs(q.norm() - 1.0) > 1e-3)
      throw osprey::InputError(p.where("camera_orientation"),
                               "parameter 'camera_orientation' must be a unit quaternion (w, x, y, z)");
    const Eigen::Vector4d u = q.normalized();
    camera_in_base_.R = geometry::rotation_from_wxyz(u[0], u[1], u[2], u[3]);
    camera_in_base_.p = Eigen::Vector3d(cp[0], cp[1], cp[2]);

    blob_options_.threshold = static_cast<int>(p.get_int("threshold"));
    blob_options_.min_area = static_cast<int>(p.get_int("min_blob_area"));
    blob_options_.max_area = static_cast<int>(p.get_int("max_blob_area"));
    blob_options_.max_elongation = p.get_double("max_elongation");
    blob_options_.min_fill = p.get_double("min_fill");
    blob_options_.max_blobs = static_cast<int>(p.get_int("max_blobs"));
    if (blob_options_.min_area > blob_options_.max_area)
      throw osprey::InputError(p.where("min_blob_area"), "parameter 'min_blob_area' exceeds 'max_blob_area'");

    PoseOptions po;
    po.affine_tolerance = p.get_double("affine_tolerance");
    po.match_radius_px = p.get_double("match_radius_px");
    po.max_reprojection_error_px = p.get_double("max_reprojection_error_px");
    po.min_markers = static_cast<int>(p.get_int("min_markers"));
    po.max_missing_markers = static_cast<int>(p.get_int("max_missing_markers"));
    po.max_candidates = static_cast<int>(p.get_int("max_hypotheses"));
    po.pixel_noise_px = p.get_double("pixel_noise_px");
    const std::string& method = p.get_string("pnp_method");
    po.method = method == "epnp"        ? PnpMethod::kEpnp
                : method == "ippe"      ? PnpMethod::kIppe
                : method == "iterative" ? PnpMethod::kIterative
                                        : PnpMethod::kSqpnp;
    if (po.min_markers > static_cast<int>(markers_.leds.size()))
      throw osprey::InputError(p.where("min_markers"), "parameter 'min_markers' = " + std::to_string(po.min_markers) +
                                                           " exceeds the " + std::to_string(markers_.leds.size()) +
                                                           " LEDs of " + markers_.file.string());
    solver_.emplace(markers_, po);
    if (po.method == PnpMethod::kIppe && !solver_->coplanar())
      throw osprey::InputError(p.where("pnp_method"), "parameter 'pnp_method' = 'ippe' needs coplanar LEDs; " +
                                                          markers_.file.string() +
                                                          " has LEDs off one plane (use 'sqpnp')");

    TrackerOptions to;
    to.angular_acceleration_std = p.get_double("angular_acceleration_std");
    to.linear_acceleration_std = p.get_double("linear_acceleration_std");
    to.gate_chi2 = p.get_double("gate_chi2");
    to.reacquire_after = static_cast<int>(p.get_int("reacquire_after"));
    to.lost_timeout_s = p.get_double("lost_timeout_s");
    tracker_ = PoseTracker(to);
    vehicle_max_age_ = osprey::from_seconds(p.get_double("vehicle_pose_max_age_s"));
  }

  osprey::msg::Detection DoDetect(const osprey::msg::CameraFrame& frame) override {
    const cv::Mat& image = frame.image;
    if (image.empty())
      throw osprey::InputError("camera frame " + std::to_string(frame.sequence) + ": the image is empty");
    if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3 && image.channels() != 4))
      throw osprey::InputError("camera frame " + std::to_string(frame.sequence) +
                               ": expected an 8-bit mono or BGR image");
    const CameraModel& cam = frame.camera;
    if (cam.width <= 0 || cam.height <= 0)
      throw osprey::InputError("camera frame " + std::to_string(frame.sequence) +
                               ": the frame carries no camera model");
    if (cam.width != image.cols || cam.height != image.rows)
      throw osprey::InputError("camera frame " + std::to_string(frame.sequence) + ": the image is " +
                               std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                               " but the calibration is for " + std::to_string(cam.width) + "x" +
                               std::to_string(cam.height));
    osprey::msg::Detection d;
    d.stamp = frame.stamp;
    detect_blobs(image, blob_options_, blob_ws_, blobs_);
    d.blobs = static_cast<std::int32_t>(blobs_.size());
    pixels_.clear();
    if (!blobs_.empty()) {
      distorted_.clear();
      for (const Blob& b : blobs_) distorted_.emplace_back(b.u, b.v);
      const cv::Matx33d K = cam.cv_camera_matrix();
      if (cam.distortion.size() > 0 && cam.distortion.cwiseAbs().maxCoeff() > 0) {
        cv::undistortPoints(distorted_, undistorted_, K, cam.cv_distortion(), cv::noArray(), K);
      } else {
        undistorted_ = distorted_;
      }
      for (const cv::Point2d& q : undistorted_) pixels_.emplace_back(q.x, q.y);
    }
    const PoseResult r = solver_->solve(pixels_, cam.camera_matrix, cam.width, cam.height);
    last_ambiguous_ = r.ambiguous;
    if (!r.found) return d;
    d.status = osprey::msg::DetectionStatus::kDetected;
    d.found = true;
    d.position_camera = r.pose.p;
    d.orientation_camera = quaternion(r.pose.R);
    d.covariance_camera = r.covariance;
    d.reprojection_error_px = r.rms_px;
    d.markers_used = r.markers_used;
    return d;
  }

  void DoStep(osprey::Time) override {
    while (auto v = vehicle_.take()) add_vehicle_pose(v->stamp, v->position, v->orientation);
    while (auto s = vehicle_state_.take()) {
      if (!s->valid || !osprey::is_flat_state_size(s->x.size())) continue;
      const osprey::ConstStateView x(s->x);
      add_vehicle_pose(s->stamp, x.position(), x.quaternion());
    }
    while (auto f = frame_.take()) process(*f);
  }

  void DoDeactivate() override {
    auto report = [&](const char* key, std::int64_t value) { context().report(key, osprey::Value::from_int(value)); };
    report("frames", frames_);
    report("detected", detected_);
    report("predicted", predicted_);
    report("not_found", not_found_);
    report("ambiguous", ambiguous_);
    report("lost_events", lost_events_);
    report("rejected_measurements", rejected_);
    report("track_restarts", restarts_);
    report("frames_without_vehicle_pose", no_vehicle_);
    report("bad_frames", bad_frames_);
  }

 private:
  void add_vehicle_pose(osprey::Time stamp, const Eigen::Vector3d& position, const Eigen::Vector4d& orientation) {
    if (!position.allFinite() || !orientation.allFinite() || std::abs(orientation.norm() - 1.0) > 1e-3) return;
    if (!vehicle_poses_.empty() && stamp <= vehicle_poses_.back().first) return;
    const Eigen::Vector4d q = orientation.normalized();
    vehicle_poses_.emplace_back(stamp, Pose{geometry::rotation_from_wxyz(q[0], q[1], q[2], q[3]), position});
    if (vehicle_poses_.size() > 256) vehicle_poses_.pop_front();
  }

  std::optional<Pose> vehicle_at(osprey::Time t) const {
    if (vehicle_poses_.empty()) return std::nullopt;
    if (t >= vehicle_poses_.back().first) {
      if (t - vehicle_poses_.back().first > vehicle_max_age_) return std::nullopt;
      return vehicle_poses_.back().second;
    }
    if (t < vehicle_poses_.front().first) return std::nullopt;
    for (std::size_t i = vehicle_poses_.size() - 1; i > 0; --i) {
      const auto& [t0, g0] = vehicle_poses_[i - 1];
      const auto& [t1, g1] = vehicle_poses_[i];
      if (t >= t0 && t <= t1) return interpolate(g0, g1, static_cast<double>(t - t0) / static_cast<double>(t1 - t0));
    }
    return std::nullopt;
  }

  void process(const osprey::msg::CameraFrame& frame) {
    ++frames_;
    osprey::msg::Detection d;
    try {
      d = DoDetect(frame);
    } catch (const osprey::InputError& e) {
      if (bad_frames_++ == 0) log().warn(std::string("ignoring a camera frame: ") + e.what());
      return;
    }
    if (last_ambiguous_) ++ambiguous_;
    const osprey::Time t = frame.stamp;
    const bool world_mode = vehicle_.connected() || vehicle_state_.connected();
    std::optional<Pose> camera_in_world;
    if (world_mode) {
      if (const auto g = vehicle_at(t))
        camera_in_world = *g * camera_in_base_;
      else
        ++no_vehicle_;
    }
    track(d, t, world_mode, camera_in_world);
    switch (d.status) {
      case osprey::msg::DetectionStatus::kDetected: ++detected_; break;
      case osprey::msg::DetectionStatus::kPredicted: ++predicted_; break;
      default: ++not_found_; break;
    }
    publish(std::move(d), t);
  }

  /// The tracker's update with detection d at t (in the world when world_mode, through
  /// camera_in_world, else in the camera frame), and d completed from the tracked pose: predicted
  /// between measurements, lost after lost_timeout_s, placed in the world when it can be.
  void track(osprey::msg::Detection& d, osprey::Time t, bool world_mode, const std::optional<Pose>& camera_in_world) {
    Pose measured;
    measured.p = d.position_camera;
    measured.R = geometry::rotation_from_wxyz(d.orientation_camera[0], d.orientation_camera[1], d.orientation_camera[2],
                                              d.orientation_camera[3]);
    // The tracking frame: world when the node has a vehicle pose input, else the camera.
    const bool can_track = !world_mode || camera_in_world.has_value();
    const Pose to_track = world_mode && camera_in_world ? *camera_in_world : Pose::Identity();
    bool measured_now = false;
    if (can_track) {
      const bool was_active = tracker_.active();
      if (d.found) {
        const auto u = tracker_.update(t, to_track * measured, rotate_covariance(d.covariance_camera, to_track.R));
        measured_now = u != PoseTracker::Update::kRejected;
        if (u == PoseTracker::Update::kRejected) ++rejected_;
        if (u == PoseTracker::Update::kRestarted) ++restarts_;
      } else {
        tracker_.predict(t);
      }
      if (was_active && !tracker_.active()) {
        ++lost_events_;
        log().info("object lost: no measurement for lost_timeout_s");
      }
    }
    if (can_track && tracker_.active()) {
      const Pose g = tracker_.pose();
      const Matrix6 C = tracker_.pose_covariance();
      const Pose in_camera = to_track.inverse() * g;
      d.found = true;
      d.status = measured_now ? osprey::msg::DetectionStatus::kDetected : osprey::msg::DetectionStatus::kPredicted;
      d.age_s = tracker_.age_s(t);
      if (!measured_now) {
        d.position_camera = in_camera.p;
        d.orientation_camera = quaternion(in_camera.R);
        d.covariance_camera = rotate_covariance(C, to_track.R.transpose());
        d.reprojection_error_px = 0;
        d.markers_used = 0;
      }
      if (world_mode) {
        d.world_valid = true;
        d.position_world = g.p;
        d.orientation_world = quaternion(g.R);
        d.covariance_world = C;
      }
    } else if (can_track && tracker_.lost()) {
      d.found = false;
      d.status = osprey::msg::DetectionStatus::kLost;
    } else if (!can_track && d.found) {
      d.status = osprey::msg::DetectionStatus::kDetected;  // measured, but not placed in the world
    }
  }

  /// Publishes the detection and the object's pose in the camera and, when known, in the world.
  void publish(osprey::msg::Detection d, osprey::Time t) {
    if (!d.found) {
      d.position_camera.setZero();
      d.orientation_camera = Eigen::Vector4d(1, 0, 0, 0);
      d.covariance_camera.setZero();
    }
    if (d.found) {
      osprey::msg::Pose pc;
      pc.stamp = t;
      pc.position = d.position_camera;
      pc.orientation = d.orientation_camera;
      object_pose_camera_.publish(std::move(pc));
    }
    if (d.found && d.world_valid) {
      osprey::msg::Pose pw;
      pw.stamp = t;
      pw.position = d.position_world;
      pw.orientation = d.orientation_world;
      object_pose_.publish(std::move(pw));
    }
    detection_.publish(std::move(d));
  }

  osprey::InputPort<osprey::msg::CameraFrame> frame_{*this, "frame", "camera frames with their camera model",
                                                     osprey::Need::Required};
  osprey::InputPort<osprey::msg::Pose> vehicle_{*this, "vehicle_pose",
                                                "base link pose in the world (motion capture or estimate)"};
  osprey::InputPort<osprey::msg::MultibodyState> vehicle_state_{
      *this, "vehicle_state",
      "instead of vehicle_pose: the base link's state estimate (its pose part; invalid states are skipped)"};
  osprey::OutputPort<osprey::msg::Pose> object_pose_{
      *this, "object_pose", "tracked object pose in the world frame (needs vehicle_pose); stamp = frame's"};
  osprey::OutputPort<osprey::msg::Pose> object_pose_camera_{
      *this, "object_pose_camera",
      "object pose in the camera frame (not the world: the port's frame); stamp = frame's"};
  osprey::OutputPort<osprey::msg::Detection> detection_{
      *this, "detection", "per frame: status, poses, covariances, reprojection error, LEDs used"};

  MarkerSet markers_;
  Pose camera_in_base_;
  BlobOptions blob_options_;
  BlobWorkspace blob_ws_;
  std::vector<Blob> blobs_;
  std::vector<cv::Point2d> distorted_, undistorted_;
  std::vector<Eigen::Vector2d> pixels_;
  std::optional<PatternPoseSolver> solver_;
  PoseTracker tracker_;
  osprey::Time vehicle_max_age_ = 0;
  std::deque<std::pair<osprey::Time, Pose>> vehicle_poses_;
  bool last_ambiguous_ = false;
  std::int64_t frames_ = 0, detected_ = 0, predicted_ = 0, not_found_ = 0, ambiguous_ = 0, lost_events_ = 0,
               rejected_ = 0, restarts_ = 0, no_vehicle_ = 0, bad_frames_ = 0;
};

}  // namespace
}  // namespace osprey::led_markers

OSPREY_PLUGIN(osprey::led_markers::LedMarkers)
