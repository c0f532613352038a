// gauss_newton: Gauss-Newton shooting (paper §III-C) with Levenberg-Marquardt damping, a
// backtracking line search and projected steps for the control bounds. README.md gives the
// algorithm and the parameters.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <utility>

#include "control_parametrization.hpp"
#include "osprey/families/solver.hpp"
#include "osprey/ocp/evaluator.hpp"
#include "osprey/plugin.hpp"
#include "shooting.hpp"

namespace {

using osprey::SolverStatus;
using osprey::gauss_newton::ControlParametrization;
using osprey::gauss_newton::ShootingLeastSquares;

/// Damping used when mu has to grow from zero.
constexpr double kSmallestIncreasedDamping = 1e-9;
/// Statistics are reserved for this many iterations at most (longer runs grow them).
constexpr int kReservedIterations = 10000;

std::string format(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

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

class GaussNewton final : public osprey::Solver {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "gauss_newton";
    d.version = "1.0.0";
    d.description =
        "Gauss-Newton shooting (paper §III-C): controls or B-spline knots as decision vector, Levenberg-Marquardt "
        "damping, backtracking line search, projected steps for the control bounds";
    d.params = {
        ParamSpec::string("parametrization", "controls")
            .one_of({"controls", "bspline"})
            .describe("decision vector: the controls u_0..u_{N-1}, or the knots of a clamped uniform B-spline"),
        ParamSpec::string("stabilization", "auto")
            .one_of({"auto", "lqr", "none"})
            .describe(
                "trial rollouts: 'lqr' closes a feedback loop around the current trajectory (LQR gains of the cost's "
                "Gauss-Newton model; controls parametrization only), 'none' is open-loop single shooting, 'auto' = "
                "lqr for controls, none for bspline"),
        ParamSpec::integer("degree", 3).range(1, 7).describe("B-spline degree p (bspline only)"),
        ParamSpec::integer("knots", 10)
            .range(2, 10000)
            .describe("number l of B-spline knots (control points), p + 1 <= l <= N (bspline only)"),
        ParamSpec::integer("max_decision_size", 600)
            .range(1, 100000)
            .describe(
                "largest decision vector (N nu or l nu) accepted; the dense Cholesky costs O(size^3) per iteration"),
        ParamSpec::real("initial_damping", 1e-4)
            .range(0, 1e12)
            .describe("initial Levenberg-Marquardt damping mu, relative to diag(J^T J)"),
        ParamSpec::real("min_damping", 1e-12).range(0, 1e12).describe("lower limit of mu after a successful step"),
        ParamSpec::real("max_damping", 1e12)
            .range(1e-6, 1e300)
            .describe("upper limit of mu: no decrease found below it ends the solve"),
        ParamSpec::integer("max_line_search_steps", 10)
            .range(0, 60)
            .describe("backtracking halvings of the projected step before the damping is raised"),
        ParamSpec::real("armijo", 1e-4)
            .range(0, 0.5)
            .describe(
                "sufficient decrease: accept when the actual decrease >= armijo * the Gauss-Newton predicted decrease"),
        ParamSpec::real("gradient_tolerance", 1e-9)
            .range(0, 1e300)
            .describe("converged when the max-norm of the projected gradient J^T h is at most this"),
        ParamSpec::real("cost_tolerance", 1e-10)
            .range(0, 1)
            .describe("converged when an accepted full step changes the cost by at most this fraction (actual and "
                      "predicted)"),
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    s_.parametrization = p.get_string("parametrization") == "bspline" ? ControlParametrization::Kind::BSpline
                                                                      : ControlParametrization::Kind::Controls;
    const std::string stabilization = p.get_string("stabilization");
    if (stabilization == "lqr" && s_.parametrization == ControlParametrization::Kind::BSpline)
      throw osprey::InputError(p.where("stabilization"),
                               "stabilization 'lqr' needs parametrization 'controls' (a feedback would leave the "
                               "B-spline's control space); use 'none' or 'auto'");
    s_.stabilize = stabilization == "lqr" ||
                   (stabilization == "auto" && s_.parametrization == ControlParametrization::Kind::Controls);
    s_.degree = static_cast<int>(p.get_int("degree"));
    s_.knots = static_cast<int>(p.get_int("knots"));
    s_.max_decision_size = static_cast<int>(p.get_int("max_decision_size"));
    s_.initial_damping = p.get_double("initial_damping");
    s_.min_damping = p.get_double("min_damping");
    s_.max_damping = p.get_double("max_damping");
    s_.max_line_search_steps = static_cast<int>(p.get_int("max_line_search_steps"));
    s_.armijo = p.get_double("armijo");
    s_.gradient_tolerance = p.get_double("gradient_tolerance");
    s_.cost_tolerance = p.get_double("cost_tolerance");
    if (s_.parametrization == ControlParametrization::Kind::BSpline && s_.knots < s_.degree + 1)
      throw osprey::InputError(p.where("knots"), "a B-spline of degree " + std::to_string(s_.degree) +
                                                     " needs at least " + std::to_string(s_.degree + 1) +
                                                     " knots, got " + std::to_string(s_.knots));
    if (s_.min_damping > s_.max_damping)
      throw osprey::InputError(p.where("min_damping"), "min_damping exceeds max_damping");
  }

  osprey::SolverStatistics DoSolve(const osprey::OptimalControlProblem& problem, const osprey::Trajectory& warm_start,
                                   const osprey::SolverBudget& budget, osprey::Trajectory& solution) override {
    const auto start = std::chrono::steady_clock::now();
    osprey::SolverStatistics stats;
    const auto finish = [&](SolverStatus status, std::string message) {
      stats.status = status;
      stats.message = std::move(message);
      stats.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      return stats;
    };

    std::optional<osprey::ocp::ProblemEvaluator> evaluator;
    try {
      evaluator.emplace(problem);
    } catch (const std::exception& e) {
      return finish(SolverStatus::InvalidProblem, e.what());
    }
    osprey::ocp::ProblemEvaluator& ev = *evaluator;
    if (std::string error = prepare(ev); !error.empty()) {
      ev.initial_guess(solution);
      hold_finite_prefix(solution);
      return finish(SolverStatus::InvalidProblem, error);
    }
    const int reserve = std::min(budget.max_iterations, kReservedIterations) + 1;
    stats.cost.reserve(static_cast<std::size_t>(reserve));
    stats.gradient_norm.reserve(static_cast<std::size_t>(reserve));
    stats.regularization.reserve(static_cast<std::size_t>(reserve));
    stats.line_search_steps.reserve(static_cast<std::size_t>(reserve));

    // Initial decision vector: the warm start's controls (fitted for the B-spline), else the guess.
    if (!warm_start.empty()) {
      if (std::string error = check_warm_start(ev, warm_start); !error.empty()) {
        ev.initial_guess(solution);
        hold_finite_prefix(solution);
        return finish(SolverStatus::InvalidProblem, error);
      }
      ev.shape(traj_);
      for (std::size_t k = 0; k < traj_.u.size(); ++k) traj_.u[k] = warm_start.u[k];
    } else {
      ev.initial_guess(traj_);
    }
    param_.fit(traj_.u, xi_);
    xi_ = xi_.cwiseMax(lower_).cwiseMin(upper_);
    double cost = ShootingLeastSquares::rollout(ev, param_, xi_, traj_);
    // The open-loop rollout of the initial controls may diverge through the unstable dynamics
    // when the start is off their plan (MPC: the previous plan shifted, or the hover guess from a
    // moving start). Roll out instead with the stabilizing feedback around a reference (the warm
    // start's states, else x0 at rest: the hover the guess holds) and keep the better start.
    if (s_.stabilize) {
      const bool warm_states = warm_states_usable(ev, warm_start);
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
    }
    stats.cost.push_back(std::isfinite(cost) ? cost : std::numeric_limits<double>::infinity());

    std::optional<SolverStatus> status;
    std::string message;
    if (!std::isfinite(cost)) {
      status = SolverStatus::Diverged;
      message = "the rollout of the initial controls is not finite";
    }
    double mu = s_.initial_damping;
    double growth = 2.0;
    while (!status) {
      if (stats.iterations >= budget.max_iterations) {
        status = SolverStatus::BudgetExhausted;
        message = "reached max_iterations = " + std::to_string(budget.max_iterations);
        break;
      }
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (elapsed >= budget.max_time_s) {
        status = SolverStatus::BudgetExhausted;
        message = "reached the time budget of " + format(budget.max_time_s) + " s";
        break;
      }

      shooting_.linearize(ev, param_, traj_, s_.stabilize);
      shooting_.normal_equations(param_);
      const Eigen::MatrixXd& G = shooting_.normal_matrix();
      const Eigen::VectorXd& g = shooting_.gradient();
      if (!g.allFinite() || !G.diagonal().allFinite()) {
        status = SolverStatus::Diverged;
        message = "the Jacobian of the residuals is not finite at iteration " + std::to_string(stats.iterations + 1);
        break;
      }
      const double gradient_norm = active_set(g);
      if (gradient_norm <= s_.gradient_tolerance) {
        status = SolverStatus::Converged;
        message = "projected gradient max-norm " + format(gradient_norm) + " <= gradient_tolerance";
        break;
      }
      // Marquardt scaling D = diag(J^T J) (floored), so that mu is unit-free: rotor inputs are
      // speeds squared (~1e5), joint torques ~1.
      const double floor = 1e-12 * std::max(G.diagonal().maxCoeff(), std::numeric_limits<double>::min());
      scaling_ = G.diagonal().cwiseMax(floor);

      bool accepted = false, any_finite = false;
      int halvings = 0;
      double trial_cost = cost, predicted = 0.0, alpha = 1.0, used_damping = mu;
      while (!accepted) {
        if (solve_step(G, g, mu)) {
          alpha = 1.0;
          for (int ls = 0; ls <= s_.max_line_search_steps; ++ls, alpha *= 0.5) {
            if (ls > 0) ++halvings;
            // Projected step: onto the box, then the model's predicted decrease along it.
            xi_trial_ = (xi_ + alpha * step_).cwiseMax(lower_).cwiseMin(upper_);
            projected_ = xi_trial_ - xi_;
            Gs_.noalias() = G.selfadjointView<Eigen::Lower>() * projected_;
            predicted = -(g.dot(projected_) + 0.5 * projected_.dot(Gs_));
            if (!(predicted > 0.0)) continue;
            trial_cost = s_.stabilize ? shooting_.rollout_stabilized(ev, xi_trial_, traj_, trial_)
                                      : ShootingLeastSquares::rollout(ev, param_, xi_trial_, trial_);
            if (!std::isfinite(trial_cost)) continue;
            any_finite = true;
            const double actual = cost - trial_cost;
            if (actual > 0.0 && actual >= s_.armijo * predicted) {
              accepted = true;
              used_damping = mu;
              break;
            }
          }
        }
        if (accepted) break;
        mu = std::max(mu * growth, kSmallestIncreasedDamping);
        growth *= 2.0;
        if (mu > s_.max_damping) break;
      }
      if (!accepted) {
        if (!any_finite) {
          status = SolverStatus::Diverged;
          message = "no trial step gave a finite rollout (damping up to max_damping " + format(s_.max_damping) + ")";
        } else if (std::abs(predicted) <= s_.cost_tolerance * cost) {
          status = SolverStatus::Converged;
          message = "no further decrease within floating-point precision (cost " + format(cost) + ")";
        } else {
          status = SolverStatus::Diverged;
          message = "no decrease found with damping up to max_damping " + format(s_.max_damping);
        }
        break;
      }

      const double previous = cost;
      const double ratio = (previous - trial_cost) / predicted;
      // The stabilized rollout applied u = v + K dx: the new point in v is those controls.
      if (s_.stabilize) param_.fit(trial_.u, xi_trial_);
      xi_.swap(xi_trial_);
      std::swap(traj_, trial_);
      cost = trial_cost;
      ++stats.iterations;
      stats.cost.push_back(cost);
      stats.gradient_norm.push_back(gradient_norm);
      stats.regularization.push_back(used_damping);
      stats.line_search_steps.push_back(halvings);
      // Gain-ratio update of the damping (Nielsen): a full step lowers mu by up to 3 when the
      // model predicted the decrease well; a step that needed backtracking raises it.
      if (alpha == 1.0) {
        mu *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * ratio - 1.0, 3));
        growth = 2.0;
      } else {
        mu = std::max(2.0 * mu, kSmallestIncreasedDamping);
      }
      mu = std::clamp(mu, s_.min_damping, s_.max_damping);
      if (alpha == 1.0 && ratio > 0.25 && previous - cost <= s_.cost_tolerance * previous &&
          predicted <= s_.cost_tolerance * previous) {
        status = SolverStatus::Converged;
        message = "relative cost change " + format((previous - cost) / previous) + " <= cost_tolerance";
      }
    }

    if (!std::isfinite(cost)) hold_finite_prefix(traj_);
    ev.shape(solution);
    for (std::size_t k = 0; k < traj_.x.size(); ++k) solution.x[k] = traj_.x[k];
    for (std::size_t k = 0; k < traj_.u.size(); ++k) solution.u[k] = traj_.u[k];
    return finish(*status, message);
  }

 private:
  /// Configures the parametrization and sizes the workspace; returns an error message or "".
  std::string prepare(osprey::ocp::ProblemEvaluator& ev) {
    const int N = ev.horizon(), nu = ev.nu();
    const int size = s_.parametrization == ControlParametrization::Kind::BSpline ? s_.knots * nu : N * nu;
    if (size > s_.max_decision_size)
      return "the decision vector would have " + std::to_string(size) + " entries (" +
             (s_.parametrization == ControlParametrization::Kind::BSpline ? std::to_string(s_.knots) + " knots"
                                                                          : "N = " + std::to_string(N)) +
             " x nu = " + std::to_string(nu) +
             "), more than max_decision_size = " + std::to_string(s_.max_decision_size);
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
      // Sizes the factor's storage; compute() also sets its status (moving from LLT(n) would
      // copy an uninitialized status, which UBSan reports).
      llt_.compute(Eigen::MatrixXd::Identity(n, n));
    }
    for (int i = 0; i < param_.blocks(); ++i) {
      lower_.segment(i * nu, nu) = ev.u_min();
      upper_.segment(i * nu, nu) = ev.u_max();
    }
    ev.shape(traj_);
    ev.shape(trial_);
    return {};
  }

  static std::string check_warm_start(const osprey::ocp::ProblemEvaluator& ev, const osprey::Trajectory& warm) {
    if (warm.u.size() != static_cast<std::size_t>(ev.horizon()))
      return "the warm start has " + std::to_string(warm.u.size()) +
             " controls, the horizon is N = " + std::to_string(ev.horizon());
    for (std::size_t k = 0; k < warm.u.size(); ++k) {
      if (warm.u[k].size() != ev.nu())
        return "warm start control " + std::to_string(k) + " has " + std::to_string(warm.u[k].size()) +
               " entries, the model has " + std::to_string(ev.nu()) + " controls";
      if (!warm.u[k].allFinite()) return "warm start control " + std::to_string(k) + " is not finite";
    }
    return {};
  }

  /// The warm start's states have the problem's shape and are finite.
  static bool warm_states_usable(const osprey::ocp::ProblemEvaluator& ev, const osprey::Trajectory& warm) {
    if (warm.x.size() != static_cast<std::size_t>(ev.horizon()) + 1) return false;
    for (const auto& x : warm.x)
      if (x.size() != ev.nx() || !x.allFinite()) return false;
    return true;
  }

  /// Marks the bound-constrained variables (at a bound, with the gradient pushing outward) as
  /// fixed for this iteration; returns the max-norm of the projected gradient.
  double active_set(const Eigen::VectorXd& g) {
    double norm = 0.0;
    for (Eigen::Index i = 0; i < g.size(); ++i) {
      const double tol = 1e-12 * (1.0 + std::abs(upper_[i] - lower_[i]));
      const bool fixed = (xi_[i] <= lower_[i] + tol && g[i] > 0.0) || (xi_[i] >= upper_[i] - tol && g[i] < 0.0);
      free_[i] = fixed ? 0.0 : 1.0;
      if (!fixed) norm = std::max(norm, std::abs(g[i]));
    }
    return norm;
  }

  /// (J^T J + mu D) step = -J^T h on the free variables (the fixed ones get step 0), by Cholesky
  /// into the preallocated factor. False if the factorization fails.
  bool solve_step(const Eigen::MatrixXd& G, const Eigen::VectorXd& g, double mu) {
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

  /// States from the first non-finite one on are held at the last finite state (never NaN out).
  static void hold_finite_prefix(osprey::Trajectory& traj) {
    std::size_t first = 1;
    while (first < traj.x.size() && traj.x[first].allFinite()) ++first;
    for (std::size_t k = first; k < traj.x.size(); ++k) traj.x[k] = traj.x[k - 1];
  }

  Settings s_;
  ControlParametrization param_;
  ShootingLeastSquares shooting_;
  osprey::Trajectory traj_, trial_, reference_;
  Eigen::VectorXd xi_, xi_trial_, step_, projected_, Gs_, rhs_, scaling_, lower_, upper_, free_;
  Eigen::MatrixXd H_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
};

}  // namespace

OSPREY_PLUGIN(GaussNewton)
