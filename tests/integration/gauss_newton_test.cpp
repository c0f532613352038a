// The gauss_newton solver plugin (paper §III-C) through the real loader, and its shooting
// Jacobian against finite differences of full rollouts.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>

#include "../../plugins/gauss_newton/control_parametrization.hpp"
#include "../../plugins/gauss_newton/shooting.hpp"
#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/standalone_context.hpp"
#include "osprey/core/yaml_value.hpp"
#include "osprey/families/dynamics_model.hpp"
#include "osprey/families/solver.hpp"
#include "osprey/multibody/loader.hpp"
#include "osprey/multibody/model.hpp"
#include "osprey/ocp/evaluator.hpp"
#include "osprey/ocp/problem_file.hpp"
#include "osprey/ocp/residuals.hpp"
#include "osprey/testing/central_difference.hpp"
#include "test_support.hpp"

namespace osprey::test {
namespace {

const std::string kArmModel = "configs/models/quadrotor_arm.yaml";

class GaussNewtonTest : public ::testing::Test {
 protected:
  GaussNewtonTest() : loader_({::osprey::test::built_plugins()}), context_(loader_) {}

  PluginPtr<DynamicsModel> model(const std::string& plugin, const std::string& params) {
    return context_.create<DynamicsModel>(
        load_yaml_string("plugin: " + plugin + "\nparams: " + params + "\n", "model"));
  }
  PluginPtr<DynamicsModel> arm() { return model("quadrotor_arm", "{model: " + source_path(kArmModel).string() + "}"); }
  PluginPtr<Solver> solver(const std::string& params = "{}") {
    return context_.create<Solver>(load_yaml_string("plugin: gauss_newton\nparams: " + params + "\n", "solver"));
  }

  PluginLoader loader_;
  StandaloneContext context_;
};

bool finite(const Trajectory& t) {
  for (const auto& x : t.x)
    if (!x.allFinite()) return false;
  for (const auto& u : t.u)
    if (!u.allFinite()) return false;
  return true;
}

bool within_bounds(const Trajectory& t, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  for (const auto& u : t.u)
    if ((u.array() < lo.array()).any() || (u.array() > hi.array()).any()) return false;
  return true;
}

bool nonincreasing(const std::vector<double>& cost) {
  for (std::size_t i = 1; i < cost.size(); ++i)
    if (cost[i] > cost[i - 1]) return false;
  return true;
}

/// Hover of the aerial manipulator: state at `position`, level, at rest, the arm hanging down
/// (joint_1 near its upper limit); the controls that hold it there. The neutral configuration
/// (joint_1 at its lower limit, the arm pointing forward and up) is an unstable equilibrium of the
/// arm: shooting sensitivities grow like exp(8.5 t) there (4e9 after 2 s), which no single-shooting
/// method survives; hanging, the arm is a stable pendulum.
struct Hover {
  Eigen::VectorXd x, u;
};
Hover hover(const DynamicsModel& m, const Eigen::Vector3d& position) {
  const multibody::Model mb(multibody::load_model(source_path(kArmModel)));
  multibody::Data data = mb.create_data();
  const Eigen::Vector2d hanging(2.8, 0.0);
  Hover h;
  h.x.resize(m.nx());
  m.neutral(h.x);
  h.x.head<3>() = position;
  h.x.segment<2>(7) = hanging;
  h.u = mb.hover_controls(data, hanging);
  return h;
}

/// Reach a hover pose 1 m away (paper (11)-(12)): terminal state cost toward the target hover,
/// velocity-only running cost, controls around hover.
OptimalControlProblem reaching_problem(const DynamicsModel& m, int N, double dt) {
  const Hover start = hover(m, Eigen::Vector3d(0, 0, 1));
  const Hover goal = hover(m, Eigen::Vector3d(1, 0, 1));
  const int n = m.nv() - 6;
  OptimalControlProblem p;
  p.model = &m;
  p.horizon = N;
  p.dt = dt;
  p.x0 = start.x;
  Eigen::VectorXd terminal(m.ndx()), running = Eigen::VectorXd::Zero(m.ndx()), wu(m.nu());
  terminal << Eigen::VectorXd::Constant(3, 10.0), Eigen::VectorXd::Constant(3, 100.0),
      Eigen::VectorXd::Constant(n, 1.0), Eigen::VectorXd::Constant(6 + n, 10.0);
  running.tail(6 + n).setConstant(0.1);
  const int rotors = m.nu() - n;
  wu << Eigen::VectorXd::Constant(rotors, 1.0 / (start.u[0] * start.u[0])), Eigen::VectorXd::Constant(n, 0.1);
  p.costs.push_back({ocp::make_state_residual(m, goal.x, running), 0, N - 1});
  p.costs.push_back({ocp::make_state_residual(m, goal.x, terminal), N, N});
  p.costs.push_back({ocp::make_control_residual(m, start.u, wu), 0, N - 1});
  p.u_guess = start.u;
  return p;
}

// ---- linear dynamics, quadratic costs: one Gauss-Newton step is the optimum -----------------

TEST_F(GaussNewtonTest, OneUndampedStepSolvesALinearQuadraticProblem) {
  auto m = model("mock_dynamics", "{size: 2, damping: 0.3}");
  const int N = 12, nu = 2;
  const double dt = 0.1;
  Eigen::VectorXd x0(4), xt(4), wx(4), ut(2), wu(2), wf(4);
  x0 << 1.0, -0.5, 0.2, 0.4;
  xt << 0.3, 0.1, 0.0, 0.0;
  wx << 1.0, 2.0, 0.1, 0.1;
  wf << 50.0, 50.0, 5.0, 5.0;
  ut << 0.2, -0.1;
  wu << 0.01, 0.03;
  OptimalControlProblem p;
  p.model = m.get();
  p.horizon = N;
  p.dt = dt;
  p.x0 = x0;
  p.costs.push_back({ocp::make_state_residual(*m, xt, wx), 0, N - 1});
  p.costs.push_back({ocp::make_state_residual(*m, xt, wf), N, N});
  p.costs.push_back({ocp::make_control_residual(*m, ut, wu), 0, N - 1});

  // The dense linear least squares, written out independently: h(u) = h(0) + M u.
  auto data = m->create_data();
  const auto h_of = [&](const Eigen::VectorXd& u) {
    Eigen::VectorXd h(4 * (N + 1) + nu * N), x = x0, next(4);
    int row = 0;
    for (int k = 0; k <= N; ++k) {
      const Eigen::VectorXd& w = k < N ? wx : wf;
      h.segment(row, 4) = w.cwiseSqrt().cwiseProduct(x - xt);
      row += 4;
      if (k == N) break;
      const Eigen::VectorXd uk = u.segment(k * nu, nu);
      h.segment(row, nu) = wu.cwiseSqrt().cwiseProduct(uk - ut);
      row += nu;
      m->step(x, uk, dt, next, *data);
      x = next;
    }
    return h;
  };
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(N * nu);
  const Eigen::VectorXd h0 = h_of(zero);
  Eigen::MatrixXd M(h0.size(), N * nu);
  for (int i = 0; i < N * nu; ++i) M.col(i) = h_of(Eigen::VectorXd::Unit(N * nu, i)) - h0;
  const Eigen::VectorXd u_star = M.colPivHouseholderQr().solve(-h0);
  const double cost_star = 0.5 * (h0 + M * u_star).squaredNorm();

  auto gn = solver("{initial_damping: 0, min_damping: 0}");
  Trajectory solution;
  SolverBudget budget;
  budget.max_iterations = 1;
  const SolverStatistics stats = gn->solve(p, Trajectory{}, budget, solution);
  ASSERT_EQ(stats.iterations, 1) << stats.message;
  ASSERT_EQ(solution.u.size(), static_cast<std::size_t>(N));
  for (int k = 0; k < N; ++k)
    EXPECT_LT((solution.u[k] - u_star.segment(k * nu, nu)).norm(), 1e-8 * (1 + u_star.norm())) << "stage " << k;
  EXPECT_NEAR(stats.final_cost(), cost_star, 1e-10 * (1 + cost_star));
  EXPECT_EQ(stats.line_search_steps[0], 0);
  EXPECT_EQ(stats.regularization[0], 0.0);

  // A second iteration only confirms it.
  budget.max_iterations = 10;
  const SolverStatistics again = gn->solve(p, solution, budget, solution);
  EXPECT_EQ(again.status, SolverStatus::Converged) << again.message;
  EXPECT_LE(again.iterations, 1);
}

// ---- the Jacobian against central differences of full rollouts --------------------------------

TEST_F(GaussNewtonTest, ShootingJacobianMatchesFiniteDifferencesOfRollouts) {
  auto m = arm();
  const int N = 5;
  OptimalControlProblem p = reaching_problem(*m, N, 0.05);
  // Tip position at the terminal stage and a moving, tilted start make every block nonzero.
  p.costs.push_back({ocp::make_frame_position_residual(*m, m->frame_index("gripper_tip"),
                                                       Eigen::Vector3d(0.8, 0.2, 0.6), Eigen::Vector3d(3, 3, 3)),
                     N, N});
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(m->ndx());
  dx << 0.1, -0.2, 0.3, 0.0, 0.0, 0.0, 0.2, -0.1, 0.3, -0.2, 0.1, 0.5, -0.3, 0.2, 0.4, -0.5;
  m->integrate(p.x0, dx, p.x0);
  ocp::ProblemEvaluator ev(p);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);

  // Open-loop controls, open-loop B-spline, and the stabilized rollout (u = v + K (x (-) xbar)
  // around the linearized trajectory), whose Jacobian is with respect to v.
  for (const int variant : {0, 1, 2}) {
    const bool bspline = variant == 1, stabilized = variant == 2;
    SCOPED_TRACE(variant == 0 ? "controls" : bspline ? "bspline" : "stabilized");
    gauss_newton::ControlParametrization param;
    if (bspline)
      param.configure_bspline(N, m->nu(), 2, 4);
    else
      param.configure_controls(N, m->nu());
    const int n = param.decision_size();
    Eigen::VectorXd xi(n);
    for (int i = 0; i < param.blocks(); ++i)
      for (int c = 0; c < m->nu(); ++c)
        xi[i * m->nu() + c] = p.u_guess[c] * (1.0 + 0.2 * uni(rng)) + (c >= 4 ? 0.3 * uni(rng) : 0.0);

    gauss_newton::ShootingLeastSquares ls;
    ls.resize(ev, param);
    Trajectory traj;
    const double cost = gauss_newton::ShootingLeastSquares::rollout(ev, param, xi, traj);
    ASSERT_TRUE(std::isfinite(cost));
    ls.linearize(ev, param, traj, stabilized);
    if (stabilized) {
      // The gains are nonzero (the arm and the attitude are unstable open loop), and at v = u the
      // stabilized rollout reproduces the linearized trajectory.
      EXPECT_GT(ls.gain(0).norm(), 0.0);
      Trajectory again;
      EXPECT_NEAR(ls.rollout_stabilized(ev, xi, traj, again), cost, 1e-12 * cost);
    }
    const Eigen::VectorXd h = ls.h();
    const Eigen::MatrixXd J = ls.jacobian();
    EXPECT_NEAR(0.5 * h.squaredNorm(), cost, 1e-12 * cost);

    Trajectory plus;
    gauss_newton::ShootingLeastSquares ls_plus;
    ls_plus.resize(ev, param);
    const Eigen::MatrixXd J_fd = osprey::testing::central_difference(
        xi,
        [&](const Eigen::VectorXd& z) {
          if (stabilized)
            ls.rollout_stabilized(ev, z, traj, plus);
          else
            gauss_newton::ShootingLeastSquares::rollout(ev, param, z, plus);
          ls_plus.residual(ev, plus);
          return Eigen::VectorXd(ls_plus.h());
        },
        1e-6, osprey::testing::Step::Relative);
    for (int i = 0; i < n; ++i)
      EXPECT_LT((J.col(i) - J_fd.col(i)).norm(), 1e-6 * J.col(i).norm() + 1e-10) << "column " << i;

    // The block-wise normal equations equal the dense products.
    ls.normal_equations(param);
    const Eigen::MatrixXd G = J.transpose() * J;
    Eigen::MatrixXd G_lower = ls.normal_matrix().triangularView<Eigen::Lower>();
    EXPECT_LT((G_lower - Eigen::MatrixXd(G.triangularView<Eigen::Lower>())).norm(), 1e-12 * G.norm());
    EXPECT_LT((ls.gradient() - J.transpose() * h).norm(), 1e-12 * (J.transpose() * h).norm());
  }
}

TEST(GaussNewtonBSpline, BasisIsAPartitionOfUnityAndTheFitReproducesSplines) {
  gauss_newton::ControlParametrization param;
  param.configure_bspline(40, 2, 3, 9);
  const Eigen::MatrixXd& B = param.basis();
  EXPECT_LT((B.rowwise().sum() - Eigen::VectorXd::Ones(40)).norm(), 1e-14);
  EXPECT_GE(B.minCoeff(), 0.0);
  EXPECT_NEAR(B(0, 0), 1.0, 1e-15);  // clamped: the ends interpolate the end knots
  EXPECT_NEAR(B(39, 8), 1.0, 1e-15);
  Eigen::VectorXd xi = Eigen::VectorXd::LinSpaced(18, -1.0, 2.0);
  std::vector<Eigen::VectorXd> u(40, Eigen::VectorXd::Zero(2));
  param.controls(xi, u);
  Eigen::VectorXd fitted(18);
  param.fit(u, fitted);
  EXPECT_LT((fitted - xi).norm(), 1e-10);
  EXPECT_THROW(param.configure_bspline(5, 2, 3, 6), std::invalid_argument);
}

// ---- bounds, monotone decrease, warm start ------------------------------------------------

TEST_F(GaussNewtonTest, BoundsAreNeverViolatedAndTheCostDecreasesMonotonically) {
  auto m = arm();
  OptimalControlProblem p = reaching_problem(*m, 40, 0.05);
  // Tight bounds: 5 % more than hover thrust per rotor, joint torques 0.05 N m around holding.
  // The reach needs more.
  p.u_min = Eigen::VectorXd::Zero(m->nu());
  p.u_max = p.u_guess * 1.05;
  p.u_min.tail(2) = p.u_guess.tail(2).array() - 0.05;
  p.u_max.tail(2) = p.u_guess.tail(2).array() + 0.05;
  for (const std::string params : {"{}", "{parametrization: bspline, degree: 3, knots: 10}"}) {
    SCOPED_TRACE(params);
    auto gn = solver(params);
    Trajectory solution;
    SolverBudget budget;
    budget.max_iterations = 40;
    const SolverStatistics stats = gn->solve(p, Trajectory{}, budget, solution);
    EXPECT_TRUE(stats.status == SolverStatus::Converged || stats.status == SolverStatus::BudgetExhausted)
        << stats.message;
    EXPECT_TRUE(finite(solution));
    EXPECT_TRUE(within_bounds(solution, p.u_min, p.u_max));
    EXPECT_TRUE(nonincreasing(stats.cost));
    EXPECT_LT(stats.final_cost(), 0.5 * stats.cost.front());
    ASSERT_EQ(stats.cost.size(), static_cast<std::size_t>(stats.iterations) + 1);
    ASSERT_EQ(stats.gradient_norm.size(), static_cast<std::size_t>(stats.iterations));
    ASSERT_EQ(stats.regularization.size(), static_cast<std::size_t>(stats.iterations));
    ASSERT_EQ(stats.line_search_steps.size(), static_cast<std::size_t>(stats.iterations));
    // Some bound is active: the box matters.
    bool at_bound = false;
    for (const auto& u : solution.u)
      at_bound = at_bound || ((u - p.u_max).cwiseAbs().minCoeff() < 1e-9 * p.u_max.maxCoeff()) ||
                 ((u - p.u_min).cwiseAbs().minCoeff() < 1e-12);
    EXPECT_TRUE(at_bound);
  }
}

TEST_F(GaussNewtonTest, ReachingAHoverPoseConvergesAndAWarmStartCutsIterations) {
  auto m = arm();
  OptimalControlProblem p = reaching_problem(*m, 50, 0.04);
  const Hover goal = hover(*m, Eigen::Vector3d(1, 0, 1));
  for (const std::string params : {"{}", "{parametrization: bspline, degree: 3, knots: 12}"}) {
    SCOPED_TRACE(params);
    auto gn = solver(params);
    Trajectory cold;
    SolverBudget budget;
    budget.max_iterations = 100;
    const SolverStatistics stats = gn->solve(p, Trajectory{}, budget, cold);
    EXPECT_EQ(stats.status, SolverStatus::Converged) << stats.message;
    EXPECT_TRUE(finite(cold));
    EXPECT_TRUE(nonincreasing(stats.cost));
    EXPECT_LT((cold.x.back().head<3>() - goal.x.head<3>()).norm(), 0.05);
    EXPECT_LT(stats.final_cost(), 0.05 * stats.cost.front());
    ::testing::Test::RecordProperty("cold_iterations_" + std::to_string(params.size()), stats.iterations);

    // MPC: the start moved a little; the previous solution as warm start needs fewer iterations.
    OptimalControlProblem moved = p;
    moved.x0[0] += 0.02;
    moved.x0[2] -= 0.01;
    Trajectory from_cold, from_warm;
    const SolverStatistics cold_again = gn->solve(moved, Trajectory{}, budget, from_cold);
    const SolverStatistics warm = gn->solve(moved, cold, budget, from_warm);
    EXPECT_EQ(warm.status, SolverStatus::Converged) << warm.message;
    EXPECT_LT(warm.iterations, cold_again.iterations);
    EXPECT_LT(warm.cost.front(), cold_again.cost.front());
    EXPECT_NEAR(warm.final_cost(), cold_again.final_cost(), 0.05 * cold_again.final_cost() + 1e-9);
  }
}

// ---- failures: clear status, never NaN ------------------------------------------------------

TEST_F(GaussNewtonTest, NaNDynamicsGiveDivergedAndAFiniteTrajectory) {
  const int N = 8;
  Eigen::VectorXd x0(2), xt(2);
  x0 << 1.0, 0.0;
  xt << 0.0, 0.0;
  // 2N steps: the evaluator's initial guess and the solver's first rollout; then every trial NaN.
  for (const int after : {2 * N, 0}) {
    auto m = model("mock_dynamics", "{size: 1, nan_after_steps: " + std::to_string(after) + "}");
    OptimalControlProblem p;
    p.model = m.get();
    p.horizon = N;
    p.dt = 0.1;
    p.x0 = x0;
    p.costs.push_back({ocp::make_state_residual(*m, xt, Eigen::VectorXd::Ones(2)), 0, N});
    p.costs.push_back({ocp::make_control_residual(*m, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1)), 0, N - 1});
    auto gn = solver();
    Trajectory solution;
    const SolverStatistics stats = gn->solve(p, Trajectory{}, SolverBudget{}, solution);
    EXPECT_EQ(stats.status, SolverStatus::Diverged) << after;
    EXPECT_FALSE(stats.message.empty());
    EXPECT_TRUE(finite(solution)) << after;
    ASSERT_EQ(solution.x.size(), static_cast<std::size_t>(N) + 1);
    for (double c : stats.cost) EXPECT_FALSE(std::isnan(c));
  }
}

TEST_F(GaussNewtonTest, AbsurdWeightsGiveAClearStatusAndNoNaN) {
  auto m = arm();
  for (const double w : {1e30, 1e308}) {
    OptimalControlProblem p = reaching_problem(*m, 20, 0.05);
    const Hover goal = hover(*m, Eigen::Vector3d(1, 0, 1));
    p.costs.push_back({ocp::make_state_residual(*m, goal.x, Eigen::VectorXd::Constant(m->ndx(), w)), 0, 20});
    auto gn = solver();
    Trajectory solution;
    SolverBudget budget;
    budget.max_iterations = 30;
    const SolverStatistics stats = gn->solve(p, Trajectory{}, budget, solution);
    EXPECT_NE(stats.status, SolverStatus::InvalidProblem) << stats.message;
    EXPECT_FALSE(stats.message.empty());
    EXPECT_TRUE(finite(solution)) << w;
    EXPECT_TRUE(within_bounds(solution, m->u_min(), m->u_max()));
    EXPECT_TRUE(nonincreasing(stats.cost));
    for (double c : stats.cost) EXPECT_FALSE(std::isnan(c));
    if (w == 1e308) {
      EXPECT_EQ(stats.status, SolverStatus::Diverged);  // the cost overflows
    }
  }
}

TEST_F(GaussNewtonTest, InvalidProblemsAreReportedWithTheReason) {
  auto m = arm();
  const struct {
    std::string params;
    int horizon;
    double dt;
    std::string fragment;
  } cases[] = {
      {"{}", 120, 0.05, "max_decision_size = 600"},
      {"{max_decision_size: 100}", 20, 0.05, "more than max_decision_size = 100"},
      {"{parametrization: bspline, knots: 30}", 20, 0.05, "needs a horizon of at least 30"},
      {"{}", 20, 0.0, "dt"},
  };
  for (const auto& c : cases) {
    OptimalControlProblem p = reaching_problem(*m, c.horizon, 0.05);
    p.dt = c.dt;
    Trajectory solution;
    const SolverStatistics stats = solver(c.params)->solve(p, Trajectory{}, SolverBudget{}, solution);
    EXPECT_EQ(stats.status, SolverStatus::InvalidProblem) << c.params;
    EXPECT_NE(stats.message.find(c.fragment), std::string::npos) << stats.message;
  }
  // A warm start of the wrong length.
  OptimalControlProblem p = reaching_problem(*m, 20, 0.05);
  Trajectory warm;
  warm.u.assign(7, p.u_guess);
  Trajectory solution;
  const SolverStatistics stats = solver()->solve(p, warm, SolverBudget{}, solution);
  EXPECT_EQ(stats.status, SolverStatus::InvalidProblem);
  EXPECT_NE(stats.message.find("7 controls"), std::string::npos) << stats.message;
  EXPECT_TRUE(finite(solution));
  // Schema: too few knots for the degree.
  EXPECT_THROW(solver("{parametrization: bspline, degree: 4, knots: 3}"), InputError);
}

// The paper's grasp problem: Gauss-Newton shooting and Stagewise Newton (DDP) reach the same
// optimum from the same initial guess (hover held) at tight tolerances.
TEST_F(GaussNewtonTest, BothSolversReachTheSameOptimumOnTheGraspProblem) {
  const auto file = source_path("configs/problems/grasp.yaml");
  ASSERT_TRUE(std::filesystem::exists(file)) << file;
  ocp::LoadedProblem loaded = ocp::load_problem(file, {}, context_);
  SolverBudget budget;
  budget.max_iterations = 400;
  budget.max_time_s = 600;

  auto gn = solver("{gradient_tolerance: 0, cost_tolerance: 1e-12}");
  Trajectory gn_solution;
  const SolverStatistics gn_stats = gn->solve(loaded.problem, Trajectory{}, budget, gn_solution);
  EXPECT_EQ(gn_stats.status, SolverStatus::Converged) << gn_stats.message;
  EXPECT_TRUE(finite(gn_solution));
  EXPECT_TRUE(nonincreasing(gn_stats.cost));
  EXPECT_TRUE(within_bounds(gn_solution, loaded.problem.model->u_min(), loaded.problem.model->u_max()));

  auto ddp = context_.create<Solver>(
      load_yaml_string("plugin: stagewise_newton\nparams: {gradient_tolerance: 0, cost_tolerance: 1e-12}\n", "solver"));
  Trajectory ddp_solution;
  const SolverStatistics ddp_stats = ddp->solve(loaded.problem, Trajectory{}, budget, ddp_solution);
  EXPECT_EQ(ddp_stats.status, SolverStatus::Converged) << ddp_stats.message;

  // The initial guess costs ~485; the optimum well below 1, the same for both.
  EXPECT_LT(gn_stats.final_cost(), 1.0);
  EXPECT_NEAR(gn_stats.final_cost(), ddp_stats.final_cost(), 1e-6 * ddp_stats.final_cost());
  // The same trajectory, not only the same cost: the terminal states agree.
  Eigen::VectorXd d(loaded.problem.model->ndx());
  loaded.problem.model->difference(ddp_solution.x.back(), gn_solution.x.back(), d);
  EXPECT_LT(d.norm(), 1e-3);
}

// Open-loop single shooting (the paper's form) still runs on it, but crawls: the stabilized
// rollout is what makes it converge.
TEST_F(GaussNewtonTest, StabilizedRolloutBeatsOpenLoopShootingOnTheGraspProblem) {
  ocp::LoadedProblem loaded = ocp::load_problem(source_path("configs/problems/grasp.yaml"), {}, context_);
  SolverBudget budget;
  budget.max_iterations = 40;
  Trajectory open_loop, stabilized;
  const SolverStatistics a = solver("{stabilization: none}")->solve(loaded.problem, Trajectory{}, budget, open_loop);
  const SolverStatistics b = solver("{stabilization: lqr}")->solve(loaded.problem, Trajectory{}, budget, stabilized);
  EXPECT_TRUE(nonincreasing(a.cost));
  EXPECT_TRUE(nonincreasing(b.cost));
  EXPECT_TRUE(finite(open_loop));
  EXPECT_LT(b.final_cost(), 0.5 * a.final_cost());
  // 'lqr' is refused with the B-spline, naming the parameter.
  try {
    solver("{parametrization: bspline, stabilization: lqr}");
    ADD_FAILURE() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("stabilization"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace osprey::test
