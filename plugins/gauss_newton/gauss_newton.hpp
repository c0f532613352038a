// gauss_newton: Gauss-Newton shooting (paper §III-C) with Levenberg-Marquardt damping, a
// backtracking line search and projected steps for the control bounds. README.md gives the
// algorithm and the parameters.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <chrono>
#include <optional>
#include <string>

#include "control_parametrization.hpp"
#include "osprey/families/solver.hpp"
#include "osprey/ocp/evaluator.hpp"
#include "shooting.hpp"

namespace osprey::gauss_newton {

struct Settings {
  ControlParametrization::Kind parametrization = ControlParametrization::Kind::Controls;
  bool stabilize = true;  ///< stabilized rollout (controls parametrization only)
  int degree = 3;
  int knots = 10;
  int max_decision_size = 600;
  double initial_damping = 1e-4;
  double min_damping = 1e-12;
  double max_damping = 1e12;
  int max_line_search_steps = 10;
  double armijo = 1e-4;
  double gradient_tolerance = 1e-9;
  double cost_tolerance = 1e-10;
};

class GaussNewton final : public Solver {
 public:
  static PluginDescriptor describe();  // parameters.cpp

 protected:
  void DoConfigure(const Params& p) override;  // parameters.cpp
  SolverStatistics DoSolve(const OptimalControlProblem& problem, const Trajectory& warm_start,
                           const SolverBudget& budget, Trajectory& solution) override;

 private:
  using Clock = std::chrono::steady_clock;
  /// One solve() call: its clock and budget, the current cost and damping, why it stopped.
  struct Run {
    Clock::time_point start;
    SolverBudget budget;
    double cost = 0.0;
    double mu = 0.0;      ///< Levenberg-Marquardt damping
    double growth = 2.0;  ///< factor of the next damping increase
    std::string message;
    double elapsed() const;
  };
  /// What the damped, projected step of one iteration found.
  struct Step {
    bool accepted = false;
    bool any_finite = false;  ///< some trial rollout was finite
    int halvings = 0;
    double trial_cost = 0.0, predicted = 0.0, alpha = 1.0, used_damping = 0.0;
  };

  /// Configures the parametrization and sizes the workspace; returns an error message or "".
  std::string prepare(ocp::ProblemEvaluator& ev);
  /// The initial decision vector (the warm start's controls, fitted for the B-spline, else the
  /// guess) and its rollout, stabilized where that is better; returns its cost.
  double initial_iterate(ocp::ProblemEvaluator& ev, const Trajectory& warm_start);
  /// One iteration: the budget tests, the normal equations, the gradient test, the damped step;
  /// a status when the solve ends (run_.message says why).
  std::optional<SolverStatus> iterate(ocp::ProblemEvaluator& ev, SolverStatistics& stats);
  /// Raises the damping until the projected line search finds a sufficient decrease, or beyond
  /// max_damping.
  Step damped_step(ocp::ProblemEvaluator& ev, const Eigen::MatrixXd& G, const Eigen::VectorXd& g);
  /// Backtracking on the projected step of solve_step(); true when a trial is accepted.
  bool line_search(ocp::ProblemEvaluator& ev, const Eigen::MatrixXd& G, const Eigen::VectorXd& g, Step& step);
  /// Why no step was accepted: a status and run_.message.
  SolverStatus no_step(const Step& step);
  /// The accepted trial becomes the current iterate; the damping update; converged or not.
  std::optional<SolverStatus> accept(const Step& step, double gradient_norm, SolverStatistics& stats);
  /// The status, run_.message and the solve time into the statistics.
  SolverStatistics finish(SolverStatus status, SolverStatistics& stats);

  /// Marks the bound-constrained variables (at a bound, with the gradient pushing outward) as
  /// fixed for this iteration; returns the max-norm of the projected gradient.
  double active_set(const Eigen::VectorXd& g);
  /// (J^T J + mu D) step = -J^T h on the free variables (the fixed ones get step 0), by Cholesky
  /// into the preallocated factor. False if the factorization fails.
  bool solve_step(const Eigen::MatrixXd& G, const Eigen::VectorXd& g, double mu);
  /// States from the first non-finite one on are held at the last finite state (never NaN out).
  static void hold_finite_prefix(Trajectory& traj);

  Settings s_;
  ControlParametrization param_;
  ShootingLeastSquares shooting_;
  Trajectory traj_, trial_, reference_;
  Eigen::VectorXd xi_, xi_trial_, step_, projected_, Gs_, rhs_, scaling_, lower_, upper_, free_;
  Eigen::MatrixXd H_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Run run_;
};

}  // namespace osprey::gauss_newton
