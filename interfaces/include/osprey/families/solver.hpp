// Plugin family 'solver': optimal control over a dynamics model (paper §III).
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "osprey/configurable.hpp"
#include "osprey/context.hpp"
#include "osprey/descriptor.hpp"
#include "osprey/families/dynamics_model.hpp"
#include "osprey/ocp/residual_base.hpp"
#include "osprey/params.hpp"

namespace osprey {

/// min_{u_0..u_{N-1}}  sum_{k=0}^{N} sum_{terms active at k} 1/2 |r(x_k, u_k)|^2
/// s.t. x_{k+1} = f(x_k, u_k, dt),  u_min <= u_k <= u_max                    (paper (9)-(12))
/// Stage N is terminal: only terms that do not use u apply there.
struct OptimalControlProblem {
  const DynamicsModel* model = nullptr;
  int horizon = 0;     ///< N
  double dt = 0.0;     ///< step [s]
  Eigen::VectorXd x0;  ///< initial state (nx)
  std::vector<CostTerm> costs;
  Eigen::VectorXd u_min, u_max;  ///< nu each; empty = the model's bounds
  /// Controls for the solver's own initial guess when no warm start is given (nu); empty = the
  /// midpoint of the bounds.
  Eigen::VectorXd u_guess;
};

struct Trajectory {
  std::vector<Eigen::VectorXd> x;  ///< N+1 states
  std::vector<Eigen::VectorXd> u;  ///< N controls
  bool empty() const { return u.empty(); }
};

enum class SolverStatus { Converged, BudgetExhausted, Diverged, InvalidProblem };

inline const char* status_name(SolverStatus s) {
  switch (s) {
    case SolverStatus::Converged: return "converged";
    case SolverStatus::BudgetExhausted: return "budget_exhausted";
    case SolverStatus::Diverged: return "diverged";
    case SolverStatus::InvalidProblem: return "invalid_problem";
  }
  return "?";
}

struct SolverStatistics {
  SolverStatus status = SolverStatus::InvalidProblem;
  int iterations = 0;
  std::vector<double> cost;  ///< after each iteration (index 0: the initial guess)
  /// First-order optimality measure per iteration, 0 at a KKT point of the box-constrained
  /// problem. Its scaling is the solver's (see its README): stagewise_newton reports the scaled
  /// norm sqrt(sum Qu_j^2 / Quu_jj) over the free controls (invariant to control units, in
  /// sqrt(cost)); gradient_tolerance parameters are on the same quantity the solver reports here.
  std::vector<double> gradient_norm;
  std::vector<double> regularization;  ///< per iteration
  std::vector<int> line_search_steps;  ///< per iteration (backtracking halvings)
  double solve_time_s = 0.0;
  std::string message;  ///< why it stopped
  double final_cost() const { return cost.empty() ? 0.0 : cost.back(); }
};

struct SolverBudget {
  int max_iterations = 100;
  double max_time_s = 1e9;  ///< wall-time budget
};

/// Solvers may keep a workspace across calls: solve() is not const and one solver object serves
/// one problem shape at a time (it reallocates when the shape changes, never inside iterations).
class Solver : public Configurable {
 public:
  static constexpr const char* kInterfaceName = "osprey.Solver";
  /// 2: DoConfigure(params) with context() and log() from Configurable (was DoConfigure(params, context)).
  static constexpr std::uint32_t kInterfaceVersion = 2;
  static constexpr PluginFamily kFamily = PluginFamily::Solver;
  using FamilyRoot = Solver;

  virtual ~Solver() = default;

  void configure(const Params& params, Context& context) {
    bind_context(context);
    DoConfigure(params);
  }
  /// Solves `problem` from `warm_start` (empty = the solver's own initial guess; the warm start's
  /// controls are used, its states recomputed by rollout). Never returns NaN: on failure the best
  /// trajectory found (at worst the rollout of the initial guess) and a status that says why.
  /// `solution` may be the same object as `warm_start`.
  ///
  /// Checks here, once for every solver, what the caller may change between solves of one problem
  /// (MPC moves x0 and passes the last plan): x0 has the model's nx entries, all finite, and a
  /// non-empty warm start has N controls of nu entries, all finite (its states are optional, used
  /// by a solver only where they have the problem's shape and are finite). Otherwise the status
  /// is `invalid_problem` with a message saying what is wrong, `solution` is left as it was, and
  /// DoSolve is not called. The rest of the problem (a model, N >= 1, dt, bounds, cost terms) is
  /// the solver's to check, through ocp::ProblemEvaluator. Allocation-free unless it fails.
  SolverStatistics solve(const OptimalControlProblem& problem, const Trajectory& warm_start, const SolverBudget& budget,
                         Trajectory& solution) {
    std::string error = check_start(problem, warm_start);
    if (error.empty()) return DoSolve(problem, warm_start, budget, solution);
    SolverStatistics stats;
    stats.status = SolverStatus::InvalidProblem;
    stats.message = std::move(error);
    return stats;
  }

 protected:
  virtual void DoConfigure(const Params& params) = 0;
  /// Called by solve() once x0 and the warm start are checked (see there).
  virtual SolverStatistics DoSolve(const OptimalControlProblem& problem, const Trajectory& warm_start,
                                   const SolverBudget& budget, Trajectory& solution) = 0;

 private:
  /// What is wrong with x0 or the warm start, or "" (see solve()). A problem without a model or
  /// horizon is left to DoSolve, which reports it.
  static std::string check_start(const OptimalControlProblem& problem, const Trajectory& warm_start) {
    if (problem.model != nullptr) {
      const DynamicsModel& m = *problem.model;
      if (problem.x0.size() != m.nx())
        return "optimal control problem: x0 has " + std::to_string(problem.x0.size()) +
               " entries, the model's state has " + std::to_string(m.nx());
      if (!problem.x0.allFinite()) return "optimal control problem: x0 is not finite";
    }
    if (warm_start.empty() || problem.model == nullptr || problem.horizon < 1) return {};
    if (warm_start.u.size() != static_cast<std::size_t>(problem.horizon))
      return "the warm start has " + std::to_string(warm_start.u.size()) +
             " controls, the horizon needs N = " + std::to_string(problem.horizon);
    const int nu = problem.model->nu();
    for (std::size_t k = 0; k < warm_start.u.size(); ++k) {
      if (warm_start.u[k].size() != nu)
        return "warm start control " + std::to_string(k) + " has " + std::to_string(warm_start.u[k].size()) +
               " entries, the model has nu = " + std::to_string(nu) + " controls";
      if (!warm_start.u[k].allFinite()) return "warm start control " + std::to_string(k) + " is not finite";
    }
    return {};
  }
};

}  // namespace osprey
