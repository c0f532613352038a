// Plugin family 'solver': optimal control over a dynamics model (paper §III).
//
// Interface version 1 is the minimal contract: a problem (model, horizon, step, initial state,
// quadratic state/control tracking costs of (11)-(12), control bounds), a warm start and a budget
// in; a trajectory and statistics out. The optimal-control issue extends the cost description.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "osprey/context.hpp"
#include "osprey/descriptor.hpp"
#include "osprey/families/dynamics_model.hpp"
#include "osprey/params.hpp"

namespace osprey {

/// min  sum_k 1/2 |x_k - x_ref_k|^2_Q + 1/2 |u_k - u_ref_k|^2_R  +  1/2 |x_N - x_ref_N|^2_Qf
/// s.t. x_{k+1} = f(x_k, u_k, dt), u_min <= u_k <= u_max      (paper (9)-(12); "-" is the lift)
struct OptimalControlProblem {
  const DynamicsModel* model = nullptr;
  int horizon = 0;   ///< N
  double dt = 0.0;   ///< step [s]
  Eigen::VectorXd x0;                ///< nx
  std::vector<Eigen::VectorXd> x_ref;  ///< N+1 states (nx)
  std::vector<Eigen::VectorXd> u_ref;  ///< N controls (nu)
  Eigen::VectorXd Q, R, Qf;          ///< diagonal weights: ndx, nu, ndx
  Eigen::VectorXd u_min, u_max;      ///< nu; empty = the model's bounds
};

struct Trajectory {
  std::vector<Eigen::VectorXd> x;  ///< N+1 states
  std::vector<Eigen::VectorXd> u;  ///< N controls
};

enum class SolverStatus { Converged, BudgetExhausted, Diverged, InvalidProblem };

struct SolverStatistics {
  SolverStatus status = SolverStatus::InvalidProblem;
  int iterations = 0;
  std::vector<double> cost;           ///< per iteration
  std::vector<double> gradient_norm;  ///< per iteration
  std::vector<double> regularization; ///< per iteration
  std::vector<int> line_search_steps; ///< per iteration
  double solve_time_s = 0.0;
  std::string message;  ///< why it stopped
};

struct SolverBudget {
  int max_iterations = 100;
  double max_time_s = 1e9;  ///< wall-time budget
};

class Solver {
 public:
  static constexpr const char* kInterfaceName = "osprey.Solver";
  static constexpr std::uint32_t kInterfaceVersion = 1;
  static constexpr PluginFamily kFamily = PluginFamily::Solver;
  using FamilyRoot = Solver;

  virtual ~Solver() = default;

  void configure(const Params& params, Context& context) { DoConfigure(params, context); }
  /// Solves `problem` from `warm_start` (empty = the solver's own initial guess). Never returns
  /// NaN: on failure the best trajectory found, and a status that says why.
  SolverStatistics solve(const OptimalControlProblem& problem, const Trajectory& warm_start,
                         const SolverBudget& budget, Trajectory& solution) {
    return DoSolve(problem, warm_start, budget, solution);
  }

 protected:
  virtual void DoConfigure(const Params& params, Context& context) = 0;
  virtual SolverStatistics DoSolve(const OptimalControlProblem& problem, const Trajectory& warm_start,
                                   const SolverBudget& budget, Trajectory& solution) = 0;
};

}  // namespace osprey
