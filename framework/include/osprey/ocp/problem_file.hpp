// Optimal control problems from YAML (configs/problems/*.yaml), for `osprey solve`, tests,
// benchmarks and the NMPC component. Format: docs/problems.md.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "osprey/core/standalone_context.hpp"
#include "osprey/families/solver.hpp"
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

/// Parses and validates a problem file; `overrides` are "key.sub=value" as in graphs
/// ("horizon=100", "solver.params.max_iterations=20"). Every error is an InputError naming the
/// file, line and column. `context` creates the model plugin and must outlive the result.
LoadedProblem load_problem(const std::filesystem::path& file, const std::vector<std::string>& overrides,
                           Context& context);

}  // namespace osprey::ocp
