// The flat state vector of osprey::DynamicsModel for floating-base models, and its conversion to
// and from multibody::State:
//   x = (p[3], quaternion (w, x, y, z)[4], r[n], omega[3], nu[3], r_dot[n]),  nx = 13 + 2n.
#pragma once

#include <Eigen/Geometry>
#include <stdexcept>

#include "osprey/geometry/lie.hpp"
#include "osprey/multibody/model.hpp"

namespace osprey::multibody {

constexpr int flat_state_size(int joints) { return 13 + 2 * joints; }

/// Unpacks x into `out` (whose r and v already have the model's sizes). The quaternion is
/// normalized; a zero quaternion is an error.
inline void state_from_flat(const Eigen::Ref<const Eigen::VectorXd>& x, State& out) {
  const Eigen::Index n = out.r.size();
  if (x.size() != 13 + 2 * n) throw std::invalid_argument("flat state has the wrong size");
  out.g.p = x.head<3>();
  const Eigen::Quaterniond q(x[3], x[4], x[5], x[6]);
  const double norm = q.norm();
  if (!(norm > 1e-12)) throw std::invalid_argument("state quaternion is zero or not finite");
  out.g.R = Eigen::Quaterniond(q.coeffs() / norm).toRotationMatrix();
  out.r = x.segment(7, n);
  out.v = x.tail(6 + n);
}

/// Packs `s` into x (size 13 + 2n); the quaternion has w >= 0.
inline void flat_from_state(const State& s, Eigen::Ref<Eigen::VectorXd> x) {
  const Eigen::Index n = s.r.size();
  if (x.size() != 13 + 2 * n) throw std::invalid_argument("flat state has the wrong size");
  x.head<3>() = s.g.p;
  Eigen::Quaterniond q(s.g.R);
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  x[3] = q.w();
  x[4] = q.x();
  x[5] = q.y();
  x[6] = q.z();
  x.segment(7, n) = s.r;
  x.tail(6 + n) = s.v;
}

}  // namespace osprey::multibody
