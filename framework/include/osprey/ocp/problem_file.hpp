// Optimal control problems from YAML (configs/problems/*.yaml), for `osprey solve`, tests,
// benchmarks and the NMPC component. Format: docs/problems.md.
#pragma once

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
  PluginPtr<DynamicsModel> model;
  std::unique_ptr<Context> model_context;
  OptimalControlProblem problem;  ///< problem.model points to `model`
  Value solver_spec;              ///< {plugin: NAME, params: {...}} from the file (or --solver)
  SolverBudget budget;
  int tip_frame = -1;             ///< the frame named by `tip_frame:` (for reports), or -1
  double duration_s = 0.0;        ///< N * dt
};

/// Parses and validates a problem file; `overrides` are "key.sub=value" as in graphs
/// ("horizon=100", "solver.params.max_iterations=20"). Every error is an InputError naming the
/// file, line and column. `context` creates the model plugin and must outlive the result.
LoadedProblem load_problem(const std::filesystem::path& file, const std::vector<std::string>& overrides,
                           StandaloneContext& context);

}  // namespace osprey::ocp
