// Problem files (docs/problems.md): YAML -> OptimalControlProblem with the residuals of
// residuals.hpp. Every value keeps the file, line and column it was written at (the YAML document
// layer, yaml_document.hpp), so that each rejection names it; overrides (--set) are applied to the
// value tree before anything is interpreted, so they are checked exactly like values written in
// the file. The model-dependent parts are problem_builder.cpp, the costs problem_costs.cpp.
#include "osprey/ocp/problem_file.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <set>

#include "osprey/core/text.hpp"
#include "osprey/core/yaml_document.hpp"
#include "osprey/core/yaml_value.hpp"
#include "osprey/ocp/evaluator.hpp"
#include "problem_builder.hpp"

namespace osprey::ocp {
namespace fs = std::filesystem;

namespace {

using detail::numbers;
using detail::ProblemBuilder;
using yaml::find_given;
using yaml::require_key;
using yaml::require_map;
using yaml::require_positive;
using yaml::require_string;

const yaml::Format kProblemFormat{"problem", "with keys 'osprey_problem', 'model', 'horizon', ..."};
const std::vector<std::string> kTopKeys = {"osprey_problem", "name",     "description", "include",   "model",
                                           "horizon",        "duration", "dt",          "tip_frame", "initial_state",
                                           "costs",          "bounds",   "u_guess",     "solver",    "budget"};
const std::vector<std::string> kSpecKeys = {"plugin", "params"};
const std::vector<std::string> kBoundsKeys = {"u_min", "u_max"};
const std::vector<std::string> kBudgetKeys = {"max_iterations", "max_time_s"};
constexpr int kMaxHorizon = 100000;

int integer(const Value& v, const std::string& what, std::int64_t lo, std::int64_t hi) {
  return static_cast<int>(yaml::require_integer(v, what, lo, hi));
}

// ---- includes and overrides ----------------------------------------------------------------------

/// Maps merge key by key (recursively); every other value of `top` replaces the one in `base`.
void merge_into(Value& base, const Value& top) {
  for (const auto& [k, v] : top.as_map()) {
    Value* existing = base.find(k);
    if (existing && existing->is_map() && v.is_map()) {
      merge_into(*existing, v);
      existing->set_where(v.where());
    } else {
      Value copy = v;
      copy.set_key_where(v.key_where());
      base.set(k, std::move(copy));
    }
  }
}

/// `file` with its `include:` chain merged under it (the including file's values win).
Value load_tree(yaml::IncludeStack& includes, const fs::path& file, const SourceLocation& included_at) {
  Value root = includes.enter(file, included_at);
  check_keys(root, kTopKeys, "the problem");
  const Value* version = root.find("osprey_problem");
  if (!version) throw InputError(root.where(), "a problem file must start with 'osprey_problem: 1'");
  if (!version->is_int() || version->as_int() != 1)
    throw InputError(version->where(), "unsupported problem format version " + to_display_string(*version) +
                                           "; expected 'osprey_problem: 1'");
  const Value* include = root.find("include");
  if (!include) {
    includes.leave();
    return root;
  }
  Value base = load_tree(includes, includes.resolve(*include, "'include'"), include->where());
  includes.leave();
  base.erase("include");
  root.erase("include");
  merge_into(base, root);
  base.set_where(root.where());
  return base;
}

/// The overrides applied to the tree. A changed solver plugin drops the file's solver params
/// (they belong to the other solver) unless an override sets some (solver_params_set).
void apply_overrides(Value& root, const std::vector<std::string>& texts, bool& solver_params_set) {
  for (yaml::Override& o : yaml::parse_overrides(texts, "horizon=100 or solver.plugin=gauss_newton")) {
    if (o.path.size() == 1 && (o.path[0] == "dt" || o.path[0] == "duration"))
      root.erase(o.path[0] == "dt" ? "duration" : "dt");
    if (o.path[0] == "solver" && o.path.size() >= 2 && o.path[1] != "plugin") solver_params_set = true;
    yaml::set_at_path(root, o.path, std::move(o.value), o.where);
  }
}

// ---- interpretation --------------------------------------------------------------------------------

/// The number of stages N and the time step dt.
std::pair<int, double> horizon_and_dt(const Value& root) {
  const int N = integer(require_key(root, "horizon", "the problem"), "'horizon'", 1, kMaxHorizon);
  const Value* duration = find_given(root, "duration");
  const Value* dt_value = find_given(root, "dt");
  if (duration && dt_value)
    throw InputError(dt_value->where(), "give either 'duration' (dt = duration / horizon) or 'dt', not both");
  if (!duration && !dt_value)
    throw InputError(root.where(), "the problem needs 'duration' (seconds) or 'dt' (seconds per stage)");
  return {N, duration ? require_positive(*duration, "'duration'") / N : require_positive(*dt_value, "'dt'")};
}

void read_bounds(const Value& bounds, const DynamicsModel& model, OptimalControlProblem& problem) {
  require_map(bounds, "'bounds'", "{u_min: [...], u_max: [...]}");
  check_keys(bounds, kBoundsKeys, "'bounds'");
  if (const Value* lo = find_given(bounds, "u_min")) problem.u_min = numbers(*lo, model.nu(), "bounds.u_min", false);
  if (const Value* hi = find_given(bounds, "u_max")) problem.u_max = numbers(*hi, model.nu(), "bounds.u_max", false);
  const Eigen::VectorXd lo = problem.u_min.size() ? problem.u_min : model.u_min();
  const Eigen::VectorXd hi = problem.u_max.size() ? problem.u_max : model.u_max();
  for (int i = 0; i < model.nu(); ++i)
    if (lo[i] > hi[i])
      throw InputError(bounds.where(), "bounds: u_min[" + std::to_string(i) + "] = " + std::to_string(lo[i]) +
                                           " exceeds u_max[" + std::to_string(i) + "] = " + std::to_string(hi[i]));
}

/// `u_guess`: 'hover', 'midpoint' (empty) or numbers; by default hover where the model can hover
/// at x0, else the bounds' midpoint.
Eigen::VectorXd initial_guess(const Value& root, ProblemBuilder& b) {
  const Value* guess = find_given(root, "u_guess");
  if (!guess) return b.hover_if_any();
  if (guess->is_string() && guess->as_string() == "midpoint") return Eigen::VectorXd();
  if (guess->is_string() && guess->as_string() != "hover")
    throw InputError(guess->where(), "'u_guess' must be 'hover', 'midpoint' or a list of " +
                                         std::to_string(b.model().nu()) + " numbers" +
                                         text::did_you_mean(guess->as_string(), {"hover", "midpoint"}));
  return b.controls(*guess, "'u_guess'");
}

/// A tip_position entry as the frame_position entry on the tip frame that it is short for.
Value as_frame_position(const Value& c, std::size_t i, const LoadedProblem& out, const Value* tip) {
  if (out.tip_frame < 0)
    throw InputError(c.where(), "costs[" + std::to_string(i) +
                                    "]: a tip_position cost needs 'tip_frame: NAME' (the model has no frame "
                                    "'gripper_tip')");
  check_keys(c, detail::cost_keys("tip_position"), "costs[" + std::to_string(i) + "] (type tip_position)");
  Value as_frame = c;
  as_frame.set("type", Value::from_string("frame_position"));
  Value frame_name = Value::from_string(out.model->frame_names()[static_cast<std::size_t>(out.tip_frame)]);
  frame_name.set_where(tip ? tip->where() : c.where());
  as_frame.set("frame", frame_name);
  // Keep the default stage range and label of tip_position.
  if (!find_given(c, "stages") && !find_given(c, "at_time") && !find_given(c, "times"))
    as_frame.set("stages", Value::from_string("terminal"));
  if (!find_given(c, "name")) as_frame.set("name", Value::from_string("tip_position"));
  return as_frame;
}

/// `costs:`, into out.problem.costs and out.cost_names. tip_position terms use the tip frame.
void read_costs(const Value& root, ProblemBuilder& b, const Value* tip, LoadedProblem& out) {
  const Value& costs = require_key(root, "costs", "the problem");
  if (!costs.is_list() || costs.as_list().empty())
    throw InputError(costs.where(), "'costs' must be a non-empty list of {type, weights, ...}");
  std::set<std::string> names;
  for (std::size_t i = 0; i < costs.as_list().size(); ++i) {
    const Value& c = costs.as_list()[i];
    std::string label;
    const Value* type = c.is_map() ? c.find("type") : nullptr;
    CostTerm term = type && type->is_string() && type->as_string() == "tip_position"
                        ? detail::parse_cost(as_frame_position(c, i, out, tip), i, b, label)
                        : detail::parse_cost(c, i, b, label);
    if (!names.insert(label).second) {
      if (find_given(c, "name")) throw InputError(c.find("name")->where(), "two costs are named '" + label + "'");
      label += "_" + std::to_string(i);  // unnamed costs of the same type: unique report labels
      names.insert(label);
    }
    out.problem.costs.push_back(std::move(term));
    out.cost_names.push_back(label);
  }
}

/// `solver:` ({plugin: stagewise_newton} by default); `file_solver` is the plugin the file named
/// before the overrides.
Value solver_spec(const Value& root, const std::string& file_solver, bool solver_params_set) {
  Value solver = Value::make_map();
  solver.set("plugin", Value::from_string("stagewise_newton"));
  const Value* s = find_given(root, "solver");
  if (!s) return solver;
  require_map(*s, "'solver'", "{plugin: NAME, params: {...}}");
  check_keys(*s, kSpecKeys, "'solver'");
  solver = *s;
  const std::string plugin = require_string(require_key(*s, "plugin", "'solver'"), "'solver.plugin'");
  if (!file_solver.empty() && plugin != file_solver && !solver_params_set) solver.erase("params");
  if (const Value* p = find_given(solver, "params")) require_map(*p, "'solver.params'", "{NAME: VALUE, ...}");
  return solver;
}

SolverBudget budget(const Value& root) {
  SolverBudget out;
  const Value* budget = find_given(root, "budget");
  if (!budget) return out;
  require_map(*budget, "'budget'", "{max_iterations: N, max_time_s: S}");
  check_keys(*budget, kBudgetKeys, "'budget'");
  if (const Value* it = find_given(*budget, "max_iterations"))
    out.max_iterations = integer(*it, "budget.max_iterations", 0, 1000000000);
  if (const Value* t = find_given(*budget, "max_time_s")) out.max_time_s = require_positive(*t, "budget.max_time_s");
  return out;
}

/// `model:`, created through `context`.
void create_model(const Value& root, Context& context, LoadedProblem& out, std::string& model_plugin) {
  const Value& model_spec =
      require_map(require_key(root, "model", "the problem"), "'model'", "{plugin: NAME, params: {...}}");
  check_keys(model_spec, kSpecKeys, "'model'");
  model_plugin = require_string(require_key(model_spec, "plugin", "'model'"), "'model.plugin'");
  out.model_context = context.child("model");
  out.model = context.plugins().create<DynamicsModel>(model_spec, *out.model_context);
}

}  // namespace

LoadedProblem load_problem(const fs::path& file, const std::vector<std::string>& overrides, Context& context) {
  yaml::IncludeStack includes(kProblemFormat);
  Value root = load_tree(includes, file, SourceLocation{});
  std::string file_solver;
  if (const Value* s = root.find("solver"); s && s->is_map())
    if (const Value* p = s->find("plugin"); p && p->is_string()) file_solver = p->as_string();
  bool solver_params_set = false;
  apply_overrides(root, overrides, solver_params_set);
  check_keys(root, kTopKeys, "the problem");

  LoadedProblem out;
  out.file = file;
  out.name = file.stem().string();
  if (const Value* v = find_given(root, "name")) out.name = require_string(*v, "'name'");
  if (const Value* v = find_given(root, "description")) require_string(*v, "'description'");
  std::string model_plugin;
  create_model(root, context, out, model_plugin);
  const DynamicsModel& model = *out.model;
  const auto [N, dt] = horizon_and_dt(root);
  ProblemBuilder b(model, model_plugin, N, dt);
  b.set_initial_state(b.state(root.find("initial_state") ? *root.find("initial_state") : Value(), "initial_state"));
  out.problem.model = out.model.get();
  out.problem.horizon = N;
  out.problem.dt = dt;
  out.problem.x0 = b.x0();
  out.duration_s = N * dt;
  const Value* tip = find_given(root, "tip_frame");
  out.tip_frame = tip ? b.frame(*tip, "'tip_frame'") : model.frame_index("gripper_tip");
  if (const Value* bounds = find_given(root, "bounds")) read_bounds(*bounds, model, out.problem);
  out.problem.u_guess = initial_guess(root, b);
  read_costs(root, b, tip, out);
  out.hover_u = b.hover_if_any();
  out.solver_spec = solver_spec(root, file_solver, solver_params_set);
  out.budget = budget(root);
  // The evaluator's checks (stage ranges, bounds, sizes) as a last line.
  try {
    const ProblemEvaluator check(out.problem);
  } catch (const InputError& e) {
    throw InputError(SourceLocation{file.string(), 0, 0}, e.what());
  }
  return out;
}

}  // namespace osprey::ocp
