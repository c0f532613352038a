// Hover controls (osprey/multibody/hover.hpp): the minimum-norm rotor inputs for a holding wrench,
// and Model::hover_controls, which holds the model still with its base level.
#include "osprey/multibody/hover.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <sstream>

#include "model_impl.hpp"
#include "osprey/multibody/model.hpp"
#include "validation.hpp"

namespace osprey::multibody {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::VectorXd;

RotorHover hover_rotor_inputs(const MatrixXd& rotor_wrench, const VectorXd& wrench) {
  RotorHover out;
  out.inputs = rotor_wrench.completeOrthogonalDecomposition().solve(wrench);
  out.residual = (rotor_wrench * out.inputs - wrench).norm();
  return out;
}

VectorXd Model::hover_controls(Data& data, const Eigen::Ref<const VectorXd>& r) const {
  const detail::ModelImpl& m = *impl_;
  const VectorXd v = VectorXd::Zero(m.nv);
  compute_bias(data, Matrix3d::Identity(), r, v);
  const VectorXd& b = data.bias();
  VectorXd u(m.nu);
  const RotorHover rotors = hover_rotor_inputs(m.B.topLeftCorner(6, m.nrot), b.head<6>());
  u.head(m.nrot) = rotors.inputs;
  u.tail(m.n) = b.tail(m.n);
  const double residual = rotors.residual;
  if (!(residual <= 1e-9 * std::max(1.0, b.head<6>().norm()))) {
    std::ostringstream out;
    out << "the rotors cannot hold the base still at this joint configuration (wrench residual " << residual << ")";
    detail::fail(m.description, out.str());
  }
  return u;
}

}  // namespace osprey::multibody
