// The solver conformance suite's identity and linear-quadratic checks: the descriptor, the LQR
// optimum of a linear-quadratic problem on mock_dynamics, and the KKT conditions of its
// box-constrained version (reference.hpp computes both references independently of any solver).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <regex>

#include "osprey/plugin.hpp"
#include "osprey/version.hpp"
#include "reference.hpp"
#include "solver_conformance_fixture.hpp"

namespace osprey::conformance {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

std::string join(const std::vector<std::filesystem::path>& paths) {
  std::string s;
  for (const auto& p : paths) s += (s.empty() ? "" : ":") + p.string();
  return s;
}

}  // namespace

// ---- identity -----------------------------------------------------------------------------------

void SolverConformanceTest::DescriptorDeclaresASolver() {
  const LoadedPlugin* plugin = nullptr;
  try {
    plugin = &loader_.load(config_.plugin);
  } catch (const std::exception& e) {
    fail("cannot load solver plugin '" + config_.plugin + "' from " + join(loader_.search_path()) + ": " + e.what());
    return;
  }
  OSPREY_CONFORMANCE_REQUIRE(plugin != nullptr && plugin->descriptor != nullptr,
                             "the plugin '" << config_.plugin << "' exports no descriptor");
  const PluginDescriptor& d = *plugin->descriptor;
  OSPREY_CONFORMANCE_EXPECT(d.name == config_.plugin, "the descriptor's name is '"
                                                          << d.name << "', expected the plugin name '" << config_.plugin
                                                          << "' (libosprey_<name>.so)");
  OSPREY_CONFORMANCE_EXPECT(d.family == PluginFamily::Solver,
                            "family is '" << family_name(d.family) << "', expected 'solver'");
  OSPREY_CONFORMANCE_EXPECT(d.interface_name == Solver::kInterfaceName,
                            "interface is '" << d.interface_name << "', expected '" << Solver::kInterfaceName << "'");
  OSPREY_CONFORMANCE_EXPECT(
      d.interface_version == Solver::kInterfaceVersion,
      "interface version is " << d.interface_version << ", expected " << Solver::kInterfaceVersion);
  OSPREY_CONFORMANCE_EXPECT(d.abi_version == kFrameworkAbiVersion,
                            "framework ABI version is " << d.abi_version << ", the host's is " << kFrameworkAbiVersion);
  OSPREY_CONFORMANCE_EXPECT(std::regex_match(d.version, std::regex(R"(\d+\.\d+\.\d+([-+].*)?)")),
                            "version '" << d.version << "' is not semver MAJOR.MINOR.PATCH");
  OSPREY_CONFORMANCE_EXPECT(!d.description.empty(), "the descriptor needs a description");
  OSPREY_CONFORMANCE_EXPECT(d.ports.empty(), "a solver is an algorithm plugin, not a graph node: it has no ports");
  for (const ParamSpec& spec : d.params) {
    OSPREY_CONFORMANCE_EXPECT(!spec.doc.empty(), "parameter '" << spec.name << "' has no doc");
    // Problem files select solvers as {plugin: NAME} and `--solver NAME` drops the file's params.
    OSPREY_CONFORMANCE_EXPECT(!spec.required(), "parameter '" << spec.name << "' has no default: {plugin: " << d.name
                                                              << "} alone would not configure");
  }
  try {
    OSPREY_CONFORMANCE_EXPECT(make_solver_from("plugin: " + config_.plugin).get() != nullptr,
                              "{plugin: " << config_.plugin << "} created no solver");
    OSPREY_CONFORMANCE_EXPECT(make_solver().get() != nullptr, "the configured solver was not created");
  } catch (const std::exception& e) {
    fail("creating '" + config_.plugin + "' failed: " + e.what());
  }
}

// ---- linear-quadratic: the Riccati optimum --------------------------------------------------------

void SolverConformanceTest::LinearQuadraticReachesTheRiccatiOptimum() {
  const LinearQuadratic lq = LinearQuadratic::standard();
  auto model = make_model(lq.model_spec());
  {  // The reference's A, B are mock_dynamics' (the suite's assumption, checked).
    auto data = model->create_data();
    MatrixXd A(model->ndx(), model->ndx()), B(model->ndx(), model->nu());
    model->linearize(lq.x0, VectorXd::Zero(lq.axes), lq.dt, A, B, *data);
    OSPREY_CONFORMANCE_REQUIRE((A - lq.A()).cwiseAbs().maxCoeff() < 1e-14 && (B - lq.B()).cwiseAbs().maxCoeff() < 1e-14,
                               "the SDK's mock_dynamics is not the double integrator reference.hpp documents");
  }
  OptimalControlProblem p = lq.problem(*model);
  p.u_guess = (VectorXd(2) << 0.2, -0.3).finished();
  const Trajectory lqr = lq.lqr();
  const double optimum = lq.cost(lqr.u);
  double gradient = 0;
  for (const auto& g : lq.gradient(lqr.u)) gradient = std::max(gradient, g.cwiseAbs().maxCoeff());
  OSPREY_CONFORMANCE_REQUIRE(gradient < 1e-10, "the suite's Riccati reference is not stationary");

  auto solver = make_solver();
  Trajectory out;
  const SolverBudget b = budget();
  const Outcome o = run(*solver, p, {}, b, out);
  if (!expect_well_formed(p, b, o, out)) return;
  expect_status(o, SolverStatus::Converged, "a linear-quadratic problem from u_guess");
  const double achieved = lq.cost(out.u);
  OSPREY_CONFORMANCE_EXPECT(std::abs(achieved - optimum) <= config_.lq_relative_tolerance * optimum,
                            "cost " << achieved << " vs the LQR optimum " << optimum << " (relative gap "
                                    << (achieved - optimum) / optimum << ", tolerance " << config_.lq_relative_tolerance
                                    << "); " << describe(o.stats));
  OSPREY_CONFORMANCE_EXPECT(achieved >= optimum * (1 - 1e-12), "cost " << achieved << " is below the optimum "
                                                                       << optimum << ": the cost is not the "
                                                                       << "problem's");
  OSPREY_CONFORMANCE_EXPECT(relative_near(o.stats.final_cost(), achieved, 1e-9),
                            "statistics.final_cost() = "
                                << o.stats.final_cost() << ", the rollout of the returned controls costs " << achieved);
  // Without a warm start the initial iterate is problem.u_guess rolled out, or one the solver
  // derives from it (e.g. a stabilized rollout) that is no worse.
  const double guess = lq.cost(std::vector<VectorXd>(static_cast<std::size_t>(lq.horizon), p.u_guess));
  OSPREY_CONFORMANCE_EXPECT(o.stats.cost.front() <= guess * (1 + 1e-9),
                            "without a warm start the solver must start from problem.u_guess: cost[0] = "
                                << o.stats.cost.front() << ", the rollout of u_guess costs " << guess);
}

void SolverConformanceTest::BoundedLinearQuadraticMeetsTheKktConditions() {
  if (config_.bounds == ControlBounds::Ignored) return skip(config_.plugin + " declares ControlBounds::Ignored");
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
  OSPREY_CONFORMANCE_REQUIRE(peak > 3 * bound, "the reference problem's bounds would not bind");

  auto solver = make_solver();
  Trajectory out;
  const SolverBudget b = budget();
  const Outcome o = run(*solver, p, {}, b, out);
  if (!expect_well_formed(p, b, o, out)) return;
  const double achieved = lq.cost(out.u);
  OSPREY_CONFORMANCE_EXPECT(achieved < o.stats.cost.front(),
                            "no progress from the initial guess; " << describe(o.stats));
  if (config_.bounds == ControlBounds::Feasible) return;

  expect_status(o, SolverStatus::Converged, "a linear-quadratic problem whose bounds |u| <= 0.4 bind");
  OSPREY_CONFORMANCE_EXPECT(
      achieved < lq.cost(clipped),
      "cost " << achieved << " is worse than clipping the unconstrained optimum (" << lq.cost(clipped) << ")");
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
      OSPREY_CONFORMANCE_EXPECT(ok || reported++ >= 5, "KKT conditions violated at stage "
                                                           << k << ", control " << j << ": u = " << u << ", dJ/du = "
                                                           << gj << " (gradient scale " << g_scale << ")");
    }
  OSPREY_CONFORMANCE_EXPECT(at_bound > 0, "no control at its bound although the unconstrained optimum leaves the box");
}

}  // namespace osprey::conformance
