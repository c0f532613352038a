// The evaluator's per-iteration calls, and the SDK's stabilized initial rollout, do not allocate
// (the solvers' iterations rely on it): global
// operator new is replaced by a counting one. Plugins (quadrotor_arm, mock_dynamics) are loaded
// from the build tree.
#include <unistd.h>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <new>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/standalone_context.hpp"
#include "osprey/ocp/evaluator.hpp"
#include "osprey/ocp/problem_file.hpp"
#include "osprey/ocp/stabilized_rollout.hpp"

#include "../support/paths.hpp"
#include "allocation_counter.hpp"

#ifndef OSPREY_SOURCE_DIR
#error "OSPREY_SOURCE_DIR must be defined"
#endif
namespace osprey::ocp {
namespace {

namespace fs = std::filesystem;

struct Fixture {
  PluginLoader loader{{::osprey::test::built_plugins()}};
  StandaloneContext context{loader};
};

/// The stabilized rollout around the warm start's states and from x0 at rest, and the initial
/// iterate it gives, into `trial`.
void exercise_start(ProblemEvaluator& ev, StabilizedRollout& start, const Trajectory& warm, Trajectory& trial,
                    double& sink) {
  for (std::size_t k = 0; k < trial.u.size(); ++k) trial.u[k] = warm.u[k];
  sink += start.rollout(ev, warm, trial);
  for (std::size_t k = 0; k < trial.u.size(); ++k) trial.u[k] = warm.u[k];
  sink += start.rollout(ev, Trajectory{}, trial);
  sink += start.initial_iterate(ev, warm, trial);
}

/// Every per-iteration call of the evaluator, once, on a shaped trajectory.
void exercise(ProblemEvaluator& ev, Trajectory& t, Trajectory& shifted, Eigen::VectorXd& lx, Eigen::VectorXd& lu,
              Eigen::MatrixXd& lxx, Eigen::MatrixXd& luu, Eigen::MatrixXd& lux, std::vector<Eigen::VectorXd>& r,
              std::vector<Eigen::MatrixXd>& Rx, std::vector<Eigen::MatrixXd>& Ru, double& sink) {
  const int N = ev.horizon();
  sink += ev.rollout(t);
  sink += ev.total_cost(t);
  for (int k = 0; k <= N; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const Eigen::VectorXd& u = t.u[std::min(i, t.u.size() - 1)];
    sink += ev.stage_cost(k, t.x[i], u);
    sink += ev.stage_derivatives(k, t.x[i], u, lx, lu, lxx, luu, lux);
    ev.stage_residual(k, t.x[i], u, r[i], Rx[i], Ru[i]);
    sink += lx.sum() + lxx.sum() + r[i].sum();
  }
  ev.shift_warm_start(t, shifted);
  ev.shift_warm_start(t, t);
  ev.clamp_controls(t.u[0]);
}

void check_problem(const fs::path& file, const std::vector<std::string>& overrides) {
  Fixture f;
  const LoadedProblem lp = load_problem(file, overrides, f.context);
  ProblemEvaluator ev(lp.problem);
  const int N = ev.horizon(), ndx = ev.ndx(), nu = ev.nu();
  Trajectory t, shifted;
  ev.initial_guess(t);
  ev.shape(shifted);
  Eigen::VectorXd lx(ndx), lu(nu);
  Eigen::MatrixXd lxx(ndx, ndx), luu(nu, nu), lux(nu, ndx);
  std::vector<Eigen::VectorXd> r;
  std::vector<Eigen::MatrixXd> Rx, Ru;
  for (int k = 0; k <= N; ++k) {
    const int nr = ev.stage_residual_size(k);
    r.emplace_back(nr);
    Rx.emplace_back(nr, ndx);
    Ru.emplace_back(nr, nu);
  }
  double sink = 0;
  exercise(ev, t, shifted, lx, lu, lxx, luu, lux, r, Rx, Ru, sink);  // warm-up
  const long before = ::osprey::test::allocation_count();
  for (int rep = 0; rep < 2; ++rep) exercise(ev, t, shifted, lx, lu, lxx, luu, lux, r, Rx, Ru, sink);
  const long after = ::osprey::test::allocation_count();
  EXPECT_EQ(after - before, 0) << file << ": allocations in the evaluator's per-iteration calls";
  EXPECT_TRUE(std::isfinite(sink));

  StabilizedRollout start;
  Trajectory trial;
  ev.shape(trial);
  ev.initial_guess(t);
  exercise_start(ev, start, t, trial, sink);  // sizes its workspace
  const long before_start = ::osprey::test::allocation_count();
  for (int rep = 0; rep < 2; ++rep) exercise_start(ev, start, t, trial, sink);
  EXPECT_EQ(::osprey::test::allocation_count() - before_start, 0) << file << ": allocations in StabilizedRollout";
  EXPECT_FALSE(std::isnan(sink));
}

TEST(OcpAllocation, GraspProblemOnQuadrotorArmDoesNotAllocate) {
  check_problem(fs::path(OSPREY_SOURCE_DIR) / "configs/problems/grasp.yaml", {});
}

TEST(OcpAllocation, EuclideanProblemOnMockDynamicsDoesNotAllocate) {
  // Default (finite-difference) difference_jacobian on a Euclidean model.
  const fs::path dir = fs::temp_directory_path() / ("osprey_ocp_alloc_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "mock.yaml";
  {
    std::ofstream out(file);
    out << "osprey_problem: 1\n"
           "model: {plugin: mock_dynamics, params: {size: 3, u_limit: 2}}\n"
           "horizon: 20\ndt: 0.05\n"
           "initial_state: {x: [1, 0, -1, 0, 0, 0]}\n"
           "costs:\n"
           "  - {type: state, weights: 1.0}\n"
           "  - {type: control, weights: [0.1, 0.2, 0.3]}\n";
  }
  check_problem(file, {});
  fs::remove_all(dir);
}

TEST(OcpAllocationCounter, CountsAllocations) {
  const long before = ::osprey::test::allocation_count();
  auto* p = new std::string(100, 'x');
  delete p;
  EXPECT_GE(::osprey::test::allocation_count() - before, 1);
}

}  // namespace
}  // namespace osprey::ocp
