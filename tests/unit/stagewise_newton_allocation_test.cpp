// The stagewise_newton solver does not allocate inside an iteration: global operator new is
// replaced by a counting one, and a 3-iteration solve must allocate exactly as much as a
// 1-iteration solve (the statistics' buffers and the message, reserved before the first iteration).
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

class StagewiseNewtonAllocation : public ::testing::Test {
 protected:
  StagewiseNewtonAllocation() : loader_({::osprey::test::built_plugins()}), context_(loader_) {
    solver_ = context_.create<Solver>(load_yaml_string("plugin: stagewise_newton\nparams: {}\n", "solver spec"));
  }

  /// Allocations of one solve from the cold start with `iterations` iterations.
  long count(const OptimalControlProblem& problem, int iterations, Trajectory& out) {
    SolverBudget budget;
    budget.max_iterations = iterations;
    const long before = ::osprey::test::allocation_count();
    const SolverStatistics stats = solver_->solve(problem, {}, budget, out);
    const long after = ::osprey::test::allocation_count();
    EXPECT_EQ(stats.status, SolverStatus::BudgetExhausted) << stats.message;
    EXPECT_EQ(stats.iterations, iterations) << stats.message;
    return after - before;
  }

  void expect_no_allocation_per_iteration(const OptimalControlProblem& problem) {
    Trajectory out;
    count(problem, 3, out);  // sizes the workspace and the solution
    const long one = count(problem, 1, out);
    const long three = count(problem, 3, out);
    EXPECT_EQ(three, one) << "allocations inside iterations 2 and 3";
    EXPECT_LE(one, 6) << "allocations of a solve outside its iterations (statistics, message)";
  }

  PluginLoader loader_;
  StandaloneContext context_;
  PluginPtr<Solver> solver_;
};

TEST_F(StagewiseNewtonAllocation, CounterCountsAllocations) {
  const long before = ::osprey::test::allocation_count();
  auto* p = new std::string(100, 'x');
  delete p;
  EXPECT_GE(::osprey::test::allocation_count() - before, 1);
}

TEST_F(StagewiseNewtonAllocation, QuadrotorArmIterationsDoNotAllocate) {
  const std::string yaml = (source_dir() / "configs/models/quadrotor_arm.yaml").string();
  auto model = context_.create<DynamicsModel>(
      load_yaml_string("plugin: quadrotor_arm\nparams: {model: " + yaml + "}\n", "model spec"));
  const DynamicsModel& m = *model;
  const multibody::Model mb(multibody::load_model(yaml));
  multibody::Data data = mb.create_data();
  const int n = m.nv() - 6, N = 50;
  Eigen::VectorXd x0(m.nx());
  m.neutral(x0);
  x0[2] = 1.0;
  const Eigen::VectorXd hover = mb.hover_controls(data, x0.segment(7, n));
  const Eigen::VectorXd target = x0 + Eigen::VectorXd::Unit(m.nx(), 0);  // 1 m along x
  Eigen::VectorXd running = Eigen::VectorXd::Zero(m.ndx()), final = Eigen::VectorXd::Constant(m.ndx(), 10.0);
  running.tail(6 + n).setConstant(0.1);
  final.segment(3, 3).setConstant(100.0);
  Eigen::VectorXd control = Eigen::VectorXd::Constant(m.nu(), 1.0);
  control.head(m.nu() - n).setConstant(1e-10);
  OptimalControlProblem p;
  p.model = &m;
  p.horizon = N;
  p.dt = 0.04;
  p.x0 = x0;
  p.u_guess = hover;
  p.costs = {{ocp::make_state_residual(m, target, running), 0, N - 1},
             {ocp::make_state_residual(m, target, final), N, N},
             {ocp::make_control_residual(m, hover, control), 0, N - 1}};
  // Tight rotor bounds, so that the box QP's clamped path runs too.
  p.u_min = m.u_min();
  p.u_max = m.u_max();
  p.u_max.head(m.nu() - n) = 1.1 * hover.head(m.nu() - n);
  expect_no_allocation_per_iteration(p);
}

TEST_F(StagewiseNewtonAllocation, LinearModelWithBindingBoundsDoesNotAllocate) {
  auto model = context_.create<DynamicsModel>(
      load_yaml_string("plugin: mock_dynamics\nparams: {size: 2, damping: 0.3}\n", "model spec"));
  const DynamicsModel& m = *model;
  const int N = 30;
  OptimalControlProblem p;
  p.model = &m;
  p.horizon = N;
  p.dt = 0.1;
  p.x0 = (Eigen::VectorXd(4) << 3.0, -2.0, 0.0, 1.0).finished();
  p.costs = {{ocp::make_state_residual(m, Eigen::VectorXd::Zero(4), Eigen::VectorXd::Ones(4)), 0, N},
             {ocp::make_control_residual(m, Eigen::VectorXd::Zero(2), Eigen::VectorXd::Constant(2, 0.1)), 0, N - 1}};
  p.u_min = Eigen::VectorXd::Constant(2, -0.4);
  p.u_max = Eigen::VectorXd::Constant(2, 0.4);
  expect_no_allocation_per_iteration(p);
}

}  // namespace
}  // namespace osprey
