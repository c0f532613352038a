// The SDK's solver seams: ProblemEvaluator::rollout never leaves a non-finite state,
// ocp::StabilizedRollout survives a start whose open-loop guess diverges, and Solver::solve
// checks x0 and the warm start in the base before DoSolve.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <string>

#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/standalone_context.hpp"
#include "osprey/core/yaml_value.hpp"
#include "osprey/families/solver.hpp"
#include "osprey/ocp/evaluator.hpp"
#include "osprey/ocp/problem_file.hpp"
#include "osprey/ocp/residuals.hpp"
#include "osprey/ocp/stabilized_rollout.hpp"
#include "test_support.hpp"

namespace osprey::test {
namespace {

using Eigen::VectorXd;
namespace fs = std::filesystem;

class SolverSeams : public ::testing::Test {
 protected:
  SolverSeams() : loader_({::osprey::test::built_plugins()}), context_(loader_) {}

  PluginPtr<DynamicsModel> mock(long nan_after_steps) {
    return context_.plugins().create<DynamicsModel>(
        load_yaml_string(
            "{plugin: mock_dynamics, params: {size: 1, nan_after_steps: " + std::to_string(nan_after_steps) + "}}",
            "spec"),
        context_);
  }
  static OptimalControlProblem double_integrator(const DynamicsModel& m) {
    OptimalControlProblem p;
    p.model = &m;
    p.horizon = 10;
    p.dt = 0.1;
    p.x0 = Eigen::Vector2d(1.0, 0.0);
    p.costs = {{ocp::make_state_residual(m, Eigen::Vector2d::Zero(), Eigen::Vector2d(1.0, 1.0)), 0, 10}};
    return p;
  }
  /// nmpc_reach.yaml from its start spinning about x and y: the hover guess's open loop diverges.
  ocp::LoadedProblem spinning_reach() {
    ocp::LoadedProblem lp = ocp::load_problem(source_path("configs/problems/nmpc_reach.yaml"), {}, context_);
    const DynamicsModel& m = *lp.model;
    lp.problem.x0.segment<3>(m.nx() - m.nv()) = Eigen::Vector3d(0.1, 0.1, 0.0);
    return lp;
  }
  static bool finite(const Trajectory& t) {
    for (const auto& x : t.x)
      if (!x.allFinite()) return false;
    for (const auto& u : t.u)
      if (!u.allFinite()) return false;
    return true;
  }

  PluginLoader loader_;
  StandaloneContext context_;
};

TEST_F(SolverSeams, RolloutHoldsTheLastFiniteStateInsteadOfNaN) {
  auto m = mock(5);  // NaN from the 6th step of its workspace on
  const OptimalControlProblem p = double_integrator(*m);
  ocp::ProblemEvaluator ev(p);
  Trajectory t;
  ev.shape(t);
  EXPECT_EQ(ev.rollout(t), std::numeric_limits<double>::infinity());
  ASSERT_TRUE(finite(t));
  for (std::size_t k = 6; k < t.x.size(); ++k) EXPECT_EQ(t.x[k], t.x[5]) << "state " << k;
}

TEST_F(SolverSeams, StabilizedStartIsFiniteWhereTheOpenLoopDiverges) {
  ocp::LoadedProblem lp = spinning_reach();
  ocp::ProblemEvaluator ev(lp.problem);
  Trajectory open_loop;
  ev.initial_guess(open_loop);
  ASSERT_FALSE(std::isfinite(ev.rollout(open_loop))) << "the premise: the open loop diverges";
  EXPECT_TRUE(finite(open_loop));
  ocp::StabilizedRollout start;
  Trajectory t;
  const double cost = start.initial_iterate(ev, Trajectory{}, t);
  ASSERT_TRUE(std::isfinite(cost));
  EXPECT_TRUE(finite(t));
  EXPECT_DOUBLE_EQ(cost, ev.total_cost(t));
  for (const auto& u : t.u) {
    EXPECT_TRUE((u.array() >= ev.u_min().array()).all() && (u.array() <= ev.u_max().array()).all());
  }
  // The returned states are the rollout of the returned controls.
  Trajectory check = t;
  EXPECT_DOUBLE_EQ(ev.rollout(check), cost);
  for (std::size_t k = 0; k < t.x.size(); ++k) EXPECT_EQ(check.x[k], t.x[k]) << "state " << k;
}

TEST_F(SolverSeams, StabilizedRolloutReproducesAWarmStartAlongItsOwnStates) {
  ocp::LoadedProblem lp = ocp::load_problem(source_path("configs/problems/hover_step.yaml"), {}, context_);
  ocp::ProblemEvaluator ev(lp.problem);
  Trajectory warm;
  ev.initial_guess(warm);
  const double open_loop = ev.rollout(warm);
  ASSERT_TRUE(std::isfinite(open_loop));
  // On the warm start's own trajectory the feedback sees no deviation: the same controls, states, cost.
  ocp::StabilizedRollout start;
  Trajectory t = warm;
  EXPECT_EQ(start.rollout(ev, warm, t), open_loop);
  for (std::size_t k = 0; k < t.u.size(); ++k) EXPECT_EQ(t.u[k], warm.u[k]) << "control " << k;
  // From x0 at rest without warm-start states, the open loop is the plan: kept as it is.
  Trajectory cold;
  EXPECT_EQ(start.initial_iterate(ev, Trajectory{}, cold), open_loop);
  for (std::size_t k = 0; k < cold.u.size(); ++k) EXPECT_EQ(cold.u[k], warm.u[k]) << "control " << k;
}

/// Counts DoSolve calls; returns a converged rollout of zero controls.
class CountingSolver final : public Solver {
 public:
  int calls = 0;

 protected:
  void DoConfigure(const Params&) override {}
  SolverStatistics DoSolve(const OptimalControlProblem&, const Trajectory&, const SolverBudget&, Trajectory&) override {
    ++calls;
    SolverStatistics s;
    s.status = SolverStatus::Converged;
    return s;
  }
};

TEST_F(SolverSeams, SolveChecksX0AndTheWarmStartInTheBase) {
  auto m = mock(-1);
  const OptimalControlProblem valid = double_integrator(*m);
  CountingSolver solver;
  Trajectory out;
  const auto expect_invalid = [&](const OptimalControlProblem& p, const Trajectory& warm, const std::string& text) {
    const SolverStatistics s = solver.solve(p, warm, {}, out);
    EXPECT_EQ(s.status, SolverStatus::InvalidProblem) << text;
    EXPECT_NE(s.message.find(text), std::string::npos) << s.message;
  };
  OptimalControlProblem p = valid;
  p.x0 = VectorXd::Zero(3);
  expect_invalid(p, {}, "x0 has 3 entries, the model's state has 2");
  p.x0 = Eigen::Vector2d(std::nan(""), 0.0);
  expect_invalid(p, {}, "x0 is not finite");
  Trajectory warm;
  warm.u.assign(3, VectorXd::Zero(1));
  expect_invalid(valid, warm, "the warm start has 3 controls, the horizon needs N = 10");
  warm.u.assign(10, VectorXd::Zero(2));
  expect_invalid(valid, warm, "warm start control 0 has 2 entries, the model has nu = 1 controls");
  warm.u.assign(10, VectorXd::Zero(1));
  warm.u[4][0] = std::nan("");
  expect_invalid(valid, warm, "warm start control 4 is not finite");
  EXPECT_EQ(solver.calls, 0) << "DoSolve must not see what the base rejects";
  // The rest is DoSolve's: no model, a valid problem, a warm start without states.
  OptimalControlProblem none;
  (void)solver.solve(none, {}, {}, out);
  warm.u[4][0] = 0.0;
  EXPECT_EQ(solver.solve(valid, warm, {}, out).status, SolverStatus::Converged);
  EXPECT_EQ(solver.calls, 2);
}

}  // namespace
}  // namespace osprey::test
