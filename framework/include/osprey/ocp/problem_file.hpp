// Optimal control problems from YAML (configs/problems/*.yaml), for `osprey solve`, tests,
// benchmarks and the NMPC component. Format: docs/problems.md.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "osprey/families/solver.hpp"
#include "osprey/framework/standalone_context.hpp"
#include "osprey/plugin_ptr.hpp"
#include "osprey/value.hpp"

namespace osprey::ocp {

struct LoadedProblem {
  std::string name;
  // model_context is declared before model so that it outlives the model (members are destroyed
  // in reverse order): a model may keep its Context until its destructor.
  std::unique_ptr<Context> model_context;
  PluginPtr<DynamicsModel> model;
  OptimalControlProblem problem;  ///< problem.model points to `model`
  Value solver_spec;              ///< {plugin: NAME, params: {...}} from the file (or --solver)
  SolverBudget budget;
  int tip_frame = -1;                   ///< the frame named by `tip_frame:` (for reports), or -1
  double duration_s = 0.0;              ///< N * dt
  std::filesystem::path file;           ///< the problem file as given
  std::vector<std::string> cost_names;  ///< one per problem.costs entry: its `name:` or its type
  Eigen::VectorXd hover_u;              ///< hover controls at x0's pose and joints (empty if none exist)
};

/// The base orientation of the flat floating-base state `x` with roll and pitch removed: the
/// quaternion (w, x, y, z) of its heading.
Eigen::Vector4d level_quaternion(const Eigen::Ref<const Eigen::VectorXd>& x);

/// `x` level at its heading and at rest (zero velocities): the state a hover reference holds.
Eigen::VectorXd level_at_rest(const DynamicsModel& model, const Eigen::Ref<const Eigen::VectorXd>& x);

/// Controls that hold `x` at rest: the u minimizing |f(x_rest, u, dt) (-) x_rest| (x_rest = x with
/// zero velocities), found by a few Gauss-Newton steps on the model's own step and linearization
/// (so any DynamicsModel works). Throws InputError when no control holds the state (residual
/// acceleration above 1e-5 (m/s^2, rad/s^2), e.g. a tilted base) or when the result leaves the model's bounds.
/// Allocates (not for hot loops).
Eigen::VectorXd hover_controls(const DynamicsModel& model, const Eigen::Ref<const Eigen::VectorXd>& x, double dt);

/// Parses and validates a problem file; `overrides` are "key.sub=value" as in graphs
/// ("horizon=100", "solver.params.max_iterations=20"). Every error is an InputError naming the
/// file, line and column. `context` creates the model plugin and must outlive the result.
LoadedProblem load_problem(const std::filesystem::path& file, const std::vector<std::string>& overrides,
                           Context& context);

}  // namespace osprey::ocp
