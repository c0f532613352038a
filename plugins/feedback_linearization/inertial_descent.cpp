#include "inertial_descent.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "osprey/geometry/lie.hpp"

namespace osprey::feedback_linearization {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

/// Largest step of the observer: a gap in the IMU is not integrated as one sample [s].
constexpr double kMaxImuStep = 0.05;
/// Low-pass weight of one anchor for the gyro bias.
constexpr double kGyroBiasWeight = 0.05;
/// After a specific-force spike, the dead-reckoned descent must stop within this to be an impact [s].
constexpr double kImpactWindow = 0.1;

Matrix3d orthonormalized(const Matrix3d& R) { return Eigen::Quaterniond(R).normalized().toRotationMatrix(); }

}  // namespace

void InertialDescent::add_imu(Time t, const Vector3d& angular_velocity, const Vector3d& specific_force) {
  if (!angular_velocity.allFinite() || !specific_force.allFinite() || (have_imu_ && t <= imu_time_)) return;
  const double dt = have_imu_ ? std::min(to_seconds(t - imu_time_), kMaxImuStep) : 0.0;
  have_imu_ = true;
  imu_time_ = t;
  gyro_ = angular_velocity;
  accel_ = specific_force;
  peak_specific_force_ = std::max(peak_specific_force_, specific_force.z());
  if (!anchored_ || !(dt > 0)) return;
  const Vector3d w = angular_velocity - gyro_bias_;
  const Matrix3d R_mid = R_ * geometry::so3_exp(w * (0.5 * dt));
  const Vector3d a = R_mid * specific_force + Vector3d(0.0, 0.0, -params_.gravity) - accel_bias_;
  R_ = orthonormalized(R_ * geometry::so3_exp(w * dt));
  p_ += dt * v_ + (0.5 * dt * dt) * a;
  v_ += dt * a;
}

void InertialDescent::anchor(Time stamp, Time now, const Matrix3d& R, const Vector3d& p, const Vector3d& v,
                             const Vector3d& omega) {
  if (phase_ == Phase::Idle) return;               // landed blind: stays down
  if (anchored_ && stamp <= anchor_time_) return;  // the same estimate again (a stalled estimator)
  const bool this_step = stamp == now;             // the estimator saw the same IMU samples
  if (anchored_ && have_imu_) {
    const double dt = std::clamp(to_seconds(stamp - anchor_time_), 0.0, kMaxImuStep);
    const Vector3d e = v_ - v;
    v_ -= std::min(1.0, params_.observer_velocity_gain * dt) * e;
    accel_bias_ += (params_.observer_bias_gain * dt) * e;
    if (this_step) gyro_bias_ += kGyroBiasWeight * ((gyro_ - omega) - gyro_bias_);
  } else {
    v_ = v;
    if (have_imu_ && this_step) gyro_bias_ = gyro_ - omega;
  }
  R_ = R;
  p_ = p;
  peak_specific_force_ = 0.0;
  anchored_ = true;
  anchor_time_ = stamp;
  phase_ = Phase::Off;
  touchdown_ = Touchdown::None;
}

bool InertialDescent::available(Time t) const {
  return phase_ == Phase::Idle || (anchored_ && have_imu_ && to_seconds(t - imu_time_) <= params_.imu_timeout_s);
}

const InertialDescent::Command& InertialDescent::step(Time t, double vertical_integral) {
  const InertialDescentParameters& k = params_;
  if (phase_ == Phase::Off) {
    phase_ = Phase::Hold;
    start_ = t;
    last_step_ = t;
    speed_setpoint_ = v_.z();
    integral_ = vertical_integral;
    armed_for_rest_ = false;
    impact_seen_ = false;
    command_.yaw = std::atan2(R_(1, 0), R_(0, 0));
    // Back off against the heading: the arm reaches forward, what it may touch is in front.
    target_ = p_.head<2>() - k.retreat * Eigen::Vector2d(std::cos(command_.yaw), std::sin(command_.yaw));
  }
  const double dt = std::clamp(to_seconds(t - last_step_), 0.0, kMaxImuStep);
  last_step_ = t;
  const double held = to_seconds(t - start_);
  const bool at_target = (p_.head<2>() - target_).norm() < k.retreat_tolerance && v_.head<2>().norm() < 0.1;
  if (phase_ == Phase::Hold && held >= k.hold_s && (at_target || held >= k.hold_s + k.retreat_timeout_s)) {
    phase_ = Phase::Descend;
    rest_since_ = t;
    // The last known height (z = 0: the ground) at the set speed, with a margin: bounded in time.
    const double height = std::max(0.0, p_.z());
    expected_touchdown_ =
        t + from_seconds(k.touchdown_time_factor * height / k.descent_speed + k.touchdown_time_margin_s);
  }
  if (phase_ == Phase::Descend) {
    // An impact is a spike that stopped the descent: the arm's reaction on the base (a servo's
    // torque step) also gives a spike of one or two samples, but no change of velocity.
    if (peak_specific_force_ > k.gravity + k.touchdown_accel) {
      impact_since_ = t;
      impact_seen_ = true;
    }
    if (impact_seen_ && to_seconds(t - impact_since_) <= kImpactWindow && v_.z() > -k.rest_speed) {
      touchdown_ = Touchdown::Impact;
    } else if (t >= expected_touchdown_) {
      touchdown_ = Touchdown::Timeout;
    } else {
      if (v_.z() < -0.6 * k.descent_speed) armed_for_rest_ = true;
      if (!armed_for_rest_ || std::abs(v_.z()) >= k.rest_speed) {
        rest_since_ = t;
      } else if (to_seconds(t - rest_since_) >= k.rest_time_s) {
        touchdown_ = Touchdown::Stop;
      }
    }
    if (touchdown_ != Touchdown::None) phase_ = Phase::Idle;
  }
  peak_specific_force_ = 0.0;
  command_.idle = phase_ == Phase::Idle;
  if (command_.idle) {
    command_.acceleration.setZero();
    return command_;
  }
  // Vertical: PI on the dead-reckoned vertical velocity, its set-point ramped (no step in thrust).
  const double target = phase_ == Phase::Descend ? -k.descent_speed : 0.0;
  const double ramp = k.speed_ramp * dt;
  const double previous_setpoint = speed_setpoint_;
  speed_setpoint_ = std::clamp(target, speed_setpoint_ - ramp, speed_setpoint_ + ramp);
  const double feed_forward = dt > 0 ? (speed_setpoint_ - previous_setpoint) / dt : 0.0;  // the ramp's slope
  const double error = speed_setpoint_ - v_.z();
  const double bound = k.max_vertical_acceleration;
  integral_ = std::clamp(integral_ + k.velocity_integral_gain * error * dt, -bound, bound);
  command_.acceleration.z() = std::clamp(feed_forward + k.velocity_gain * error + integral_, -bound, bound);
  // Horizontal: to the retreat point and held there on the dead-reckoned position, the tilt bounded.
  Eigen::Vector2d horizontal = k.position_gain * (target_ - p_.head<2>()) - k.horizontal_velocity_gain * v_.head<2>();
  const double horizontal_max = (k.gravity + command_.acceleration.z()) * std::tan(k.max_tilt);
  if (horizontal.norm() > horizontal_max) horizontal *= horizontal_max / horizontal.norm();
  command_.acceleration.head<2>() = horizontal;
  return command_;
}

}  // namespace osprey::feedback_linearization
