#include "stagewise_newton.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>

#include "osprey/plugin.hpp"

namespace osprey::stagewise_newton {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
using Clock = std::chrono::steady_clock;

std::size_t at(int k) { return static_cast<std::size_t>(k); }

// Copies the lower triangle onto the upper one.
void symmetrize_from_lower(Eigen::MatrixXd& M) {
  for (Eigen::Index j = 1; j < M.cols(); ++j)
    for (Eigen::Index i = 0; i < j; ++i) M(i, j) = M(j, i);
}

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

// ---- workspace ----------------------------------------------------------------------------------

void Workspace::resize(int horizon, int nx, int ndx, int nu) {
  horizon_ = horizon;
  nx_ = nx;
  ndx_ = ndx;
  nu_ = nu;
  const auto n = at(horizon);
  const int nz = ndx + nu;
  for (Trajectory* t : {&current, &candidate}) {
    t->x.assign(n + 1, Eigen::VectorXd::Zero(nx));
    t->u.assign(n, Eigen::VectorXd::Zero(nu));
  }
  F.assign(n, Eigen::MatrixXd::Zero(ndx, nz));
  l.assign(n + 1, Eigen::VectorXd::Zero(nz));
  L.assign(n + 1, Eigen::MatrixXd::Zero(nz, nz));
  k.assign(n, Eigen::VectorXd::Zero(nu));
  K.assign(n, Eigen::MatrixXd::Zero(nu, ndx));
  for (Eigen::VectorXd* v : {&Vx, &dx}) v->setZero(ndx);
  for (Eigen::VectorXd* v : {&lower, &upper, &work_u, &terminal_u}) v->setZero(nu);
  q.setZero(nz);
  Vxx.setZero(ndx, ndx);
  VF.setZero(ndx, nz);
  Q.setZero(nz, nz);
  for (Eigen::MatrixXd* m : {&Quu, &Quu_regularized}) m->setZero(nu, nu);
  GK.setZero(nu, ndx);
  scratch.setZero(std::max(kernels::scratch_size(nz, ndx), kernels::scratch_size(ndx, nu)), 1);
  qp.resize(nu, ndx);
}

// ---- plugin -------------------------------------------------------------------------------------

PluginDescriptor StagewiseNewton::describe() {
  PluginDescriptor d;
  d.name = "stagewise_newton";
  d.version = "1.0.0";
  d.description =
      "Box-constrained DDP / Stagewise Newton (paper §III-D): Gauss-Newton Riccati sweep on trivialized "
      "linearizations, a projected-Newton box QP per stage for the control bounds, Levenberg-Marquardt "
      "regularization and a backtracking line search on the expected decrease";
  const Settings s;
  d.params = {
      ParamSpec::real("gradient_tolerance", s.gradient_tolerance)
          .range(0, 1e10)
          .describe("converged when the scaled gradient norm sqrt(sum over stages and free controls of "
                    "Qu_j^2 / Quu_jj) is at most this [sqrt(cost)]: the Q-function gradient of every control "
                    "divided by the square root of its curvature, so rotor speeds squared and joint torques "
                    "weigh alike; controls held at a bound by the gradient are left out"),
      ParamSpec::real("cost_tolerance", s.cost_tolerance)
          .range(0, 1)
          .describe("converged when an accepted step (or, after a failed line search, the predicted step) "
                    "changes the cost by at most this fraction of it"),
      ParamSpec::real("regularization_initial", s.regularization_initial)
          .range(1e-20, 1e20)
          .describe("first Levenberg-Marquardt regularization mu: Quu + mu diag(Quu) (diagonal scaling keeps it "
                    "meaningful for rotor speeds squared and joint torques alike); later solves continue from the "
                    "last value"),
      ParamSpec::real("regularization_min", s.regularization_min).range(1e-20, 1e20).describe("lower limit of mu"),
      ParamSpec::real("regularization_max", s.regularization_max)
          .range(1e-20, 1e20)
          .describe("mu beyond this ends the solve as diverged"),
      ParamSpec::real("regularization_increase", s.regularization_increase)
          .range(1.01, 1e6)
          .describe("mu is multiplied by this when Quu is not positive definite or the line search fails"),
      ParamSpec::real("regularization_decrease", s.regularization_decrease)
          .range(1.01, 1e6)
          .describe("mu is divided by this after an accepted step"),
      ParamSpec::real("line_search_min_step", s.line_search_min_step)
          .range(1e-16, 1)
          .describe("smallest step alpha tried by the backtracking line search (alpha = 1, 1/2, 1/4, ...)"),
      ParamSpec::real("line_search_acceptance", s.line_search_acceptance)
          .range(0, 0.99)
          .describe("a step is accepted when the actual decrease is at least this fraction of the decrease "
                    "the quadratic model predicts (and the cost decreases)"),
      ParamSpec::integer("line_search_max_steps", s.line_search_max_steps)
          .range(0, 60)
          .describe("most halvings of alpha per iteration"),
      ParamSpec::boolean("stabilized_start", s.stabilized_start)
          .describe("roll the initial controls out through a stabilizing feedback around the warm start's states "
                    "(or x0 at rest) and keep it when it beats the open-loop rollout (MPC from a state off the plan)"),
      ParamSpec::boolean("verbose", s.verbose)
          .describe("log every iteration through the context logger at debug level"),
  };
  return d;
}

void StagewiseNewton::DoConfigure(const Params& p) {
  settings_.gradient_tolerance = p.get_double("gradient_tolerance");
  settings_.cost_tolerance = p.get_double("cost_tolerance");
  settings_.regularization_initial = p.get_double("regularization_initial");
  settings_.regularization_min = p.get_double("regularization_min");
  settings_.regularization_max = p.get_double("regularization_max");
  settings_.regularization_increase = p.get_double("regularization_increase");
  settings_.regularization_decrease = p.get_double("regularization_decrease");
  settings_.line_search_min_step = p.get_double("line_search_min_step");
  settings_.line_search_acceptance = p.get_double("line_search_acceptance");
  settings_.line_search_max_steps = static_cast<int>(p.get_int("line_search_max_steps"));
  settings_.verbose = p.get_bool("verbose");
  settings_.stabilized_start = p.get_bool("stabilized_start");
  if (settings_.regularization_min > settings_.regularization_max)
    throw InputError(p.where("regularization_min"),
                     "regularization_min (" + std::to_string(settings_.regularization_min) +
                         ") must not exceed regularization_max (" + std::to_string(settings_.regularization_max) + ")");
  if (settings_.regularization_initial < settings_.regularization_min ||
      settings_.regularization_initial > settings_.regularization_max)
    throw InputError(p.where("regularization_initial"),
                     "regularization_initial must lie within [regularization_min, regularization_max]");
  regularization_ = settings_.regularization_initial;
}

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

double StagewiseNewton::rollout(Trajectory& t) {
  const DynamicsModel& m = evaluator_->model();
  DynamicsData& data = evaluator_->model_data();
  const int N = problem_->horizon;
  t.x[0] = problem_->x0;
  double cost = 0.0;
  for (int k = 0; k < N; ++k) {
    cost += evaluator_->stage_cost(k, t.x[at(k)], t.u[at(k)]);
    m.step(t.x[at(k)], t.u[at(k)], problem_->dt, t.x[at(k) + 1], data);
    if (!t.x[at(k) + 1].allFinite()) return kInfinity;
  }
  cost += evaluator_->stage_cost(N, t.x[at(N)], workspace_.terminal_u);
  return std::isfinite(cost) ? cost : kInfinity;
}

bool StagewiseNewton::linearize() {
  Workspace& w = workspace_;
  const DynamicsModel& m = evaluator_->model();
  DynamicsData& data = evaluator_->model_data();
  const int N = problem_->horizon, ndx = w.ndx_, nu = w.nu_;
  const Trajectory& t = w.current;
  double check = 0.0;  // NaN and infinity propagate into the sum
  for (int k = 0; k <= N; ++k) {
    const std::size_t s = at(k);
    const auto& u = k < N ? t.u[s] : w.terminal_u;
    Eigen::MatrixXd& L = w.L[s];
    Eigen::VectorXd& l = w.l[s];
    if (k < N) {
      Eigen::MatrixXd& F = w.F[s];
      m.linearize(t.x[s], u, problem_->dt, F.leftCols(ndx), F.rightCols(nu), data);
      check += F.sum();
    }
    evaluator_->stage_derivatives(k, t.x[s], u, l.head(ndx), l.tail(nu), L.topLeftCorner(ndx, ndx),
                                  L.bottomRightCorner(nu, nu), L.bottomLeftCorner(nu, ndx));
    check += l.sum() + L.sum();
  }
  return std::isfinite(check);
}

StagewiseNewton::BackwardResult StagewiseNewton::backward_pass(double mu) {
  Workspace& w = workspace_;
  const int N = problem_->horizon, ndx = w.ndx_, nu = w.nu_;
  const Eigen::VectorXd& u_min = evaluator_->u_min();
  const Eigen::VectorXd& u_max = evaluator_->u_max();
  w.Vx = w.l[at(N)].head(ndx);
  w.Vxx = w.L[at(N)].topLeftCorner(ndx, ndx);
  symmetrize_from_lower(w.Vxx);
  w.expected_linear = 0.0;
  w.expected_quadratic = 0.0;
  double scaled_gradient = 0.0;  // sum of Qu_j^2 / Quu_jj over the free controls
  for (int k = N - 1; k >= 0; --k) {
    const std::size_t s = at(k);
    const Eigen::MatrixXd& F = w.F[s];
    // Q-function of stage k around the current iterate with Gauss-Newton Hessians (17)-(18):
    //   q = l + F^T Vx,  Q = L + F^T Vxx F  (lower triangle; blocks Qxx, Qux, Quu).
    w.q = w.l[s];
    kernels::add_transpose_times(F, w.Vx, w.q);
    kernels::multiply(w.Vxx, F, w.VF);
    w.Q = w.L[s];
    kernels::add_lower_transpose_product(1.0, F, w.VF, w.Q, w.scratch);
    const auto Qx = w.q.head(ndx);
    const auto Qu = w.q.tail(nu);
    const auto Qxx = w.Q.topLeftCorner(ndx, ndx);
    const auto Qux = w.Q.bottomLeftCorner(nu, ndx);
    w.Quu = w.Q.bottomRightCorner(nu, nu);
    symmetrize_from_lower(w.Quu);
    if (!std::isfinite(w.q.sum() + w.Quu.sum() + Qux.sum())) return BackwardResult::NonFinite;

    // Levenberg-Marquardt with Marquardt's diagonal scaling: the curvature along rotor inputs
    // (speeds squared, ~1e5) and joint torques differs by ~1e15, so mu I would either swamp the
    // rotors or not regularize the joints at all.
    const double max_diagonal = w.Quu.diagonal().maxCoeff();
    const double floor = max_diagonal > 0.0 ? std::numeric_limits<double>::epsilon() * max_diagonal : 1.0;
    w.Quu_regularized = w.Quu;
    for (int j = 0; j < nu; ++j) w.Quu_regularized(j, j) += mu * std::max(w.Quu(j, j), floor);

    // The convergence measure (README, "Scaled gradient"): Qu_j / sqrt(Quu_jj) is invariant to the
    // unit of u_j (rotor speeds squared ~1e5 and joint torques ~1 alike); Qu_j^2 / (2 Quu_jj) is
    // the decrease a Newton step along u_j alone would predict. Controls at a bound with the
    // gradient pointing out of the box satisfy their KKT condition and are left out.
    for (int j = 0; j < nu; ++j) {
      const double g = Qu[j], u = w.current.u[s][j];
      const bool held = (u <= u_min[j] && g > 0.0) || (u >= u_max[j] && g < 0.0);
      if (!held) scaled_gradient += g * g / std::max(w.Quu(j, j), floor);
    }

    // The box QP on the step: u_min - u_k <= du <= u_max - u_k (Tassa et al. 2014), warm-started
    // from the previous iteration's step at this stage.
    w.lower = u_min - w.current.u[s];
    w.upper = u_max - w.current.u[s];
    w.work_u = Qu;
    if (w.qp.solve(w.Quu_regularized, w.work_u, w.lower, w.upper, w.k[s]) != BoxQp::Result::Solved)
      return BackwardResult::NotPositiveDefinite;
    Eigen::MatrixXd& K = w.K[s];
    w.qp.free_gain(Qux, K);
    const Eigen::VectorXd& kff = w.k[s];

    // Value function, with Quu unregularized:
    //   Vx  = Qx + K^T (Quu k + Qu) + Qux^T k
    //   Vxx = Qxx + K^T Quu K + K^T Qux + Qux^T K = Qxx - K^T (Quu + 2 mu D) K,
    // the second form because Qux_f = -(Quu + mu D)_ff K_f on the free rows and K is zero on the
    // clamped ones; it is symmetric by construction and costs half as much.
    w.work_u.noalias() = w.Quu * kff;
    w.expected_linear += kff.dot(Qu);
    w.expected_quadratic += 0.5 * kff.dot(w.work_u);
    w.work_u += Qu;
    w.Vx = Qx;
    w.Vx.noalias() += K.transpose() * w.work_u;
    w.Vx.noalias() += Qux.transpose() * kff;
    // Quu_regularized becomes G = Quu + 2 mu D (the QP is done with it).
    for (int j = 0; j < nu; ++j) w.Quu_regularized(j, j) += w.Quu_regularized(j, j) - w.Quu(j, j);
    w.GK.noalias() = w.Quu_regularized.lazyProduct(K);
    w.Vxx.triangularView<Eigen::Lower>() = Qxx;
    kernels::add_lower_transpose_product(-1.0, K, w.GK, w.Vxx, w.scratch);
    symmetrize_from_lower(w.Vxx);
  }
  if (!std::isfinite(w.expected_linear + w.expected_quadratic + w.Vxx.sum() + scaled_gradient))
    return BackwardResult::NonFinite;
  w.gradient_norm = std::sqrt(scaled_gradient);
  return BackwardResult::Ok;
}

double StagewiseNewton::forward_pass(double alpha, double current, double min_decrease) {
  Workspace& w = workspace_;
  const DynamicsModel& m = evaluator_->model();
  DynamicsData& data = evaluator_->model_data();
  const Eigen::VectorXd& u_min = evaluator_->u_min();
  const Eigen::VectorXd& u_max = evaluator_->u_max();
  const int N = problem_->horizon;
  Trajectory& c = w.candidate;
  const Trajectory& t = w.current;
  c.x[0] = problem_->x0;
  double cost = 0.0;
  for (int k = 0; k < N; ++k) {
    const std::size_t s = at(k);
    m.difference(t.x[s], c.x[s], w.dx);  // x_new (-) x_k, a tangent vector at x_k
    c.u[s] = t.u[s] + alpha * w.k[s];
    c.u[s].noalias() += w.K[s] * w.dx;
    // The QP keeps u_k + k_ff inside the box; this guards round-off and the feedback term.
    c.u[s] = c.u[s].cwiseMax(u_min).cwiseMin(u_max);
    cost += evaluator_->stage_cost(k, c.x[s], c.u[s]);
    // Stage costs are sums of squares, so the rounded running sum never decreases: once it fails
    // the acceptance test (cost < current, current - cost >= min_decrease), so does the total.
    if (!(cost < current && current - cost >= min_decrease)) return kInfinity;
    m.step(c.x[s], c.u[s], problem_->dt, c.x[s + 1], data);
    if (!c.x[s + 1].allFinite()) return kInfinity;
  }
  cost += evaluator_->stage_cost(N, c.x[at(N)], w.terminal_u);
  return std::isfinite(cost) ? cost : kInfinity;
}

double StagewiseNewton::stabilized_rollout(const Trajectory& warm_start) {
  Workspace& w = workspace_;
  const DynamicsModel& m = evaluator_->model();
  const int N = problem_->horizon, ndx = w.ndx_, nu = w.nu_;
  bool warm_states = warm_start.x.size() == at(N) + 1;
  for (std::size_t i = 0; warm_states && i < warm_start.x.size(); ++i)
    warm_states = warm_start.x[i].size() == m.nx() && warm_start.x[i].allFinite();
  for (int k = 0; k <= N; ++k) {
    Eigen::VectorXd& x = w.current.x[at(k)];
    if (warm_states) {
      x = warm_start.x[at(k)];
    } else {
      x = problem_->x0;
      if (m.floating_base()) x.tail(m.nv()).setZero();
    }
  }
  if (!linearize()) return kInfinity;
  // The gains of the cost's own model leave free what the cost does not weigh (the arm held up
  // against gravity, the attitude under velocity-only costs), and those modes diverge within a
  // horizon. For these gains only: a unit weight on every tangent component, and a full control
  // range costing as much.
  const Eigen::VectorXd& u_min = evaluator_->u_min();
  const Eigen::VectorXd& u_max = evaluator_->u_max();
  for (int k = 0; k <= N; ++k) {
    Eigen::MatrixXd& L = w.L[at(k)];
    L.diagonal().head(ndx).array() += 1.0;
    if (k == N) continue;
    for (int j = 0; j < nu; ++j) {
      const double range = u_max[j] - u_min[j];
      if (std::isfinite(range) && range > 0.0) L(ndx + j, ndx + j) += 1.0 / (range * range);
    }
  }
  BackwardResult result = backward_pass(regularization_);
  for (double mu = std::max(regularization_, 1e-9); result == BackwardResult::NotPositiveDefinite && mu < 1e6;
       mu *= 100)
    result = backward_pass(mu);
  for (auto& kff : w.k) kff.setZero();
  if (result != BackwardResult::Ok) return kInfinity;
  // alpha = 0: the initial controls plus the feedback on the deviation from the reference.
  return forward_pass(0.0, kInfinity, -kInfinity);
}

void StagewiseNewton::make_finite(Trajectory& t) const {
  for (std::size_t i = 1; i < t.x.size(); ++i)
    if (!t.x[i].allFinite()) t.x[i] = t.x[i - 1];
}

SolverStatistics StagewiseNewton::DoSolve(const OptimalControlProblem& problem, const Trajectory& warm_start,
                                          const SolverBudget& budget, Trajectory& solution) {
  const Clock::time_point start = Clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  SolverStatistics stats;
  try {
    prepare(problem);
  } catch (const std::exception& e) {
    evaluator_.reset();
    stats.status = SolverStatus::InvalidProblem;
    stats.message = e.what();
    return stats;
  }
  Workspace& w = workspace_;
  const int N = problem.horizon, nu = w.nu_;
  const DynamicsModel& model = evaluator_->model();
  // The problem object is reused by MPC callers: x0 may change between solves.
  if (problem.x0.size() != model.nx() || !problem.x0.allFinite()) {
    stats.status = SolverStatus::InvalidProblem;
    set_message(stats, "x0 must have %d finite entries", model.nx());
    return stats;
  }

  // Initial controls: the warm start's (clamped into the box) or the evaluator's default guess.
  if (warm_start.empty()) {
    evaluator_->initial_guess(w.current);
  } else {
    if (warm_start.u.size() != at(N)) {
      stats.status = SolverStatus::InvalidProblem;
      set_message(stats, "warm start has %zu controls, the horizon needs %d", warm_start.u.size(), N);
      return stats;
    }
    for (int k = 0; k < N; ++k) {
      const Eigen::VectorXd& u = warm_start.u[at(k)];
      if (u.size() != nu || !u.allFinite()) {
        stats.status = SolverStatus::InvalidProblem;
        set_message(stats, "warm start control %d must have %d finite entries", k, nu);
        return stats;
      }
      w.current.u[at(k)] = u;
    }
  }
  for (auto& u : w.current.u) evaluator_->clamp_controls(u);
  for (auto& k : w.k) k.setZero();

  const int max_iterations = std::max(0, budget.max_iterations);
  const std::size_t capacity = at(std::min(max_iterations, 100000)) + 2;
  stats.cost.reserve(capacity);
  stats.gradient_norm.reserve(capacity);
  stats.regularization.reserve(capacity);
  stats.line_search_steps.reserve(capacity);
  // A solve that ended beyond the limit restarts from the initial value.
  if (!(regularization_ <= settings_.regularization_max)) regularization_ = settings_.regularization_initial;
  regularization_ = std::max(regularization_, settings_.regularization_min);

  const auto finish = [&](SolverStatus status) {
    stats.status = status;
    evaluator_->shape(solution);
    for (int k = 0; k < N; ++k) solution.u[at(k)] = w.current.u[at(k)];
    for (int k = 0; k <= N; ++k) solution.x[at(k)] = w.current.x[at(k)];
    stats.solve_time_s = elapsed();
    return SolverStatistics(std::move(stats));  // every return goes through here, once
  };

  double cost = rollout(w.current);
  if (settings_.stabilized_start) {
    // Worth a backward pass unless the open loop is already the plan: a finite rollout from x0
    // at rest without reference states (the default guess holds that rest).
    bool at_rest = !model.floating_base() || problem.x0.tail(model.nv()).isZero(0.0);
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
  if (!std::isfinite(cost)) {
    make_finite(w.current);
    set_message(stats, "diverged: the rollout of the initial guess has no finite cost");
    return finish(SolverStatus::Diverged);
  }
  if (!linearize()) {
    set_message(stats, "diverged: non-finite derivatives at the initial guess");
    return finish(SolverStatus::Diverged);
  }

  Logger* const iteration_log = settings_.verbose && log().enabled(LogLevel::Debug) ? &log() : nullptr;
  const double increase = settings_.regularization_increase, decrease = settings_.regularization_decrease;
  for (;;) {
    // Here the current iterate is linearized, unless the budget ended the last iteration.
    if (stats.iterations >= max_iterations) {
      set_message(stats, "budget exhausted: max_iterations (%d) reached", max_iterations);
      return finish(SolverStatus::BudgetExhausted);
    }
    if (elapsed() >= budget.max_time_s) {
      set_message(stats, "budget exhausted: wall time %.3e s >= %.3e s", elapsed(), budget.max_time_s);
      return finish(SolverStatus::BudgetExhausted);
    }

    // Backward pass; Quu not positive definite raises the regularization and sweeps again.
    BackwardResult result = backward_pass(regularization_);
    while (result == BackwardResult::NotPositiveDefinite) {
      regularization_ *= increase;
      if (regularization_ > settings_.regularization_max) break;
      result = backward_pass(regularization_);
    }
    if (result != BackwardResult::Ok) {
      ++stats.iterations;
      stats.regularization.push_back(regularization_);
      stats.line_search_steps.push_back(0);
      stats.cost.push_back(cost);
      if (result == BackwardResult::NonFinite)
        set_message(stats, "diverged: the backward pass is not finite (cost curvature overflows)");
      else
        set_message(stats, "diverged: Quu not positive definite up to regularization_max %.3e",
                    settings_.regularization_max);
      return finish(SolverStatus::Diverged);
    }
    // The scaled gradient of the current iterate, from this backward pass: a stationary point
    // ends the solve before the iteration counts.
    const double gradient = w.gradient_norm;
    stats.gradient_norm.push_back(gradient);
    if (gradient <= settings_.gradient_tolerance) {
      set_message(stats, "converged: scaled gradient norm %.3e <= gradient_tolerance %.3e", gradient,
                  settings_.gradient_tolerance);
      return finish(SolverStatus::Converged);
    }
    ++stats.iterations;
    const double mu = regularization_;

    // Backtracking line search on the expected decrease -(alpha sum k^T Qu + alpha^2 sum 1/2 k^T Quu k).
    double alpha = 1.0, trial = kInfinity;
    int halvings = 0;
    bool accepted = false;
    for (;;) {
      const double expected = -(alpha * w.expected_linear + alpha * alpha * w.expected_quadratic);
      const double min_decrease = settings_.line_search_acceptance * expected;
      trial = forward_pass(alpha, cost, min_decrease);
      if (trial < cost && cost - trial >= min_decrease) {
        accepted = true;
        break;
      }
      if (halvings >= settings_.line_search_max_steps || 0.5 * alpha < settings_.line_search_min_step) break;
      alpha *= 0.5;
      ++halvings;
    }
    stats.regularization.push_back(mu);
    stats.line_search_steps.push_back(halvings);

    if (accepted) {
      std::swap(w.current, w.candidate);
      const double change = cost - trial, previous = cost;
      cost = trial;
      stats.cost.push_back(cost);
      regularization_ = std::max(regularization_ / decrease, settings_.regularization_min);
      if (iteration_log) {
        char line[200];
        std::snprintf(line, sizeof line,
                      "stagewise_newton it %d: cost %.9e gradient %.3e mu %.2e alpha %.4g (%d halvings)",
                      stats.iterations, cost, gradient, mu, alpha, halvings);
        iteration_log->debug(line);
      }
      if (change <= settings_.cost_tolerance * std::abs(previous)) {
        set_message(stats, "converged: relative cost change %.3e <= cost_tolerance %.3e",
                    change / std::max(std::abs(previous), std::numeric_limits<double>::min()),
                    settings_.cost_tolerance);
        return finish(SolverStatus::Converged);
      }
      // The budget ends the solve at the loop's head, without a linearization nobody would use.
      if (stats.iterations >= max_iterations || elapsed() >= budget.max_time_s) continue;
      if (!linearize()) {
        set_message(stats, "diverged: non-finite derivatives at iteration %d", stats.iterations);
        return finish(SolverStatus::Diverged);
      }
    } else {
      stats.cost.push_back(cost);
      const double predicted = -(w.expected_linear + w.expected_quadratic);
      if (iteration_log) {
        char line[200];
        std::snprintf(line, sizeof line,
                      "stagewise_newton it %d: line search failed, cost %.9e predicted decrease %.3e mu %.2e",
                      stats.iterations, cost, predicted, mu);
        iteration_log->debug(line);
      }
      if (predicted <= settings_.cost_tolerance * std::abs(cost)) {
        set_message(stats, "converged: predicted decrease %.3e within cost_tolerance of the cost", predicted);
        return finish(SolverStatus::Converged);
      }
      regularization_ *= increase;
      if (regularization_ > settings_.regularization_max) {
        set_message(stats, "diverged: no descent step up to regularization_max %.3e", settings_.regularization_max);
        return finish(SolverStatus::Diverged);
      }
    }
  }
}

}  // namespace osprey::stagewise_newton

OSPREY_PLUGIN(osprey::stagewise_newton::StagewiseNewton)
