// The gauss_newton solver does not allocate inside its iterations: global operator new is replaced
// by a counting one, and a solve of K iterations must allocate exactly as much as a solve of one
// (the per-solve set-up: evaluator, statistics, message).
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <new>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/standalone_context.hpp"
#include "osprey/core/yaml_value.hpp"
#include "osprey/families/dynamics_model.hpp"
#include "osprey/families/solver.hpp"
#include "osprey/multibody/loader.hpp"
#include "osprey/multibody/model.hpp"
#include "osprey/ocp/residuals.hpp"

#include "../support/paths.hpp"
#include "allocation_counter.hpp"

namespace osprey {
namespace {

using osprey::test::source_dir;

struct Case {
  std::string solver_params;
  int horizon;
};

class GaussNewtonAllocation : public ::testing::TestWithParam<Case> {};

TEST_P(GaussNewtonAllocation, IterationsDoNotAllocate) {
  PluginLoader loader({::osprey::test::built_plugins()});
  StandaloneContext context(loader);
  const std::string model_file = (source_dir() / "configs/models/quadrotor_arm.yaml").string();
  PluginPtr<DynamicsModel> model = context.create<DynamicsModel>(
      load_yaml_string("plugin: quadrotor_arm\nparams: {model: " + model_file + "}\n", "m"));
  PluginPtr<Solver> solver =
      context.create<Solver>(load_yaml_string("plugin: gauss_newton\nparams: " + GetParam().solver_params + "\n", "s"));

  const multibody::Model mb(multibody::load_model(model_file));
  multibody::Data mb_data = mb.create_data();
  const Eigen::VectorXd u_hover = mb.hover_controls(mb_data, mb.neutral_state().r);
  const int N = GetParam().horizon;
  OptimalControlProblem p;
  p.model = model.get();
  p.horizon = N;
  p.dt = 0.04;
  p.x0.resize(model->nx());
  model->neutral(p.x0);
  p.x0[2] = 1.0;
  Eigen::VectorXd target(model->nx());
  model->neutral(target);
  target.head<3>() = Eigen::Vector3d(1.0, 0.0, 1.0);
  Eigen::VectorXd wu = Eigen::VectorXd::Constant(model->nu(), 0.1);
  wu.head(4).setConstant(1.0 / (u_hover[0] * u_hover[0]));
  p.costs.push_back({ocp::make_state_residual(*model, target, Eigen::VectorXd::Constant(model->ndx(), 10.0)), N, N});
  p.costs.push_back({ocp::make_control_residual(*model, u_hover, wu), 0, N - 1});
  p.u_guess = u_hover;

  Trajectory solution;
  SolverBudget budget;
  budget.max_iterations = 1;
  (void)solver->solve(p, Trajectory{}, budget, solution);  // sizes the workspace

  const long before_one = ::osprey::test::allocation_count();
  const SolverStatistics one = solver->solve(p, Trajectory{}, budget, solution);
  const long one_iteration = ::osprey::test::allocation_count() - before_one;
  budget.max_iterations = 5;
  const long before_five = ::osprey::test::allocation_count();
  const SolverStatistics five = solver->solve(p, Trajectory{}, budget, solution);
  const long five_iterations = ::osprey::test::allocation_count() - before_five;

  ASSERT_EQ(one.iterations, 1) << one.message;
  ASSERT_EQ(five.iterations, 5) << five.message;
  EXPECT_EQ(five_iterations, one_iteration) << "allocations inside Gauss-Newton iterations";
}

INSTANTIATE_TEST_SUITE_P(
    Parametrizations, GaussNewtonAllocation,
    ::testing::Values(Case{"{gradient_tolerance: 0, cost_tolerance: 0}", 50},
                      Case{"{gradient_tolerance: 0, cost_tolerance: 0, parametrization: bspline, knots: 12}", 50},
                      Case{"{gradient_tolerance: 0, cost_tolerance: 0, max_decision_size: 600}", 100}));

TEST(GaussNewtonAllocationCounter, CountsAllocations) {
  const long before = ::osprey::test::allocation_count();
  auto* p = new std::string(100, 'x');
  delete p;
  EXPECT_GE(::osprey::test::allocation_count() - before, 1);
}

}  // namespace
}  // namespace osprey
