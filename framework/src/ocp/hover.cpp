// Hover helpers (osprey/ocp/hover.hpp).
#include "osprey/ocp/hover.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <string>

#include "osprey/value.hpp"

namespace osprey::ocp {

Eigen::Vector4d level_quaternion(const Eigen::Ref<const Eigen::VectorXd>& x) {
  const Eigen::Quaterniond q(x[3], x[4], x[5], x[6]);
  const Eigen::Vector3d forward = q.normalized() * Eigen::Vector3d::UnitX();
  const double yaw = std::atan2(forward.y(), forward.x());
  return {std::cos(yaw / 2), 0.0, 0.0, std::sin(yaw / 2)};
}

Eigen::VectorXd level_at_rest(const DynamicsModel& model, const Eigen::Ref<const Eigen::VectorXd>& x) {
  Eigen::VectorXd out = x;
  out.tail(model.nv()).setZero();
  out.segment<4>(3) = level_quaternion(x);
  return out;
}

Eigen::VectorXd hover_controls(const DynamicsModel& model, const Eigen::Ref<const Eigen::VectorXd>& x, double dt) {
  if (x.size() != model.nx())
    throw InputError("hover controls: the state has " + std::to_string(x.size()) + " entries, expected " +
                     std::to_string(model.nx()));
  if (!(dt > 0)) throw InputError("hover controls: dt must be > 0");
  const int ndx = model.ndx(), nu = model.nu();
  Eigen::VectorXd rest = x;
  if (model.floating_base()) rest.tail(model.nv()).setZero();
  auto data = model.create_data();
  // Start inside the bounds (the midpoint where both are finite), then Gauss-Newton on
  // e(u) = f(rest, u) (-) rest with B = de/du, columns equilibrated (rotor inputs are ~1e5,
  // joint torques ~1): minimum-norm least-squares steps by complete orthogonal decomposition.
  Eigen::VectorXd u = Eigen::VectorXd::Zero(nu);
  for (int i = 0; i < nu; ++i) {
    const double lo = model.u_min()[i], hi = model.u_max()[i];
    u[i] = std::isfinite(lo) && std::isfinite(hi) ? 0.5 * (lo + hi)
           : std::isfinite(lo)                    ? lo
           : std::isfinite(hi)                    ? hi
                                                  : 0.0;
  }
  Eigen::VectorXd next(model.nx()), e(ndx);
  Eigen::MatrixXd A(ndx, ndx), B(ndx, nu);
  const auto residual = [&](const Eigen::VectorXd& uu) {
    model.step(rest, uu, dt, next, *data);
    model.difference(rest, next, e);
    return e.allFinite() ? e.norm() : std::numeric_limits<double>::infinity();
  };
  double norm = residual(u);
  for (int it = 0; it < 8 && norm > 1e-14; ++it) {
    model.linearize(rest, u, dt, A, B, *data);
    Eigen::VectorXd scale = B.colwise().norm().transpose();
    for (int i = 0; i < nu; ++i) scale[i] = scale[i] > 0 ? scale[i] : 1.0;
    const Eigen::MatrixXd Bs = B * scale.cwiseInverse().asDiagonal();
    const Eigen::VectorXd step = -(Bs.completeOrthogonalDecomposition().solve(e)).cwiseQuotient(scale);
    const Eigen::VectorXd trial = u + step;
    const double trial_norm = residual(trial);
    if (!(trial_norm < norm)) break;
    u = trial;
    norm = trial_norm;
  }
  residual(u);
  // The velocity part of e is dt times the acceleration that remains.
  const double accel = (model.floating_base() ? e.tail(model.nv()).norm() : e.norm()) / dt;
  if (!std::isfinite(accel) || accel > 1e-5)
    throw InputError("no controls hold this state at rest (the best leave an acceleration of " + std::to_string(accel) +
                     "; a tilted base cannot hover): give the controls as numbers");
  for (int i = 0; i < nu; ++i)
    if (u[i] < model.u_min()[i] - 1e-9 * (1 + std::abs(model.u_min()[i])) ||
        u[i] > model.u_max()[i] + 1e-9 * (1 + std::abs(model.u_max()[i])))
      throw InputError("the controls that hold this state at rest leave the model's bounds (u[" + std::to_string(i) +
                       "] = " + std::to_string(u[i]) + " outside [" + std::to_string(model.u_min()[i]) + ", " +
                       std::to_string(model.u_max()[i]) + "])");
  return u.cwiseMax(model.u_min()).cwiseMin(model.u_max());
}

}  // namespace osprey::ocp
