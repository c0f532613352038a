// The controller's landing without a state estimate (issue 13): when the estimate is lost (motion
// capture stopped) but the IMU still runs, the vehicle flies on an attitude and velocity
// dead-reckoned from the IMU, from the last valid estimate on: it holds its height for a moment,
// descends at a set speed, and cuts the rotors to idle at touchdown.
//
// Observer (every IMU sample; body angular velocity w_m, specific force f_m):
//   R' = R hat(w_m - b_g),   v' = R f_m + g - b_a,   p' = v
// - b_g, the gyro bias, is what the estimator subtracts: w_m - omega_est of the newest sample,
//   low-passed while the estimate is valid.
// - b_a, a world-frame accelerometer bias, and v come from a second-order complementary filter on
//   the estimate's world velocity while it is valid (v += k_v dt (v_est - v), b_a -= k_b dt (v_est - v)):
//   the dead reckoning starts from the estimator's velocity with the bias it showed.
// - No correction toward the accelerometer's gravity direction (Mahony): on a multirotor the
//   specific force is the thrust along the body z axis (plus drag) whatever the tilt, so it does
//   not observe the tilt; it pulls the estimate toward "level" by the horizontal acceleration / g.
//   Measured in the pick-and-place: a gain of 0.02 rad/s gave 0.1 m/s of horizontal velocity
//   drift over 5 s, the gyro alone (with the estimator's bias) drifts by milliradians.
// While the estimate is valid, R and p are the estimate's (anchor()).
//
// Descent (the set-points of the controller's failsafe, step()):
//   hold   (at least hold_s): vertical speed set-point 0, level with the last yaw, and back off by
//                     `retreat` against the heading on the dead-reckoned position (the arm reaches
//                     forward: what it was about to touch is in front, the way it came is clear);
//   descend:          the retreat point held, the vertical set-point ramped to -descent_speed (its slope fed forward); touchdown is expected within
//                     touchdown_time_factor x (last known height / descent_speed) + margin;
//   idle:             on an impact (specific force above gravity + touchdown_accel, and the
//                     dead-reckoned descent stopped within 0.1 s: not an arm's reaction), on a stop
//                     (|v_z| < rest_speed for rest_time_s after it descended), or at the expected
//                     time. Idle is latched: a vehicle that landed blind stays down.
// The ground is z = 0 of the world frame (the mocap frame's floor).
//
// Nothing allocates.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "osprey/time.hpp"

namespace osprey::feedback_linearization {

struct InertialDescentParameters {
  double gravity = 9.81;                   ///< [m/s^2], along -z of the world
  double descent_speed = 0.5;              ///< [m/s]
  double hold_s = 0.5;                     ///< height hold before the descent [s]
  double retreat = 0.5;                    ///< back off this far against the heading before descending [m]
  double retreat_tolerance = 0.05;         ///< at the retreat point within this [m] ...
  double retreat_timeout_s = 3.0;          ///< ... or after hold_s + this: descend [s]
  double position_gain = 4.0;              ///< horizontal position loop [1/s^2]
  double horizontal_velocity_gain = 4.0;   ///< horizontal velocity loop [1/s]
  double velocity_gain = 2.5;              ///< vertical velocity loop [1/s]
  double velocity_integral_gain = 1.0;     ///< vertical velocity loop, integral [1/s^2]
  double max_vertical_acceleration = 3.0;  ///< bound of the commanded vertical acceleration [m/s^2]
  double max_tilt = 0.12;                  ///< bound of the braking tilt [rad]
  double speed_ramp = 1.0;                 ///< slope of the vertical speed set-point [m/s^2]
  double observer_velocity_gain = 4.0;     ///< complementary filter on the estimate's velocity [1/s]
  double observer_bias_gain = 4.0;         ///< its accelerometer bias gain [1/s^2]
  double imu_timeout_s = 0.05;             ///< the IMU counts as stopped after this [s]
  double touchdown_accel = 5.0;            ///< impact: specific force above gravity by this [m/s^2]
  double touchdown_time_factor = 1.5;      ///< expected descent time x this ...
  double touchdown_time_margin_s = 1.0;    ///< ... + this: then idle [s]
  double rest_speed = 0.15;                ///< a stop: |v_z| below this ... [m/s]
  double rest_time_s = 0.3;                ///< ... this long [s]
};

class InertialDescent {
 public:
  enum class Phase : std::uint8_t { Off, Hold, Descend, Idle };
  enum class Touchdown : std::uint8_t { None, Impact, Stop, Timeout };

  /// The set-points of one step: the desired acceleration of the base (world frame, gravity not
  /// included: hover is zero) and the heading to hold. In Idle only `idle` matters.
  struct Command {
    Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
    double yaw = 0.0;
    bool idle = false;
  };

  explicit InertialDescent(const InertialDescentParameters& parameters) : params_(parameters) {}

  /// One IMU sample (IMU frame = base link frame). Samples must come in increasing time and be
  /// finite; others are ignored.
  void add_imu(Time t, const Eigen::Vector3d& angular_velocity, const Eigen::Vector3d& specific_force);
  /// A valid estimate stamped `stamp`, seen at `now`: attitude R (base to world), position p,
  /// world velocity v, body rate omega. A new estimate (a later stamp) anchors the observer and
  /// ends a descent that had not reached idle; the same one again is ignored. The gyro bias is
  /// learned only from an estimate of this step (stamp == now: the same IMU samples).
  void anchor(Time stamp, Time now, const Eigen::Matrix3d& R, const Eigen::Vector3d& p, const Eigen::Vector3d& v,
              const Eigen::Vector3d& omega);
  /// Whether a descent can fly at t: anchored once, and an IMU sample within imu_timeout_s.
  bool available(Time t) const;
  /// Starts (the first call after anchor()) or continues the descent at t. `vertical_integral`
  /// seeds the vertical loop's integral [m/s^2]: what the tracking loop had learned (mass error).
  const Command& step(Time t, double vertical_integral);

  Phase phase() const { return phase_; }
  Touchdown touchdown() const { return touchdown_; }
  /// The dead-reckoned state (the estimate's while it is valid).
  const Eigen::Matrix3d& attitude() const { return R_; }
  const Eigen::Vector3d& velocity() const { return v_; }
  const Eigen::Vector3d& position() const { return p_; }
  /// Body angular velocity of the newest sample minus the gyro bias.
  Eigen::Vector3d angular_velocity() const { return gyro_ - gyro_bias_; }
  /// When the descent expects touchdown (valid in Descend).
  Time expected_touchdown() const { return expected_touchdown_; }

 private:
  InertialDescentParameters params_;
  bool anchored_ = false, have_imu_ = false, armed_for_rest_ = false, impact_seen_ = false;
  Time imu_time_ = 0, anchor_time_ = 0, start_ = 0, last_step_ = 0, impact_since_ = 0, expected_touchdown_ = 0,
       rest_since_ = 0;
  Eigen::Matrix3d R_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_ = Eigen::Vector3d::Zero(), v_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_ = Eigen::Vector3d::Zero(), accel_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias_ = Eigen::Vector3d::Zero(), accel_bias_ = Eigen::Vector3d::Zero();
  double peak_specific_force_ = 0.0;  ///< largest |f| since the last step
  Phase phase_ = Phase::Off;
  Touchdown touchdown_ = Touchdown::None;
  double speed_setpoint_ = 0.0, integral_ = 0.0;
  Eigen::Vector2d target_ = Eigen::Vector2d::Zero();  ///< retreat point (world x, y)
  Command command_;
};

}  // namespace osprey::feedback_linearization
