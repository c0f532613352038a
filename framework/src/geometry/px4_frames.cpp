// osprey ENU / FLU <-> PX4 NED / FRD (osprey/geometry/px4_frames.hpp, docs/frames.md).
#include "osprey/geometry/px4_frames.hpp"

#include <cmath>

namespace osprey::geometry::px4 {
namespace {

/// Hamilton product a (x) b of quaternions stored (w, x, y, z).
Eigen::Vector4d multiply(const Eigen::Vector4d& a, const Eigen::Vector4d& b) {
  return Eigen::Vector4d(
      a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3], a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
      a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1], a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]);
}

/// q_T (pi about (e_x + e_y)/sqrt 2) and q_S (pi about e_x).
const Eigen::Vector4d& q_T() {
  static const Eigen::Vector4d q(0.0, std::sqrt(0.5), std::sqrt(0.5), 0.0);
  return q;
}
const Eigen::Vector4d& q_S() {
  static const Eigen::Vector4d q(0.0, 1.0, 0.0, 0.0);
  return q;
}

}  // namespace

Matrix3 ned_from_enu_matrix() {
  Matrix3 T;
  T << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  return T;
}

Matrix3 frd_from_flu_matrix() { return Eigen::Vector3d(1, -1, -1).asDiagonal(); }

Matrix3 ned_frd_from_enu_flu(const Matrix3& R) { return ned_from_enu_matrix() * R * frd_from_flu_matrix(); }

Matrix3 enu_flu_from_ned_frd(const Matrix3& R) { return ned_from_enu_matrix() * R * frd_from_flu_matrix(); }

// q_T and q_S are their own inverses up to sign (rotations by pi), so both directions are the
// same sandwich; the signs cancel: q_T (q_T q q_S) q_S = (-1)(-1) q.
Eigen::Vector4d ned_frd_quaternion_from_enu_flu(const Eigen::Vector4d& q) {
  return multiply(multiply(q_T(), q), q_S());
}

Eigen::Vector4d enu_flu_quaternion_from_ned_frd(const Eigen::Vector4d& q) {
  return multiply(multiply(q_T(), q), q_S());
}

Odometry odometry_from_state(const Vector3& position_world, const Eigen::Vector4d& q_world_base,
                             const Vector3& angular_velocity_base, const Vector3& linear_velocity_base) {
  Odometry o;
  o.position_ned = ned_from_enu(position_world);
  o.q_ned_frd = ned_frd_quaternion_from_enu_flu(q_world_base);
  o.velocity_frd = frd_from_flu(linear_velocity_base);
  o.angular_velocity_frd = frd_from_flu(angular_velocity_base);
  return o;
}

void state_from_odometry(const Odometry& o, Vector3& position_world, Eigen::Vector4d& q_world_base,
                         Vector3& angular_velocity_base, Vector3& linear_velocity_base) {
  position_world = enu_from_ned(o.position_ned);
  q_world_base = enu_flu_quaternion_from_ned_frd(o.q_ned_frd);
  angular_velocity_base = flu_from_frd(o.angular_velocity_frd);
  linear_velocity_base = flu_from_frd(o.velocity_frd);
}

}  // namespace osprey::geometry::px4
