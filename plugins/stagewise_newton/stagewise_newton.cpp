// stagewise_newton's solve: prepare, the initial iterate, iterations (backward pass, line search,
// acceptance) until a stopping test holds. The passes themselves are in passes.cpp.
#include "stagewise_newton.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>

#include "osprey/plugin.hpp"

namespace osprey::stagewise_newton {

namespace {

// One allocation at most (the string), so that the allocation count of a solve does not depend
// on how it ended.
void set_message(SolverStatistics& stats, const char* format, ...) {
  char buffer[256];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buffer, sizeof buffer, format, args);
  va_end(args);
  stats.message = buffer;
}

}  // namespace

void StagewiseNewton::prepare(const OptimalControlProblem& problem) {
  // The evaluator holds the problem's residuals, so matches() cannot mistake a new residual at a
  // recycled address for the old one.
  if (!evaluator_ || !evaluator_->matches(problem)) {
    evaluator_.reset();
    evaluator_ = std::make_unique<ocp::ProblemEvaluator>(problem);  // validates; throws InputError
  }
  problem_ = &problem;
  const auto& m = evaluator_->model();
  if (!workspace_.has_shape(problem.horizon, m.nx(), m.ndx(), m.nu()))
    workspace_.resize(problem.horizon, m.nx(), m.ndx(), m.nu());
}

double StagewiseNewton::Run::elapsed() const { return std::chrono::duration<double>(Clock::now() - start).count(); }

SolverStatistics StagewiseNewton::DoSolve(const OptimalControlProblem& problem, const Trajectory& warm_start,
                                          const SolverBudget& budget, Trajectory& solution) {
  run_ = Run{Clock::now(), budget, std::max(0, budget.max_iterations), 0.0, nullptr};
  SolverStatistics stats;
  try {
    prepare(problem);
  } catch (const std::exception& e) {
    evaluator_.reset();
    stats.status = SolverStatus::InvalidProblem;
    stats.message = e.what();
    return stats;
  }
  // x0 and the warm start are checked by Solver::solve.
  start_statistics(stats);
  std::optional<SolverStatus> status = initial_iterate(warm_start, stats);
  while (!status) status = iterate(stats);
  return finish(*status, stats, solution);
}

void StagewiseNewton::start_statistics(SolverStatistics& stats) {
  const std::size_t capacity = at(std::min(run_.max_iterations, 100000)) + 2;
  stats.cost.reserve(capacity);
  stats.gradient_norm.reserve(capacity);
  stats.regularization.reserve(capacity);
  stats.line_search_steps.reserve(capacity);
  // A solve that ended beyond the limit restarts from the initial value.
  if (!(regularization_ <= settings_.regularization_max)) regularization_ = settings_.regularization_initial;
  regularization_ = std::max(regularization_, settings_.regularization_min);
  run_.debug = settings_.verbose && log().enabled(LogLevel::Debug) ? &log() : nullptr;
}

std::optional<SolverStatus> StagewiseNewton::initial_iterate(const Trajectory& warm_start, SolverStatistics& stats) {
  Workspace& w = workspace_;
  const int N = problem_->horizon;
  const DynamicsModel& model = evaluator_->model();
  // Initial controls: the warm start's (clamped into the box) or the evaluator's default guess.
  if (warm_start.empty()) {
    evaluator_->initial_guess(w.current);
  } else {
    for (int k = 0; k < N; ++k) w.current.u[at(k)] = warm_start.u[at(k)];
  }
  for (auto& u : w.current.u) evaluator_->clamp_controls(u);
  for (auto& k : w.k) k.setZero();

  double cost = rollout(w.current);
  if (settings_.stabilized_start) {
    // Worth a backward pass unless the open loop is already the plan: a finite rollout from x0
    // at rest without reference states (the default guess holds that rest).
    bool at_rest = !model.floating_base() || problem_->x0.tail(model.nv()).isZero(0.0);
    if (!std::isfinite(cost) || !warm_start.x.empty() || !at_rest) {
      const double stabilized = stabilized_rollout(warm_start);
      if (stabilized < cost) {
        std::swap(w.current, w.candidate);
        cost = stabilized;
      } else {
        cost = rollout(w.current);  // stabilized_rollout overwrote the states
      }
    }
  }
  stats.cost.push_back(cost);
  run_.cost = cost;
  if (!std::isfinite(cost)) {
    make_finite(w.current);
    set_message(stats, "diverged: the rollout of the initial guess has no finite cost");
    return SolverStatus::Diverged;
  }
  if (!linearize()) {
    set_message(stats, "diverged: non-finite derivatives at the initial guess");
    return SolverStatus::Diverged;
  }
  return std::nullopt;
}

std::optional<SolverStatus> StagewiseNewton::iterate(SolverStatistics& stats) {
  // Here the current iterate is linearized, unless the budget ended the last iteration.
  if (stats.iterations >= run_.max_iterations) {
    set_message(stats, "budget exhausted: max_iterations (%d) reached", run_.max_iterations);
    return SolverStatus::BudgetExhausted;
  }
  if (run_.elapsed() >= run_.budget.max_time_s) {
    set_message(stats, "budget exhausted: wall time %.3e s >= %.3e s", run_.elapsed(), run_.budget.max_time_s);
    return SolverStatus::BudgetExhausted;
  }
  // Backward pass; Quu not positive definite raises the regularization and sweeps again.
  BackwardResult result = backward_pass(regularization_);
  while (result == BackwardResult::NotPositiveDefinite) {
    regularization_ *= settings_.regularization_increase;
    if (regularization_ > settings_.regularization_max) break;
    result = backward_pass(regularization_);
  }
  if (result != BackwardResult::Ok) {
    ++stats.iterations;
    stats.regularization.push_back(regularization_);
    stats.line_search_steps.push_back(0);
    stats.cost.push_back(run_.cost);
    if (result == BackwardResult::NonFinite)
      set_message(stats, "diverged: the backward pass is not finite (cost curvature overflows)");
    else
      set_message(stats, "diverged: Quu not positive definite up to regularization_max %.3e",
                  settings_.regularization_max);
    return SolverStatus::Diverged;
  }
  // The scaled gradient of the current iterate, from this backward pass: a stationary point
  // ends the solve before the iteration counts.
  const double gradient = workspace_.gradient_norm;
  stats.gradient_norm.push_back(gradient);
  if (gradient <= settings_.gradient_tolerance) {
    set_message(stats, "converged: scaled gradient norm %.3e <= gradient_tolerance %.3e", gradient,
                settings_.gradient_tolerance);
    return SolverStatus::Converged;
  }
  ++stats.iterations;
  const double mu = regularization_;
  const LineSearch search = line_search();
  stats.regularization.push_back(mu);
  stats.line_search_steps.push_back(search.halvings);
  return search.accepted ? accept(search, gradient, mu, stats) : reject(mu, stats);
}

StagewiseNewton::LineSearch StagewiseNewton::line_search() {
  // Backtracking on the expected decrease -(alpha sum k^T Qu + alpha^2 sum 1/2 k^T Quu k).
  const Workspace& w = workspace_;
  const double cost = run_.cost;
  LineSearch search;
  for (;;) {
    const double alpha = search.alpha;
    const double expected = -(alpha * w.expected_linear + alpha * alpha * w.expected_quadratic);
    const double min_decrease = settings_.line_search_acceptance * expected;
    search.trial = forward_pass(alpha, cost, min_decrease);
    if (search.trial < cost && cost - search.trial >= min_decrease) {
      search.accepted = true;
      return search;
    }
    if (search.halvings >= settings_.line_search_max_steps || 0.5 * alpha < settings_.line_search_min_step)
      return search;
    search.alpha *= 0.5;
    ++search.halvings;
  }
}

std::optional<SolverStatus> StagewiseNewton::accept(const LineSearch& search, double gradient, double mu,
                                                    SolverStatistics& stats) {
  std::swap(workspace_.current, workspace_.candidate);
  const double change = run_.cost - search.trial, previous = run_.cost;
  run_.cost = search.trial;
  stats.cost.push_back(run_.cost);
  regularization_ = std::max(regularization_ / settings_.regularization_decrease, settings_.regularization_min);
  if (run_.debug) {
    char line[200];
    std::snprintf(line, sizeof line, "stagewise_newton it %d: cost %.9e gradient %.3e mu %.2e alpha %.4g (%d halvings)",
                  stats.iterations, run_.cost, gradient, mu, search.alpha, search.halvings);
    run_.debug->debug(line);
  }
  if (change <= settings_.cost_tolerance * std::abs(previous)) {
    set_message(stats, "converged: relative cost change %.3e <= cost_tolerance %.3e",
                change / std::max(std::abs(previous), std::numeric_limits<double>::min()), settings_.cost_tolerance);
    return SolverStatus::Converged;
  }
  // The budget ends the solve at the next iteration's head, without a linearization nobody would use.
  if (stats.iterations >= run_.max_iterations || run_.elapsed() >= run_.budget.max_time_s) return std::nullopt;
  if (!linearize()) {
    set_message(stats, "diverged: non-finite derivatives at iteration %d", stats.iterations);
    return SolverStatus::Diverged;
  }
  return std::nullopt;
}

std::optional<SolverStatus> StagewiseNewton::reject(double mu, SolverStatistics& stats) {
  const Workspace& w = workspace_;
  const double cost = run_.cost;
  stats.cost.push_back(cost);
  const double predicted = -(w.expected_linear + w.expected_quadratic);
  if (run_.debug) {
    char line[200];
    std::snprintf(line, sizeof line,
                  "stagewise_newton it %d: line search failed, cost %.9e predicted decrease %.3e mu %.2e",
                  stats.iterations, cost, predicted, mu);
    run_.debug->debug(line);
  }
  if (predicted <= settings_.cost_tolerance * std::abs(cost)) {
    set_message(stats, "converged: predicted decrease %.3e within cost_tolerance of the cost", predicted);
    return SolverStatus::Converged;
  }
  regularization_ *= settings_.regularization_increase;
  if (regularization_ > settings_.regularization_max) {
    set_message(stats, "diverged: no descent step up to regularization_max %.3e", settings_.regularization_max);
    return SolverStatus::Diverged;
  }
  return std::nullopt;
}

SolverStatistics StagewiseNewton::finish(SolverStatus status, SolverStatistics& stats, Trajectory& solution) {
  const Workspace& w = workspace_;
  const int N = problem_->horizon;
  stats.status = status;
  evaluator_->shape(solution);
  for (int k = 0; k < N; ++k) solution.u[at(k)] = w.current.u[at(k)];
  for (int k = 0; k <= N; ++k) solution.x[at(k)] = w.current.x[at(k)];
  stats.solve_time_s = run_.elapsed();
  return SolverStatistics(std::move(stats));
}

}  // namespace osprey::stagewise_newton

OSPREY_PLUGIN(osprey::stagewise_newton::StagewiseNewton)
