#include "position_control.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace osprey::px4_emulator {

using Eigen::Vector3d;

PositionControl::PositionControl(double mass, double gravity, const multibody::ThrustCurve& curve,
                                 const PositionGains& gains)
    : mass_(mass), gravity_(gravity), curve_(curve), gains_(gains) {}

AttitudeThrustSetpoint PositionControl::step(const PositionEstimate& estimate, const Vector3d& target, double yaw,
                                             double descend_speed, double dt) {
  Vector3d v_sp = gains_.position_p.cwiseProduct(target - estimate.position);
  const double xy = std::hypot(v_sp.x(), v_sp.y());
  if (xy > gains_.max_speed_xy) v_sp.head<2>() *= gains_.max_speed_xy / xy;
  v_sp.z() = std::clamp(v_sp.z(), -gains_.max_speed_z, gains_.max_speed_z);
  if (descend_speed > 0.0) v_sp.z() = descend_speed;

  const Vector3d v_error = v_sp - estimate.velocity;
  integral_z_ = std::clamp(integral_z_ + gains_.velocity_i_z * v_error.z() * dt, -gains_.integral_limit_z,
                           gains_.integral_limit_z);
  Vector3d accel = gains_.velocity_p.cwiseProduct(v_error);
  accel.z() += integral_z_;

  // Specific force the rotors must make (NED, gravity +z): f = a - g; the body z axis (FRD, down)
  // points against it. The tilt is limited by shrinking the horizontal part.
  Vector3d f = accel - Vector3d(0.0, 0.0, gravity_);
  if (f.z() > -0.1 * gravity_) f.z() = -0.1 * gravity_;  // never command thrust downwards
  const double horizontal = std::hypot(f.x(), f.y());
  const double max_horizontal = -f.z() * std::tan(gains_.max_tilt);
  if (horizontal > max_horizontal) f.head<2>() *= max_horizontal / horizontal;
  const Vector3d z_body = -f.normalized();
  const Vector3d x_course(std::cos(yaw), std::sin(yaw), 0.0);
  Vector3d y_body = z_body.cross(x_course);
  if (y_body.norm() < 1e-6) y_body = Vector3d::UnitY();
  y_body.normalize();
  const Vector3d x_body = y_body.cross(z_body);
  Eigen::Matrix3d R;
  R.col(0) = x_body;
  R.col(1) = y_body;
  R.col(2) = z_body;
  const Eigen::Quaterniond q(R);

  // The force along the current body z axis, so that a tilted vehicle does not climb.
  const Eigen::Quaterniond q_now(estimate.q[0], estimate.q[1], estimate.q[2], estimate.q[3]);
  const Vector3d z_now = q_now.normalized() * Vector3d::UnitZ();
  const double force = mass_ * std::max(0.0, -f.dot(z_now));

  AttitudeThrustSetpoint sp;
  sp.q = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
  sp.yaw_rate = 0.0;
  sp.thrust = curve_.command(force);
  return sp;
}

}  // namespace osprey::px4_emulator
