// stagewise_newton: box-constrained DDP / Stagewise Newton on trivialized linearizations (paper
// §III-D, (15)-(20)), with the box QP of Tassa, Mansard & Todorov 2014 in the backward pass.
#pragma once

#include <Eigen/Core>
#include <chrono>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include "box_qp.hpp"
#include "kernels.hpp"
#include "osprey/context.hpp"
#include "osprey/families/solver.hpp"
#include "osprey/ocp/evaluator.hpp"

namespace osprey::stagewise_newton {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// Index of stage k in the per-stage vectors.
inline std::size_t at(int k) { return static_cast<std::size_t>(k); }

struct Settings {
  /// On the scaled gradient norm sqrt(sum_k sum_j free Qu_kj^2 / Quu_kjj) (README: "Scaled
  /// gradient"), in units of sqrt(cost), the same for every control unit.
  double gradient_tolerance = 1e-6;
  double cost_tolerance = 1e-9;  ///< on the relative cost change of an accepted step
  double regularization_initial = 1e-9;
  double regularization_min = 1e-12;
  double regularization_max = 1e10;
  double regularization_increase = 10.0;
  double regularization_decrease = 10.0;
  double line_search_min_step = 1e-4;
  double line_search_acceptance = 0.1;
  int line_search_max_steps = 20;
  bool verbose = false;
  /// Initial trajectory through a stabilizing feedback around the warm start's states (or x0 at
  /// rest) instead of the open-loop rollout of the initial controls (README: "Initial rollout").
  bool stabilized_start = true;
};

/// Everything one iteration touches, sized for one problem shape. Stage quantities are stacked
/// over z = (dx, du) (tangent vectors ordered (omega, nu, r, ...) as the paper orders them, see
/// dynamics_model.hpp) so that each stage of the Riccati sweep is two matrix products:
///   F_k = [A_k B_k] (15),  l_k = (lx, lu) (17),  L_k = [lxx .; lux luu] (18, lower triangle).
struct Workspace {
  /// Sizes every buffer. Allocates; only when the problem shape changes.
  void resize(int horizon, int nx, int ndx, int nu);
  bool has_shape(int horizon, int nx, int ndx, int nu) const {
    return horizon == horizon_ && nx == nx_ && ndx == ndx_ && nu == nu_;
  }

  int horizon_ = -1, nx_ = -1, ndx_ = -1, nu_ = -1;
  Trajectory current, candidate;                           // the accepted iterate and the line-search trial
  std::vector<Eigen::MatrixXd> F;                          // ndx x (ndx + nu), stages 0..N-1
  std::vector<Eigen::VectorXd> l;                          // ndx + nu, stages 0..N (lu = 0 at N)
  std::vector<Eigen::MatrixXd> L;                          // (ndx + nu)^2, stages 0..N, lower triangle
  std::vector<Eigen::VectorXd> k;                          // feed-forward steps
  std::vector<Eigen::MatrixXd> K;                          // feedback gains (free subspace)
  double expected_linear = 0.0, expected_quadratic = 0.0;  // sum k^T Qu, sum 1/2 k^T Quu k
  double gradient_norm = 0.0;  // the scaled gradient of the last backward pass (Settings::gradient_tolerance)
  Eigen::VectorXd Vx, q, lower, upper, dx, work_u, terminal_u;
  Eigen::MatrixXd Vxx, VF, Q, Quu, Quu_regularized, GK;
  Eigen::MatrixXd scratch;  // of the kernels (kernels.hpp)
  BoxQp qp;
};

class StagewiseNewton final : public Solver {
 public:
  static PluginDescriptor describe();

 protected:
  void DoConfigure(const Params& params) override;
  SolverStatistics DoSolve(const OptimalControlProblem& problem, const Trajectory& warm_start,
                           const SolverBudget& budget, Trajectory& solution) override;

 private:
  using Clock = std::chrono::steady_clock;
  enum class BackwardResult { Ok, NotPositiveDefinite, NonFinite };
  /// One solve() call: its clock and budget, the cost of the current iterate.
  struct Run {
    Clock::time_point start;
    SolverBudget budget;
    int max_iterations = 0;
    double cost = 0.0;
    Logger* debug = nullptr;  ///< verbose and the logger at debug level: where iterations are logged
    double elapsed() const;
  };
  /// What a backtracking line search found.
  struct LineSearch {
    bool accepted = false;
    double alpha = 1.0;
    double trial = kInfinity;  ///< the cost of the last trial
    int halvings = 0;
  };

  // ---- the solve (stagewise_newton.cpp) ----
  /// (Re)builds the evaluator and the workspace when the problem differs from the last one.
  void prepare(const OptimalControlProblem& problem);
  /// Reserves the statistics, restarts a regularization left beyond its limit.
  void start_statistics(SolverStatistics& stats);
  /// The initial controls (the warm start's or the default guess, clamped), rolled out open loop
  /// or through the stabilizing feedback, linearized; a status when that already ends the solve.
  std::optional<SolverStatus> initial_iterate(const Trajectory& warm_start, SolverStatistics& stats);
  /// One iteration from a linearized current iterate: the budget tests, the backward pass, the
  /// gradient test, the line search; a status when the solve ends.
  std::optional<SolverStatus> iterate(SolverStatistics& stats);
  /// Backtracking alpha = 1, 1/2, ... on the expected decrease of the last backward pass.
  LineSearch line_search();
  /// The accepted candidate becomes the current iterate (linearized unless the solve ends).
  std::optional<SolverStatus> accept(const LineSearch& search, double gradient, double mu, SolverStatistics& stats);
  /// A failed line search: the predicted-decrease test, then more regularization.
  std::optional<SolverStatus> reject(double mu, SolverStatistics& stats);
  /// The current iterate into `solution`, the status and the time into the statistics.
  SolverStatistics finish(SolverStatus status, SolverStatistics& stats, Trajectory& solution);

  // ---- the passes (passes.cpp) ----
  /// x_0 = problem.x0, x_{k+1} = f(x_k, u_k): the total cost, +infinity when not finite.
  double rollout(Trajectory& trajectory);
  /// The initial controls rolled out through the feedback of one backward pass around reference
  /// states (the warm start's, or x0 at rest), into workspace_.candidate; returns its cost.
  double stabilized_rollout(const Trajectory& warm_start);
  /// A_k, B_k and the cost derivatives along the current iterate; false if any is not finite.
  bool linearize();
  /// Riccati recursion with a box QP per stage at regularization mu; also the scaled gradient
  /// of the current iterate (Workspace::gradient_norm).
  BackwardResult backward_pass(double mu);
  /// Stage k of the backward pass: Q-function, regularization, scaled gradient, box QP, value
  /// function; adds stage k's share to `scaled_gradient`.
  BackwardResult backward_stage(int k, double mu, double& scaled_gradient);
  /// q and the lower triangle of Q of stage k from Vx, Vxx of stage k + 1; false if not finite.
  bool q_function(int k);
  /// Vx, Vxx of stage k from its Q-function and policy; the expected decrease's share.
  void value_function(int k);
  /// u = u_k + alpha k_ff + K (x_new (-) x_k), clamped, rolled out into the candidate: its cost.
  /// +infinity (the candidate left incomplete) as soon as the running sum of the non-negative
  /// stage costs fails the line search's test (sum < current, current - sum >= min_decrease):
  /// the total would fail it too, so the decision is the same as after the whole rollout.
  double forward_pass(double alpha, double current, double min_decrease);
  /// Holds the states from the first non-finite one at the last finite one.
  void make_finite(Trajectory& trajectory) const;

  Settings settings_;
  /// Levenberg-Marquardt regularization; persists across iterations and solve() calls (MPC).
  double regularization_ = 0.0;
  const OptimalControlProblem* problem_ = nullptr;
  /// Kept across solve() calls while ProblemEvaluator::matches(problem); it holds the residuals.
  std::unique_ptr<ocp::ProblemEvaluator> evaluator_;
  Workspace workspace_;
  Run run_;
};

}  // namespace osprey::stagewise_newton
