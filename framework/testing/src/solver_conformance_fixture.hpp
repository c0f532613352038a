// The fixture of the solver conformance suite (internal to osprey::solver_conformance): the solver
// under test, the SDK's models and problem files, what every solve must return, and the suite's
// way of reporting a failure in plain words (what was checked, what was expected, what came
// back), never as a raw GoogleTest expression pointing at a source file the SDK does not ship.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <list>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/standalone_context.hpp"
#include "osprey/families/dynamics_model.hpp"
#include "osprey/families/solver.hpp"
#include "osprey/ocp/problem_file.hpp"
#include "osprey/testing/solver_conformance.hpp"

/// Inside a check: when `condition` fails, records the failure `words` (stream syntax: `words` is
/// a chain of << operands, so it cannot be parenthesized).
#define OSPREY_CONFORMANCE_EXPECT(condition, words)                         \
  do {                                                                      \
    if (!(condition)) {                                                     \
      std::ostringstream conformance_words_;                                \
      conformance_words_ << words; /* NOLINT(bugprone-macro-parentheses) */ \
      fail(conformance_words_.str());                                       \
    }                                                                       \
  } while (0)

/// The same, and the check (the calling function, which returns void) ends.
#define OSPREY_CONFORMANCE_REQUIRE(condition, words) \
  do {                                               \
    if (!(condition)) {                              \
      OSPREY_CONFORMANCE_EXPECT(false, words);       \
      return;                                        \
    }                                                \
  } while (0)

namespace osprey::conformance {

/// What a check knows about one solve: what came back and how long it took.
struct Outcome {
  SolverStatistics stats;
  double wall_s = 0.0;  ///< measured around solve()
  bool threw = false;
};

/// "status S after N iterations, cost a -> b ('message')".
std::string describe(const SolverStatistics& s);
/// |a - b| <= tolerance * max(1, |a|, |b|).
bool relative_near(double a, double b, double tolerance);

/// One fixture per check: a plugin loader and context of its own, so checks are independent.
class SolverConformanceTest : public ::testing::Test {
 public:
  using Body = void (SolverConformanceTest::*)();

  SolverConformanceTest(SolverConformanceConfig config, const std::string& check, Body body);
  void TestBody() override { (this->*body_)(); }

  // ---- the checks (docs/solvers.md lists what each asserts) ----
  // solver_conformance_lq.cpp
  void DescriptorDeclaresASolver();
  void LinearQuadraticReachesTheRiccatiOptimum();
  void BoundedLinearQuadraticMeetsTheKktConditions();
  // solver_conformance_nonlinear.cpp
  void NonlinearProblemReducesTheCost();
  void IterationBudgetEndsTheSolve();
  void WallTimeBudgetEndsTheSolve();
  void WarmStartNeedsNoMoreIterationsThanCold();
  // solver_conformance_failures.cpp
  void NaNDynamicsEndDivergedWithoutNaN();
  void AbsurdWeightsProduceNoNaN();
  void InvalidProblemsAreReportedNotThrown();
  void OneObjectServesProblemsOfDifferentShapes();
  void FreshInstancesAreDeterministic();
  void IterationsDoNotAllocate();
  // solver_conformance_mpc.cpp: what an NMPC asks of a solver (plugins/nmpc)
  void OpenLoopUnstableStartIsStabilized();
  void WarmStartedReplansFollowAMovingState();
  void GoalChangeFromAMovingState();

 protected:
  /// Records a failure: "<scopes>: <words>", located at the check's name.
  void fail(const std::string& words);
  /// Marks the check skipped with the reason `words` (the caller returns).
  void skip(const std::string& words);
  /// True when the returned status is `expected`; otherwise a failure "expected status 'E',
  /// returned 'R' (...): <what>".
  bool expect_status(const Outcome& o, SolverStatus expected, const std::string& what);
  /// True when the status is converged or budget_exhausted (a result an MPC can use).
  bool expect_usable(const Outcome& o, const std::string& what);

  /// Names the part of a check that a failure belongs to (e.g. one case of several) while alive.
  class Scope {
   public:
    Scope(SolverConformanceTest& test, std::string name) : test_(test) { test_.scopes_.push_back(std::move(name)); }
    ~Scope() { test_.scopes_.pop_back(); }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    SolverConformanceTest& test_;
  };

  /// The solver under test, from {plugin: NAME, params: config.params}. Its context lives as
  /// long as the fixture.
  PluginPtr<Solver> make_solver();
  /// A solver from the full spec `spec` (e.g. "plugin: NAME"), with a context of its own.
  PluginPtr<Solver> make_solver_from(const std::string& spec);
  PluginPtr<DynamicsModel> make_model(const std::string& spec);
  /// `given`, or config_dir/problems/`default_name`.
  std::filesystem::path problem_file(const std::filesystem::path& given, const char* default_name) const;
  /// A problem file through the problem-file loader (docs/problems.md), with overrides.
  std::unique_ptr<ocp::LoadedProblem> load(const std::filesystem::path& file,
                                           const std::vector<std::string>& overrides = {});
  /// The config's iteration budget, or `max_iterations` when given.
  SolverBudget budget(int max_iterations = -1) const;
  /// Runs solve(); a solver reports failures through its status and never throws.
  Outcome run(Solver& solver, const OptimalControlProblem& p, const Trajectory& warm, const SolverBudget& b,
              Trajectory& out);

  /// What every solve must return: the problem's shape, finite states and controls, controls
  /// within the bounds (unless the solver ignores bounds), statistics that agree with each other
  /// and, when the solve did not fail, a trajectory that is the rollout of its controls with the
  /// cost the statistics report. `dynamics` replaces the problem's model for the rollout check
  /// (for models that fail on purpose). Returns false when the trajectory cannot be examined.
  bool expect_well_formed(const OptimalControlProblem& p, const SolverBudget& b, const Outcome& o, const Trajectory& t,
                          const DynamicsModel* dynamics = nullptr);
  /// The cost of the problem's own initial guess (u_guess or the bounds' midpoint, rolled out).
  static double initial_guess_cost(const OptimalControlProblem& p);

  SolverConformanceConfig config_;

 private:
  static std::vector<std::filesystem::path> search_path(const SolverConformanceConfig& c);
  bool expect_shape(const OptimalControlProblem& p, const Outcome& o, const Trajectory& t);
  bool expect_finite(const Outcome& o, const Trajectory& t);
  void expect_within_bounds(const OptimalControlProblem& p, const Trajectory& t);
  void expect_statistics(const SolverBudget& b, const Outcome& o);
  void expect_rollout(const OptimalControlProblem& p, const Outcome& o, const Trajectory& t,
                      const DynamicsModel* dynamics);

  std::string location_;  ///< where failures are reported: SolverConformance.<Check> (<plugin>)
  Body body_;
  std::vector<std::string> scopes_;

 protected:
  PluginLoader loader_;
  StandaloneContext context_;

 private:
  std::list<std::unique_ptr<Context>> contexts_;  ///< of the solvers, which are locals of the checks: outlive them
};

}  // namespace osprey::conformance
