// The world-frame spatial momentum of a multibody state, for the conservation tests of the
// dynamics and the integrator: angular about the world origin, then linear, from M v.
#pragma once

#include <Eigen/Core>

#include "osprey/multibody/model.hpp"

namespace osprey::test {

inline Eigen::Matrix<double, 6, 1> world_momentum(const multibody::Model& model, multibody::Data& data,
                                                  const multibody::State& x) {
  model.compute_mass_matrix(data, x.r);
  const Eigen::Matrix<double, 6, 1> hb = (data.mass_matrix() * x.v).head<6>();
  Eigen::Matrix<double, 6, 1> hw;
  hw.tail<3>() = x.g.R * hb.tail<3>();
  hw.head<3>() = x.g.R * hb.head<3>() + x.g.p.cross(hw.tail<3>());
  return hw;
}

}  // namespace osprey::test
