// The fixture of the solver conformance suite (solver_conformance_fixture.hpp).
#include "solver_conformance_fixture.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "osprey/core/yaml_value.hpp"
#include "osprey/ocp/evaluator.hpp"

namespace osprey::conformance {

namespace fs = std::filesystem;
using Eigen::VectorXd;

std::string describe(const SolverStatistics& s) {
  std::ostringstream o;
  o << "status '" << status_name(s.status) << "' after " << s.iterations << " iterations";
  if (!s.cost.empty()) o << ", cost " << s.cost.front() << " -> " << s.cost.back();
  o << " ('" << s.message << "')";
  return o.str();
}

bool relative_near(double a, double b, double tolerance) {
  return std::abs(a - b) <= tolerance * std::max({1.0, std::abs(a), std::abs(b)});
}

SolverConformanceTest::SolverConformanceTest(SolverConformanceConfig config, const std::string& check, Body body)
    : config_(std::move(config)),
      location_("SolverConformance." + check + " (" + config_.plugin + ")"),
      body_(body),
      loader_(search_path(config_)),
      context_(loader_, "conformance") {}

std::vector<fs::path> SolverConformanceTest::search_path(const SolverConformanceConfig& c) {
  std::vector<fs::path> path = c.plugin_path;
  if (!c.sdk_plugin_dir.empty()) path.push_back(c.sdk_plugin_dir);
  for (auto& p : PluginLoader::default_search_path()) path.push_back(p);
  return path;
}

void SolverConformanceTest::fail(const std::string& words) {
  std::string text;
  for (const std::string& s : scopes_) text += s + ": ";
  text += words;
  // Located at the check's name (no source line): the SDK ships no sources to point at.
  GTEST_MESSAGE_AT_(location_.c_str(), -1, text.c_str(), ::testing::TestPartResult::kNonFatalFailure);
}

void SolverConformanceTest::skip(const std::string& words) {
  GTEST_MESSAGE_AT_(location_.c_str(), -1, words.c_str(), ::testing::TestPartResult::kSkip);
}

bool SolverConformanceTest::expect_status(const Outcome& o, SolverStatus expected, const std::string& what) {
  if (o.stats.status == expected) return true;
  fail("expected status '" + std::string(status_name(expected)) + "', returned '" + status_name(o.stats.status) +
       "' (" + describe(o.stats) + "): " + what);
  return false;
}

bool SolverConformanceTest::expect_usable(const Outcome& o, const std::string& what) {
  const SolverStatus s = o.stats.status;
  if (s == SolverStatus::Converged || s == SolverStatus::BudgetExhausted) return true;
  fail("expected status 'converged' or 'budget_exhausted' (a result an MPC can use), returned '" +
       std::string(status_name(s)) + "' (" + describe(o.stats) + "): " + what);
  return false;
}

PluginPtr<Solver> SolverConformanceTest::make_solver() {
  return make_solver_from("plugin: " + config_.plugin + "\nparams: " + config_.params + "\n");
}

PluginPtr<Solver> SolverConformanceTest::make_solver_from(const std::string& spec) {
  contexts_.push_back(context_.child("solver"));
  return context_.plugins().create<Solver>(load_yaml_string(spec, "solver spec of the conformance suite"),
                                           *contexts_.back());
}

PluginPtr<DynamicsModel> SolverConformanceTest::make_model(const std::string& spec) {
  return context_.create<DynamicsModel>(load_yaml_string(spec, "model spec of the conformance suite"));
}

fs::path SolverConformanceTest::problem_file(const fs::path& given, const char* default_name) const {
  if (!given.empty()) return given;
  return config_.config_dir / "problems" / default_name;
}

std::unique_ptr<ocp::LoadedProblem> SolverConformanceTest::load(const fs::path& file,
                                                                const std::vector<std::string>& overrides) {
  if (!fs::is_regular_file(file))
    throw std::runtime_error("conformance problem file '" + file.string() +
                             "' does not exist (SolverConformanceConfig::config_dir is '" +
                             config_.config_dir.string() + "')");
  return std::make_unique<ocp::LoadedProblem>(ocp::load_problem(file, overrides, context_));
}

SolverBudget SolverConformanceTest::budget(int max_iterations) const {
  SolverBudget b;
  b.max_iterations = max_iterations < 0 ? config_.max_iterations : max_iterations;
  return b;
}

Outcome SolverConformanceTest::run(Solver& solver, const OptimalControlProblem& p, const Trajectory& warm,
                                   const SolverBudget& b, Trajectory& out) {
  Outcome o;
  const auto start = std::chrono::steady_clock::now();
  try {
    o.stats = solver.solve(p, warm, b, out);
  } catch (const std::exception& e) {
    o.threw = true;
    fail(std::string("solve() threw instead of returning a status: ") + e.what());
  }
  o.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return o;
}

double SolverConformanceTest::initial_guess_cost(const OptimalControlProblem& p) {
  ocp::ProblemEvaluator evaluator(p);
  Trajectory t;
  evaluator.initial_guess(t);
  return evaluator.total_cost(t);
}

// ---- what every solve returns -------------------------------------------------------------------

bool SolverConformanceTest::expect_well_formed(const OptimalControlProblem& p, const SolverBudget& b, const Outcome& o,
                                               const Trajectory& t, const DynamicsModel* dynamics) {
  if (o.threw || p.model == nullptr) return false;
  if (!expect_shape(p, o, t)) return false;
  const bool finite = expect_finite(o, t);
  if (config_.bounds != ControlBounds::Ignored) expect_within_bounds(p, t);
  expect_statistics(b, o);
  if (o.stats.status != SolverStatus::Converged && o.stats.status != SolverStatus::BudgetExhausted) return finite;
  if (!finite) return false;
  expect_rollout(p, o, t, dynamics);
  return true;
}

bool SolverConformanceTest::expect_shape(const OptimalControlProblem& p, const Outcome& o, const Trajectory& t) {
  const DynamicsModel& m = *p.model;
  const auto N = static_cast<std::size_t>(p.horizon);
  if (t.x.size() != N + 1 || t.u.size() != N) {
    fail("the solution has " + std::to_string(t.x.size()) + " states and " + std::to_string(t.u.size()) +
         " controls, expected " + std::to_string(N + 1) + " and " + std::to_string(N) + " (N = " + std::to_string(N) +
         "); " + describe(o.stats));
    return false;
  }
  for (std::size_t k = 0; k <= N; ++k)
    if (t.x[k].size() != m.nx()) {
      fail("state " + std::to_string(k) + " has " + std::to_string(t.x[k].size()) +
           " entries, expected nx = " + std::to_string(m.nx()));
      return false;
    }
  for (std::size_t k = 0; k < N; ++k)
    if (t.u[k].size() != m.nu()) {
      fail("control " + std::to_string(k) + " has " + std::to_string(t.u[k].size()) +
           " entries, expected nu = " + std::to_string(m.nu()));
      return false;
    }
  return true;
}

bool SolverConformanceTest::expect_finite(const Outcome& o, const Trajectory& t) {
  for (const auto& [series, what] : {std::pair{&t.x, "state"}, std::pair{&t.u, "control"}})
    for (std::size_t k = 0; k < series->size(); ++k)
      if (!(*series)[k].allFinite()) {
        std::ostringstream words;
        words << "the solution must never hold NaN or infinity, " << what << " " << k << " is "
              << (*series)[k].transpose() << "; " << describe(o.stats);
        fail(words.str());
        return false;
      }
  return true;
}

void SolverConformanceTest::expect_within_bounds(const OptimalControlProblem& p, const Trajectory& t) {
  const DynamicsModel& m = *p.model;
  const VectorXd& lo = p.u_min.size() ? p.u_min : m.u_min();
  const VectorXd& hi = p.u_max.size() ? p.u_max : m.u_max();
  int reported = 0;
  for (std::size_t k = 0; k < t.u.size(); ++k)
    for (Eigen::Index j = 0; j < m.nu(); ++j)
      OSPREY_CONFORMANCE_EXPECT((t.u[k][j] >= lo[j] && t.u[k][j] <= hi[j]) || reported++ >= 5,
                                "control " << j << " at stage " << k << " is " << t.u[k][j] << ", outside its bounds ["
                                           << lo[j] << ", " << hi[j] << "]");
}

void SolverConformanceTest::expect_statistics(const SolverBudget& b, const Outcome& o) {
  const SolverStatistics& s = o.stats;
  const int it = s.iterations;
  OSPREY_CONFORMANCE_EXPECT(it >= 0, "statistics.iterations is negative (" << it << ")");
  OSPREY_CONFORMANCE_EXPECT(it <= b.max_iterations, "more iterations than budget.max_iterations = "
                                                        << b.max_iterations << " allows; " << describe(s));
  const auto n = static_cast<std::size_t>(std::max(it, 0));
  OSPREY_CONFORMANCE_EXPECT(s.cost.size() == n + 1, "statistics.cost has " << s.cost.size() << " entries for " << it
                                                                           << " iterations, expected one per "
                                                                              "iteration plus the initial iterate");
  OSPREY_CONFORMANCE_EXPECT(
      s.gradient_norm.empty() || s.gradient_norm.size() == n || s.gradient_norm.size() == n + 1,
      "statistics.gradient_norm has " << s.gradient_norm.size() << " entries for " << it << " iterations");
  OSPREY_CONFORMANCE_EXPECT(
      s.regularization.empty() || s.regularization.size() == n,
      "statistics.regularization has " << s.regularization.size() << " entries for " << it << " iterations");
  OSPREY_CONFORMANCE_EXPECT(
      s.line_search_steps.empty() || s.line_search_steps.size() == n,
      "statistics.line_search_steps has " << s.line_search_steps.size() << " entries for " << it << " iterations");
  for (const auto* series : {&s.cost, &s.gradient_norm, &s.regularization})
    for (std::size_t i = 0; i < series->size(); ++i)
      OSPREY_CONFORMANCE_EXPECT(!std::isnan((*series)[i]), "a statistic is NaN at iteration " << i);
  for (std::size_t i = 0; i < s.line_search_steps.size(); ++i)
    OSPREY_CONFORMANCE_EXPECT(s.line_search_steps[i] >= 0, "statistics.line_search_steps is negative at " << i);
  OSPREY_CONFORMANCE_EXPECT(std::isfinite(s.solve_time_s) && s.solve_time_s >= 0.0,
                            "statistics.solve_time_s = " << s.solve_time_s);
  OSPREY_CONFORMANCE_EXPECT(s.solve_time_s <= 1.05 * o.wall_s + 1e-3, "the reported solve time "
                                                                          << s.solve_time_s << " s exceeds the "
                                                                          << o.wall_s << " s measured around solve()");
  OSPREY_CONFORMANCE_EXPECT(!s.message.empty(), "statistics.message must say why the solve stopped");
  if (!config_.descent) return;
  for (std::size_t i = 1; i < s.cost.size(); ++i)
    OSPREY_CONFORMANCE_EXPECT(s.cost[i] <= s.cost[i - 1], "the cost increased at iteration "
                                                              << i << " (" << s.cost[i - 1] << " -> " << s.cost[i]
                                                              << ") of a descent method");
}

void SolverConformanceTest::expect_rollout(const OptimalControlProblem& p, const Outcome& o, const Trajectory& t,
                                           const DynamicsModel* dynamics) {
  // A successful solve returns the rollout of its controls, and the cost it reports.
  const SolverStatistics& s = o.stats;
  const DynamicsModel& f = dynamics ? *dynamics : *p.model;
  auto data = f.create_data();
  VectorXd next(f.nx()), error(f.ndx());
  f.difference(p.x0, t.x[0], error);
  OSPREY_CONFORMANCE_EXPECT(error.cwiseAbs().maxCoeff() <= 1e-12,
                            "the solution does not start at x0 (off by " << error.cwiseAbs().maxCoeff() << ")");
  for (std::size_t k = 0; k + 1 < t.x.size(); ++k) {
    f.step(t.x[k], t.u[k], p.dt, next, *data);
    f.difference(next, t.x[k + 1], error);
    const double scale = 1.0 + next.cwiseAbs().maxCoeff();
    if (!(error.cwiseAbs().maxCoeff() <= 1e-9 * scale)) {
      fail("state " + std::to_string(k + 1) + " of a '" + status_name(s.status) + "' solution is not f(x_" +
           std::to_string(k) + ", u_" + std::to_string(k) + "): off by " + std::to_string(error.cwiseAbs().maxCoeff()));
      break;
    }
  }
  OSPREY_CONFORMANCE_EXPECT(std::isfinite(s.final_cost()),
                            "a successful solve reported a non-finite cost; " << describe(s));
  if (dynamics != nullptr) return;
  ocp::ProblemEvaluator evaluator(p);
  const double evaluated = evaluator.total_cost(t);
  OSPREY_CONFORMANCE_EXPECT(
      relative_near(s.final_cost(), evaluated, 1e-9),
      "statistics.final_cost() = " << s.final_cost() << " but the returned trajectory costs " << evaluated);
}

}  // namespace osprey::conformance
