// The initial iterate a solver needs under MPC: the initial controls rolled out through a
// stabilizing feedback, for every solver (built-in and third-party) to call.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

#include "osprey/families/solver.hpp"
#include "osprey/ocp/evaluator.hpp"

namespace osprey::ocp {

/// The open-loop rollout of an initial guess (the hover controls, or the previous plan shifted)
/// from a state off that guess's own trajectory diverges within a horizon on an unstable plant (a
/// multirotor, an arm held up against gravity): an MPC's first solve from a moving start, or a
/// replan after a disturbance, would end 'diverged' before its first iteration. This rolls the
/// initial controls u_ref out through a time-varying LQR feedback
///     u_k = clamp(u_ref_k + K_k (x_k (-) x_ref_k), u_min, u_max)
/// around reference states x_ref: the warm start's states when they have the problem's shape
/// and are finite, else x0 at rest (the hover the default guess holds). K_k are the LQR gains of
/// the cost's Gauss-Newton model along (x_ref, u_ref) (paper (15), (17)-(18)) with a unit weight
/// added on every tangent component of the state and 1 / range^2 on every control of finite
/// range, so that the feedback also holds the modes the cost leaves free (the arm's angles under
/// velocity-only costs, the attitude) without driving the controls to their bounds. Tangent
/// vectors are ordered (omega, nu, r, ...) as the paper orders them (dynamics_model.hpp).
///
/// One object serves one problem shape at a time: the first call for a new shape (horizon, nx,
/// ndx, nu) sizes the workspace; every other call is allocation-free.
class StabilizedRollout {
 public:
  /// The initial iterate of a solve, into `traj` (which must not be `warm_start`): the warm
  /// start's controls (the problem's default guess when `warm_start` is empty) clamped into the
  /// bounds and rolled out open loop; then, unless that rollout is finite, `warm_start` has no
  /// usable states and x0 is at rest (the open loop is then the plan), the stabilized rollout of
  /// the same controls, kept when it costs less. Returns the cost of `traj`, +infinity when no
  /// rollout is finite (its states are then finite all the same: held at the last finite one).
  /// The warm start's controls must have the problem's shape (Solver::solve checks it).
  double initial_iterate(ProblemEvaluator& evaluator, const Trajectory& warm_start, Trajectory& traj);

  /// The stabilized rollout of `traj.u` (the problem's shape; the initial controls u_ref) around
  /// the reference of `warm_start` (see the class comment); on return `traj` holds the controls
  /// actually applied and their states. Returns the cost, or +infinity when the rollout or its
  /// cost is not finite (states from the first non-finite one on held at the last finite one).
  double rollout(ProblemEvaluator& evaluator, const Trajectory& warm_start, Trajectory& traj);

  /// Whether `warm_start`'s states can be the reference: N + 1 finite states of nx.
  static bool usable_states(const ProblemEvaluator& evaluator, const Trajectory& warm_start);

  /// The feedback gain K_k (nu x ndx) of the last rollout().
  const Eigen::MatrixXd& gain(int k) const { return K_[static_cast<std::size_t>(k)]; }

 private:
  void resize(const ProblemEvaluator& evaluator);
  /// The reference state of stage k for the last usable_states() decision.
  const Eigen::VectorXd& reference(const Trajectory& warm_start, int k) const;
  /// K_k for k = N-1..0 by the backward Riccati recursion along (x_ref, traj.u).
  void compute_gains(ProblemEvaluator& evaluator, const Trajectory& warm_start, const Trajectory& traj);
  /// Stage k's gain from P (the value Hessian of stage k + 1); updates P to stage k's.
  void stage_gain(int k);

  int horizon_ = -1, nx_ = -1, ndx_ = -1, nu_ = -1;
  bool warm_states_ = false;
  std::vector<Eigen::MatrixXd> K_;
  Eigen::VectorXd rest_, control_weight_, lx_, lu_, dx_, no_control_;
  Eigen::MatrixXd lxx_, luu_, lux_, A_, B_, P_, PA_, PB_, Qxx_, Quu_, Qux_, Quu_regularized_, QuuK_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Trajectory trial_;
};

}  // namespace osprey::ocp
