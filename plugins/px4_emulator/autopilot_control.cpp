// The autopilot emulator's control core (autopilot_control.hpp).
#include "autopilot_control.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "osprey/check.hpp"
#include "osprey/geometry/px4_frames.hpp"

namespace osprey::px4_emulator {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

Quaterniond quaternion(const Eigen::Vector4d& q) { return Quaterniond(q[0], q[1], q[2], q[3]).normalized(); }

void check_gains(const AutopilotGains& g) {
  const auto non_negative = [](const Vector3d& v) { return v.allFinite() && (v.array() >= 0.0).all(); };
  if (!non_negative(g.attitude_p) || !non_negative(g.rate_p) || !non_negative(g.rate_i) || !non_negative(g.rate_d) ||
      !non_negative(g.rate_integral_limit))
    throw std::invalid_argument("autopilot gains must be finite and >= 0");
  if (!(g.yaw_weight >= 0.0 && g.yaw_weight <= 1.0))
    throw std::invalid_argument("autopilot yaw_weight (MC_YAW_WEIGHT) must be in [0, 1], got " +
                                std::to_string(g.yaw_weight));
  if (!g.max_rate.allFinite() || !(g.max_rate.array() > 0.0).all())
    throw std::invalid_argument("autopilot rate limits must be finite and > 0");
}

}  // namespace

AutopilotControl::AutopilotControl(const multibody::Model& model, const AutopilotGains& gains)
    : gains_(gains), curve_(multibody::ThrustCurve::collective(model)) {
  check_gains(gains_);
  // PX4 divides the yaw gain by the yaw weight: the weight scales the yaw error down (tilt first),
  // the gain restores the yaw's own time constant once the tilt is done.
  attitude_gain_ = gains_.attitude_p;
  if (gains_.yaw_weight > 1e-4) attitude_gain_.z() /= gains_.yaw_weight;
  const int nr = model.num_rotors();
  allocation_.emplace(model.control_matrix().topLeftCorner(6, nr), model.control_lower_bound().head(nr),
                      model.control_upper_bound().head(nr));
  // The airframe's inertia: rotational block of M about the base origin at the neutral joints.
  multibody::Data data = model.create_data();
  model.compute_mass_matrix(data, model.neutral_state().r);
  const Eigen::Matrix3d S = geometry::px4::frd_from_flu_matrix();
  inertia_frd_ = S * data.mass_matrix().topLeftCorner<3, 3>() * S;
  out_.speeds_squared.setZero(nr);
}

void AutopilotControl::reset() {
  integral_.setZero();
  last_rates_.setZero();
  have_last_ = false;
}

Vector3d AutopilotControl::rate_setpoint(const Eigen::Vector4d& q_wxyz, const Eigen::Vector4d& q_d_wxyz,
                                         double yaw_rate) const {
  const Quaterniond q = quaternion(q_wxyz), q_d = quaternion(q_d_wxyz);
  const Vector3d e_z = q * Vector3d::UnitZ(), e_z_d = q_d * Vector3d::UnitZ();
  // Reduced attitude: the shortest rotation from the thrust axis to the desired one, applied to
  // the current attitude (it keeps the current heading). Half-angle form of (1 + cos, sin axis).
  Quaterniond q_tilt = q_d;  // thrust axes (nearly) opposite: no unique shortest turn, full attitude
  const double c = e_z.dot(e_z_d);
  if (c > -1.0 + 1e-9) {
    const Vector3d a = e_z.cross(e_z_d);
    q_tilt = Quaterniond(1.0 + c, a.x(), a.y(), a.z()).normalized() * q;
  }
  // The rest is a rotation about the body z axis: the yaw, weighted.
  Quaterniond q_mix = q_tilt.conjugate() * q_d;
  if (q_mix.w() < 0.0) q_mix.coeffs() = -q_mix.coeffs();
  const double w = std::clamp(q_mix.w(), -1.0, 1.0), z = std::clamp(q_mix.z(), -1.0, 1.0);
  const double yw = gains_.yaw_weight;
  const Quaterniond q_goal = q_tilt * Quaterniond(std::cos(yw * std::acos(w)), 0.0, 0.0, std::sin(yw * std::asin(z)));
  // Error in the body frame: 2 sign(w) (x, y, z) of q^-1 q_goal (the angle-axis to first order).
  const Quaterniond q_e = q.conjugate() * q_goal;
  const Vector3d e = (q_e.w() >= 0.0 ? 2.0 : -2.0) * q_e.vec();
  Vector3d rates = attitude_gain_.cwiseProduct(e) + (q.conjugate() * Vector3d::UnitZ()) * yaw_rate;
  return rates.cwiseMax(-gains_.max_rate).cwiseMin(gains_.max_rate);
}

multibody::RotorAllocation::Result AutopilotControl::mix(double thrust, const Vector3d& torque_frd,
                                                         Eigen::Ref<Eigen::VectorXd> speeds_squared) {
  const Vector3d torque_flu = geometry::px4::flu_from_frd(torque_frd);
  const Eigen::Vector4d w(curve_.force(thrust), torque_flu.x(), torque_flu.y(), torque_flu.z());
  return allocation_->allocate(w, speeds_squared);
}

const AutopilotOutput& AutopilotControl::step(const VehicleAttitude& state, const AttitudeThrustSetpoint& setpoint,
                                              double dt) {
  OSPREY_DEMAND(dt > 0.0, "autopilot step: dt must be > 0");
  out_.rate_setpoint = rate_setpoint(state.q, setpoint.q, setpoint.yaw_rate);
  const Vector3d error = out_.rate_setpoint - state.rates;
  const Vector3d rate_derivative = have_last_ ? Vector3d((state.rates - last_rates_) / dt) : Vector3d::Zero();
  const Vector3d alpha = gains_.rate_p.cwiseProduct(error) + integral_ - gains_.rate_d.cwiseProduct(rate_derivative);
  out_.torque = inertia_frd_ * alpha;
  out_.force = curve_.force(setpoint.thrust);
  out_.mix = mix(setpoint.thrust, out_.torque, out_.speeds_squared);
  // Integrate where the mixer delivered the axis in full (no windup behind saturation).
  for (int i = 0; i < 3; ++i) {
    const bool saturated = i < 2 ? out_.mix.roll_pitch_scale < 1.0 : out_.mix.yaw_scale < 1.0;
    if (saturated) continue;
    const double bound = gains_.rate_integral_limit[i];
    integral_[i] = std::clamp(integral_[i] + gains_.rate_i[i] * error[i] * dt, -bound, bound);
  }
  last_rates_ = state.rates;
  have_last_ = true;
  return out_;
}

}  // namespace osprey::px4_emulator
