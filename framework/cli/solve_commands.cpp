// osprey solve: loads a problem file (docs/problems.md), solves it once from the default initial
// guess with the solver plugin it names, prints JSON statistics; --csv writes the trajectory.
// Exit codes: 0 converged or budget exhausted, 2 invalid input, 1 solver failure (diverged,
// invalid problem, non-finite result, controls outside the bounds).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "command.hpp"
#include "numbers.hpp"
#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/standalone_context.hpp"
#include "osprey/core/yaml_value.hpp"
#include "osprey/ocp/evaluator.hpp"
#include "osprey/ocp/problem_file.hpp"

namespace osprey::cli {
namespace fs = std::filesystem;

namespace {

using Json = nlohmann::ordered_json;

struct SolveArgs {
  std::string problem;
  std::string solver;
  std::vector<std::string> overrides;
  std::vector<std::string> plugin_path;
  std::string csv;
  int max_iterations = -1;
};

Json vec(const Eigen::Ref<const Eigen::VectorXd>& v) {
  Json j = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) j.push_back(v[i]);
  return j;
}

Json vec(const std::vector<double>& v) {
  Json j = Json::array();
  for (double d : v) j.push_back(d);
  return j;
}

Json state_json(const DynamicsModel& m, const Eigen::VectorXd& x) {
  if (!m.floating_base()) return Json{{"x", vec(x)}};
  const Eigen::Index nq = m.nx() - m.nv();
  return Json{{"q", vec(x.head(nq))}, {"v", vec(x.tail(m.nv()))}};
}

std::vector<std::string> state_columns(const DynamicsModel& m) {
  std::vector<std::string> c;
  if (!m.floating_base()) {
    for (int i = 0; i < m.nx(); ++i) c.push_back("x" + std::to_string(i + 1));
    return c;
  }
  const int n = m.nv() - 6;
  c = {"px", "py", "pz", "qw", "qx", "qy", "qz"};
  for (int i = 0; i < n; ++i) c.push_back("r" + std::to_string(i + 1));
  for (const char* s : {"wx", "wy", "wz", "vx", "vy", "vz"}) c.emplace_back(s);
  for (int i = 0; i < n; ++i) c.push_back("rd" + std::to_string(i + 1));
  return c;
}

/// What came back from the solver, checked: shape, finiteness, bounds.
struct Checked {
  bool shaped = false, finite = false;
  double violation = 0.0;
  double final_cost = std::numeric_limits<double>::quiet_NaN();
  std::string failure;  ///< why the result is a failure, or ""
};

Checked check_solution(const ocp::LoadedProblem& lp, ocp::ProblemEvaluator& evaluator, const SolverStatistics& stats,
                       const Trajectory& solution) {
  const DynamicsModel& model = *lp.model;
  Checked c;
  c.shaped = solution.x.size() == static_cast<std::size_t>(lp.problem.horizon) + 1 &&
             solution.u.size() == static_cast<std::size_t>(lp.problem.horizon);
  for (const auto& x : solution.x) c.shaped = c.shaped && x.size() == model.nx();
  for (const auto& u : solution.u) c.shaped = c.shaped && u.size() == model.nu();
  c.finite = c.shaped;
  if (c.shaped) {
    for (const auto& x : solution.x) c.finite = c.finite && x.allFinite();
    for (const auto& u : solution.u) {
      c.finite = c.finite && u.allFinite();
      c.violation = std::max(c.violation, (evaluator.u_min() - u).cwiseMax(u - evaluator.u_max()).maxCoeff());
    }
    c.violation = std::max(0.0, c.violation);
    if (c.finite) c.final_cost = evaluator.total_cost(solution);
  }
  if (!c.shaped)
    c.failure = "the solver returned a trajectory of the wrong shape";
  else if (!c.finite)
    c.failure = "the solver returned a non-finite trajectory";
  else if (stats.status == SolverStatus::Diverged || stats.status == SolverStatus::InvalidProblem)
    c.failure = std::string("solver status '") + status_name(stats.status) + "'" +
                (stats.message.empty() ? "" : ": " + stats.message);
  else if (c.violation >
           1e-9 * (1.0 + std::max(evaluator.u_max().cwiseAbs().maxCoeff(), evaluator.u_min().cwiseAbs().maxCoeff())))
    c.failure = "the solver returned controls outside the bounds (by " + std::to_string(c.violation) + ")";
  return c;
}

/// The cost of every term (by name) along the solution.
Json cost_terms(const ocp::LoadedProblem& lp, ocp::ProblemEvaluator& evaluator, const Trajectory& solution) {
  const DynamicsModel& model = *lp.model;
  Json terms = Json::object();
  for (std::size_t i = 0; i < lp.problem.costs.size(); ++i) {
    const CostTerm& t = lp.problem.costs[i];
    double c = 0.0;
    auto data = t.residual->create_data(model);
    const Eigen::VectorXd no_u;
    for (int k = t.first_stage; k <= t.last_stage; ++k) {
      if (k == lp.problem.horizon && t.residual->uses_control()) continue;
      t.residual->calc(model, evaluator.model_data(), solution.x[static_cast<std::size_t>(k)],
                       k < lp.problem.horizon ? solution.u[static_cast<std::size_t>(k)] : no_u, *data);
      c += 0.5 * data->r.squaredNorm();
    }
    terms[lp.cost_names[i]] = c;
  }
  return terms;
}

/// The JSON `osprey solve` prints (docs/problems.md).
Json report(const ocp::LoadedProblem& lp, ocp::ProblemEvaluator& evaluator, const std::string& solver_name,
            const SolverStatistics& stats, const Trajectory& solution, const Checked& c) {
  const DynamicsModel& model = *lp.model;
  Json j;
  j["problem"] = lp.name;
  j["solver"] = solver_name;
  j["status"] = status_name(stats.status);
  j["message"] = stats.message;
  j["iterations"] = stats.iterations;
  j["horizon"] = lp.problem.horizon;
  j["dt"] = lp.problem.dt;
  j["duration_s"] = lp.duration_s;
  j["cost"] = vec(stats.cost);
  j["gradient_norm"] = vec(stats.gradient_norm);
  j["solve_time_s"] = stats.solve_time_s;
  j["final_cost"] = c.final_cost;
  if (c.shaped && c.finite) {
    j["final_cost_terms"] = cost_terms(lp, evaluator, solution);
    j["final_state"] = state_json(model, solution.x.back());
    if (lp.tip_frame >= 0) {
      Eigen::Vector3d p;
      Eigen::Matrix3d R;
      model.frame_pose(solution.x.back(), lp.tip_frame, p, R, evaluator.model_data());
      j["tip_frame"] = model.frame_names()[static_cast<std::size_t>(lp.tip_frame)];
      j["tip_position"] = vec(p);
    }
  }
  j["max_control_bound_violation"] = c.violation;
  if (!c.failure.empty()) j["error"] = c.failure;
  return j;
}

/// --csv: one row per stage (t, the state, the controls, the tip position).
void write_csv(const std::string& file, const ocp::LoadedProblem& lp, ocp::ProblemEvaluator& evaluator,
               const Trajectory& solution) {
  const DynamicsModel& model = *lp.model;
  std::ofstream csv(file);
  if (!csv) throw InputError("--csv: cannot write '" + file + "'");
  csv.precision(17);
  csv << "t";
  for (const auto& c : state_columns(model)) csv << ',' << c;
  for (int i = 0; i < model.nu(); ++i) csv << ",u" << i + 1;
  if (lp.tip_frame >= 0) csv << ",tip_x,tip_y,tip_z";
  csv << "\n";
  for (int k = 0; k <= lp.problem.horizon; ++k) {
    const auto i = static_cast<std::size_t>(k);
    csv << k * lp.problem.dt;
    for (Eigen::Index c = 0; c < model.nx(); ++c) csv << ',' << solution.x[i][c];
    for (int c = 0; c < model.nu(); ++c) {
      csv << ',';
      if (k < lp.problem.horizon) csv << solution.u[i][c];  // the terminal stage has no control
    }
    if (lp.tip_frame >= 0) {
      Eigen::Vector3d p;
      Eigen::Matrix3d R;
      model.frame_pose(solution.x[i], lp.tip_frame, p, R, evaluator.model_data());
      csv << ',' << p.x() << ',' << p.y() << ',' << p.z();
    }
    csv << "\n";
  }
}

int solve(const SolveArgs& a) {
  std::vector<fs::path> path(a.plugin_path.begin(), a.plugin_path.end());
  for (auto& p : PluginLoader::default_search_path()) path.push_back(p);
  PluginLoader loader(path);
  StandaloneContext context(loader, "solve");

  // --solver and --max-iterations are overrides applied before the --set ones.
  std::vector<std::string> overrides;
  if (!a.solver.empty()) overrides.push_back("solver.plugin=" + a.solver);
  if (a.max_iterations >= 0) overrides.push_back("budget.max_iterations=" + std::to_string(a.max_iterations));
  overrides.insert(overrides.end(), a.overrides.begin(), a.overrides.end());
  ocp::LoadedProblem lp = ocp::load_problem(a.problem, overrides, context);

  std::unique_ptr<Context> solver_context = context.child("solver");
  PluginPtr<Solver> solver = context.plugins().create<Solver>(lp.solver_spec, *solver_context);
  const std::string solver_name = lp.solver_spec.find("plugin")->as_string();

  ocp::ProblemEvaluator evaluator(lp.problem);
  Trajectory solution;
  const SolverStatistics stats = solver->solve(lp.problem, Trajectory{}, lp.budget, solution);
  const Checked checked = check_solution(lp, evaluator, stats, solution);
  const Json j = report(lp, evaluator, solver_name, stats, solution, checked);
  if (!a.csv.empty() && checked.shaped) write_csv(a.csv, lp, evaluator, solution);

  std::cout << j.dump(2) << "\n";
  if (!checked.failure.empty()) {
    std::cerr << "error: " << checked.failure << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

void add_solve_commands(CLI::App& app, Action& selected) {
  static SolveArgs args;
  CLI::App* sub = add_command(app, "solve", "Solve an optimal control problem file once; JSON statistics to stdout",
                              selected, [] { return solve(args); });
  sub->add_option("problem", args.problem, "Problem file (YAML, docs/problems.md)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--solver", args.solver, "Solver plugin (replaces the file's solver and its params)");
  sub->add_option("--set", args.overrides, "Override: KEY[.SUB]=VALUE, e.g. horizon=100, solver.params.X=V")
      ->take_all();
  sub->add_option("--csv", args.csv, "Write the trajectory here (t, x..., u..., tip position)");
  sub->add_option("--max-iterations", args.max_iterations, "Iteration budget (budget.max_iterations)")
      ->check(integer_option(0, 1000000000));
  sub->add_option("--plugin-path", args.plugin_path, "Extra plugin directory, searched first");
}

}  // namespace osprey::cli
