// tp_ilqr: iterative LQR as a third-party osprey solver plugin (family 'solver').
//
// Each iteration linearizes the dynamics along the current trajectory (the model's trivialized
// A_k, B_k) and takes the Gauss-Newton model of the least-squares cost from the SDK's
// ProblemEvaluator, then
//   backward pass  Q_k = l_k + (A_k B_k)^T V_{k+1} (A_k B_k), gains du = kff_k + K_k dx from
//                  Quu^-1, with Levenberg-Marquardt regularization of the value function:
//                  Vxx + mu I in Quu and Qux only, so mu has the units of the state, never of the
//                  controls (rotor speeds squared and joint torques differ by ~1e11 in curvature);
//   forward pass   u_k = u_k + alpha kff_k + K_k (x_new_k (-) x_k) through the nonlinear model,
//                  alpha = 1, 1/2, ... until the cost falls by armijo x the predicted decrease.
// mu shrinks after an accepted step and grows after a failed line search or a Quu that is not
// positive definite; beyond regularization_max the solve ends 'diverged'.
//
// The initial iterate is the SDK's (ocp::StabilizedRollout): the initial controls rolled out
// through a stabilizing feedback when their open-loop rollout would diverge (an MPC's solve from a
// moving state), so the NMPC of the flagship graph can use this solver as it uses the built-ins.
//
// Control bounds are not enforced beyond clamping the initial controls (the conformance suite runs
// with ControlBounds::Ignored); the statistics' message says so when the result leaves them.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <osprey/families/solver.hpp>
#include <osprey/ocp/evaluator.hpp>
#include <osprey/ocp/llt.hpp>
#include <osprey/ocp/stabilized_rollout.hpp>
#include <osprey/plugin.hpp>
#include <string>
#include <vector>

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using Clock = std::chrono::steady_clock;

/// A number for messages: 3 significant digits, scientific.
std::string sci(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3e", v);
  return buffer;
}

struct Settings {
  double cost_tolerance = 1e-10;
  double regularization_initial = 1e-6;
  double regularization_min = 1e-10;
  double regularization_max = 1e10;
  double regularization_factor = 10.0;
  double armijo = 1e-4;
  int max_line_search_steps = 12;
};

/// Everything an iteration touches, sized when the problem's shape changes and never inside an
/// iteration.
struct Workspace {
  int N = -1, nx = 0, ndx = 0, nu = 0;
  std::vector<MatrixXd> A, B, K, lxx, luu, lux;
  std::vector<VectorXd> kff, lx, lu;
  osprey::Trajectory current, trial;
  VectorXd Vx, Qx, Qu, lambda, g, dx, no_u;
  VectorXd Quu_k;                                           ///< Quu kff
  MatrixXd Vxx, VxxA, VxxB, Qxx, Quu, Quu_reg, Qux, Quu_K;  ///< Quu_K = Quu K
  Eigen::LLT<MatrixXd> llt;

  bool fits(int n, int x, int dx_size, int u) const { return N == n && nx == x && ndx == dx_size && nu == u; }

  void resize(int n, int x, int dx_size, int u) {
    N = n;
    nx = x;
    ndx = dx_size;
    nu = u;
    const auto stages = static_cast<std::size_t>(n);
    A.assign(stages, MatrixXd::Zero(ndx, ndx));
    B.assign(stages, MatrixXd::Zero(ndx, nu));
    K.assign(stages, MatrixXd::Zero(nu, ndx));
    kff.assign(stages, VectorXd::Zero(nu));
    lx.assign(stages + 1, VectorXd::Zero(ndx));
    lu.assign(stages + 1, VectorXd::Zero(nu));
    lxx.assign(stages + 1, MatrixXd::Zero(ndx, ndx));
    luu.assign(stages + 1, MatrixXd::Zero(nu, nu));
    lux.assign(stages + 1, MatrixXd::Zero(nu, ndx));
    for (osprey::Trajectory* t : {&current, &trial}) {
      t->x.assign(stages + 1, VectorXd::Zero(nx));
      t->u.assign(stages, VectorXd::Zero(nu));
    }
    for (VectorXd* v : {&Vx, &Qx, &lambda, &dx}) v->setZero(ndx);
    for (VectorXd* v : {&Qu, &g, &no_u}) v->setZero(nu);
    for (MatrixXd* m : {&Vxx, &VxxA, &Qxx}) m->setZero(ndx, ndx);
    VxxB.setZero(ndx, nu);
    Quu_k.setZero(nu);
    Quu.setZero(nu, nu);
    Quu_reg.setZero(nu, nu);
    Qux.setZero(nu, ndx);
    Quu_K.setZero(nu, ndx);
    osprey::ocp::size_llt(llt, nu);
  }
};

/// What a backward pass found.
struct Backward {
  enum class Result { Ok, NotPositiveDefinite, NotFinite } result = Result::Ok;
  int stage = -1;              ///< where it failed
  double linear = 0.0;         ///< d1 = sum kff^T Qu            (< 0 for a descent step)
  double quadratic = 0.0;      ///< d2 = sum kff^T Quu kff
  double gradient_norm = 0.0;  ///< max-norm of dJ/du, the rolled-out cost's control gradient
  /// Predicted decrease of the cost for step length alpha.
  double predicted(double alpha) const { return -(alpha * linear + 0.5 * alpha * alpha * quadratic); }
};

class Ilqr final : public osprey::Solver {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    const Settings s;
    osprey::PluginDescriptor d;
    d.name = "tp_ilqr";
    d.version = "0.1.0";
    d.description =
        "Iterative LQR (third-party example): Gauss-Newton cost model, value-function regularization, backtracking "
        "forward pass with feedback; control bounds are not enforced";
    d.params = {
        ParamSpec::real("cost_tolerance", s.cost_tolerance)
            .range(0, 1)
            .describe("converged when the predicted decrease of a full step, or the decrease of an accepted full step, "
                      "is at most this times (1 + cost)"),
        ParamSpec::real("regularization_initial", s.regularization_initial)
            .range(0, 1e20)
            .describe("mu of the first backward pass (Vxx + mu I in Quu and Qux)"),
        ParamSpec::real("regularization_min", s.regularization_min).range(0, 1e20).describe("lower limit of mu"),
        ParamSpec::real("regularization_max", s.regularization_max)
            .range(1e-20, 1e300)
            .describe("the solve ends 'diverged' when mu would exceed this"),
        ParamSpec::real("regularization_factor", s.regularization_factor)
            .range(1.01, 1e6)
            .describe("mu is divided by this after an accepted step and multiplied after a failed one"),
        ParamSpec::real("armijo", s.armijo)
            .range(0, 0.5)
            .describe("a step is accepted when the cost falls by at least this fraction of the predicted decrease"),
        ParamSpec::integer("max_line_search_steps", s.max_line_search_steps)
            .range(0, 60)
            .describe("halvings of the step length before mu is raised"),
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    s_.cost_tolerance = p.get_double("cost_tolerance");
    s_.regularization_initial = p.get_double("regularization_initial");
    s_.regularization_min = p.get_double("regularization_min");
    s_.regularization_max = p.get_double("regularization_max");
    s_.regularization_factor = p.get_double("regularization_factor");
    s_.armijo = p.get_double("armijo");
    s_.max_line_search_steps = static_cast<int>(p.get_int("max_line_search_steps"));
    if (s_.regularization_min > s_.regularization_initial)
      throw osprey::InputError(p.where("regularization_min"), "regularization_min (" + sci(s_.regularization_min) +
                                                                  ") must not exceed regularization_initial (" +
                                                                  sci(s_.regularization_initial) + ")");
    if (s_.regularization_initial > s_.regularization_max)
      throw osprey::InputError(p.where("regularization_max"), "regularization_max (" + sci(s_.regularization_max) +
                                                                  ") must be at least regularization_initial (" +
                                                                  sci(s_.regularization_initial) + ")");
  }

  osprey::SolverStatistics DoSolve(const osprey::OptimalControlProblem& problem, const osprey::Trajectory& warm,
                                   const osprey::SolverBudget& budget, osprey::Trajectory& solution) override {
    using osprey::SolverStatus;
    run_ = Run{Clock::now(), budget};
    osprey::SolverStatistics stats;
    std::unique_ptr<osprey::ocp::ProblemEvaluator> evaluator;
    try {
      evaluator = std::make_unique<osprey::ocp::ProblemEvaluator>(problem);
    } catch (const std::exception& e) {
      stats.status = SolverStatus::InvalidProblem;
      stats.message = e.what();
      stats.solve_time_s = run_.elapsed();
      return stats;
    }
    osprey::ocp::ProblemEvaluator& ev = *evaluator;
    // x0 and the warm start are checked by Solver::solve before DoSolve is called.
    if (!ws_.fits(ev.horizon(), ev.nx(), ev.ndx(), ev.nu())) ws_.resize(ev.horizon(), ev.nx(), ev.ndx(), ev.nu());
    const std::size_t reserve = static_cast<std::size_t>(std::clamp(budget.max_iterations, 0, 10000)) + 1;
    stats.cost.reserve(reserve);
    stats.gradient_norm.reserve(reserve);
    stats.regularization.reserve(reserve);
    stats.line_search_steps.reserve(reserve);

    // The initial iterate: the warm start's controls or the problem's own initial guess, rolled
    // out open loop or, where that is worse, through the SDK's stabilizing feedback around the
    // warm start's states (or x0 at rest). `solution` may alias `warm`: it is written only at the
    // end.
    run_.cost = start_.initial_iterate(ev, warm, ws_.current);
    stats.cost.push_back(run_.cost);
    std::optional<End> end;
    if (!std::isfinite(run_.cost))
      end = End{SolverStatus::Diverged, "diverged: the initial guess's rollout or cost is not finite"};
    run_.mu = s_.regularization_initial;
    while (!end) end = iterate(ev, stats);
    stats.status = end->status;
    stats.iterations = run_.iterations;
    stats.message = std::move(end->message) + bound_note(ev, ws_.current);
    solution = ws_.current;
    stats.solve_time_s = run_.elapsed();
    return stats;
  }

 private:
  /// One solve() call: its clock and budget, the current cost, regularization and iteration.
  struct Run {
    Clock::time_point start;
    osprey::SolverBudget budget;
    double cost = 0.0, mu = 0.0;
    int iterations = 0;
    bool linearized = false;  ///< the current iterate's linearization is in the workspace
    double elapsed() const { return std::chrono::duration<double>(Clock::now() - start).count(); }
  };
  /// How a solve ended.
  struct End {
    osprey::SolverStatus status;
    std::string message;
  };

  /// One pass of the loop: the budget tests, the backward pass (more regularization when Quu is
  /// not positive definite), the convergence test, the forward pass; how the solve ended, if it did.
  std::optional<End> iterate(osprey::ocp::ProblemEvaluator& ev, osprey::SolverStatistics& stats) {
    using osprey::SolverStatus;
    const osprey::SolverBudget& budget = run_.budget;
    if (run_.elapsed() >= budget.max_time_s)
      return End{SolverStatus::BudgetExhausted, "wall-time budget of " + sci(budget.max_time_s) +
                                                    " s exhausted after " + std::to_string(run_.iterations) +
                                                    " iterations"};
    if (run_.iterations >= budget.max_iterations)
      return End{SolverStatus::BudgetExhausted,
                 "iteration budget of " + std::to_string(budget.max_iterations) + " exhausted"};
    if (!run_.linearized) {
      linearize(ev, ev.model());
      run_.linearized = true;
    }
    const Backward back = backward_pass(run_.mu);
    if (back.result == Backward::Result::NotFinite)
      return End{SolverStatus::Diverged,
                 "diverged: non-finite cost derivatives or linearization at stage " + std::to_string(back.stage)};
    if (back.result == Backward::Result::NotPositiveDefinite) {
      run_.mu = raised(run_.mu);
      if (run_.mu > s_.regularization_max)
        return End{SolverStatus::Diverged, "diverged: Quu is not positive definite at stage " +
                                               std::to_string(back.stage) + " with regularization up to " +
                                               sci(s_.regularization_max)};
      return std::nullopt;  // the same linearization, more regularization; not an iteration
    }
    const double scale = 1.0 + std::abs(run_.cost);
    if (back.predicted(1.0) <= s_.cost_tolerance * scale) {
      stats.gradient_norm.push_back(back.gradient_norm);
      return End{SolverStatus::Converged,
                 "converged: predicted decrease " + sci(back.predicted(1.0)) + " <= cost_tolerance x (1 + cost)"};
    }
    return step(ev, back, scale, stats);
  }

  /// The forward pass with backtracking and what follows from it.
  std::optional<End> step(osprey::ocp::ProblemEvaluator& ev, const Backward& back, double scale,
                          osprey::SolverStatistics& stats) {
    using osprey::SolverStatus;
    double alpha = 1.0, trial_cost = std::numeric_limits<double>::infinity();
    int halvings = 0;
    bool accepted = false;
    for (; halvings <= s_.max_line_search_steps; ++halvings, alpha *= 0.5) {
      trial_cost = forward_pass(ev, ev.model(), alpha);
      if (std::isfinite(trial_cost) && run_.cost - trial_cost >= s_.armijo * back.predicted(alpha) &&
          trial_cost < run_.cost) {
        accepted = true;
        break;
      }
    }
    ++run_.iterations;
    stats.gradient_norm.push_back(back.gradient_norm);
    stats.regularization.push_back(run_.mu);
    stats.line_search_steps.push_back(halvings);
    if (!accepted) {
      stats.cost.push_back(run_.cost);
      run_.mu = raised(run_.mu);
      if (run_.mu > s_.regularization_max)
        return End{SolverStatus::Diverged,
                   "diverged: no step decreases the cost with regularization up to " + sci(s_.regularization_max)};
      return std::nullopt;
    }
    const double decrease = run_.cost - trial_cost;
    std::swap(ws_.current, ws_.trial);
    run_.cost = trial_cost;
    run_.linearized = false;
    stats.cost.push_back(run_.cost);
    run_.mu = std::max(run_.mu / s_.regularization_factor, s_.regularization_min);
    if (halvings == 0 && decrease <= s_.cost_tolerance * scale)
      return End{SolverStatus::Converged,
                 "converged: a full step decreased the cost by " + sci(decrease) + " <= cost_tolerance x (1 + cost)"};
    return std::nullopt;
  }

  /// mu after a failure: multiplied by the factor, at least regularization_min (or 1e-12).
  double raised(double mu) const {
    return std::max(mu * s_.regularization_factor, s_.regularization_min > 0 ? s_.regularization_min : 1e-12);
  }

  void linearize(osprey::ocp::ProblemEvaluator& ev, const osprey::DynamicsModel& model) {
    const double dt = ev.problem().dt;
    const auto N = static_cast<std::size_t>(ws_.N);
    for (std::size_t k = 0; k < N; ++k) {
      const VectorXd& x = ws_.current.x[k];
      const VectorXd& u = ws_.current.u[k];
      model.linearize(x, u, dt, ws_.A[k], ws_.B[k], ev.model_data());
      ev.stage_derivatives(static_cast<int>(k), x, u, ws_.lx[k], ws_.lu[k], ws_.lxx[k], ws_.luu[k], ws_.lux[k]);
    }
    ev.stage_derivatives(ws_.N, ws_.current.x[N], ws_.no_u, ws_.lx[N], ws_.lu[N], ws_.lxx[N], ws_.luu[N], ws_.lux[N]);
  }

  Backward backward_pass(double mu) {
    Workspace& w = ws_;
    Backward out;
    const auto N = static_cast<std::size_t>(w.N);
    w.Vx = w.lx[N];
    w.Vxx = w.lxx[N];
    w.lambda = w.lx[N];
    for (std::size_t i = N; i-- > 0;) {
      const MatrixXd& A = w.A[i];
      const MatrixXd& B = w.B[i];
      // The control gradient of the rolled-out cost (adjoint recursion), for the statistics.
      w.g = w.lu[i];
      w.g.noalias() += B.transpose() * w.lambda;
      out.gradient_norm = std::max(out.gradient_norm, w.g.cwiseAbs().maxCoeff());
      w.Qx = w.lx[i];
      w.Qx.noalias() += A.transpose() * w.lambda;
      w.lambda = w.Qx;

      w.Qx = w.lx[i];
      w.Qx.noalias() += A.transpose() * w.Vx;
      w.Qu = w.lu[i];
      w.Qu.noalias() += B.transpose() * w.Vx;
      w.VxxA.noalias() = w.Vxx * A;
      w.VxxB.noalias() = w.Vxx * B;
      w.Qxx = w.lxx[i];
      w.Qxx.noalias() += A.transpose() * w.VxxA;
      // Unregularized Quu, Qux for the value function; regularized ones for the gains.
      w.Quu = w.luu[i];
      w.Quu.noalias() += B.transpose() * w.VxxB;
      w.Qux = w.lux[i];
      w.Qux.noalias() += B.transpose() * w.VxxA;
      if (!w.Qx.allFinite() || !w.Qu.allFinite() || !w.Qxx.allFinite() || !w.Quu.allFinite() || !w.Qux.allFinite()) {
        out.result = Backward::Result::NotFinite;
        out.stage = static_cast<int>(i);
        return out;
      }
      // Gains from the regularized system: Quu + mu B^T B, Qux + mu B^T A.
      MatrixXd& K = w.K[i];
      VectorXd& kff = w.kff[i];
      K = w.Qux;
      K.noalias() += mu * B.transpose() * A;
      w.Quu_reg = w.Quu;
      w.Quu_reg.noalias() += mu * B.transpose() * B;
      w.llt.compute(w.Quu_reg);
      if (w.llt.info() != Eigen::Success) {
        out.result = Backward::Result::NotPositiveDefinite;
        out.stage = static_cast<int>(i);
        return out;
      }
      w.llt.solveInPlace(K);
      K = -K;
      kff = w.Qu;
      w.llt.solveInPlace(kff);
      kff = -kff;
      if (!K.allFinite() || !kff.allFinite()) {
        out.result = Backward::Result::NotFinite;
        out.stage = static_cast<int>(i);
        return out;
      }
      // Value function for any gains: Vx = Qx + K^T Quu k + K^T Qu + Qux^T k,
      // Vxx = Qxx + K^T Quu K + K^T Qux + Qux^T K (symmetrized).
      w.Quu_k.noalias() = w.Quu * kff;
      w.Quu_K.noalias() = w.Quu * K;
      w.Vx = w.Qx;
      w.Vx.noalias() += K.transpose() * w.Quu_k;
      w.Vx.noalias() += K.transpose() * w.Qu;
      w.Vx.noalias() += w.Qux.transpose() * kff;
      w.Vxx = w.Qxx;
      w.Vxx.noalias() += K.transpose() * w.Quu_K;
      w.Vxx.noalias() += K.transpose() * w.Qux;
      w.Vxx.noalias() += w.Qux.transpose() * K;
      w.VxxA = w.Vxx.transpose();
      w.Vxx = 0.5 * (w.Vxx + w.VxxA);
      out.linear += kff.dot(w.Qu);
      out.quadratic += kff.dot(w.Quu_k);
    }
    if (!std::isfinite(out.linear) || !std::isfinite(out.quadratic)) {
      out.result = Backward::Result::NotFinite;
      out.stage = 0;
    }
    return out;
  }

  /// Rolls out u = u_k + alpha kff_k + K_k (x_new (-) x_k) into ws_.trial; its cost, or +infinity.
  double forward_pass(osprey::ocp::ProblemEvaluator& ev, const osprey::DynamicsModel& model, double alpha) {
    Workspace& w = ws_;
    const double dt = ev.problem().dt;
    const auto N = static_cast<std::size_t>(w.N);
    w.trial.x[0] = w.current.x[0];
    double cost = 0.0;
    for (std::size_t k = 0; k < N; ++k) {
      model.difference(w.current.x[k], w.trial.x[k], w.dx);
      w.trial.u[k] = w.current.u[k];
      w.trial.u[k].noalias() += alpha * w.kff[k];
      w.trial.u[k].noalias() += w.K[k] * w.dx;
      cost += ev.stage_cost(static_cast<int>(k), w.trial.x[k], w.trial.u[k]);
      model.step(w.trial.x[k], w.trial.u[k], dt, w.trial.x[k + 1], ev.model_data());
      if (!w.trial.x[k + 1].allFinite() || !std::isfinite(cost)) return std::numeric_limits<double>::infinity();
    }
    cost += ev.stage_cost(w.N, w.trial.x[N], w.no_u);
    return std::isfinite(cost) ? cost : std::numeric_limits<double>::infinity();
  }

  /// tp_ilqr does not enforce the bounds: say so when the result leaves them.
  static std::string bound_note(const osprey::ocp::ProblemEvaluator& ev, const osprey::Trajectory& t) {
    double violation = 0.0;
    for (const VectorXd& u : t.u)
      if (u.size() == ev.u_min().size())
        violation = std::max(violation, (ev.u_min() - u).cwiseMax(u - ev.u_max()).maxCoeff());
    if (!(violation > 0.0)) return {};
    return " (tp_ilqr does not enforce control bounds: the controls leave them by up to " + sci(violation) + ")";
  }

  Settings s_;
  Workspace ws_;
  osprey::ocp::StabilizedRollout start_;
  Run run_;
};

}  // namespace

OSPREY_PLUGIN(Ilqr)
