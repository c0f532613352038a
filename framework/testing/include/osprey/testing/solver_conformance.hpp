// The solver conformance suite: the GoogleTest checks every solver plugin (family 'solver',
// osprey/families/solver.hpp) must pass, shipped with the SDK as osprey::solver_conformance.
//
//   #include <osprey/testing/solver_conformance.hpp>
//   OSPREY_INSTANTIATE_SOLVER_CONFORMANCE(MySolver, {.plugin = "my_solver",
//                                                    .bounds = osprey::conformance::ControlBounds::Ignored,
//                                                    .plugin_path = {MY_PLUGIN_DIR}});
//
// links the suite into a test executable (with GTest::gtest_main): every check becomes a test
// MySolver/SolverConformance.<Check>. The suite loads the solver by name through the plugin loader,
// as `osprey solve` does, and the SDK's dynamics models mock_dynamics (linear) and quadrotor_arm
// (nonlinear, from the installed configs), including the NMPC's problem template: a solver that
// passes flies the flagship graph. A failure says in words what was checked, what was expected
// and what came back. What it checks and why: docs/solvers.md.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace osprey::conformance {

/// What a solver promises about the control bounds u_min <= u_k <= u_max.
enum class ControlBounds {
  /// Controls never leave the box, and a solve that binds the bounds converges to the
  /// box-constrained optimum (its KKT conditions are checked).
  Optimal,
  /// Controls never leave the box (e.g. they are clamped), no optimality claim where bounds bind.
  Feasible,
  /// The solver does not handle bounds: bound checks are skipped. Use such a solver only on
  /// problems whose bounds do not bind (`osprey solve` still reports controls outside the bounds).
  Ignored,
};

/// Where the suite finds the SDK's plugins (mock_dynamics, quadrotor_arm) and configs (models/,
/// problems/). OSPREY_SOLVER_CONFORMANCE_SDK gives the ones of the SDK the test executable is built
/// against: the osprey::solver_conformance target carries them as compile definitions (the
/// installed, relocatable prefix; in-tree, the build and source trees).
struct SdkPaths {
  std::filesystem::path plugin_dir;
  std::filesystem::path config_dir;
};

/// What to test and what the solver declares about itself. Members are in designated-initializer
/// order; only `plugin` is required.
struct SolverConformanceConfig {
  std::string plugin;         ///< the solver plugin's name (libosprey_<plugin>.so)
  std::string params = "{}";  ///< its parameters, a YAML map, e.g. "{parametrization: controls}"
  ControlBounds bounds = ControlBounds::Optimal;
  /// A descent method: the cost statistics never increase (line search or trust region).
  bool descent = true;
  /// Iteration budget of the solves that must converge.
  int max_iterations = 100;
  /// Linear-quadratic problem: |J - J_lqr| <= lq_relative_tolerance * J_lqr.
  double lq_relative_tolerance = 1e-6;
  /// Nonlinear problem: final cost <= nonlinear_cost_ratio * cost of the initial guess.
  double nonlinear_cost_ratio = 0.1;
  /// Nonlinear problem: max-norm of the projected gradient of the rolled-out cost, each control
  /// scaled by its bound range, at most this fraction of its value at the initial guess.
  double nonlinear_gradient_ratio = 1e-3;
  /// Searched first for plugins: where the solver under test is built. Then sdk_plugin_dir, then
  /// $OSPREY_PLUGIN_PATH and the host's default directories.
  std::vector<std::filesystem::path> plugin_path = {};
  std::filesystem::path sdk_plugin_dir = {};  ///< mock_dynamics, quadrotor_arm; empty: the SDK's
  std::filesystem::path config_dir = {};      ///< osprey's configs/ (models/, problems/); empty: the SDK's
  /// The small nonlinear problem; empty: config_dir/problems/hover_step.yaml.
  std::filesystem::path nonlinear_problem = {};
  /// The problem of the budget and allocation checks (must need more than six iterations); empty:
  /// config_dir/problems/grasp.yaml.
  std::filesystem::path budget_problem = {};
  /// The NMPC checks' problem template (plugins/nmpc's, quadrotor_arm); empty:
  /// config_dir/problems/nmpc_reach.yaml.
  std::filesystem::path mpc_problem = {};
  /// Iteration budget of the NMPC checks' warm-started replans (the flagship graph's
  /// replan_iterations).
  int replan_iterations = 1;
  /// Overrides of mpc_problem that make the goal change of GoalChangeFromAMovingState.
  std::vector<std::string> mpc_goal_change = {"costs.reach.target=[-0.6, 0.5, 1.3]"};
};

/// Turns the check IterationsDoNotAllocate on: `count` returns the number of heap allocations
/// so far. Link osprey::allocation_counter into the test executable and pass
/// &osprey::testing::allocation_count (osprey/testing/allocation_counter.hpp), before
/// RUN_ALL_TESTS, e.g. from a static initializer; without a counter the check is skipped.
void set_allocation_counter(long (*count)());

/// Registers the suite's tests as `<prefix>/SolverConformance.<Check>` (call before
/// RUN_ALL_TESTS, e.g. from a static initializer). Empty SDK directories in `config` are taken
/// from `sdk` (pass OSPREY_SOLVER_CONFORMANCE_SDK). Returns the number of tests registered.
int register_solver_conformance(const std::string& prefix, SolverConformanceConfig config, const SdkPaths& sdk = {});

/// The names of the checks, in registration order.
std::vector<std::string> solver_conformance_checks();

}  // namespace osprey::conformance

// A macro, not an inline function: it expands in the test's own translation unit, with the paths
// of the SDK that test is built against.
#if defined(OSPREY_SOLVER_CONFORMANCE_PLUGIN_DIR) && defined(OSPREY_SOLVER_CONFORMANCE_CONFIG_DIR)
#define OSPREY_SOLVER_CONFORMANCE_SDK \
  (::osprey::conformance::SdkPaths{OSPREY_SOLVER_CONFORMANCE_PLUGIN_DIR, OSPREY_SOLVER_CONFORMANCE_CONFIG_DIR})
#else
#define OSPREY_SOLVER_CONFORMANCE_SDK (::osprey::conformance::SdkPaths{})
#endif

/// OSPREY_INSTANTIATE_SOLVER_CONFORMANCE(Prefix, {.plugin = "name", ...}): registers the suite for
/// one solver configuration at static initialization. Prefix must be a valid identifier.
#define OSPREY_INSTANTIATE_SOLVER_CONFORMANCE(Prefix, ...)                          \
  [[maybe_unused]] static const int osprey_solver_conformance_registered_##Prefix = \
      ::osprey::conformance::register_solver_conformance(                           \
          #Prefix, ::osprey::conformance::SolverConformanceConfig __VA_ARGS__, OSPREY_SOLVER_CONFORMANCE_SDK)
