// Hover helpers for floating-base dynamics models (any osprey::DynamicsModel): the level
// attitude at a state's heading, that state level and at rest, and the controls that hold a state
// at rest. Used by problem files (`u_guess: hover`, `target: hover`), the NMPC's hold and hover
// references, the link failsafe and the manual reference. For a multibody model the closed form
// is osprey::multibody::Model::hover_controls (osprey/multibody/hover.hpp).
#pragma once

#include <Eigen/Core>

#include "osprey/families/dynamics_model.hpp"

namespace osprey::ocp {

/// The base orientation of the flat floating-base state `x` with roll and pitch removed: the
/// quaternion (w, x, y, z) of its heading.
Eigen::Vector4d level_quaternion(const Eigen::Ref<const Eigen::VectorXd>& x);

/// `x` level at its heading and at rest (zero velocities): the state a hover reference holds.
Eigen::VectorXd level_at_rest(const DynamicsModel& model, const Eigen::Ref<const Eigen::VectorXd>& x);

/// Controls that hold `x` at rest: the u minimizing |f(x_rest, u, dt) (-) x_rest| (x_rest = x with
/// zero velocities), found by a few Gauss-Newton steps on the model's own step and linearization
/// (so any DynamicsModel works). Throws InputError when no control holds the state (residual
/// acceleration above 1e-5 (m/s^2, rad/s^2), e.g. a tilted base) or when the result leaves the model's bounds.
/// Allocates (not for hot loops).
Eigen::VectorXd hover_controls(const DynamicsModel& model, const Eigen::Ref<const Eigen::VectorXd>& x, double dt);

}  // namespace osprey::ocp
