#include "pose_tracker.hpp"

#include <Eigen/Dense>

namespace osprey::led_markers {

void PoseTracker::start(Time t, const geometry::Pose& measured, const Matrix6& covariance) {
  active_ = true;
  lost_ = false;
  pose_ = measured;
  omega_.setZero();
  velocity_.setZero();
  P_.setZero();
  P_.topLeftCorner<6, 6>() = covariance;
  P_.bottomRightCorner<6, 6>() = Matrix6::Identity() * (options_.initial_velocity_std * options_.initial_velocity_std);
  time_ = last_update_ = t;
  rejected_in_row_ = 0;
}

void PoseTracker::propagate(Time t) {
  const double dt = to_seconds(t - time_);
  if (dt <= 0) return;
  pose_.R = geometry::so3_exp(omega_ * dt) * pose_.R;
  pose_.p += velocity_ * dt;
  Matrix12 F = Matrix12::Identity();
  F.block<3, 3>(0, 6) = Eigen::Matrix3d::Identity() * dt;
  F.block<3, 3>(3, 9) = Eigen::Matrix3d::Identity() * dt;
  // White acceleration noise q: position block q dt^3/3, cross q dt^2/2, velocity q dt.
  Matrix12 Q = Matrix12::Zero();
  const double qa = options_.angular_acceleration_std * options_.angular_acceleration_std;
  const double ql = options_.linear_acceleration_std * options_.linear_acceleration_std;
  const double d3 = dt * dt * dt / 3.0, d2 = dt * dt / 2.0;
  for (int i = 0; i < 3; ++i) {
    Q(i, i) = qa * d3;
    Q(i, 6 + i) = Q(6 + i, i) = qa * d2;
    Q(6 + i, 6 + i) = qa * dt;
    Q(3 + i, 3 + i) = ql * d3;
    Q(3 + i, 9 + i) = Q(9 + i, 3 + i) = ql * d2;
    Q(9 + i, 9 + i) = ql * dt;
  }
  P_ = F * P_ * F.transpose() + Q;
  time_ = t;
}

void PoseTracker::predict(Time t) {
  if (!active_) return;
  propagate(t);
  if (to_seconds(t - last_update_) > options_.lost_timeout_s) {
    active_ = false;
    lost_ = true;
  }
}

PoseTracker::Update PoseTracker::update(Time t, const geometry::Pose& measured, const Matrix6& covariance) {
  if (!active_) {
    start(t, measured, covariance);
    return Update::kStarted;
  }
  propagate(t);
  Eigen::Matrix<double, 6, 1> y;
  y.head<3>() = geometry::so3_log(measured.R * pose_.R.transpose());
  y.tail<3>() = measured.p - pose_.p;
  const Matrix6 S = P_.topLeftCorner<6, 6>() + covariance;
  const Eigen::LDLT<Matrix6> S_ldlt(S);
  const double d2 = y.dot(S_ldlt.solve(y));
  if (!(d2 <= options_.gate_chi2)) {
    if (++rejected_in_row_ >= options_.reacquire_after) {
      start(t, measured, covariance);
      return Update::kRestarted;
    }
    if (to_seconds(t - last_update_) > options_.lost_timeout_s) {
      start(t, measured, covariance);
      return Update::kRestarted;
    }
    return Update::kRejected;
  }
  rejected_in_row_ = 0;
  // K = P H^T S^-1 with H = [I6 0].
  const Eigen::Matrix<double, 12, 6> PHt = P_.leftCols<6>();
  const Eigen::Matrix<double, 12, 6> K = S_ldlt.solve(PHt.transpose()).transpose();
  const Eigen::Matrix<double, 12, 1> dx = K * y;
  pose_.R = geometry::so3_exp(dx.head<3>()) * pose_.R;
  pose_.p += dx.segment<3>(3);
  omega_ += dx.segment<3>(6);
  velocity_ += dx.tail<3>();
  // Joseph form keeps P symmetric positive definite.
  Matrix12 IKH = Matrix12::Identity();
  IKH.leftCols<6>() -= K;
  P_ = IKH * P_ * IKH.transpose() + K * covariance * K.transpose();
  last_update_ = t;
  lost_ = false;
  return Update::kAccepted;
}

}  // namespace osprey::led_markers
