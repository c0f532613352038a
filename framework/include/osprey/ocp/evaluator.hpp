// Preallocated evaluation of an OptimalControlProblem, shared by every solver (built-in and
// third-party): per-stage costs, trivialized gradients and Gauss-Newton Hessians (paper
// (17)-(18)), stacked residuals for Gauss-Newton shooting (§III-C), rollouts.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "osprey/families/solver.hpp"

namespace osprey::ocp {

class ProblemEvaluator {
 public:
  /// Checks the problem (model set, N >= 1, dt > 0, x0 finite with nx entries, cost stage ranges
  /// within [0, N], bound sizes, u_min <= u_max) and throws InputError naming what is wrong.
  /// Allocates every workspace. The evaluator shares ownership of the problem's residuals (a
  /// copy of its CostTerms), so they outlive it whatever the caller does with the problem's cost
  /// list. `problem` itself (x0 is read from it at every rollout, so MPC may move it between
  /// calls) and its model (a plain pointer in the problem) must outlive the evaluator.
  explicit ProblemEvaluator(const OptimalControlProblem& problem);
  ~ProblemEvaluator();
  ProblemEvaluator(const ProblemEvaluator&) = delete;
  ProblemEvaluator& operator=(const ProblemEvaluator&) = delete;

  /// True if this evaluator was built for `problem` as it is now: the same object, model,
  /// horizon, dt, cost terms (the same residual objects on the same stages) and given bounds and
  /// guess; only x0 may differ (it is read at every rollout). Solvers use it to keep one
  /// evaluator across solve() calls. Residual pointers compare safely: the evaluator holds its
  /// residuals, so none of them can be destroyed and another made at its address meanwhile.
  bool matches(const OptimalControlProblem& problem) const;

  const OptimalControlProblem& problem() const;
  const DynamicsModel& model() const;
  int horizon() const;
  int nx() const;
  int ndx() const;
  int nu() const;
  /// Control bounds: the problem's, or the model's where the problem gives none.
  const Eigen::VectorXd& u_min() const;
  const Eigen::VectorXd& u_max() const;
  /// The model workspace the evaluator uses; solvers may use it too (not concurrently).
  DynamicsData& model_data();

  /// Cost of stage k (0..N) at (x, u); at k == N u is ignored (pass any vector).
  double stage_cost(int k, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u);
  /// Cost of stage k and its derivatives: gradient lx (ndx), lu (nu) and Gauss-Newton Hessian
  /// lxx = Rx^T Rx (ndx x ndx), luu (nu x nu), lux = Ru^T Rx (nu x ndx). At k == N, lu, luu, lux
  /// are set to zero. lxx and luu are exactly symmetric. Each term adds its share through
  /// Residual::add_gauss_newton (structured Jacobians are not multiplied out densely).
  /// Allocation-free.
  double stage_derivatives(int k, const Eigen::Ref<const Eigen::VectorXd>& x,
                           const Eigen::Ref<const Eigen::VectorXd>& u, Eigen::Ref<Eigen::VectorXd> lx,
                           Eigen::Ref<Eigen::VectorXd> lu, Eigen::Ref<Eigen::MatrixXd> lxx,
                           Eigen::Ref<Eigen::MatrixXd> luu, Eigen::Ref<Eigen::MatrixXd> lux);
  /// Total residual size of stage k (sum of its active terms' sizes).
  int stage_residual_size(int k) const;
  /// Stacked residual of stage k (stage_residual_size(k) rows) and its Jacobians Rx, Ru.
  void stage_residual(int k, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u,
                      Eigen::Ref<Eigen::VectorXd> r, Eigen::Ref<Eigen::MatrixXd> Rx, Eigen::Ref<Eigen::MatrixXd> Ru);

  /// Gives `traj` this problem's shape (N+1 states of nx, N controls of nu); allocates only when
  /// the shape differs.
  void shape(Trajectory& traj) const;
  /// x_0 = problem.x0, x_{k+1} = f(x_k, u_k); returns the total cost, or +infinity if a state or
  /// the cost is not finite. The trajectory never holds a non-finite state: from the first one on,
  /// the states are held at the last finite state. Allocation-free for a shaped trajectory.
  double rollout(Trajectory& traj);
  /// Total cost of a trajectory as it is (no rollout).
  double total_cost(const Trajectory& traj);
  /// The default initial guess: u_k = problem.u_guess (or the bounds' midpoint), rolled out.
  void initial_guess(Trajectory& traj);
  /// Warm start for MPC: shifts `previous` one stage (u_k <- u_{k+1}, the last control repeated)
  /// into `traj` and rolls it out from problem.x0.
  void shift_warm_start(const Trajectory& previous, Trajectory& traj);
  /// Clamps u into [u_min, u_max] in place.
  void clamp_controls(Eigen::Ref<Eigen::VectorXd> u) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace osprey::ocp
