// Independent references of the solver conformance suite: the linear-quadratic problem on
// mock_dynamics with its finite-horizon LQR optimum (a Riccati recursion written out here, not
// taken from any solver), and the gradient of a rolled-out cost by the adjoint recursion.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "osprey/families/solver.hpp"
#include "osprey/ocp/evaluator.hpp"

namespace osprey::conformance {

/// min sum_{k<N} 1/2 (x_k - x_ref)^T Q (x_k - x_ref) + 1/2 (u_k - u_ref)^T R (u_k - u_ref)
///       + 1/2 (x_N - x_ref)^T Q_N (x_N - x_ref)
/// on mock_dynamics with n axes, x = (p, v), u = acceleration:
///   v' = v + dt (u - c v),  p' = p + dt v'   i.e.  x' = A x + B u.
/// Q, Q_N, R diagonal (the residuals are the SDK's state and control residuals).
struct LinearQuadratic {
  int axes = 2;
  int horizon = 25;
  double dt = 0.08;
  double damping = 0.4;
  Eigen::VectorXd x0, x_ref, q, q_final, u_ref, r;

  /// The default instance (2 axes, N = 25).
  static LinearQuadratic standard();
  /// Another shape (3 axes, N = 12), for solvers reused across problem shapes.
  static LinearQuadratic other_shape();

  /// {plugin: mock_dynamics, params: {...}} for this system.
  std::string model_spec(long nan_after_steps = -1) const;
  Eigen::MatrixXd A() const;
  Eigen::MatrixXd B() const;
  /// The problem on `model` (which must be mock_dynamics configured by model_spec()); empty
  /// bounds mean the model's (|u| <= 1e9, never binding).
  OptimalControlProblem problem(const DynamicsModel& model) const;

  /// x_0 = x0, x_{k+1} = A x_k + B u_k.
  Trajectory simulate(const std::vector<Eigen::VectorXd>& u) const;
  /// The cost of simulate(u), written out from the definition above.
  double cost(const std::vector<Eigen::VectorXd>& u) const;
  /// The unconstrained optimum: finite-horizon LQR with affine terms.
  Trajectory lqr() const;
  /// dJ/du_k of cost(u), by the adjoint recursion on A, B.
  std::vector<Eigen::VectorXd> gradient(const std::vector<Eigen::VectorXd>& u) const;
};

/// dJ/du_k of the rolled-out cost J(u_0..u_{N-1}) of any problem at the trajectory `t` (a
/// rollout of its controls), by the adjoint recursion with the model's linearization and the
/// evaluator's stage gradients: lambda_N = lx_N, g_k = lu_k + B_k^T lambda_{k+1},
/// lambda_k = lx_k + A_k^T lambda_{k+1} (trivialized coordinates, paper (15), (17)).
std::vector<Eigen::VectorXd> rollout_gradient(ocp::ProblemEvaluator& evaluator, const Trajectory& t);

/// Max-norm of the gradient projected on the box, each component multiplied by `scale`:
/// components at a bound (within 1e-9 (1 + |bound|)) whose descent direction leaves the box
/// count as zero.
double projected_gradient_norm(const std::vector<Eigen::VectorXd>& g, const Trajectory& t, const Eigen::VectorXd& u_min,
                               const Eigen::VectorXd& u_max, const Eigen::VectorXd& scale);

}  // namespace osprey::conformance
