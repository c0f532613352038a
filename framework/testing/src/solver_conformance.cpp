// The solver conformance suite (osprey/testing/solver_conformance.hpp; docs/solvers.md): the list
// of checks and their registration as GoogleTest tests.
//
// Every check creates the solver through the plugin loader from {plugin: NAME, params: ...}, as
// `osprey solve` does, and judges what solve() returns against references computed here: the LQR
// optimum of a linear-quadratic problem (reference.hpp), the KKT conditions of its box-constrained
// version, the gradient of the rolled-out cost, rollouts of the returned controls, the NMPC's
// situations. Every solve, whatever the check, must return a well-formed result
// (SolverConformanceTest::expect_well_formed). The checks are in solver_conformance_*.cpp.
#include "osprey/testing/solver_conformance.hpp"

#include <stdexcept>

#include "solver_conformance_fixture.hpp"

namespace osprey::conformance {

namespace {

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
      {"IterationsDoNotAllocate", &T::IterationsDoNotAllocate},
      {"OpenLoopUnstableStartIsStabilized", &T::OpenLoopUnstableStartIsStabilized},
      {"WarmStartedReplansFollowAMovingState", &T::WarmStartedReplansFollowAMovingState},
      {"GoalChangeFromAMovingState", &T::GoalChangeFromAMovingState},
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
    // The location GoogleTest shows for the test: the suite's name, not a file the SDK does not ship.
    ::testing::RegisterTest(suite.c_str(), c.name, nullptr, value.c_str(), "osprey::solver_conformance", -1,
                            [config, name = std::string(c.name), body = c.body]() -> SolverConformanceTest* {
                              return new SolverConformanceTest(config, name, body);
                            });
    ++count;
  }
  return count;
}

}  // namespace osprey::conformance
