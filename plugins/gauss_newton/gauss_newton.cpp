// gauss_newton's solve: prepare, the initial iterate, iterations (normal equations, the damped
// and projected step, its line search, acceptance) until a stopping test holds.
#include "gauss_newton.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "osprey/ocp/llt.hpp"
#include "osprey/ocp/stabilized_rollout.hpp"
#include "osprey/plugin.hpp"

namespace osprey::gauss_newton {

namespace {

/// Damping used when mu has to grow from zero.
constexpr double kSmallestIncreasedDamping = 1e-9;
/// Statistics are reserved for this many iterations at most (longer runs grow them).
constexpr int kReservedIterations = 10000;

std::string format(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace

double GaussNewton::Run::elapsed() const { return std::chrono::duration<double>(Clock::now() - start).count(); }

SolverStatistics GaussNewton::DoSolve(const OptimalControlProblem& problem, const Trajectory& warm_start,
                                      const SolverBudget& budget, Trajectory& solution) {
  run_.start = Clock::now();
  run_.budget = budget;
  run_.message.clear();
  SolverStatistics stats;
  std::optional<ocp::ProblemEvaluator> evaluator;
  try {
    evaluator.emplace(problem);
  } catch (const std::exception& e) {
    run_.message = e.what();
    return finish(SolverStatus::InvalidProblem, stats);
  }
  ocp::ProblemEvaluator& ev = *evaluator;
  if (std::string error = prepare(ev); !error.empty()) {
    ev.initial_guess(solution);
    hold_finite_prefix(solution);
    run_.message = std::move(error);
    return finish(SolverStatus::InvalidProblem, stats);
  }
  const int reserve = std::min(budget.max_iterations, kReservedIterations) + 1;
  stats.cost.reserve(static_cast<std::size_t>(reserve));
  stats.gradient_norm.reserve(static_cast<std::size_t>(reserve));
  stats.regularization.reserve(static_cast<std::size_t>(reserve));
  stats.line_search_steps.reserve(static_cast<std::size_t>(reserve));

  // x0 and the warm start are checked by Solver::solve.
  run_.cost = initial_iterate(ev, warm_start);
  stats.cost.push_back(std::isfinite(run_.cost) ? run_.cost : std::numeric_limits<double>::infinity());
  std::optional<SolverStatus> status;
  if (!std::isfinite(run_.cost)) {
    status = SolverStatus::Diverged;
    run_.message = "the rollout of the initial controls is not finite";
  }
  run_.mu = s_.initial_damping;
  run_.growth = 2.0;
  while (!status) status = iterate(ev, stats);
  if (!std::isfinite(run_.cost)) hold_finite_prefix(traj_);
  ev.shape(solution);
  for (std::size_t k = 0; k < traj_.x.size(); ++k) solution.x[k] = traj_.x[k];
  for (std::size_t k = 0; k < traj_.u.size(); ++k) solution.u[k] = traj_.u[k];
  return finish(*status, stats);
}

double GaussNewton::initial_iterate(ocp::ProblemEvaluator& ev, const Trajectory& warm_start) {
  const OptimalControlProblem& problem = ev.problem();
  // The warm start's controls (fitted for the B-spline), else the guess.
  if (!warm_start.empty()) {
    ev.shape(traj_);
    for (std::size_t k = 0; k < traj_.u.size(); ++k) traj_.u[k] = warm_start.u[k];
  } else {
    ev.initial_guess(traj_);
  }
  param_.fit(traj_.u, xi_);
  xi_ = xi_.cwiseMax(lower_).cwiseMin(upper_);
  double cost = ShootingLeastSquares::rollout(ev, param_, xi_, traj_);
  if (!s_.stabilize) return cost;
  // The open-loop rollout of the initial controls may diverge through the unstable dynamics
  // when the start is off their plan (MPC: the previous plan shifted, or the hover guess from a
  // moving start). Roll out instead with the stabilizing feedback around a reference (the warm
  // start's states, else x0 at rest: the hover the guess holds) and keep the better start. The
  // gains are the stabilized shooting's own (shooting.hpp), which every iteration uses too.
  const bool warm_states = ocp::StabilizedRollout::usable_states(ev, warm_start);
  for (std::size_t k = 0; k < trial_.x.size(); ++k) {
    if (warm_states) {
      trial_.x[k] = warm_start.x[k];
    } else {
      trial_.x[k] = problem.x0;
      if (problem.model->floating_base()) trial_.x[k].tail(problem.model->nv()).setZero();
    }
  }
  for (std::size_t k = 0; k < trial_.u.size(); ++k) trial_.u[k] = traj_.u[k];
  reference_ = trial_;
  shooting_.linearize(ev, param_, reference_, true, true);
  const double stabilized = shooting_.rollout_stabilized(ev, xi_, reference_, trial_);
  if (std::isfinite(stabilized) && !(stabilized >= cost)) {
    std::swap(traj_, trial_);
    param_.fit(traj_.u, xi_);
    cost = stabilized;
  }
  return cost;
}

std::optional<SolverStatus> GaussNewton::iterate(ocp::ProblemEvaluator& ev, SolverStatistics& stats) {
  if (stats.iterations >= run_.budget.max_iterations) {
    run_.message = "reached max_iterations = " + std::to_string(run_.budget.max_iterations);
    return SolverStatus::BudgetExhausted;
  }
  if (run_.elapsed() >= run_.budget.max_time_s) {
    run_.message = "reached the time budget of " + format(run_.budget.max_time_s) + " s";
    return SolverStatus::BudgetExhausted;
  }
  shooting_.linearize(ev, param_, traj_, s_.stabilize);
  shooting_.normal_equations(param_);
  const Eigen::MatrixXd& G = shooting_.normal_matrix();
  const Eigen::VectorXd& g = shooting_.gradient();
  if (!g.allFinite() || !G.diagonal().allFinite()) {
    run_.message = "the Jacobian of the residuals is not finite at iteration " + std::to_string(stats.iterations + 1);
    return SolverStatus::Diverged;
  }
  const double gradient_norm = active_set(g);
  if (gradient_norm <= s_.gradient_tolerance) {
    run_.message = "projected gradient max-norm " + format(gradient_norm) + " <= gradient_tolerance";
    return SolverStatus::Converged;
  }
  // Marquardt scaling D = diag(J^T J) (floored), so that mu is unit-free: rotor inputs are
  // speeds squared (~1e5), joint torques ~1.
  const double floor = 1e-12 * std::max(G.diagonal().maxCoeff(), std::numeric_limits<double>::min());
  scaling_ = G.diagonal().cwiseMax(floor);
  const Step step = damped_step(ev, G, g);
  if (!step.accepted) return no_step(step);
  return accept(step, gradient_norm, stats);
}

GaussNewton::Step GaussNewton::damped_step(ocp::ProblemEvaluator& ev, const Eigen::MatrixXd& G,
                                           const Eigen::VectorXd& g) {
  Step step;
  step.trial_cost = run_.cost;
  step.used_damping = run_.mu;
  while (!step.accepted) {
    if (solve_step(G, g, run_.mu) && line_search(ev, G, g, step)) break;
    run_.mu = std::max(run_.mu * run_.growth, kSmallestIncreasedDamping);
    run_.growth *= 2.0;
    if (run_.mu > s_.max_damping) break;
  }
  return step;
}

bool GaussNewton::line_search(ocp::ProblemEvaluator& ev, const Eigen::MatrixXd& G, const Eigen::VectorXd& g,
                              Step& step) {
  step.alpha = 1.0;
  for (int ls = 0; ls <= s_.max_line_search_steps; ++ls, step.alpha *= 0.5) {
    if (ls > 0) ++step.halvings;
    // Projected step: onto the box, then the model's predicted decrease along it.
    xi_trial_ = (xi_ + step.alpha * step_).cwiseMax(lower_).cwiseMin(upper_);
    projected_ = xi_trial_ - xi_;
    Gs_.noalias() = G.selfadjointView<Eigen::Lower>() * projected_;
    step.predicted = -(g.dot(projected_) + 0.5 * projected_.dot(Gs_));
    if (!(step.predicted > 0.0)) continue;
    step.trial_cost = s_.stabilize ? shooting_.rollout_stabilized(ev, xi_trial_, traj_, trial_)
                                   : ShootingLeastSquares::rollout(ev, param_, xi_trial_, trial_);
    if (!std::isfinite(step.trial_cost)) continue;
    step.any_finite = true;
    const double actual = run_.cost - step.trial_cost;
    if (actual > 0.0 && actual >= s_.armijo * step.predicted) {
      step.accepted = true;
      step.used_damping = run_.mu;
      return true;
    }
  }
  return false;
}

SolverStatus GaussNewton::no_step(const Step& step) {
  if (!step.any_finite) {
    run_.message = "no trial step gave a finite rollout (damping up to max_damping " + format(s_.max_damping) + ")";
    return SolverStatus::Diverged;
  }
  if (std::abs(step.predicted) <= s_.cost_tolerance * run_.cost) {
    run_.message = "no further decrease within floating-point precision (cost " + format(run_.cost) + ")";
    return SolverStatus::Converged;
  }
  run_.message = "no decrease found with damping up to max_damping " + format(s_.max_damping);
  return SolverStatus::Diverged;
}

std::optional<SolverStatus> GaussNewton::accept(const Step& step, double gradient_norm, SolverStatistics& stats) {
  const double previous = run_.cost;
  const double ratio = (previous - step.trial_cost) / step.predicted;
  // The stabilized rollout applied u = v + K dx: the new point in v is those controls.
  if (s_.stabilize) param_.fit(trial_.u, xi_trial_);
  xi_.swap(xi_trial_);
  std::swap(traj_, trial_);
  run_.cost = step.trial_cost;
  ++stats.iterations;
  stats.cost.push_back(run_.cost);
  stats.gradient_norm.push_back(gradient_norm);
  stats.regularization.push_back(step.used_damping);
  stats.line_search_steps.push_back(step.halvings);
  // Gain-ratio update of the damping (Nielsen): a full step lowers mu by up to 3 when the
  // model predicted the decrease well; a step that needed backtracking raises it.
  if (step.alpha == 1.0) {
    run_.mu *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * ratio - 1.0, 3));
    run_.growth = 2.0;
  } else {
    run_.mu = std::max(2.0 * run_.mu, kSmallestIncreasedDamping);
  }
  run_.mu = std::clamp(run_.mu, s_.min_damping, s_.max_damping);
  if (step.alpha == 1.0 && ratio > 0.25 && previous - run_.cost <= s_.cost_tolerance * previous &&
      step.predicted <= s_.cost_tolerance * previous) {
    run_.message = "relative cost change " + format((previous - run_.cost) / previous) + " <= cost_tolerance";
    return SolverStatus::Converged;
  }
  return std::nullopt;
}

SolverStatistics GaussNewton::finish(SolverStatus status, SolverStatistics& stats) {
  stats.status = status;
  stats.message = std::move(run_.message);
  stats.solve_time_s = run_.elapsed();
  return SolverStatistics(std::move(stats));
}

std::string GaussNewton::prepare(ocp::ProblemEvaluator& ev) {
  const int N = ev.horizon(), nu = ev.nu();
  const int size = s_.parametrization == ControlParametrization::Kind::BSpline ? s_.knots * nu : N * nu;
  if (size > s_.max_decision_size)
    return "the decision vector would have " + std::to_string(size) + " entries (" +
           (s_.parametrization == ControlParametrization::Kind::BSpline ? std::to_string(s_.knots) + " knots"
                                                                        : "N = " + std::to_string(N)) +
           " x nu = " + std::to_string(nu) + "), more than max_decision_size = " + std::to_string(s_.max_decision_size);
  if (param_.kind() != s_.parametrization || param_.horizon() != N || param_.nu() != nu) {
    try {
      if (s_.parametrization == ControlParametrization::Kind::BSpline)
        param_.configure_bspline(N, nu, s_.degree, s_.knots);
      else
        param_.configure_controls(N, nu);
    } catch (const std::invalid_argument& e) {
      param_.clear();
      return e.what();
    }
  }
  shooting_.resize(ev, param_);
  const int n = param_.decision_size();
  if (xi_.size() != n) {
    xi_.setZero(n);
    xi_trial_.setZero(n);
    step_.setZero(n);
    projected_.setZero(n);
    Gs_.setZero(n);
    rhs_.setZero(n);
    scaling_.setZero(n);
    lower_.setZero(n);
    upper_.setZero(n);
    free_.setZero(n);
    H_.setZero(n, n);
    ocp::size_llt(llt_, n);
  }
  for (int i = 0; i < param_.blocks(); ++i) {
    lower_.segment(Eigen::Index{i} * nu, nu) = ev.u_min();
    upper_.segment(Eigen::Index{i} * nu, nu) = ev.u_max();
  }
  ev.shape(traj_);
  ev.shape(trial_);
  return {};
}

double GaussNewton::active_set(const Eigen::VectorXd& g) {
  double norm = 0.0;
  for (Eigen::Index i = 0; i < g.size(); ++i) {
    const double tol = 1e-12 * (1.0 + std::abs(upper_[i] - lower_[i]));
    const bool fixed = (xi_[i] <= lower_[i] + tol && g[i] > 0.0) || (xi_[i] >= upper_[i] - tol && g[i] < 0.0);
    free_[i] = fixed ? 0.0 : 1.0;
    if (!fixed) norm = std::max(norm, std::abs(g[i]));
  }
  return norm;
}

bool GaussNewton::solve_step(const Eigen::MatrixXd& G, const Eigen::VectorXd& g, double mu) {
  const Eigen::Index n = g.size();
  H_.triangularView<Eigen::Lower>() = G;
  H_.diagonal() += mu * scaling_;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (free_[i] != 0.0) continue;
    H_.row(i).head(i).setZero();
    H_.col(i).tail(n - i - 1).setZero();
    H_(i, i) = 1.0;
  }
  rhs_ = -g.cwiseProduct(free_);
  llt_.compute(H_);
  if (llt_.info() != Eigen::Success) return false;
  step_ = rhs_;
  llt_.solveInPlace(step_);
  return step_.allFinite();
}

void GaussNewton::hold_finite_prefix(Trajectory& traj) {
  std::size_t first = 1;
  while (first < traj.x.size() && traj.x[first].allFinite()) ++first;
  for (std::size_t k = first; k < traj.x.size(); ++k) traj.x[k] = traj.x[k - 1];
}

}  // namespace osprey::gauss_newton

OSPREY_PLUGIN(osprey::gauss_newton::GaussNewton)
