// The solver conformance suite (osprey/testing/solver_conformance.hpp; docs/solvers.md).
//
// Every check creates the solver through the plugin loader from {plugin: NAME, params: ...}, as
// `osprey solve` does, and judges what solve() returns against references computed here:
// the LQR optimum of a linear-quadratic problem (reference.hpp), the KKT conditions of its
// box-constrained version, the gradient of the rolled-out cost, rollouts of the returned controls.
// Every solve, whatever the check, must return a well-formed result (expect_well_formed).
#include "osprey/testing/solver_conformance.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <list>
#include <memory>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "osprey/families/dynamics_model.hpp"
#include "osprey/families/solver.hpp"
#include "osprey/framework/plugin_loader.hpp"
#include "osprey/framework/standalone_context.hpp"
#include "osprey/framework/yaml_value.hpp"
#include "osprey/ocp/evaluator.hpp"
#include "osprey/ocp/problem_file.hpp"
#include "osprey/plugin.hpp"
#include "osprey/version.hpp"
#include "reference.hpp"

namespace osprey::conformance {
namespace {

namespace fs = std::filesystem;
using Eigen::MatrixXd;
using Eigen::VectorXd;

std::string join(const std::vector<fs::path>& paths) {
  std::string s;
  for (const auto& p : paths) s += (s.empty() ? "" : ":") + p.string();
  return s;
}

std::string describe(const SolverStatistics& s) {
  std::ostringstream o;
  o << "status " << status_name(s.status) << " after " << s.iterations << " iterations";
  if (!s.cost.empty()) o << ", cost " << s.cost.front() << " -> " << s.cost.back();
  o << " ('" << s.message << "')";
  return o.str();
}

/// Statuses compared by name: a PrintTo for SolverStatus here would clash (one definition rule)
/// with the printer a test executable instantiates without it.
::testing::AssertionResult has_status(SolverStatus actual, SolverStatus expected) {
  if (actual == expected) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "status '" << status_name(actual) << "', expected '" << status_name(expected)
                                       << "'";
}

bool relative_near(double a, double b, double tolerance) {
  return std::abs(a - b) <= tolerance * std::max({1.0, std::abs(a), std::abs(b)});
}

/// What a check knows about one solve: the problem, the budget, and what came back.
struct Outcome {
  SolverStatistics stats;
  double wall_s = 0.0;  ///< measured around solve()
  bool threw = false;
};

/// One fixture per check: a plugin loader and context of its own, so checks are independent.
class SolverConformanceTest : public ::testing::Test {
 public:
  using Body = void (SolverConformanceTest::*)();

  SolverConformanceTest(SolverConformanceConfig config, Body body)
      : config_(std::move(config)), body_(body), loader_(search_path(config_)), context_(loader_, "conformance") {}

  void TestBody() override { (this->*body_)(); }

  // ---- the checks (registered by checks() below; docs/solvers.md lists what each asserts) ----
  void DescriptorDeclaresASolver();
  void LinearQuadraticReachesTheRiccatiOptimum();
  void BoundedLinearQuadraticMeetsTheKktConditions();
  void NonlinearProblemReducesTheCost();
  void IterationBudgetEndsTheSolve();
  void WallTimeBudgetEndsTheSolve();
  void WarmStartNeedsNoMoreIterationsThanCold();
  void NaNDynamicsEndDivergedWithoutNaN();
  void AbsurdWeightsProduceNoNaN();
  void InvalidProblemsAreReportedNotThrown();
  void OneObjectServesProblemsOfDifferentShapes();
  void FreshInstancesAreDeterministic();

 private:
  static std::vector<fs::path> search_path(const SolverConformanceConfig& c) {
    std::vector<fs::path> path = c.plugin_path;
    if (!c.sdk_plugin_dir.empty()) path.push_back(c.sdk_plugin_dir);
    for (auto& p : PluginLoader::default_search_path()) path.push_back(p);
    return path;
  }

  /// The solver under test, from {plugin: NAME, params: config.params}. Its context lives as
  /// long as the fixture.
  PluginPtr<Solver> make_solver() {
    const std::string spec = "plugin: " + config_.plugin + "\nparams: " + config_.params + "\n";
    contexts_.push_back(context_.child("solver"));
    return context_.plugins().create<Solver>(load_yaml_string(spec, "solver spec of the conformance suite"),
                                             *contexts_.back());
  }
  PluginPtr<DynamicsModel> make_model(const std::string& spec) {
    return context_.create<DynamicsModel>(load_yaml_string(spec, "model spec of the conformance suite"));
  }
  fs::path problem_file(const fs::path& given, const char* default_name) const {
    if (!given.empty()) return given;
    return config_.config_dir / "problems" / default_name;
  }
  /// A problem file through the problem-file loader (docs/problems.md).
  std::unique_ptr<ocp::LoadedProblem> load(const fs::path& file) {
    if (!fs::is_regular_file(file))
      throw std::runtime_error("conformance problem file '" + file.string() +
                               "' does not exist (SolverConformanceConfig::config_dir is '" +
                               config_.config_dir.string() + "')");
    return std::make_unique<ocp::LoadedProblem>(ocp::load_problem(file, {}, context_));
  }
  SolverBudget budget(int max_iterations = -1) const {
    SolverBudget b;
    b.max_iterations = max_iterations < 0 ? config_.max_iterations : max_iterations;
    return b;
  }

  /// Runs solve(); a solver reports failures through its status and never throws.
  Outcome run(Solver& solver, const OptimalControlProblem& p, const Trajectory& warm, const SolverBudget& b,
              Trajectory& out) {
    Outcome o;
    const auto start = std::chrono::steady_clock::now();
    try {
      o.stats = solver.solve(p, warm, b, out);
    } catch (const std::exception& e) {
      o.threw = true;
      ADD_FAILURE() << "solve() threw instead of returning a status: " << e.what();
    }
    o.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return o;
  }

  /// What every solve must return: the problem's shape, finite states and controls, controls
  /// within the bounds (unless the solver ignores bounds), statistics that agree with each other
  /// and, when the solve did not fail, a trajectory that is the rollout of its controls with the
  /// cost the statistics report. `dynamics` replaces the problem's model for the rollout check
  /// (for models that fail on purpose). Returns false when the trajectory cannot be examined.
  bool expect_well_formed(const OptimalControlProblem& p, const SolverBudget& b, const Outcome& o, const Trajectory& t,
                          const DynamicsModel* dynamics = nullptr) {
    if (o.threw || p.model == nullptr) return false;
    const DynamicsModel& m = *p.model;
    const SolverStatistics& s = o.stats;
    const auto N = static_cast<std::size_t>(p.horizon);
    // Shape.
    if (t.x.size() != N + 1 || t.u.size() != N) {
      ADD_FAILURE() << "the solution has " << t.x.size() << " states and " << t.u.size() << " controls, expected "
                    << N + 1 << " and " << N << " (N = " << N << "); " << describe(s);
      return false;
    }
    for (std::size_t k = 0; k <= N; ++k)
      if (t.x[k].size() != m.nx()) {
        ADD_FAILURE() << "state " << k << " has " << t.x[k].size() << " entries, expected nx = " << m.nx();
        return false;
      }
    for (std::size_t k = 0; k < N; ++k)
      if (t.u[k].size() != m.nu()) {
        ADD_FAILURE() << "control " << k << " has " << t.u[k].size() << " entries, expected nu = " << m.nu();
        return false;
      }
    // Never NaN.
    bool finite = true;
    for (std::size_t k = 0; k <= N && finite; ++k)
      if (!t.x[k].allFinite()) {
        ADD_FAILURE() << "state " << k << " is not finite (" << t.x[k].transpose() << "); " << describe(s);
        finite = false;
      }
    for (std::size_t k = 0; k < N && finite; ++k)
      if (!t.u[k].allFinite()) {
        ADD_FAILURE() << "control " << k << " is not finite (" << t.u[k].transpose() << "); " << describe(s);
        finite = false;
      }
    // Bounds.
    const VectorXd& lo = p.u_min.size() ? p.u_min : m.u_min();
    const VectorXd& hi = p.u_max.size() ? p.u_max : m.u_max();
    if (config_.bounds != ControlBounds::Ignored) {
      int reported = 0;
      for (std::size_t k = 0; k < N; ++k)
        for (Eigen::Index j = 0; j < m.nu(); ++j)
          if (!(t.u[k][j] >= lo[j] && t.u[k][j] <= hi[j]) && reported++ < 5)
            ADD_FAILURE() << "control " << j << " at stage " << k << " is " << t.u[k][j] << ", outside its bounds ["
                          << lo[j] << ", " << hi[j] << "]";
    }
    // Statistics.
    const int it = s.iterations;
    EXPECT_GE(it, 0) << "negative iteration count";
    EXPECT_LE(it, b.max_iterations) << "more iterations than the budget allows; " << describe(s);
    const auto n = static_cast<std::size_t>(std::max(it, 0));
    EXPECT_EQ(s.cost.size(), n + 1) << "statistics.cost needs one entry per iteration plus the initial guess";
    EXPECT_TRUE(s.gradient_norm.empty() || s.gradient_norm.size() == n || s.gradient_norm.size() == n + 1)
        << "statistics.gradient_norm has " << s.gradient_norm.size() << " entries for " << it << " iterations";
    EXPECT_TRUE(s.regularization.empty() || s.regularization.size() == n)
        << "statistics.regularization has " << s.regularization.size() << " entries for " << it << " iterations";
    EXPECT_TRUE(s.line_search_steps.empty() || s.line_search_steps.size() == n)
        << "statistics.line_search_steps has " << s.line_search_steps.size() << " entries for " << it << " iterations";
    for (const auto* series : {&s.cost, &s.gradient_norm, &s.regularization})
      for (std::size_t i = 0; i < series->size(); ++i)
        EXPECT_FALSE(std::isnan((*series)[i])) << "a statistic is NaN at iteration " << i;
    for (std::size_t i = 0; i < s.line_search_steps.size(); ++i) EXPECT_GE(s.line_search_steps[i], 0);
    EXPECT_TRUE(std::isfinite(s.solve_time_s) && s.solve_time_s >= 0.0) << "solve_time_s = " << s.solve_time_s;
    EXPECT_LE(s.solve_time_s, 1.05 * o.wall_s + 1e-3) << "the reported solve time exceeds the measured wall time";
    EXPECT_FALSE(s.message.empty()) << "statistics.message must say why the solve stopped";
    if (config_.descent) {
      for (std::size_t i = 1; i < s.cost.size(); ++i)
        EXPECT_LE(s.cost[i], s.cost[i - 1]) << "the cost increased at iteration " << i << " of a descent method";
    }
    if (s.status != SolverStatus::Converged && s.status != SolverStatus::BudgetExhausted) return finite;
    if (!finite) return false;

    // A successful solve returns the rollout of its controls, and the cost it reports.
    const DynamicsModel& f = dynamics ? *dynamics : m;
    auto data = f.create_data();
    VectorXd next(f.nx()), error(f.ndx());
    f.difference(p.x0, t.x[0], error);
    EXPECT_LE(error.cwiseAbs().maxCoeff(), 1e-12) << "the solution does not start at x0";
    for (std::size_t k = 0; k < N; ++k) {
      f.step(t.x[k], t.u[k], p.dt, next, *data);
      f.difference(next, t.x[k + 1], error);
      const double scale = 1.0 + next.cwiseAbs().maxCoeff();
      if (!(error.cwiseAbs().maxCoeff() <= 1e-9 * scale)) {
        ADD_FAILURE() << "state " << k + 1 << " is not f(x_" << k << ", u_" << k << "): off by "
                      << error.cwiseAbs().maxCoeff();
        break;
      }
    }
    EXPECT_TRUE(std::isfinite(s.final_cost())) << "a successful solve reported a non-finite cost; " << describe(s);
    if (dynamics == nullptr) {
      ocp::ProblemEvaluator evaluator(p);
      const double evaluated = evaluator.total_cost(t);
      EXPECT_TRUE(relative_near(s.final_cost(), evaluated, 1e-9))
          << "statistics.final_cost() = " << s.final_cost() << " but the returned trajectory costs " << evaluated;
    }
    return true;
  }

  /// The cost of the problem's own initial guess (u_guess or the bounds' midpoint, rolled out).
  static double initial_guess_cost(const OptimalControlProblem& p) {
    ocp::ProblemEvaluator evaluator(p);
    Trajectory t;
    evaluator.initial_guess(t);
    return evaluator.total_cost(t);
  }

  SolverConformanceConfig config_;
  Body body_;
  PluginLoader loader_;
  StandaloneContext context_;
  std::list<std::unique_ptr<Context>> contexts_;  ///< of the solvers, which are locals of the checks: outlive them
};

// ---- identity -----------------------------------------------------------------------------------

void SolverConformanceTest::DescriptorDeclaresASolver() {
  const LoadedPlugin* plugin = nullptr;
  try {
    plugin = &loader_.load(config_.plugin);
  } catch (const std::exception& e) {
    FAIL() << "cannot load solver plugin '" << config_.plugin << "' from " << join(loader_.search_path()) << ": "
           << e.what();
  }
  ASSERT_NE(plugin, nullptr);
  ASSERT_NE(plugin->descriptor, nullptr);
  const PluginDescriptor& d = *plugin->descriptor;
  EXPECT_EQ(d.name, config_.plugin) << "the descriptor's name must be the plugin name (libosprey_<name>.so)";
  EXPECT_EQ(d.family, PluginFamily::Solver) << "family is '" << family_name(d.family) << "', expected 'solver'";
  EXPECT_EQ(d.interface_name, Solver::kInterfaceName);
  EXPECT_EQ(d.interface_version, Solver::kInterfaceVersion);
  EXPECT_EQ(d.abi_version, kFrameworkAbiVersion);
  EXPECT_TRUE(std::regex_match(d.version, std::regex(R"(\d+\.\d+\.\d+([-+].*)?)")))
      << "version '" << d.version << "' is not semver MAJOR.MINOR.PATCH";
  EXPECT_FALSE(d.description.empty()) << "the descriptor needs a description";
  EXPECT_TRUE(d.ports.empty()) << "a solver is an algorithm plugin, not a graph node: it has no ports";
  for (const ParamSpec& spec : d.params) {
    EXPECT_FALSE(spec.doc.empty()) << "parameter '" << spec.name << "' has no doc";
    // Problem files select solvers as {plugin: NAME} and `--solver NAME` drops the file's params.
    EXPECT_FALSE(spec.required()) << "parameter '" << spec.name << "' has no default: {plugin: " << d.name
                                  << "} alone would not configure";
  }
  try {
    contexts_.push_back(context_.child("solver"));
    auto defaults =
        context_.plugins().create<Solver>(load_yaml_string("plugin: " + config_.plugin, "spec"), *contexts_.back());
    EXPECT_NE(defaults.get(), nullptr);
    auto configured = make_solver();
    EXPECT_NE(configured.get(), nullptr);
  } catch (const std::exception& e) {
    FAIL() << "creating '" << config_.plugin << "' failed: " << e.what();
  }
}

// ---- linear-quadratic: the Riccati optimum --------------------------------------------------------

void SolverConformanceTest::LinearQuadraticReachesTheRiccatiOptimum() {
  const LinearQuadratic lq = LinearQuadratic::standard();
  auto model = make_model(lq.model_spec());
  ASSERT_NE(model.get(), nullptr);
  {  // The reference's A, B are mock_dynamics' (the suite's assumption, checked).
    auto data = model->create_data();
    MatrixXd A(model->ndx(), model->ndx()), B(model->ndx(), model->nu());
    model->linearize(lq.x0, VectorXd::Zero(lq.axes), lq.dt, A, B, *data);
    ASSERT_LT((A - lq.A()).cwiseAbs().maxCoeff(), 1e-14)
        << "mock_dynamics is not the double integrator reference.hpp documents";
    ASSERT_LT((B - lq.B()).cwiseAbs().maxCoeff(), 1e-14)
        << "mock_dynamics is not the double integrator reference.hpp documents";
  }
  OptimalControlProblem p = lq.problem(*model);
  p.u_guess = (VectorXd(2) << 0.2, -0.3).finished();
  const Trajectory lqr = lq.lqr();
  const double optimum = lq.cost(lqr.u);
  double gradient = 0;
  for (const auto& g : lq.gradient(lqr.u)) gradient = std::max(gradient, g.cwiseAbs().maxCoeff());
  ASSERT_LT(gradient, 1e-10) << "the suite's Riccati reference is not stationary";

  auto solver = make_solver();
  Trajectory out;
  const SolverBudget b = budget();
  const Outcome o = run(*solver, p, {}, b, out);
  ASSERT_TRUE(expect_well_formed(p, b, o, out));
  EXPECT_TRUE(has_status(o.stats.status, SolverStatus::Converged)) << describe(o.stats);
  const double achieved = lq.cost(out.u);
  EXPECT_LE(std::abs(achieved - optimum), config_.lq_relative_tolerance * optimum)
      << "cost " << achieved << " vs the LQR optimum " << optimum << " (relative gap " << (achieved - optimum) / optimum
      << ", tolerance " << config_.lq_relative_tolerance << "); " << describe(o.stats);
  EXPECT_GE(achieved, optimum * (1 - 1e-12)) << "below the optimum: the cost is not the problem's";
  EXPECT_TRUE(relative_near(o.stats.final_cost(), achieved, 1e-9))
      << "statistics.final_cost() = " << o.stats.final_cost() << ", the rollout of the returned controls costs "
      << achieved;
  ASSERT_FALSE(o.stats.cost.empty());
  // Without a warm start the initial iterate is problem.u_guess rolled out, or one the solver
  // derives from it (e.g. a stabilized rollout) that is no worse.
  const double guess = lq.cost(std::vector<VectorXd>(static_cast<std::size_t>(lq.horizon), p.u_guess));
  EXPECT_LE(o.stats.cost.front(), guess * (1 + 1e-9))
      << "without a warm start the solver must start from problem.u_guess: cost[0] = " << o.stats.cost.front()
      << ", the rollout of u_guess costs " << guess;
}

void SolverConformanceTest::BoundedLinearQuadraticMeetsTheKktConditions() {
  if (config_.bounds == ControlBounds::Ignored) GTEST_SKIP() << config_.plugin << " declares ControlBounds::Ignored";
  LinearQuadratic lq = LinearQuadratic::standard();
  lq.x0 = (VectorXd(4) << 3.0, -2.0, 0.0, 1.0).finished();
  const double bound = 0.4;
  auto model = make_model(lq.model_spec());
  OptimalControlProblem p = lq.problem(*model);
  p.u_min = VectorXd::Constant(lq.axes, -bound);
  p.u_max = VectorXd::Constant(lq.axes, bound);
  std::vector<VectorXd> clipped = lq.lqr().u;
  double peak = 0;
  for (auto& u : clipped) {
    peak = std::max(peak, u.cwiseAbs().maxCoeff());
    u = u.cwiseMax(-bound).cwiseMin(bound);
  }
  ASSERT_GT(peak, 3 * bound) << "the reference problem's bounds would not bind";

  auto solver = make_solver();
  Trajectory out;
  const SolverBudget b = budget();
  const Outcome o = run(*solver, p, {}, b, out);
  ASSERT_TRUE(expect_well_formed(p, b, o, out));
  const double achieved = lq.cost(out.u);
  ASSERT_FALSE(o.stats.cost.empty());
  EXPECT_LT(achieved, o.stats.cost.front()) << "no progress from the initial guess; " << describe(o.stats);
  if (config_.bounds == ControlBounds::Feasible) return;

  EXPECT_TRUE(has_status(o.stats.status, SolverStatus::Converged)) << describe(o.stats);
  EXPECT_LT(achieved, lq.cost(clipped)) << "worse than clipping the unconstrained optimum";
  // KKT of min J(u) s.t. |u| <= bound: zero gradient where free, pointing out of the box at a bound.
  double g_scale = 0;
  for (const auto& g : lq.gradient(std::vector<VectorXd>(clipped.size(), VectorXd::Zero(lq.axes))))
    g_scale = std::max(g_scale, g.cwiseAbs().maxCoeff());
  const std::vector<VectorXd> g = lq.gradient(out.u);
  const double at = 1e-9 * (1 + bound);
  int at_bound = 0, reported = 0;
  for (std::size_t k = 0; k < g.size(); ++k)
    for (Eigen::Index j = 0; j < lq.axes; ++j) {
      const double u = out.u[k][j], gj = g[k][j];
      const bool ok = u <= -bound + at  ? gj >= -1e-6 * g_scale
                      : u >= bound - at ? gj <= 1e-6 * g_scale
                                        : std::abs(gj) <= 1e-5 * g_scale;
      at_bound += std::abs(std::abs(u) - bound) <= at;
      if (!ok && reported++ < 5)
        ADD_FAILURE() << "KKT violated at stage " << k << ", control " << j << ": u = " << u << ", dJ/du = " << gj
                      << " (gradient scale " << g_scale << ")";
    }
  EXPECT_GT(at_bound, 0) << "no control at its bound although the unconstrained optimum leaves the box";
}

// ---- nonlinear: quadrotor_arm --------------------------------------------------------------------

void SolverConformanceTest::NonlinearProblemReducesTheCost() {
  auto lp = load(problem_file(config_.nonlinear_problem, "hover_step.yaml"));
  const OptimalControlProblem& p = lp->problem;
  auto solver = make_solver();
  Trajectory out;
  const SolverBudget b = budget();
  const Outcome o = run(*solver, p, {}, b, out);
  ASSERT_TRUE(expect_well_formed(p, b, o, out));
  EXPECT_TRUE(has_status(o.stats.status, SolverStatus::Converged)) << lp->name << ": " << describe(o.stats);
  ocp::ProblemEvaluator evaluator(p);
  Trajectory guess;
  evaluator.initial_guess(guess);
  const double initial = evaluator.total_cost(guess), final_cost = evaluator.total_cost(out);
  ASSERT_FALSE(o.stats.cost.empty());
  EXPECT_LE(o.stats.cost.front(), initial * (1 + 1e-9))
      << "cost[0] = " << o.stats.cost.front() << " but the problem's initial guess (u_guess) costs " << initial;
  EXPECT_LE(final_cost, config_.nonlinear_cost_ratio * initial)
      << lp->name << ": cost " << initial << " -> " << final_cost << ", required at most "
      << config_.nonlinear_cost_ratio << " x the initial cost";
  // First-order optimality, each control scaled by its bound range (rotor speeds squared ~1e6,
  // joint torques ~1).
  const VectorXd range = (evaluator.u_max() - evaluator.u_min()).cwiseMin(1e6);
  const double g0 =
      projected_gradient_norm(rollout_gradient(evaluator, guess), guess, evaluator.u_min(), evaluator.u_max(), range);
  const double g1 =
      projected_gradient_norm(rollout_gradient(evaluator, out), out, evaluator.u_min(), evaluator.u_max(), range);
  EXPECT_LE(g1, config_.nonlinear_gradient_ratio * g0)
      << lp->name << ": scaled projected gradient " << g0 << " -> " << g1 << ", required at most "
      << config_.nonlinear_gradient_ratio << " x the initial one; " << describe(o.stats);
}

// ---- budgets -------------------------------------------------------------------------------------

void SolverConformanceTest::IterationBudgetEndsTheSolve() {
  auto lp = load(problem_file(config_.budget_problem, "grasp.yaml"));
  const OptimalControlProblem& p = lp->problem;
  const double initial = initial_guess_cost(p);
  for (int max_iterations : {0, 1, 3}) {
    SCOPED_TRACE("budget.max_iterations = " + std::to_string(max_iterations));
    auto solver = make_solver();
    Trajectory out;
    const SolverBudget b = budget(max_iterations);
    const Outcome o = run(*solver, p, {}, b, out);
    ASSERT_TRUE(expect_well_formed(p, b, o, out));
    EXPECT_TRUE(has_status(o.stats.status, SolverStatus::BudgetExhausted)) << lp->name << ": " << describe(o.stats);
    EXPECT_EQ(o.stats.iterations, max_iterations) << describe(o.stats);
    ASSERT_FALSE(o.stats.cost.empty());
    EXPECT_LE(o.stats.cost.front(), initial * (1 + 1e-9))
        << "cost[0] = " << o.stats.cost.front() << " is worse than the initial guess's " << initial;
    if (max_iterations == 0) {
      EXPECT_EQ(o.stats.final_cost(), o.stats.cost.front()) << "no iteration, yet not the initial iterate";
    }
  }
}

void SolverConformanceTest::WallTimeBudgetEndsTheSolve() {
  auto lp = load(problem_file(config_.budget_problem, "grasp.yaml"));
  const OptimalControlProblem& p = lp->problem;
  {
    auto solver = make_solver();
    Trajectory out;
    SolverBudget b = budget();
    b.max_time_s = 0.0;
    const Outcome o = run(*solver, p, {}, b, out);
    ASSERT_TRUE(expect_well_formed(p, b, o, out));
    EXPECT_TRUE(has_status(o.stats.status, SolverStatus::BudgetExhausted)) << "max_time_s = 0: " << describe(o.stats);
    EXPECT_EQ(o.stats.iterations, 0) << "max_time_s = 0 leaves no time for an iteration";
  }
  // Full solves (the faster of two, against transient load), then a quarter of that time: the
  // solve must stop early, at most about one iteration late (slack for a loaded machine).
  Trajectory out;
  const SolverBudget full = budget();
  Outcome reference;
  for (int repeat = 0; repeat < 2; ++repeat) {
    auto solver = make_solver();
    const Outcome o = run(*solver, p, {}, full, out);
    ASSERT_TRUE(expect_well_formed(p, full, o, out));
    if (repeat == 0 || o.wall_s < reference.wall_s) reference = o;
  }
  if (reference.stats.iterations < 8)
    GTEST_SKIP() << lp->name << " needs only " << reference.stats.iterations << " iterations: too few to cut short";
  const double per_iteration = reference.wall_s / reference.stats.iterations;
  SolverBudget b = full;
  b.max_time_s = 0.25 * reference.wall_s;
  auto fresh = make_solver();
  const Outcome o = run(*fresh, p, {}, b, out);
  ASSERT_TRUE(expect_well_formed(p, b, o, out));
  EXPECT_TRUE(has_status(o.stats.status, SolverStatus::BudgetExhausted))
      << "max_time_s = " << b.max_time_s << " (a quarter of a full solve's " << reference.wall_s
      << " s): " << describe(o.stats);
  EXPECT_LT(o.stats.iterations, reference.stats.iterations);
  EXPECT_LE(o.wall_s, b.max_time_s + 3 * per_iteration + 0.25)
      << "the solve took " << o.wall_s << " s with a budget of " << b.max_time_s << " s (" << per_iteration
      << " s per iteration)";
}

// ---- warm starts ---------------------------------------------------------------------------------

void SolverConformanceTest::WarmStartNeedsNoMoreIterationsThanCold() {
  const LinearQuadratic lq = LinearQuadratic::standard();
  auto model = make_model(lq.model_spec());
  const OptimalControlProblem linear = lq.problem(*model);
  auto lp = load(problem_file(config_.nonlinear_problem, "hover_step.yaml"));
  const std::vector<const OptimalControlProblem*> problems = {&linear, &lp->problem};
  for (const OptimalControlProblem* p : problems) {
    SCOPED_TRACE(p == &linear ? "linear-quadratic problem" : "nonlinear problem " + lp->name);
    auto solver = make_solver();
    Trajectory cold;
    const SolverBudget b = budget();
    const Outcome c = run(*solver, *p, {}, b, cold);
    ASSERT_TRUE(expect_well_formed(*p, b, c, cold));
    ASSERT_TRUE(has_status(c.stats.status, SolverStatus::Converged)) << describe(c.stats);

    // MPC style: the same object, the solution as its own warm start (solution aliases warm_start).
    Trajectory warm = cold;
    const Outcome w = run(*solver, *p, warm, b, warm);
    ASSERT_TRUE(expect_well_formed(*p, b, w, warm));
    EXPECT_TRUE(has_status(w.stats.status, SolverStatus::Converged)) << describe(w.stats);
    EXPECT_LE(w.stats.iterations, c.stats.iterations)
        << "warm: " << describe(w.stats) << "; cold: " << describe(c.stats);
    ASSERT_FALSE(w.stats.cost.empty());
    EXPECT_TRUE(relative_near(w.stats.cost.front(), c.stats.final_cost(), 1e-9))
        << "a warm start's controls must be the initial iterate: cost[0] = " << w.stats.cost.front()
        << ", the warm start costs " << c.stats.final_cost();
    EXPECT_LE(w.stats.final_cost(), c.stats.final_cost() * (1 + 1e-9) + 1e-12);

    // A fresh object; the warm start's states are wrong on purpose: only its controls count.
    Trajectory controls_only = cold;
    for (auto& x : controls_only.x) x = VectorXd::Constant(x.size(), 1e3);
    auto fresh = make_solver();
    Trajectory out;
    const Outcome f = run(*fresh, *p, controls_only, b, out);
    ASSERT_TRUE(expect_well_formed(*p, b, f, out));
    EXPECT_LE(f.stats.iterations, c.stats.iterations)
        << "warm: " << describe(f.stats) << "; cold: " << describe(c.stats);
    ASSERT_FALSE(f.stats.cost.empty());
    EXPECT_TRUE(relative_near(f.stats.cost.front(), c.stats.final_cost(), 1e-9))
        << "the warm start's states must be recomputed by rollout: cost[0] = " << f.stats.cost.front();
  }
}

// ---- failures ------------------------------------------------------------------------------------

void SolverConformanceTest::NaNDynamicsEndDivergedWithoutNaN() {
  const LinearQuadratic lq = LinearQuadratic::standard();
  auto clean = make_model(lq.model_spec());
  const double optimum = lq.cost(lq.lqr().u);
  const long N = lq.horizon;
  auto solver = make_solver();  // one object through all failures: it must recover afterwards
  // mock_dynamics returns NaN after this many steps of one workspace. Before N steps the rollout
  // of the initial guess fails: nothing can be evaluated, the solve must diverge.
  for (long after : {0L, N / 2, 2 * N + 5, 5 * N + 1, 12 * N + 3}) {
    SCOPED_TRACE("mock_dynamics nan_after_steps = " + std::to_string(after));
    auto model = make_model(lq.model_spec(after));
    const OptimalControlProblem p = lq.problem(*model);
    Trajectory out;
    const SolverBudget b = budget();
    const Outcome o = run(*solver, p, {}, b, out);
    ASSERT_TRUE(expect_well_formed(p, b, o, out, clean.get()));
    const SolverStatus s = o.stats.status;
    if (after < N) {
      EXPECT_TRUE(has_status(s, SolverStatus::Diverged)) << describe(o.stats);
    } else {
      EXPECT_TRUE(s == SolverStatus::Diverged || s == SolverStatus::Converged)
          << "dynamics that return NaN must end the solve 'diverged' (or it converged before): " << describe(o.stats);
      if (s == SolverStatus::Converged) {
        EXPECT_LE(std::abs(lq.cost(out.u) - optimum), config_.lq_relative_tolerance * optimum) << describe(o.stats);
      }
    }
  }
  const OptimalControlProblem p = lq.problem(*clean);
  Trajectory out;
  const SolverBudget b = budget();
  const Outcome o = run(*solver, p, {}, b, out);
  ASSERT_TRUE(expect_well_formed(p, b, o, out));
  EXPECT_TRUE(has_status(o.stats.status, SolverStatus::Converged)) << "after the failures: " << describe(o.stats);
  EXPECT_LE(std::abs(lq.cost(out.u) - optimum), config_.lq_relative_tolerance * optimum) << describe(o.stats);
}

void SolverConformanceTest::AbsurdWeightsProduceNoNaN() {
  struct Case {
    const char* what;
    double q, q_final, r;
    VectorXd x0;
  };
  const std::vector<Case> cases = {
      {"terminal weights 1e300 (the cost overflows)", 1.0, 1e300, 1.0,
       (VectorXd(4) << 30.0, -20.0, 0.0, 1.0).finished()},
      {"all state weights 1e300", 1e300, 1e300, 1.0, (VectorXd(4) << 0.8, -0.6, 0.3, -0.2).finished()},
      {"control weights 1e300", 1.0, 10.0, 1e300, (VectorXd(4) << 0.8, -0.6, 0.3, -0.2).finished()},
      {"state weights 1e30, control weights 1e-30", 1e30, 1e30, 1e-30,
       (VectorXd(4) << 0.8, -0.6, 0.3, -0.2).finished()},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    LinearQuadratic lq = LinearQuadratic::standard();
    lq.q.setConstant(c.q);
    lq.q_final.setConstant(c.q_final);
    lq.r.setConstant(c.r);
    lq.x0 = c.x0;
    auto model = make_model(lq.model_spec());
    OptimalControlProblem p = lq.problem(*model);
    p.u_min = VectorXd::Constant(lq.axes, -1.0);
    p.u_max = VectorXd::Constant(lq.axes, 1.0);
    auto solver = make_solver();
    Trajectory out;
    const SolverBudget b = budget();
    const Outcome o = run(*solver, p, {}, b, out);
    EXPECT_TRUE(expect_well_formed(p, b, o, out)) << describe(o.stats);
    EXPECT_FALSE(has_status(o.stats.status, SolverStatus::InvalidProblem))
        << "the problem is valid: " << describe(o.stats);
  }
}

void SolverConformanceTest::InvalidProblemsAreReportedNotThrown() {
  const LinearQuadratic lq = LinearQuadratic::standard();
  auto model = make_model(lq.model_spec());
  const OptimalControlProblem valid = lq.problem(*model);
  const auto N = static_cast<std::size_t>(lq.horizon);
  struct Case {
    std::string what;
    OptimalControlProblem problem;
    Trajectory warm;
  };
  std::vector<Case> cases;
  cases.push_back({"no model", valid, {}});
  cases.back().problem.model = nullptr;
  cases.push_back({"horizon 0", valid, {}});
  cases.back().problem.horizon = 0;
  cases.push_back({"dt 0", valid, {}});
  cases.back().problem.dt = 0.0;
  cases.push_back({"x0 of the wrong size", valid, {}});
  cases.back().problem.x0 = VectorXd::Zero(3);
  cases.push_back({"u_min of the wrong size", valid, {}});
  cases.back().problem.u_min = VectorXd::Zero(5);
  cases.back().problem.u_max = VectorXd::Ones(5);
  cases.push_back({"u_min > u_max", valid, {}});
  cases.back().problem.u_min = VectorXd::Constant(2, 1.0);
  cases.back().problem.u_max = VectorXd::Constant(2, -1.0);
  cases.push_back({"a cost term beyond the horizon", valid, {}});
  cases.back().problem.costs[0].last_stage = lq.horizon + 3;
  Trajectory short_warm;
  short_warm.u.assign(3, VectorXd::Zero(2));
  cases.push_back({"a warm start with 3 controls", valid, short_warm});
  Trajectory wide_warm;
  wide_warm.u.assign(N, VectorXd::Zero(5));
  cases.push_back({"a warm start with controls of size 5", valid, wide_warm});

  auto solver = make_solver();
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    Trajectory out;
    SolverStatistics s;
    try {
      s = solver->solve(c.problem, c.warm, budget(), out);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "solve() threw instead of reporting invalid_problem: " << e.what();
      continue;
    }
    EXPECT_TRUE(has_status(s.status, SolverStatus::InvalidProblem)) << describe(s);
    EXPECT_FALSE(s.message.empty()) << "the message must say what is wrong";
  }
  Trajectory out;
  const SolverBudget b = budget();
  const Outcome o = run(*solver, valid, {}, b, out);
  ASSERT_TRUE(expect_well_formed(valid, b, o, out));
  EXPECT_TRUE(has_status(o.stats.status, SolverStatus::Converged))
      << "after the invalid problems: " << describe(o.stats);
}

// ---- reuse and determinism -----------------------------------------------------------------------

void SolverConformanceTest::OneObjectServesProblemsOfDifferentShapes() {
  const LinearQuadratic a = LinearQuadratic::standard(), c = LinearQuadratic::other_shape();
  auto model_a = make_model(a.model_spec());
  auto model_c = make_model(c.model_spec());
  const OptimalControlProblem pa = a.problem(*model_a), pc = c.problem(*model_c);
  auto lp = load(problem_file(config_.nonlinear_problem, "hover_step.yaml"));
  auto solver = make_solver();
  const SolverBudget b = budget();
  const double initial = initial_guess_cost(lp->problem);
  const std::vector<std::pair<const OptimalControlProblem*, const LinearQuadratic*>> sequence = {
      {&pa, &a}, {&pc, &c}, {&lp->problem, nullptr}, {&pa, &a}, {&pc, &c}};
  Trajectory out;  // one solution object too: the solver gives it each problem's shape
  for (std::size_t i = 0; i < sequence.size(); ++i) {
    const auto& [p, lq] = sequence[i];
    SCOPED_TRACE("solve " + std::to_string(i) + " of the sequence (N = " + std::to_string(p->horizon) +
                 ", nu = " + std::to_string(p->model ? p->model->nu() : 0) + ")");
    const Outcome o = run(*solver, *p, {}, b, out);
    ASSERT_TRUE(expect_well_formed(*p, b, o, out));
    EXPECT_TRUE(has_status(o.stats.status, SolverStatus::Converged)) << describe(o.stats);
    if (lq) {
      const double optimum = lq->cost(lq->lqr().u);
      EXPECT_LE(std::abs(lq->cost(out.u) - optimum), config_.lq_relative_tolerance * optimum) << describe(o.stats);
    } else {
      EXPECT_LE(o.stats.final_cost(), config_.nonlinear_cost_ratio * initial) << describe(o.stats);
    }
  }
}

void SolverConformanceTest::FreshInstancesAreDeterministic() {
  auto lp = load(problem_file(config_.nonlinear_problem, "hover_step.yaml"));
  const OptimalControlProblem& p = lp->problem;
  const SolverBudget b = budget();
  auto first = make_solver();
  auto second = make_solver();
  Trajectory a, c;
  const Outcome oa = run(*first, p, {}, b, a);
  const Outcome oc = run(*second, p, {}, b, c);
  ASSERT_TRUE(expect_well_formed(p, b, oa, a));
  ASSERT_TRUE(expect_well_formed(p, b, oc, c));
  EXPECT_EQ(oa.stats.iterations, oc.stats.iterations);
  EXPECT_EQ(oa.stats.cost, oc.stats.cost) << "two fresh solvers on one problem must give bit-identical results";
  for (std::size_t k = 0; k < a.u.size(); ++k) EXPECT_EQ(a.u[k], c.u[k]) << "control " << k << " differs";
}

// ---- registration --------------------------------------------------------------------------------

struct Check {
  const char* name;
  SolverConformanceTest::Body body;
};

const std::vector<Check>& checks() {
  using T = SolverConformanceTest;
  static const std::vector<Check> list = {
      {"DescriptorDeclaresASolver", &T::DescriptorDeclaresASolver},
      {"LinearQuadraticReachesTheRiccatiOptimum", &T::LinearQuadraticReachesTheRiccatiOptimum},
      {"BoundedLinearQuadraticMeetsTheKktConditions", &T::BoundedLinearQuadraticMeetsTheKktConditions},
      {"NonlinearProblemReducesTheCost", &T::NonlinearProblemReducesTheCost},
      {"IterationBudgetEndsTheSolve", &T::IterationBudgetEndsTheSolve},
      {"WallTimeBudgetEndsTheSolve", &T::WallTimeBudgetEndsTheSolve},
      {"WarmStartNeedsNoMoreIterationsThanCold", &T::WarmStartNeedsNoMoreIterationsThanCold},
      {"NaNDynamicsEndDivergedWithoutNaN", &T::NaNDynamicsEndDivergedWithoutNaN},
      {"AbsurdWeightsProduceNoNaN", &T::AbsurdWeightsProduceNoNaN},
      {"InvalidProblemsAreReportedNotThrown", &T::InvalidProblemsAreReportedNotThrown},
      {"OneObjectServesProblemsOfDifferentShapes", &T::OneObjectServesProblemsOfDifferentShapes},
      {"FreshInstancesAreDeterministic", &T::FreshInstancesAreDeterministic},
  };
  return list;
}

}  // namespace

std::vector<std::string> solver_conformance_checks() {
  std::vector<std::string> names;
  for (const Check& c : checks()) names.emplace_back(c.name);
  return names;
}

int register_solver_conformance(const std::string& prefix, SolverConformanceConfig config, const SdkPaths& sdk) {
  if (config.plugin.empty()) throw std::invalid_argument("register_solver_conformance: config.plugin is empty");
  if (config.sdk_plugin_dir.empty()) config.sdk_plugin_dir = sdk.plugin_dir;
  if (config.config_dir.empty()) config.config_dir = sdk.config_dir;
  const std::string suite = prefix + "/SolverConformance";
  const std::string value = "plugin: " + config.plugin + ", params: " + config.params;
  int count = 0;
  for (const Check& c : checks()) {
    ::testing::RegisterTest(
        suite.c_str(), c.name, nullptr, value.c_str(), __FILE__, __LINE__,
        [config, body = c.body]() -> SolverConformanceTest* { return new SolverConformanceTest(config, body); });
    ++count;
  }
  return count;
}

}  // namespace osprey::conformance
