// The control core of the PX4 autopilot emulator: what a multicopter autopilot runs between an
// offboard attitude-and-thrust setpoint (SET_ATTITUDE_TARGET) and its motors, on the model of the
// vehicle. No MAVLink, no clock, no I/O: the emulator plugin wraps it around the simulated plant.
//
//   attitude  quaternion error -> body rate setpoint, tilt first (reduced attitude, Brescianini,
//             Hehn, D'Andrea 2013, as PX4's AttitudeControl): the thrust direction is turned onto
//             the desired one by the shortest rotation, the yaw follows with weight MC_YAW_WEIGHT;
//             rate_sp = P .* 2 sign(q_e,w) q_e,xyz (+ yaw-rate feed-forward), clamped to the rate
//             limits. Gains default to PX4's MC_ROLL_P, MC_PITCH_P, MC_YAW_P, MC_YAW_WEIGHT,
//             MC_*RATE_MAX.
//   rate      PID on body rates, derivative on the measurement, bounded integral that stops where
//             the mixer saturated the axis; the output is an angular acceleration [rad/s^2] times
//             the airframe's inertia J (the model's rotational inertia about the base origin at its
//             neutral joint angles), so the gains are the vehicle's, not PX4's normalised ones.
//   mixer     collective force F = F_max ((1 - f) u + f u^2) from the normalised thrust u (the model's
//             thrust curve, osprey/multibody/thrust_curve.hpp) and the torques -> rotor speeds
//             squared by the model's allocation, saturating roll/pitch last, then thrust, then yaw
//             (osprey/multibody/rotor_allocation.hpp).
// Frames are PX4's, as the autopilot sees them: attitudes q (w, x, y, z) LOCAL_NED <- BODY_FRD,
// rates and torques in FRD (osprey/geometry/px4_frames.hpp converts the plant's state). Rotor
// speeds are in the model's rotor order. step() does not allocate.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "osprey/multibody/model.hpp"
#include "osprey/multibody/rotor_allocation.hpp"
#include "osprey/multibody/thrust_curve.hpp"

namespace osprey::px4_emulator {

/// Gains and limits; per axis (roll, pitch, yaw) = FRD (x, y, z).
struct AutopilotGains {
  /// MC_ROLL_P, MC_PITCH_P, MC_YAW_P (PX4 defaults) [1/s].
  Eigen::Vector3d attitude_p = Eigen::Vector3d(6.5, 6.5, 2.8);
  /// MC_YAW_WEIGHT: the yaw's share of the attitude error, in [0, 1] (PX4 default 0.4).
  double yaw_weight = 0.4;
  /// MC_ROLLRATE_MAX, MC_PITCHRATE_MAX, MC_YAWRATE_MAX (220, 220, 200 deg/s) [rad/s].
  Eigen::Vector3d max_rate = Eigen::Vector3d(3.8397243543875251, 3.8397243543875251, 3.4906585039886591);
  /// Rate PID: angular acceleration per rate error [1/s], per integrated error [1/s^2], per
  /// measured angular acceleration (derivative on the measurement) [-].
  Eigen::Vector3d rate_p = Eigen::Vector3d(25.0, 25.0, 12.0);
  Eigen::Vector3d rate_i = Eigen::Vector3d(10.0, 10.0, 5.0);
  Eigen::Vector3d rate_d = Eigen::Vector3d(0.02, 0.02, 0.0);
  /// Bound of each integral term [rad/s^2]: PX4's MC_*R_INT_LIM (0.3 of the normalised torque) in
  /// these units, about 30 % of the torque authority of the shipped airframes over their inertia.
  Eigen::Vector3d rate_integral_limit = Eigen::Vector3d(40.0, 40.0, 4.0);
};

/// What the autopilot's estimator gives it.
struct VehicleAttitude {
  Eigen::Vector4d q = Eigen::Vector4d(1.0, 0.0, 0.0, 0.0);  ///< LOCAL_NED <- BODY_FRD (w, x, y, z)
  Eigen::Vector3d rates = Eigen::Vector3d::Zero();          ///< FRD [rad/s]
};

/// The offboard setpoint (SET_ATTITUDE_TARGET with the attitude and thrust used).
struct AttitudeThrustSetpoint {
  Eigen::Vector4d q = Eigen::Vector4d(1.0, 0.0, 0.0, 0.0);  ///< desired LOCAL_NED <- BODY_FRD
  double yaw_rate = 0.0;                                    ///< feed-forward about NED z [rad/s]
  double thrust = 0.0;                                      ///< collective, normalised, [0, 1]
};

/// One step's result (valid until the next step).
struct AutopilotOutput {
  Eigen::VectorXd speeds_squared;                           ///< rotor commands [(rad/s)^2], model order
  Eigen::Vector3d rate_setpoint = Eigen::Vector3d::Zero();  ///< FRD [rad/s]
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();         ///< commanded body torque, FRD [N m]
  double force = 0.0;                                       ///< commanded collective force [N]
  multibody::RotorAllocation::Result mix;                   ///< saturation of the mixer
};

class AutopilotControl {
 public:
  /// @throws std::invalid_argument for gains out of range (negative, yaw_weight outside [0, 1],
  ///         non-positive rate limits) or rotors that cannot make thrust and three torques.
  explicit AutopilotControl(const multibody::Model& model, const AutopilotGains& gains = {});

  /// Clears the integrals and the derivative's memory (arming).
  void reset();

  /// Attitude, rate and mixer for one period dt > 0 [s].
  const AutopilotOutput& step(const VehicleAttitude& state, const AttitudeThrustSetpoint& setpoint, double dt);

  /// The attitude loop alone: body rate setpoint (FRD) for attitude q and desired q_d.
  Eigen::Vector3d rate_setpoint(const Eigen::Vector4d& q, const Eigen::Vector4d& q_d, double yaw_rate) const;
  /// The mixer alone: collective thrust u in [0, 1] and torque (FRD) -> speeds squared.
  multibody::RotorAllocation::Result mix(double thrust, const Eigen::Vector3d& torque_frd,
                                         Eigen::Ref<Eigen::VectorXd> speeds_squared);

  const multibody::ThrustCurve& thrust_curve() const { return curve_; }
  const Eigen::Matrix3d& inertia() const { return inertia_frd_; }  ///< J in FRD [kg m^2]
  const AutopilotGains& gains() const { return gains_; }

 private:
  AutopilotGains gains_;
  Eigen::Vector3d attitude_gain_;  ///< attitude_p with the yaw gain divided by yaw_weight (see .cpp)
  multibody::ThrustCurve curve_;
  std::optional<multibody::RotorAllocation> allocation_;
  Eigen::Matrix3d inertia_frd_;
  Eigen::Vector3d integral_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_rates_ = Eigen::Vector3d::Zero();
  bool have_last_ = false;
  AutopilotOutput out_;
};

}  // namespace osprey::px4_emulator
