// The closed form of hover controls for a multirotor (paper §II): the minimum-norm rotor inputs
// that produce the wrench holding the base still. multibody::Model::hover_controls computes that
// wrench with its own dynamics (RNEA bias at rest, level base); sim_mujoco's Plant::hover with
// MuJoCo's inverse dynamics of the simulated vehicle; both solve for the rotor inputs here. For
// any DynamicsModel (no multibody model inside) the iterative counterpart is
// osprey::ocp::hover_controls (osprey/ocp/hover.hpp).
#pragma once

#include <Eigen/Core>

namespace osprey::multibody {

/// Rotor inputs u (one per column of the map) and how far they miss the wrench.
struct RotorHover {
  Eigen::VectorXd inputs;
  double residual = 0.0;  ///< |rotor_wrench u - wrench|
};

/// The minimum-norm least-squares u of rotor_wrench u = wrench (complete orthogonal
/// decomposition): rotor_wrench (6 x rotors) maps rotor inputs to the base wrench (torque, force),
/// `wrench` (6) is the wrench that holds the base still. The caller judges the residual (a tilted
/// base, or rotors that cannot produce a horizontal force, leave one). Allocates.
RotorHover hover_rotor_inputs(const Eigen::MatrixXd& rotor_wrench, const Eigen::VectorXd& wrench);

}  // namespace osprey::multibody
