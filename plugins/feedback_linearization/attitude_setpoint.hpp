// The tracking controller's attitude-and-thrust output (msg::VehicleAttitudeSetpoint), for an
// autopilot that closes its own attitude and rate loops (PX4 offboard, SET_ATTITUDE_TARGET):
//   attitude   R_d, the desired frame of the control law: b3 along the desired force F_d, the
//              heading from the reference (the attitude the rotor allocation's thrust, along the
//              base z axis, needs to produce F_d);
//   body rates R_d^T R_ref omega_ref, the reference's angular velocity in the desired frame;
//   thrust     the control law's collective thrust T along the base z axis, clamped into
//              [0, F_max], in newtons and normalised by the vehicle's thrust curve (PX4's
//              THR_MDL_FAC, osprey/multibody/thrust_curve.hpp). Not the collective of the
//              allocated rotor speeds: the autopilot allocates itself, and where osprey's own
//              allocation saturates (its attitude loop asking for torques the vehicle under PX4's
//              attitude loop does not follow), it keeps the torques and raises the collective
//              (SITL: a take-off that did not stop climbing). Without a control law's thrust (a
//              repeated command, the failsafe's level hover) it is e_z . B_r u of the rotor speeds.
// While the controller repeats its last command, the setpoint repeats too; in the inertial descent
// it is the descent's desired frame with zero rates; in the blind failsafe (no state, no IMU) it is
// level at the last heading with zero rates.
// Nothing allocates after construction.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "osprey/geometry/lie.hpp"
#include "osprey/messages/attitude_setpoint.hpp"
#include "osprey/multibody/thrust_curve.hpp"

namespace osprey::feedback_linearization {

class AttitudeSetpointOutput {
 public:
  /// `thrust_row`: e_z^T of the rotors' force rows of B (k_t a_i . e_z per speed squared).
  AttitudeSetpointOutput(const multibody::ThrustCurve& curve, const Eigen::VectorXd& thrust_row)
      : curve_(curve), thrust_row_(thrust_row) {}

  /// The tracking law's desired frame and rates (called every tracking step).
  void set_desired(const Eigen::Matrix3d& R_d, const Eigen::Vector3d& body_rates) {
    R_d_ = R_d;
    rates_ = body_rates;
  }

  /// The setpoint at time t for the control law's collective `thrust_n` [N] (NaN: that of the
  /// rotor speeds squared `u`); `failsafe`: level at R_d's heading.
  void fill(Time t, const Eigen::VectorXd& u, double thrust_n, bool failsafe, msg::VehicleAttitudeSetpoint& out) const {
    out.stamp = t;
    if (failsafe) {
      const double yaw = std::atan2(R_d_(1, 0), R_d_(0, 0));
      out.orientation = Eigen::Vector4d(std::cos(0.5 * yaw), 0.0, 0.0, std::sin(0.5 * yaw));
      out.body_rates.setZero();
    } else {
      out.orientation = geometry::wxyz_from_rotation(R_d_);
      out.body_rates = rates_;
    }
    out.thrust_n = std::isfinite(thrust_n) ? std::clamp(thrust_n, 0.0, curve_.max_thrust()) : thrust_row_.dot(u);
    out.thrust = curve_.command(out.thrust_n);
  }

  const multibody::ThrustCurve& curve() const { return curve_; }

 private:
  multibody::ThrustCurve curve_;
  Eigen::VectorXd thrust_row_;
  Eigen::Matrix3d R_d_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d rates_ = Eigen::Vector3d::Zero();
};

}  // namespace osprey::feedback_linearization
