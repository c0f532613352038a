// Frame conversions between osprey and PX4 / MAVLink: the one place they live (docs/frames.md has
// the picture and the table).
//
//   osprey world  W   ENU: x East, y North, z Up (gravity -z)          (REP 103, as MAVROS)
//   osprey body   B   FLU: the model's base link frame, x forward, y left, z up (the rotor plane's
//                     normal; the model YAMLs put the front rotor on +x, the left one on +y)
//   PX4 local     N   NED: x North, y East, z Down                       (MAV_FRAME_LOCAL_NED)
//   PX4 body      F   FRD: x forward, y right, z down                    (MAV_FRAME_BODY_FRD)
//
// Both changes of axes are proper rotations by pi, each its own inverse:
//   v_N = T v_W,  T = [0 1 0; 1 0 0; 0 0 -1]   (pi about (e_x + e_y)/sqrt 2)
//   v_F = S v_B,  S = diag(1, -1, -1)           (pi about e_x)
// Attitudes: osprey's quaternion q_WB (w, x, y, z) rotates base-link coordinates into world
// coordinates (x_W = R_WB x_B; msg::Pose, the state's quaternion). PX4's attitude quaternion (the
// q of SET_ATTITUDE_TARGET, ATTITUDE_QUATERNION, ODOMETRY: "rotation from LOCAL_NED to BODY_FRD",
// w, x, y, z) is the same kind of object, R_NF with x_N = R_NF x_F. Hence
//   R_NF = T R_WB S,    q_NF = q_T (x) q_WB (x) q_S,
// q_T = (0, 1/sqrt 2, 1/sqrt 2, 0), q_S = (0, 1, 0, 0). The quaternion maps are linear and exact
// (no renormalisation, no sign flip): a round trip returns the input to rounding. Headings: yaw_NED
// = pi/2 - yaw_ENU (osprey yaw 0 faces East, PX4 yaw 90 deg).
//
// What converts how:
//   positions, velocities, accelerations in the world (LOCAL_POSITION_NED, ODOMETRY x y z) -> T
//   body rates, body velocities, specific forces / accelerations in the body (ATTITUDE_TARGET
//   rates, HIGHRES_IMU, ODOMETRY v and rates with child_frame_id BODY_FRD)                  -> S
//   a body-z thrust: osprey T along +z_B is PX4 thrust_body.z = -T / max (SET_ATTITUDE_TARGET).
// Everything here is allocation-free and may be called in a control step.
#pragma once

#include <Eigen/Core>

#include "osprey/geometry/lie.hpp"

namespace osprey::geometry::px4 {

/// T: world ENU -> local NED (and back: T is its own inverse).
Matrix3 ned_from_enu_matrix();
/// S: body FLU -> body FRD (and back).
Matrix3 frd_from_flu_matrix();

// ---- world vectors (positions, velocities, accelerations) ----------------------------------------

/// v_N = T v_W: (x, y, z) East-North-Up -> (y, x, -z) North-East-Down.
inline Vector3 ned_from_enu(const Vector3& v_enu) { return Vector3(v_enu.y(), v_enu.x(), -v_enu.z()); }
/// v_W = T v_N.
inline Vector3 enu_from_ned(const Vector3& v_ned) { return Vector3(v_ned.y(), v_ned.x(), -v_ned.z()); }

// ---- body vectors (angular rates, body velocities, accelerations, forces, torques) --------------

/// v_F = S v_B: forward-left-up -> forward-right-down (x, -y, -z).
inline Vector3 frd_from_flu(const Vector3& v_flu) { return Vector3(v_flu.x(), -v_flu.y(), -v_flu.z()); }
/// v_B = S v_F.
inline Vector3 flu_from_frd(const Vector3& v_frd) { return Vector3(v_frd.x(), -v_frd.y(), -v_frd.z()); }

// ---- attitudes ------------------------------------------------------------------------------

/// R_NF = T R_WB S: osprey's base attitude in the world -> PX4's body FRD attitude in LOCAL_NED.
Matrix3 ned_frd_from_enu_flu(const Matrix3& R_world_base);
/// R_WB = T R_NF S.
Matrix3 enu_flu_from_ned_frd(const Matrix3& R_ned_frd);
/// q_NF = q_T q_WB q_S, both (w, x, y, z): osprey's quaternion -> PX4's (SET_ATTITUDE_TARGET.q).
/// Linear in q: a non-unit input gives the same-norm output. (Named apart from the matrix maps so
/// that an Eigen expression argument is never ambiguous.)
Eigen::Vector4d ned_frd_quaternion_from_enu_flu(const Eigen::Vector4d& q_world_base);
/// q_WB = q_T q_NF q_S (the inverse map).
Eigen::Vector4d enu_flu_quaternion_from_ned_frd(const Eigen::Vector4d& q_ned_frd);

// ---- ODOMETRY (id 331) without its covariances --------------------------------------------------

/// The covariance-free content of a MAVLink ODOMETRY message with frame_id MAV_FRAME_LOCAL_NED and
/// child_frame_id MAV_FRAME_BODY_FRD (how PX4 takes mocap, docs/frames.md).
struct Odometry {
  Vector3 position_ned = Vector3::Zero();                           ///< x, y, z [m]
  Eigen::Vector4d q_ned_frd = Eigen::Vector4d(1.0, 0.0, 0.0, 0.0);  ///< q (w, x, y, z)
  Vector3 velocity_frd = Vector3::Zero();                           ///< vx, vy, vz in BODY_FRD [m/s]
  Vector3 angular_velocity_frd = Vector3::Zero();                   ///< rollspeed, pitchspeed, yawspeed [rad/s]
};

/// osprey's base state -> ODOMETRY: position in the world, q_WB, and the body-fixed twist
/// (omega, nu) of the base link in base link axes (the state's V, paper §II).
Odometry odometry_from_state(const Vector3& position_world, const Eigen::Vector4d& q_world_base,
                             const Vector3& angular_velocity_base, const Vector3& linear_velocity_base);

/// The state's pieces back from an ODOMETRY (the inverse of odometry_from_state).
void state_from_odometry(const Odometry& odometry, Vector3& position_world, Eigen::Vector4d& q_world_base,
                         Vector3& angular_velocity_base, Vector3& linear_velocity_base);

}  // namespace osprey::geometry::px4
