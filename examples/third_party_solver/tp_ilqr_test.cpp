// tp_ilqr's tests: osprey's solver conformance suite (every check, as
// TpIlqr/SolverConformance.*), then checks of what is particular to this solver.
#include <gtest/gtest.h>

#include <osprey/core/plugin_loader.hpp>
#include <osprey/core/standalone_context.hpp>
#include <osprey/core/yaml_value.hpp>
#include <osprey/families/solver.hpp>
#include <osprey/ocp/residuals.hpp>
#include <osprey/testing/solver_conformance.hpp>

using osprey::conformance::ControlBounds;

#ifdef TP_ILQR_COUNT_ALLOCATIONS
#include <osprey/testing/allocation_counter.hpp>
// Turns IterationsDoNotAllocate on: every heap allocation of the process is counted.
[[maybe_unused]] static const bool kCounting =
    (osprey::conformance::set_allocation_counter(&osprey::testing::allocation_count), true);
#endif

// tp_ilqr does not enforce control bounds: the suite skips its bound checks.
OSPREY_INSTANTIATE_SOLVER_CONFORMANCE(TpIlqr, {.plugin = "tp_ilqr",
                                               .bounds = ControlBounds::Ignored,
                                               .plugin_path = {TP_ILQR_PLUGIN_DIR}});

namespace {

class TpIlqrTest : public ::testing::Test {
 protected:
  TpIlqrTest() : loader_(search_path()), context_(loader_) {}
  static std::vector<std::filesystem::path> search_path() {
    std::vector<std::filesystem::path> path = {TP_ILQR_PLUGIN_DIR};
    for (auto& p : osprey::PluginLoader::default_search_path()) path.push_back(p);
    path.push_back(OSPREY_SOLVER_CONFORMANCE_SDK.plugin_dir);  // the SDK's mock_dynamics
    return path;
  }
  osprey::PluginPtr<osprey::Solver> solver(const std::string& params) {
    return context_.create<osprey::Solver>(
        osprey::load_yaml_string("{plugin: tp_ilqr, params: " + params + "}", "test"));
  }
  osprey::PluginLoader loader_;
  osprey::StandaloneContext context_;
};

TEST_F(TpIlqrTest, InconsistentRegularizationIsRejectedNamingTheParameter) {
  try {
    solver("{regularization_min: 1.0, regularization_initial: 0.1}");
    FAIL() << "expected an InputError";
  } catch (const osprey::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("regularization_min"), std::string::npos) << e.what();
  }
  EXPECT_THROW(solver("{armijo: 0.9}"), osprey::InputError);  // outside the schema's range
}

TEST_F(TpIlqrTest, SaysSoWhenTheResultLeavesTheBounds) {
  // A double integrator pushed from x = 3 back to 0: the optimum needs |u| > 0.1.
  auto model = context_.create<osprey::DynamicsModel>(
      osprey::load_yaml_string("{plugin: mock_dynamics, params: {size: 1}}", "test"));
  osprey::OptimalControlProblem p;
  p.model = model.get();
  p.horizon = 20;
  p.dt = 0.1;
  p.x0 = Eigen::Vector2d(3.0, 0.0);
  p.costs = {{osprey::ocp::make_state_residual(*model, Eigen::Vector2d::Zero(), Eigen::Vector2d(1.0, 1.0)), 0, 20},
             {osprey::ocp::make_control_residual(*model, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, 0.01)),
              0, 19}};
  p.u_min = Eigen::VectorXd::Constant(1, -0.1);
  p.u_max = Eigen::VectorXd::Constant(1, 0.1);
  osprey::Trajectory out;
  const osprey::SolverStatistics s = solver("{}")->solve(p, {}, {}, out);
  EXPECT_STREQ(osprey::status_name(s.status), "converged") << s.message;
  EXPECT_NE(s.message.find("does not enforce control bounds"), std::string::npos) << s.message;
}

}  // namespace
