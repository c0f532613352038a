// The stagewise_newton solver plugin (box-constrained DDP, paper §III-D) through the real loader:
// LQR in one iteration, control bounds, monotone cost, warm starts, failure handling, and the
// quadrotor_arm model.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <string>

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
#include "test_support.hpp"

namespace osprey::test {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

bool finite(const Trajectory& t) {
  for (const auto& x : t.x)
    if (!x.allFinite()) return false;
  for (const auto& u : t.u)
    if (!u.allFinite()) return false;
  return !t.x.empty();
}

void expect_within_bounds(const Trajectory& t, const VectorXd& lo, const VectorXd& hi) {
  for (std::size_t k = 0; k < t.u.size(); ++k)
    for (Eigen::Index j = 0; j < lo.size(); ++j) {
      EXPECT_GE(t.u[k][j], lo[j]) << "stage " << k << " control " << j;
      EXPECT_LE(t.u[k][j], hi[j]) << "stage " << k << " control " << j;
    }
}

void expect_monotone(const SolverStatistics& s) {
  ASSERT_EQ(s.cost.size(), static_cast<std::size_t>(s.iterations) + 1);
  for (std::size_t i = 1; i < s.cost.size(); ++i) EXPECT_LE(s.cost[i], s.cost[i - 1]) << "iteration " << i;
}

class StagewiseNewtonTest : public ::testing::Test {
 protected:
  StagewiseNewtonTest() : loader_({::osprey::test::built_plugins()}), context_(loader_) {}

  PluginPtr<DynamicsModel> model(const std::string& spec) {
    return context_.create<DynamicsModel>(load_yaml_string(spec, "model spec"));
  }
  PluginPtr<Solver> solver(const std::string& params = "{}") {
    return context_.create<Solver>(
        load_yaml_string("plugin: stagewise_newton\nparams: " + params + "\n", "solver spec"));
  }

  PluginLoader loader_;
  StandaloneContext context_;
};

// ---- linear model: the mock double integrator -----------------------------------------------------

// mock_dynamics with n axes: v' = v + dt (u - c v), p' = p + dt v'; x = (p, v).
struct LinearQuadratic {
  int n = 2, N = 30;
  double dt = 0.1, damping = 0.3;
  VectorXd x0, x_ref, q, q_final, u_ref, r;
  MatrixXd A, B;

  LinearQuadratic() {
    x0 = (VectorXd(4) << 1.0, -0.5, 0.2, 0.1).finished();
    x_ref = (VectorXd(4) << 0.3, 0.2, 0.0, 0.0).finished();
    q = (VectorXd(4) << 2.0, 1.0, 0.5, 0.5).finished();
    q_final = (VectorXd(4) << 50.0, 50.0, 10.0, 10.0).finished();
    u_ref = (VectorXd(2) << 0.1, -0.1).finished();
    r = (VectorXd(2) << 0.5, 0.2).finished();
    const MatrixXd I = MatrixXd::Identity(n, n);
    A.setZero(2 * n, 2 * n);
    B.setZero(2 * n, n);
    A.topLeftCorner(n, n) = I;
    A.topRightCorner(n, n) = dt * (1 - dt * damping) * I;
    A.bottomRightCorner(n, n) = (1 - dt * damping) * I;
    B.topRows(n) = dt * dt * I;
    B.bottomRows(n) = dt * I;
  }
  std::string spec(int nan_after_steps = -1) const {
    return "plugin: mock_dynamics\nparams: {size: " + std::to_string(n) + ", damping: " + std::to_string(damping) +
           ", nan_after_steps: " + std::to_string(nan_after_steps) + "}\n";
  }
  OptimalControlProblem problem(const DynamicsModel& m, double bound) const {
    OptimalControlProblem p;
    p.model = &m;
    p.horizon = N;
    p.dt = dt;
    p.x0 = x0;
    p.costs = {{ocp::make_state_residual(m, x_ref, q), 0, N - 1},
               {ocp::make_state_residual(m, x_ref, q_final), N, N},
               {ocp::make_control_residual(m, u_ref, r), 0, N - 1}};
    p.u_min = VectorXd::Constant(n, -bound);
    p.u_max = VectorXd::Constant(n, bound);
    return p;
  }
  double cost(const Trajectory& t) const {
    double c = 0;
    for (int k = 0; k < N; ++k) {
      const VectorXd e = t.x[k] - x_ref, d = t.u[k] - u_ref;
      c += 0.5 * e.dot(q.asDiagonal() * e) + 0.5 * d.dot(r.asDiagonal() * d);
    }
    const VectorXd e = t.x[N] - x_ref;
    return c + 0.5 * e.dot(q_final.asDiagonal() * e);
  }
  Trajectory simulate(const std::vector<VectorXd>& u) const {
    Trajectory t;
    t.u = u;
    t.x.assign(N + 1, x0);
    for (int k = 0; k < N; ++k) t.x[k + 1] = A * t.x[k] + B * u[k];
    return t;
  }
  /// Finite-horizon LQR with affine terms: V_k(x) = 1/2 x^T P x + p^T x.
  Trajectory riccati() const {
    const MatrixXd Q = q.asDiagonal(), Qf = q_final.asDiagonal(), R = r.asDiagonal();
    MatrixXd P = Qf;
    VectorXd p = -Qf * x_ref;
    std::vector<MatrixXd> K(N);
    std::vector<VectorXd> kff(N);
    for (int k = N - 1; k >= 0; --k) {
      const MatrixXd Huu = R + B.transpose() * P * B, Hux = B.transpose() * P * A;
      const MatrixXd Hxx = Q + A.transpose() * P * A;
      const VectorXd hu = -R * u_ref + B.transpose() * p, hx = -Q * x_ref + A.transpose() * p;
      const Eigen::LDLT<MatrixXd> ldlt(Huu);
      K[k] = -ldlt.solve(Hux);
      kff[k] = -ldlt.solve(hu);
      P = Hxx + Hux.transpose() * K[k];
      P = 0.5 * (P + P.transpose()).eval();
      p = hx + Hux.transpose() * kff[k];
    }
    std::vector<VectorXd> u(N);
    VectorXd x = x0;
    for (int k = 0; k < N; ++k) {
      u[k] = K[k] * x + kff[k];
      x = A * x + B * u[k];
    }
    return simulate(u);
  }
  /// dJ/du_k of the rolled-out cost by the adjoint recursion.
  std::vector<VectorXd> gradient(const Trajectory& t) const {
    std::vector<VectorXd> g(N);
    VectorXd lambda = q_final.asDiagonal() * (t.x[N] - x_ref);
    for (int k = N - 1; k >= 0; --k) {
      g[k] = r.asDiagonal() * (t.u[k] - u_ref) + B.transpose() * lambda;
      lambda = q.asDiagonal() * (t.x[k] - x_ref) + A.transpose() * lambda;
    }
    return g;
  }
};

TEST_F(StagewiseNewtonTest, LinearQuadraticConvergesInOneIterationToTheRiccatiSolution) {
  const LinearQuadratic lq;
  auto m = model(lq.spec());
  // The test's A, B are the model's.
  {
    auto data = m->create_data();
    MatrixXd A(4, 4), B(4, 2);
    m->linearize(lq.x0, VectorXd::Zero(2), lq.dt, A, B, *data);
    ASSERT_LT((A - lq.A).norm(), 1e-14);
    ASSERT_LT((B - lq.B).norm(), 1e-14);
  }
  const OptimalControlProblem p = lq.problem(*m, 1e6);
  auto s = solver();
  Trajectory solution;
  const SolverStatistics stats = s->solve(p, {}, {}, solution);
  EXPECT_EQ(stats.status, SolverStatus::Converged) << stats.message;
  EXPECT_EQ(stats.iterations, 1) << stats.message;
  ASSERT_EQ(stats.line_search_steps.size(), 1u);
  EXPECT_EQ(stats.line_search_steps[0], 0);  // alpha = 1 accepted
  ASSERT_EQ(stats.regularization.size(), 1u);
  EXPECT_GE(stats.gradient_norm.size(), 2u);  // the gradient test at the solution ended it
  EXPECT_NE(stats.message.find("gradient"), std::string::npos) << stats.message;

  const Trajectory lqr = lq.riccati();
  double u_scale = 1.0;
  for (const auto& u : lqr.u) u_scale = std::max(u_scale, u.cwiseAbs().maxCoeff());
  for (int k = 0; k < lq.N; ++k) {
    EXPECT_LT((solution.u[k] - lqr.u[k]).cwiseAbs().maxCoeff(), 1e-6 * u_scale) << "stage " << k;
    EXPECT_LT((solution.x[k + 1] - lqr.x[k + 1]).cwiseAbs().maxCoeff(), 1e-6) << "stage " << k + 1;
  }
  EXPECT_NEAR(stats.final_cost(), lq.cost(lqr), 1e-9 * lq.cost(lqr));
  EXPECT_NEAR(stats.final_cost(), lq.cost(solution), 1e-9 * lq.cost(lqr));
  EXPECT_GT(stats.cost[0], stats.cost[1]);
  EXPECT_GE(stats.solve_time_s, 0.0);
}

TEST_F(StagewiseNewtonTest, TightBoundsBindHoldExactlyAndMeetTheKktConditions) {
  LinearQuadratic lq;
  lq.x0 = (VectorXd(4) << 3.0, -2.0, 0.0, 1.0).finished();
  const double bound = 0.4;
  auto m = model(lq.spec());
  const OptimalControlProblem p = lq.problem(*m, bound);
  // The unconstrained solution leaves the box by far.
  double lqr_peak = 0;
  for (const auto& u : lq.riccati().u) lqr_peak = std::max(lqr_peak, u.cwiseAbs().maxCoeff());
  ASSERT_GT(lqr_peak, 3 * bound);

  auto s = solver();
  Trajectory solution;
  SolverBudget budget;
  budget.max_iterations = 200;
  const SolverStatistics stats = s->solve(p, {}, budget, solution);
  EXPECT_EQ(stats.status, SolverStatus::Converged) << stats.message;
  EXPECT_GT(stats.iterations, 1);
  expect_monotone(stats);
  expect_within_bounds(solution, p.u_min, p.u_max);

  // KKT of the box-constrained problem: zero gradient inside, outward-pointing at the bounds.
  const std::vector<VectorXd> g = lq.gradient(solution);
  double g_scale = 0;
  for (const auto& gk : lq.gradient(lq.simulate(std::vector<VectorXd>(lq.N, VectorXd::Zero(2)))))
    g_scale = std::max(g_scale, gk.cwiseAbs().maxCoeff());
  int at_bound = 0;
  for (int k = 0; k < lq.N; ++k)
    for (int j = 0; j < 2; ++j) {
      const double u = solution.u[k][j], gj = g[k][j];
      if (u == -bound) {
        ++at_bound;
        EXPECT_GE(gj, -1e-6 * g_scale) << "stage " << k;
      } else if (u == bound) {
        ++at_bound;
        EXPECT_LE(gj, 1e-6 * g_scale) << "stage " << k;
      } else {
        EXPECT_LT(std::abs(gj), 1e-5 * g_scale) << "stage " << k << " control " << j << " u " << u;
      }
    }
  EXPECT_GT(at_bound, 4);
  // Better than clipping the unconstrained optimum.
  std::vector<VectorXd> clipped = lq.riccati().u;
  for (auto& u : clipped) u = u.cwiseMax(-bound).cwiseMin(bound);
  EXPECT_LT(stats.final_cost(), lq.cost(lq.simulate(clipped)));
  EXPECT_NEAR(stats.final_cost(), lq.cost(solution), 1e-9 * stats.final_cost());
}

TEST_F(StagewiseNewtonTest, WarmStartControlsAreRolledOutAndClampedAndRegularizationPersists) {
  LinearQuadratic lq;
  auto m = model(lq.spec());
  const OptimalControlProblem p = lq.problem(*m, 0.5);
  auto s = solver("{regularization_initial: 1e-6, regularization_min: 1e-9, regularization_decrease: 10}");
  Trajectory warm;
  warm.u.assign(lq.N, VectorXd::Constant(2, 7.0));      // outside the box: clamped to 0.5
  warm.x.assign(lq.N + 1, VectorXd::Constant(4, 1e3));  // states are ignored
  SolverBudget one;
  one.max_iterations = 1;
  Trajectory out;
  const SolverStatistics a = s->solve(p, warm, one, out);
  EXPECT_EQ(a.status, SolverStatus::BudgetExhausted) << a.message;
  EXPECT_NEAR(a.cost[0], lq.cost(lq.simulate(std::vector<VectorXd>(lq.N, VectorXd::Constant(2, 0.5)))),
              1e-9 * a.cost[0]);
  ASSERT_EQ(a.regularization.size(), 1u);
  EXPECT_DOUBLE_EQ(a.regularization[0], 1e-6);
  // The next solve (MPC) continues with the regularization where the last one left it.
  const SolverStatistics b = s->solve(p, out, one, out);  // solution aliases the warm start
  ASSERT_EQ(b.regularization.size(), 1u);
  EXPECT_DOUBLE_EQ(b.regularization[0], 1e-7);
  EXPECT_DOUBLE_EQ(b.cost[0], a.final_cost());  // the warm start's rollout is the last solution
  EXPECT_LT(b.final_cost(), b.cost[0]);
  EXPECT_TRUE(finite(out));
}

TEST_F(StagewiseNewtonTest, ANewResidualInTheSameProblemObjectIsANewProblem) {
  // The solver keeps its evaluator across solves while the problem matches; the evaluator holds
  // the residuals, so a residual replaced by a new one (even if the old one is gone and the
  // allocator could reuse its address) is seen, and the solve equals a fresh solver's.
  LinearQuadratic lq;
  auto m = model(lq.spec());
  OptimalControlProblem p = lq.problem(*m, 1e6);
  auto s = solver();
  Trajectory first, again, fresh;
  ASSERT_EQ(s->solve(p, {}, {}, first).status, SolverStatus::Converged);
  for (int round = 0; round < 3; ++round) {
    lq.u_ref[0] += 0.25;  // the control target moves: a new control residual object
    p.costs[2].residual.reset();
    p.costs[2].residual = ocp::make_control_residual(*m, lq.u_ref, lq.r);
    const SolverStatistics a = s->solve(p, {}, {}, again);
    const SolverStatistics b = solver()->solve(p, {}, {}, fresh);
    EXPECT_EQ(a.status, SolverStatus::Converged) << a.message;
    // (The regularization carries over between solves, so equal up to the solver's accuracy.)
    EXPECT_NEAR(a.final_cost(), b.final_cost(), 1e-9 * b.final_cost()) << "round " << round;
    EXPECT_NEAR(a.final_cost(), lq.cost(lq.riccati()), 1e-9 * a.final_cost()) << "round " << round;
    EXPECT_NEAR(a.final_cost(), lq.cost(again), 1e-9 * a.final_cost()) << "round " << round;
    for (int k = 0; k < lq.N; ++k)
      EXPECT_LT((again.u[k] - fresh.u[k]).cwiseAbs().maxCoeff(), 1e-6) << "round " << round << " stage " << k;
  }
}

TEST_F(StagewiseNewtonTest, BudgetsEndTheSolveWithAFiniteBestTrajectory) {
  LinearQuadratic lq;
  lq.x0 = (VectorXd(4) << 3.0, -2.0, 0.0, 1.0).finished();
  auto m = model(lq.spec());
  const OptimalControlProblem p = lq.problem(*m, 0.4);
  auto s = solver();
  Trajectory out;
  SolverBudget two;
  two.max_iterations = 2;
  const SolverStatistics a = s->solve(p, {}, two, out);
  EXPECT_EQ(a.status, SolverStatus::BudgetExhausted);
  EXPECT_EQ(a.iterations, 2);
  EXPECT_EQ(a.regularization.size(), 2u);
  EXPECT_EQ(a.line_search_steps.size(), 2u);
  expect_monotone(a);
  EXPECT_NEAR(a.final_cost(), lq.cost(out), 1e-9 * a.final_cost());
  SolverBudget no_time;
  no_time.max_time_s = 0.0;
  const SolverStatistics b = s->solve(p, {}, no_time, out);
  EXPECT_EQ(b.status, SolverStatus::BudgetExhausted);
  EXPECT_EQ(b.iterations, 0);
  EXPECT_NE(b.message.find("wall time"), std::string::npos) << b.message;
  EXPECT_TRUE(finite(out));
  EXPECT_EQ(out.u.size(), static_cast<std::size_t>(lq.N));
}

TEST_F(StagewiseNewtonTest, OverflowingCostsEndDivergedWithoutNaN) {
  LinearQuadratic lq;
  lq.q_final.setConstant(1e300);  // 1/2 w e^2 overflows
  lq.x0 = (VectorXd(4) << 30.0, -20.0, 0.0, 1.0).finished();
  auto m = model(lq.spec());
  const OptimalControlProblem p = lq.problem(*m, 1.0);
  auto s = solver();
  Trajectory out;
  const SolverStatistics stats = s->solve(p, {}, {}, out);
  EXPECT_EQ(stats.status, SolverStatus::Diverged) << stats.message;
  EXPECT_NE(stats.message.find("diverged"), std::string::npos);
  EXPECT_TRUE(finite(out));
}

TEST_F(StagewiseNewtonTest, AbsurdWeightsEndCleanly) {
  LinearQuadratic lq;
  lq.q.setConstant(1e30);
  lq.q_final.setConstant(1e30);
  auto m = model(lq.spec());
  const OptimalControlProblem p = lq.problem(*m, 1.0);
  auto s = solver();
  Trajectory out;
  const SolverStatistics stats = s->solve(p, {}, {}, out);
  EXPECT_TRUE(finite(out));
  expect_monotone(stats);
  expect_within_bounds(out, p.u_min, p.u_max);
  for (double c : stats.cost) EXPECT_FALSE(std::isnan(c));
  EXPECT_FALSE(stats.message.empty());
}

TEST_F(StagewiseNewtonTest, NaNDynamicsEndDivergedWithTheBestTrajectory) {
  LinearQuadratic lq;
  // The evaluator's initial guess and the solver's rollout of it are fine (2 N steps); every
  // line-search rollout after the first few steps returns NaN.
  auto m = model(lq.spec(2 * lq.N + 5));
  const OptimalControlProblem p = lq.problem(*m, 1.0);
  auto s = solver("{regularization_max: 1e3}");
  Trajectory out;
  const SolverStatistics stats = s->solve(p, {}, {}, out);
  EXPECT_EQ(stats.status, SolverStatus::Diverged) << stats.message;
  EXPECT_TRUE(finite(out));
  ASSERT_FALSE(stats.cost.empty());
  EXPECT_TRUE(std::isfinite(stats.final_cost()));
  EXPECT_DOUBLE_EQ(stats.final_cost(), stats.cost[0]);  // no step was ever accepted
  for (int steps : stats.line_search_steps) EXPECT_GT(steps, 0);
  for (std::size_t i = 1; i < stats.regularization.size(); ++i)  // raised after every failed line search
    EXPECT_GT(stats.regularization[i], stats.regularization[i - 1]);
  EXPECT_GT(stats.regularization.back(), 1e2);
  // The initial guess u = 0 rolled out.
  EXPECT_NEAR(stats.final_cost(), lq.cost(lq.simulate(std::vector<VectorXd>(lq.N, VectorXd::Zero(2)))),
              1e-9 * stats.final_cost());
  // A NaN right away: the initial rollout fails.
  auto m0 = model(lq.spec(lq.N + 3));
  const OptimalControlProblem p0 = lq.problem(*m0, 1.0);
  const SolverStatistics early = s->solve(p0, {}, {}, out);
  EXPECT_EQ(early.status, SolverStatus::Diverged) << early.message;
  EXPECT_TRUE(finite(out));
}

TEST_F(StagewiseNewtonTest, VerboseLoggingDoesNotChangeTheResult) {
  LinearQuadratic lq;
  lq.x0 = (VectorXd(4) << 3.0, -2.0, 0.0, 1.0).finished();
  auto m = model(lq.spec());
  const OptimalControlProblem p = lq.problem(*m, 0.4);
  StandaloneContext debug(loader_, "verbose", LogLevel::Debug);
  auto loud = debug.create<Solver>(load_yaml_string("plugin: stagewise_newton\nparams: {verbose: true}\n", "spec"));
  auto quiet = solver();
  Trajectory a, b;
  SolverBudget budget;
  budget.max_iterations = 200;
  const SolverStatistics sa = loud->solve(p, {}, budget, a);
  const SolverStatistics sb = quiet->solve(p, {}, budget, b);
  EXPECT_EQ(sa.iterations, sb.iterations);
  EXPECT_EQ(sa.cost, sb.cost);  // bit-identical: deterministic
  for (int k = 0; k < lq.N; ++k) EXPECT_EQ(a.u[k], b.u[k]);
}

TEST_F(StagewiseNewtonTest, InvalidProblemsAreReportedNotThrown) {
  LinearQuadratic lq;
  auto m = model(lq.spec());
  auto s = solver();
  Trajectory out;
  OptimalControlProblem none;
  EXPECT_EQ(s->solve(none, {}, {}, out).status, SolverStatus::InvalidProblem);
  OptimalControlProblem p = lq.problem(*m, 1.0);
  p.horizon = 0;
  const SolverStatistics h = s->solve(p, {}, {}, out);
  EXPECT_EQ(h.status, SolverStatus::InvalidProblem);
  EXPECT_NE(h.message.find("horizon"), std::string::npos) << h.message;
  p = lq.problem(*m, 1.0);
  Trajectory short_warm;
  short_warm.u.assign(3, VectorXd::Zero(2));
  const SolverStatistics w = s->solve(p, short_warm, {}, out);
  EXPECT_EQ(w.status, SolverStatus::InvalidProblem);
  EXPECT_NE(w.message.find("warm start"), std::string::npos) << w.message;
  // The solver recovers for a valid problem.
  EXPECT_EQ(s->solve(p, {}, {}, out).status, SolverStatus::Converged);
}

TEST_F(StagewiseNewtonTest, ParameterSchemaRejectsInconsistentRegularization) {
  try {
    solver("{regularization_min: 1.0, regularization_max: 0.1}");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("regularization_min"), std::string::npos) << e.what();
  }
  EXPECT_THROW(solver("{line_search_acceptance: 2.0}"), InputError);
  EXPECT_THROW(solver("{regularizaton_max: 1.0}"), InputError);
  const PluginDescriptor& d = *loader_.load("stagewise_newton").descriptor;
  EXPECT_EQ(d.family, PluginFamily::Solver);
  for (const char* name : {"gradient_tolerance", "cost_tolerance", "regularization_initial", "regularization_min",
                           "regularization_max", "regularization_increase", "regularization_decrease",
                           "line_search_min_step", "line_search_acceptance", "line_search_max_steps", "verbose"}) {
    const ParamSpec* spec = d.find_param(name);
    ASSERT_NE(spec, nullptr) << name;
    EXPECT_FALSE(spec->doc.empty()) << name;
  }
}

// ---- quadrotor_arm: reaching a hover pose 1 m away --------------------------------------------

struct Reaching {
  PluginPtr<DynamicsModel> model;
  OptimalControlProblem problem;
  VectorXd hover, target;
};

Reaching make_reaching(StandaloneContext& context, int N, double dt) {
  Reaching r;
  const std::string yaml = source_path("configs/models/quadrotor_arm.yaml").string();
  r.model =
      context.create<DynamicsModel>(load_yaml_string("plugin: quadrotor_arm\nparams: {model: " + yaml + "}\n", "spec"));
  const DynamicsModel& m = *r.model;
  const multibody::Model mb(multibody::load_model(yaml));
  multibody::Data data = mb.create_data();
  const int n = m.nv() - 6;
  VectorXd x0(m.nx());
  m.neutral(x0);
  x0[2] = 1.0;
  r.hover = mb.hover_controls(data, x0.segment(7, n));
  r.target = x0;
  r.target[0] = 0.8;
  r.target[1] = 0.6;  // 1 m away, same height and attitude, at rest
  VectorXd running = VectorXd::Zero(m.ndx()), final = VectorXd::Zero(m.ndx()), control(m.nu());
  running.tail(6 + n).setConstant(0.1);    // velocity-only stage cost (paper §III-A)
  final.head(3).setConstant(10.0);         // attitude
  final.segment(3, 3).setConstant(100.0);  // position
  final.segment(6, n).setConstant(10.0);   // joint angles
  final.tail(6 + n).setConstant(10.0);     // velocities
  for (int i = 0; i < m.nu(); ++i) control[i] = i < m.nu() - n ? 1e-10 : 1.0;  // rotors: speeds squared ~3e5
  r.problem.model = &m;
  r.problem.horizon = N;
  r.problem.dt = dt;
  r.problem.x0 = x0;
  r.problem.u_guess = r.hover;
  r.problem.costs = {{ocp::make_state_residual(m, r.target, running), 0, N - 1},
                     {ocp::make_state_residual(m, r.target, final), N, N},
                     {ocp::make_control_residual(m, r.hover, control), 0, N - 1}};
  return r;
}

TEST_F(StagewiseNewtonTest, QuadrotorArmReachesAHoverPoseOneMetreAway) {
  Reaching r = make_reaching(context_, 50, 0.04);
  const DynamicsModel& m = *r.model;
  auto s = solver();
  Trajectory cold;
  SolverBudget budget;
  budget.max_iterations = 200;
  const SolverStatistics a = s->solve(r.problem, {}, budget, cold);
  EXPECT_EQ(a.status, SolverStatus::Converged) << a.message;
  expect_monotone(a);
  expect_within_bounds(cold, m.u_min(), m.u_max());
  EXPECT_TRUE(finite(cold));
  EXPECT_LT(a.final_cost(), 0.05 * a.cost[0]);
  VectorXd error(m.ndx());
  m.difference(r.target, cold.x.back(), error);
  EXPECT_LT(error.segment(3, 3).norm(), 0.1) << "final position error";
  std::cout << "[ reaching ] cold: " << a.iterations << " iterations, " << a.solve_time_s * 1e3 << " ms, cost "
            << a.cost[0] << " -> " << a.final_cost() << " (" << a.message << ")\n";

  // MPC: a slightly moved x0, warm-started from the solution, needs fewer iterations.
  OptimalControlProblem moved = r.problem;
  moved.x0[0] += 0.02;
  moved.x0[2] -= 0.01;
  Trajectory warm;
  const SolverStatistics w = s->solve(moved, cold, budget, warm);
  Trajectory fresh;
  auto s2 = solver();
  const SolverStatistics c = s2->solve(moved, {}, budget, fresh);
  EXPECT_EQ(w.status, SolverStatus::Converged) << w.message;
  EXPECT_EQ(c.status, SolverStatus::Converged) << c.message;
  EXPECT_LT(w.iterations, c.iterations);
  EXPECT_NEAR(w.final_cost(), c.final_cost(), 1e-3 * c.final_cost());
  expect_within_bounds(warm, m.u_min(), m.u_max());
  std::cout << "[ reaching ] warm: " << w.iterations << " iterations, " << w.solve_time_s * 1e3
            << " ms; cold from the moved x0: " << c.iterations << " iterations, " << c.solve_time_s * 1e3 << " ms\n";

  // Time per iteration (informative; bench/ measures it properly): single-iteration solves.
  SolverBudget one;
  one.max_iterations = 1;
  Trajectory scratch;
  const int reps = 50;
  double total = 0;
  for (int i = 0; i < reps; ++i) total += s->solve(r.problem, {}, one, scratch).solve_time_s;
  SolverBudget six;
  six.max_iterations = 6;
  double total6 = 0;
  int iterations6 = 0;
  for (int i = 0; i < reps; ++i) {
    const SolverStatistics st = s->solve(r.problem, {}, six, scratch);
    total6 += st.solve_time_s;
    iterations6 += st.iterations;
  }
  std::cout << "[ reaching ] N = 50, ndx = " << m.ndx() << ", nu = " << m.nu() << ": a 1-iteration solve "
            << total / reps * 1e3 << " ms, per further iteration " << (total6 - total) / (iterations6 - reps) * 1e3
            << " ms\n";
}

TEST_F(StagewiseNewtonTest, QuadrotorArmBoundsHoldWhenTheyBind) {
  Reaching r = make_reaching(context_, 40, 0.04);
  const DynamicsModel& m = *r.model;
  // Rotors may use at most 10% over hover; the arm's torques are limited to their holding torque +- 0.05.
  r.problem.u_min = m.u_min();
  r.problem.u_max = m.u_max();
  const int rotors = m.nu() - (m.nv() - 6);
  for (int i = 0; i < rotors; ++i) r.problem.u_max[i] = 1.1 * r.hover[i];
  for (int i = rotors; i < m.nu(); ++i) {
    r.problem.u_min[i] = r.hover[i] - 0.05;
    r.problem.u_max[i] = r.hover[i] + 0.05;
  }
  auto s = solver();
  Trajectory out;
  SolverBudget budget;
  budget.max_iterations = 300;
  const SolverStatistics a = s->solve(r.problem, {}, budget, out);
  EXPECT_NE(a.status, SolverStatus::Diverged) << a.message;
  EXPECT_NE(a.status, SolverStatus::InvalidProblem) << a.message;
  expect_monotone(a);
  expect_within_bounds(out, r.problem.u_min, r.problem.u_max);
  int at_bound = 0;
  for (const auto& u : out.u)
    for (int i = 0; i < m.nu(); ++i) at_bound += u[i] == r.problem.u_min[i] || u[i] == r.problem.u_max[i];
  EXPECT_GT(at_bound, 0);
  EXPECT_LT(a.final_cost(), a.cost[0]);
  std::cout << "[ bounded reaching ] " << a.iterations << " iterations, " << a.solve_time_s * 1e3 << " ms, " << at_bound
            << " controls at a bound (" << a.message << ")\n";
}

TEST_F(StagewiseNewtonTest, GraspProblemFile) {
  const auto file = source_path("configs/problems/grasp.yaml");
  if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " does not exist yet";
  ocp::LoadedProblem loaded = ocp::load_problem(file, {}, context_);
  auto s = solver();
  Trajectory out;
  const SolverStatistics a = s->solve(loaded.problem, {}, loaded.budget, out);
  EXPECT_TRUE(a.status == SolverStatus::Converged || a.status == SolverStatus::BudgetExhausted) << a.message;
  expect_monotone(a);
  const ocp::ProblemEvaluator evaluator(loaded.problem);
  expect_within_bounds(out, evaluator.u_min(), evaluator.u_max());
  EXPECT_TRUE(finite(out));
  EXPECT_LT(a.final_cost(), a.cost[0]);
  std::cout << "[ grasp ] N = " << loaded.problem.horizon << ": " << a.iterations << " iterations, "
            << a.solve_time_s * 1e3 << " ms, cost " << a.cost[0] << " -> " << a.final_cost() << " (" << a.message
            << ")\n";
}

}  // namespace
}  // namespace osprey::test
