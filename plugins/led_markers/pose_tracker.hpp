// Constant-velocity filter on SE(3): bridges short dropouts, rejects outliers, declares the track
// lost after a timeout.
//
// State: pose (R, p) and velocity (omega, v), both in the axes of the tracking frame (world, or
// camera when the vehicle pose is unknown). Error state dx = (d_theta, d_p, d_omega, d_v) with
// R = exp(hat(d_theta)) R_hat (the same left, frame-axes convention as msg::Detection's
// covariances). Prediction over dt: R <- exp(hat(omega dt)) R, p <- p + v dt, with white
// angular and linear acceleration noise. Measurement: a pose with its 6x6 covariance (omega, nu);
// innovation (log(R_m R^T), p_m - p). A measurement whose Mahalanobis distance exceeds the gate
// is rejected; `reacquire_after` rejections in a row restart the track from the measurement (the
// object really moved, e.g. it was picked up).
#pragma once

#include <Eigen/Core>

#include "osprey/geometry/lie.hpp"
#include "osprey/time.hpp"

namespace osprey::led_markers {

struct TrackerOptions {
  double angular_acceleration_std = 2.0;  ///< [rad/s^2]
  double linear_acceleration_std = 2.0;   ///< [m/s^2]
  double gate_chi2 = 22.46;               ///< chi-square 6 dof, p = 0.999
  int reacquire_after = 3;
  double lost_timeout_s = 0.5;
  double initial_velocity_std = 0.5;  ///< [m/s] and [rad/s]
};

class PoseTracker {
 public:
  using Matrix6 = Eigen::Matrix<double, 6, 6>;
  using Matrix12 = Eigen::Matrix<double, 12, 12>;

  explicit PoseTracker(const TrackerOptions& options = {}) : options_(options) {}

  enum class Update { kStarted, kAccepted, kRejected, kRestarted };
  /// Predicts to `t` and fuses a measured pose (covariance over (omega, nu), tracking axes).
  Update update(Time t, const geometry::Pose& measured, const Matrix6& covariance);
  /// Predicts to `t` (no measurement). The track ends when t - last update > lost_timeout_s.
  void predict(Time t);

  bool active() const { return active_; }
  /// A track existed and timed out (until the next update).
  bool lost() const { return lost_; }
  const geometry::Pose& pose() const { return pose_; }
  /// Covariance of (d_theta, d_p).
  Matrix6 pose_covariance() const { return P_.topLeftCorner<6, 6>(); }
  double age_s(Time t) const { return to_seconds(t - last_update_); }

 private:
  void start(Time t, const geometry::Pose& measured, const Matrix6& covariance);
  void propagate(Time t);

  TrackerOptions options_;
  bool active_ = false, lost_ = false;
  geometry::Pose pose_;
  Eigen::Vector3d omega_ = Eigen::Vector3d::Zero(), velocity_ = Eigen::Vector3d::Zero();
  Matrix12 P_ = Matrix12::Zero();
  Time time_ = 0, last_update_ = 0;
  int rejected_in_row_ = 0;
};

}  // namespace osprey::led_markers
