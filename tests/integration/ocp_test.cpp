// Optimal control problems on the real plugins: residual Jacobians on quadrotor_arm and
// mock_dynamics, the evaluator on quadrotor_arm, problem files (configs/problems/; the invalid ones
// are tests/invalid/problems/, run by tests/invalid/check_invalid.cmake), overrides, and `osprey solve`.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>
#include <random>

#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/standalone_context.hpp"
#include "osprey/core/yaml_value.hpp"
#include "osprey/families/dynamics_model.hpp"
#include "osprey/ocp/evaluator.hpp"
#include "osprey/ocp/problem_file.hpp"
#include "osprey/ocp/residuals.hpp"
#include "osprey/testing/central_difference.hpp"
#include "test_support.hpp"

namespace osprey::test {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using Json = nlohmann::json;
namespace fs = std::filesystem;

class Ocp : public ::testing::Test {
 protected:
  Ocp() : loader_({::osprey::test::built_plugins()}), context_(loader_) {}

  PluginPtr<DynamicsModel> model(const std::string& plugin, const std::string& params) {
    return context_.plugins().create<DynamicsModel>(
        load_yaml_string("plugin: " + plugin + "\nparams: " + params + "\n", "spec"), context_);
  }
  PluginPtr<DynamicsModel> quadrotor_arm() {
    return model("quadrotor_arm", "{model: " + source_path("configs/models/quadrotor_arm.yaml").string() + "}");
  }
  ocp::LoadedProblem load(const std::string& relative, const std::vector<std::string>& overrides = {}) {
    return ocp::load_problem(source_path(relative), overrides, context_);
  }

  PluginLoader loader_;
  StandaloneContext context_;
};

VectorXd random_state(const DynamicsModel& m, std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> uni(-1, 1);
  VectorXd x(m.nx()), dx(m.ndx()), out(m.nx());
  m.neutral(x);
  for (int i = 0; i < m.ndx(); ++i) dx[i] = scale * uni(rng);
  m.integrate(x, dx, out);
  return out;
}

VectorXd random_controls(const DynamicsModel& m, std::mt19937& rng) {
  std::uniform_real_distribution<double> uni(0.1, 0.9);
  VectorXd u(m.nu());
  for (int i = 0; i < m.nu(); ++i) {
    u[i] = m.u_min()[i] + uni(rng) * (m.u_max()[i] - m.u_min()[i]);  // finite bounds in these models
  }
  return u;
}

/// Rx and Ru of a residual against central differences through integrate (x) and addition (u).
void check_jacobians(const DynamicsModel& m, const Residual& res, const VectorXd& x, const VectorXd& u,
                     const std::string& what, double tol = 1e-6) {
  auto md = m.create_data();
  auto d = res.create_data(m);
  auto e = res.create_data(m);
  res.calc_diff(m, *md, x, u, *d);
  res.calc(m, *md, x, u, *e);
  EXPECT_LT((e->r - d->r).norm(), 1e-13 * (1 + d->r.norm())) << what;
  const auto residual_at = [&](const VectorXd& xx, const VectorXd& uu) {
    res.calc(m, *md, xx, uu, *e);
    return VectorXd(e->r);
  };
  const MatrixXd Fx =
      osprey::testing::central_difference_in_state(m, x, [&](const VectorXd& xp) { return residual_at(xp, u); });
  const MatrixXd Fu = osprey::testing::central_difference(
      u, [&](const VectorXd& up) { return residual_at(x, up); }, 1e-6, osprey::testing::Step::Relative);
  EXPECT_LT((Fx - d->Rx).norm(), tol * (1 + d->Rx.norm())) << what << " Rx\n" << d->Rx << "\nFD\n" << Fx;
  EXPECT_LT((Fu - d->Ru).norm(), tol * (1 + d->Ru.norm())) << what << " Ru";
}

// ---- residuals on the plugins ------------------------------------------------------------------

TEST_F(Ocp, QuadrotorArmResidualJacobiansMatchFiniteDifferences) {
  const auto m = quadrotor_arm();
  const int n = m->nv() - 6;
  ASSERT_EQ(n, 2);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(0.5, 2.0);
  const int tip = m->frame_index("gripper_tip");
  ASSERT_GE(tip, 0);
  int tilt_active = 0, ground_active = 0;
  for (int trial = 0; trial < 8; ++trial) {
    const VectorXd x = random_state(*m, rng, 0.7), target = random_state(*m, rng, 0.7);
    const VectorXd u = random_controls(*m, rng);
    const VectorXd w = VectorXd::NullaryExpr(m->ndx(), [&] { return uni(rng); });
    check_jacobians(*m, *ocp::make_state_residual(*m, target, w), x, u, "state");
    const VectorXd wu = VectorXd::NullaryExpr(m->nu(), [&] { return uni(rng); });
    check_jacobians(*m, *ocp::make_control_residual(*m, random_controls(*m, rng), wu), x, u, "control");
    for (int f = 0; f < static_cast<int>(m->frame_names().size()); ++f)
      check_jacobians(
          *m, *ocp::make_frame_position_residual(*m, f, Eigen::Vector3d(0.3, -0.2, 1.0), Eigen::Vector3d(1, 2, 3)), x,
          u, "frame " + m->frame_names()[static_cast<std::size_t>(f)]);
    // Limits around the sampled joints so that some are active.
    const VectorXd r = x.segment(7, n);
    check_jacobians(
        *m, *ocp::make_joint_limit_residual(*m, r.array() - 0.1 + 0.2 * (trial % 2), r.array() + 0.3, 0.05, 50.0), x, u,
        "joint limits");
    const auto ground = ocp::make_ground_clearance_residual(*m, {0, tip}, x[2] + (trial % 2 ? 0.05 : -0.05), 100.0);
    check_jacobians(*m, *ground, x, u, "ground clearance");
    const auto tilt = ocp::make_tilt_residual(*m, 0.2, 30.0);
    check_jacobians(*m, *tilt, x, u, "tilt");
    auto md = m->create_data();
    auto d = tilt->create_data(*m);
    tilt->calc(*m, *md, x, u, *d);
    tilt_active += d->r[0] > 0;
    d = ground->create_data(*m);
    ground->calc(*m, *md, x, u, *d);
    ground_active += d->r.sum() > 0;
  }
  EXPECT_GT(tilt_active, 2);
  EXPECT_GT(ground_active, 2);
}

TEST_F(Ocp, MockDynamicsResidualJacobiansMatchFiniteDifferences) {
  const auto m = model("mock_dynamics", "{size: 3, u_limit: 5}");
  std::mt19937 rng(9);
  for (int trial = 0; trial < 5; ++trial) {
    const VectorXd x = random_state(*m, rng, 2.0), target = random_state(*m, rng, 2.0);
    const VectorXd u = random_controls(*m, rng);
    check_jacobians(*m, *ocp::make_state_residual(*m, target, VectorXd::LinSpaced(6, 0.5, 3)), x, u, "state");
    check_jacobians(*m, *ocp::make_control_residual(*m, VectorXd::Zero(3), VectorXd::Constant(3, 2)), x, u, "control");
  }
  // The floating-base residuals refuse a Euclidean model.
  EXPECT_THROW(ocp::make_tilt_residual(*m, 0.3, 1), InputError);
  EXPECT_THROW(ocp::make_joint_limit_residual(*m, VectorXd::Zero(3), VectorXd::Ones(3), 0, 1), InputError);
}

TEST_F(Ocp, QuadrotorArmFramePositionJacobianMatchesFiniteDifferencesOfThePose) {
  // The plugin's analytic frame_position_jacobian against differences of the pose, on every
  // shipped model (with and without an arm).
  for (const std::string name : {"quadrotor_arm", "quadrotor", "hexarotor_arm"}) {
    SCOPED_TRACE(name);
    const auto m = model("quadrotor_arm", "{model: " + source_path("configs/models/" + name + ".yaml").string() + "}");
    auto md = m->create_data();
    std::mt19937 rng(21);
    MatrixXd J(3, m->ndx());
    Eigen::Vector3d pp;
    Eigen::Matrix3d R;
    for (int trial = 0; trial < 5; ++trial) {
      const VectorXd x = random_state(*m, rng, 1.0);
      for (int f = 0; f < static_cast<int>(m->frame_names().size()); ++f) {
        m->frame_position_jacobian(x, f, J, *md);
        const MatrixXd F = osprey::testing::central_difference_in_state(*m, x, [&](const VectorXd& xp) {
          m->frame_pose(xp, f, pp, R, *md);
          return pp;
        });
        EXPECT_LT((J - F).norm(), 1e-7 * (1 + J.norm())) << m->frame_names()[static_cast<std::size_t>(f)];
        // Only the pose and joint angles move a frame.
        EXPECT_EQ(J.rightCols(m->nv()).norm(), 0.0);
      }
    }
  }
}

// ---- the evaluator on quadrotor_arm --------------------------------------------------------------

TEST_F(Ocp, EvaluatorGradientMatchesFiniteDifferencesOnTheGraspProblem) {
  const ocp::LoadedProblem lp = load("configs/problems/grasp.yaml");
  ocp::ProblemEvaluator ev(lp.problem);
  const DynamicsModel& m = *lp.model;
  Trajectory t;
  ev.initial_guess(t);
  std::mt19937 rng(4);
  const int ndx = m.ndx(), nu = m.nu();
  VectorXd lx(ndx), lu(nu);
  MatrixXd lxx(ndx, ndx), luu(nu, nu), lux(nu, ndx);
  for (int k : {0, 10, 49, 50}) {
    // Perturb the state so that velocity, tilt and joint-limit terms are all non-trivial.
    VectorXd delta = VectorXd::NullaryExpr(ndx, [&] { return std::uniform_real_distribution<double>(-0.4, 0.4)(rng); });
    VectorXd x(m.nx());
    m.integrate(t.x[static_cast<std::size_t>(k)], delta, x);
    const VectorXd u = k < 50 ? VectorXd(t.u[static_cast<std::size_t>(k)] * 1.1) : VectorXd(VectorXd::Zero(0));
    const double c = ev.stage_derivatives(k, x, k < 50 ? u : VectorXd::Zero(nu), lx, lu, lxx, luu, lux);
    EXPECT_TRUE(std::isfinite(c) && lx.allFinite() && lxx.allFinite() && lu.allFinite() && luu.allFinite());
    const auto cost_at = [&](const VectorXd& xx, const VectorXd& uu) { return ev.stage_cost(k, xx, uu); };
    const VectorXd gx = osprey::testing::central_difference_in_state(m, x, [&](const VectorXd& xp) {
                          return cost_at(xp, u);
                        }).transpose();
    for (int i = 0; i < ndx; ++i)
      EXPECT_NEAR(gx[i], lx[i], 1e-5 * (1 + lx.norm())) << "stage " << k << " lx[" << i << "]";
    if (k < 50) {
      const VectorXd gu =
          osprey::testing::central_difference(
              u, [&](const VectorXd& up) { return cost_at(x, up); }, 1e-6, osprey::testing::Step::Relative)
              .transpose();
      for (int j = 0; j < nu; ++j)
        EXPECT_NEAR(gu[j], lu[j], 1e-6 * (1 + lu.cwiseAbs().maxCoeff())) << "stage " << k << " lu[" << j << "]";
    } else {
      EXPECT_EQ(lu.norm() + luu.norm() + lux.norm(), 0.0);
    }
    // The GN Hessian is symmetric positive semidefinite.
    EXPECT_LT((lxx - lxx.transpose()).norm(), 1e-12 * (1 + lxx.norm()));
    EXPECT_GE(Eigen::SelfAdjointEigenSolver<MatrixXd>(lxx).eigenvalues().minCoeff(), -1e-9 * (1 + lxx.norm()));
  }
}

TEST_F(Ocp, RolloutEqualsRepeatedStepsAndWarmStartShifts) {
  const ocp::LoadedProblem lp =
      load("configs/problems/grasp.yaml", {"horizon=10", "dt=0.06", "costs.grasp.at_time=0.6"});
  ocp::ProblemEvaluator ev(lp.problem);
  const DynamicsModel& m = *lp.model;
  Trajectory t;
  ev.initial_guess(t);
  std::mt19937 rng(2);
  // A short horizon: the open-loop dynamics are unstable (the arm above the horizontal tips over
  // with a time constant of ~0.3 s, the base follows), so perturbed hover diverges over 3 s.
  for (auto& u : t.u) u = lp.hover_u + 0.01 * lp.hover_u.cwiseProduct(VectorXd::Random(m.nu()));
  const double c = ev.rollout(t);
  ASSERT_TRUE(std::isfinite(c));
  auto md = m.create_data();
  VectorXd x = lp.problem.x0, xn(m.nx());
  for (int k = 0; k < lp.problem.horizon; ++k) {
    EXPECT_EQ(t.x[static_cast<std::size_t>(k)], x) << k;
    m.step(x, t.u[static_cast<std::size_t>(k)], lp.problem.dt, xn, *md);
    x = xn;
  }
  EXPECT_EQ(t.x.back(), x);
  EXPECT_DOUBLE_EQ(c, ev.total_cost(t));

  Trajectory w;
  ev.shift_warm_start(t, w);
  for (int k = 0; k + 1 < lp.problem.horizon; ++k)
    EXPECT_EQ(w.u[static_cast<std::size_t>(k)], t.u[static_cast<std::size_t>(k) + 1]);
  EXPECT_EQ(w.u.back(), t.u.back());
  EXPECT_EQ(w.x[0], lp.problem.x0);
  m.step(w.x[0], w.u[0], lp.problem.dt, xn, *md);
  EXPECT_EQ(w.x[1], xn);
}

// ---- problem files -------------------------------------------------------------------------------

TEST_F(Ocp, GraspProblemLoadsAndIsWellScaled) {
  const ocp::LoadedProblem lp = load("configs/problems/grasp.yaml");
  EXPECT_EQ(lp.name, "grasp");
  EXPECT_EQ(lp.problem.horizon, 50);
  EXPECT_DOUBLE_EQ(lp.problem.dt, 0.06);
  EXPECT_DOUBLE_EQ(lp.duration_s, 3.0);
  EXPECT_EQ(lp.solver_spec.find("plugin")->as_string(), "stagewise_newton");
  EXPECT_EQ(lp.budget.max_iterations, 200);
  ASSERT_GE(lp.tip_frame, 0);
  EXPECT_EQ(lp.model->frame_names()[static_cast<std::size_t>(lp.tip_frame)], "gripper_tip");
  EXPECT_EQ(lp.cost_names,
            (std::vector<std::string>{"velocity", "effort", "grasp", "arrive", "joint_limits", "ground", "tilt"}));
  const DynamicsModel& m = *lp.model;
  // x0: base at (-1.5, 0, 1), level, joints neutral (joint 1 at its lower limit), at rest.
  EXPECT_EQ(lp.problem.x0.head<3>(), Eigen::Vector3d(-1.5, 0, 1.0));
  EXPECT_NEAR(lp.problem.x0[7], 1.309, 1e-12);
  EXPECT_EQ(lp.problem.x0.tail(m.nv()).norm(), 0.0);
  // Hover: one step from x0 with the hover controls stays at x0; the rotors carry the weight.
  ASSERT_EQ(lp.hover_u.size(), m.nu());
  EXPECT_EQ(lp.problem.u_guess, lp.hover_u);
  auto md = m.create_data();
  VectorXd next(m.nx()), d(m.ndx());
  m.step(lp.problem.x0, lp.hover_u, lp.problem.dt, next, *md);
  m.difference(lp.problem.x0, next, d);
  EXPECT_LT(d.norm(), 1e-9);
  EXPECT_NEAR(1.4e-5 * lp.hover_u.head(4).sum(), m.total_mass() * 9.81, 1e-6);
  // The costs' stages: the grasp (at_time 3.0) and the arrival at N; effort on 0..N-1.
  EXPECT_EQ(lp.problem.costs[2].first_stage, 50);
  EXPECT_EQ(lp.problem.costs[2].last_stage, 50);
  EXPECT_EQ(lp.problem.costs[1].last_stage, 49);
  EXPECT_EQ(lp.problem.costs[0].last_stage, 49);
  // The hover initial guess: finite cost dominated by the tip's 0.99 m distance, finite gradients.
  ocp::ProblemEvaluator ev(lp.problem);
  Trajectory t;
  ev.initial_guess(t);
  const double cost = ev.total_cost(t);
  EXPECT_GT(cost, 400);
  EXPECT_LT(cost, 600);
  VectorXd lx(m.ndx()), lu(m.nu());
  MatrixXd lxx(m.ndx(), m.ndx()), luu(m.nu(), m.nu()), lux(m.nu(), m.ndx());
  for (int k = 0; k <= 50; ++k) {
    ev.stage_derivatives(k, t.x[static_cast<std::size_t>(k)], k < 50 ? t.u[static_cast<std::size_t>(k)] : t.u[0], lx,
                         lu, lxx, luu, lux);
    EXPECT_TRUE(lx.allFinite() && lu.allFinite() && lxx.allFinite() && luu.allFinite() && lux.allFinite()) << k;
    if (k < 50) {
      EXPECT_GT(luu.diagonal().minCoeff(), 0.0) << "every control is regularized at stage " << k;
    }
  }
}

TEST_F(Ocp, TheN100VariantIncludesGraspAndScalesRunningWeightsByDt) {
  const ocp::LoadedProblem a = load("configs/problems/grasp.yaml");
  const ocp::LoadedProblem b = load("configs/problems/grasp_n100.yaml");
  EXPECT_EQ(b.name, "grasp_n100");
  EXPECT_EQ(b.problem.horizon, 100);
  EXPECT_DOUBLE_EQ(b.problem.dt, 0.03);
  EXPECT_EQ(b.problem.costs.size(), a.problem.costs.size());
  EXPECT_EQ(b.problem.costs[2].first_stage, 100);  // at_time 3.0
  // The hover guess costs about the same on both grids (per-second running weights).
  ocp::ProblemEvaluator ea(a.problem), eb(b.problem);
  Trajectory ta, tb;
  ea.initial_guess(ta);
  eb.initial_guess(tb);
  EXPECT_NEAR(ea.total_cost(ta), eb.total_cost(tb), 1e-3 * ea.total_cost(ta));
}

TEST_F(Ocp, OverridesChangeTheProblem) {
  const ocp::LoadedProblem lp =
      load("configs/problems/grasp.yaml", {"horizon=100", "budget.max_iterations=5", "costs.grasp.weights=10",
                                           "initial_state.position=[-1, 0.5, 2]", "costs.2.at_time=1.5"});
  EXPECT_EQ(lp.problem.horizon, 100);
  EXPECT_DOUBLE_EQ(lp.problem.dt, 0.03);  // duration stays 3 s
  EXPECT_EQ(lp.budget.max_iterations, 5);
  EXPECT_EQ(lp.problem.x0.head<3>(), Eigen::Vector3d(-1, 0.5, 2));
  EXPECT_EQ(lp.problem.costs[2].first_stage, 50);
  // The tip cost now has weight 10: r = sqrt(10) (p - target).
  const Residual& tip = *lp.problem.costs[2].residual;
  auto md = lp.model->create_data();
  auto rd = tip.create_data(*lp.model);
  tip.calc(*lp.model, *md, lp.problem.x0, lp.hover_u, *rd);
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
  lp.model->frame_pose(lp.problem.x0, lp.tip_frame, p, R, *md);
  EXPECT_LT((rd->r - std::sqrt(10.0) * (p - Eigen::Vector3d(0, 0, 0.9))).norm(), 1e-12);
  // dt replaces duration; a changed solver drops the file's solver params.
  const ocp::LoadedProblem d = load("configs/problems/grasp.yaml", {"dt=0.075"});
  EXPECT_DOUBLE_EQ(d.problem.dt, 0.075);
  EXPECT_DOUBLE_EQ(d.duration_s, 3.75);
  EXPECT_EQ(d.problem.costs[2].first_stage, 40);  // at_time 3.0
  const ocp::LoadedProblem s =
      load("configs/problems/grasp.yaml", {"solver.params.gradient_tolerance=1e-3", "solver.plugin=gauss_newton"});
  EXPECT_EQ(s.solver_spec.find("plugin")->as_string(), "gauss_newton");
  ASSERT_NE(s.solver_spec.find("params"), nullptr);  // set by an override: kept
  const ocp::LoadedProblem g = load("configs/problems/grasp.yaml", {"solver.plugin=mock_solver"});
  EXPECT_EQ(g.solver_spec.find("params"), nullptr);
  // Inside a plugin spec the 'params' level may be left out.
  const ocp::LoadedProblem h = load("configs/problems/grasp.yaml", {"solver.gradient_tolerance=0.5"});
  ASSERT_NE(h.solver_spec.find("params"), nullptr);
  EXPECT_EQ(h.solver_spec.find("params")->find("gradient_tolerance")->as_double(), 0.5);
  const ocp::LoadedProblem fd = load("configs/problems/grasp.yaml", {"model.params.linearization=finite_difference"});
  EXPECT_EQ(fd.problem.horizon, 50);
}

TEST_F(Ocp, BadOverridesAreLocatedErrors) {
  const struct {
    std::string override_text, fragment;
  } cases[] = {
      {"horizn=100", "--set #1 'horizn=100': unknown key 'horizn' in the problem (did you mean 'horizon'?)"},
      {"horizon=0", "--set #1 'horizon=0': 'horizon' must be an integer in [1, 100000], got 0"},
      {"costs.gasp.weights=1", "override names no list entry 'gasp' (did you mean 'grasp'?)"},
      {"costs.9.weights=1", "override index 9 is out of range: the list has 7 entries"},
      {"horizon", "override 'horizon' must be KEY=VALUE"},
      {"costs.grasp.weights=[1, 2]", "costs[2] ('grasp').weights must have 3 numbers, got 2"},
  };
  for (const auto& c : cases) {
    try {
      load("configs/problems/grasp.yaml", {c.override_text});
      ADD_FAILURE() << c.override_text << ": no error";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(c.fragment), std::string::npos) << c.override_text << "\n" << e.what();
    }
  }
}

TEST_F(Ocp, EuclideanModelsUseTheFlatStateForm) {
  TempDir dir;
  const auto file = dir.write("mock.yaml", R"(osprey_problem: 1
model: {plugin: mock_dynamics, params: {size: 2, u_limit: 3}}
horizon: 10
dt: 0.1
initial_state: {x: [1, 2, 0, 0]}
costs:
  - {type: state, target: {x: [0, 0, 0, 0]}, weights: [1, 1, 0.1, 0.1]}
  - {type: control, weights: 0.01, stages: [0, 9]}
)");
  const ocp::LoadedProblem lp = ocp::load_problem(file, {}, context_);
  EXPECT_EQ(lp.cost_names, (std::vector<std::string>{"state", "control"}));
  EXPECT_EQ(lp.problem.x0, Eigen::Vector4d(1, 2, 0, 0));
  EXPECT_EQ(lp.hover_u, Eigen::Vector2d::Zero());
  EXPECT_EQ(lp.tip_frame, -1);
  ocp::ProblemEvaluator ev(lp.problem);
  Trajectory t;
  ev.initial_guess(t);
  EXPECT_NEAR(ev.total_cost(t), 11 * 0.5 * (1 + 4), 1e-12);  // held at x0 by u = 0
  const auto bad = dir.write("bad.yaml", R"(osprey_problem: 1
model: {plugin: mock_dynamics, params: {size: 2}}
horizon: 10
dt: 0.1
initial_state: {position: [1, 2, 3]}
costs: [{type: control, weights: 1}]
)");
  try {
    ocp::load_problem(bad, {}, context_);
    ADD_FAILURE() << "loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml:5:16: initial_state: model 'mock_dynamics' has no floating base; "
                                         "give the state as x: [4 numbers]"),
              std::string::npos)
        << e.what();
  }
}

// ---- osprey solve --------------------------------------------------------------------------------

TEST(OcpSolveCli, MockSolverOnTheGraspProblemGivesTheJsonReport) {
  TempDir dir;
  const auto csv = dir.path() / "traj.csv";
  const auto r = run_cli("solve " + source_path("configs/problems/grasp.yaml").string() +
                         " --solver mock_solver --set solver.params.iterations=3 --csv " + csv.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Json j = Json::parse(r.output);
  EXPECT_EQ(j["problem"], "grasp");
  EXPECT_EQ(j["solver"], "mock_solver");
  EXPECT_EQ(j["status"], "converged");
  EXPECT_EQ(j["iterations"], 3);
  EXPECT_EQ(j["horizon"], 50);
  for (const char* key : {"cost", "gradient_norm", "solve_time_s", "final_cost", "final_cost_terms", "final_state",
                          "tip_position", "max_control_bound_violation"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["final_state"]["q"].size(), 9u);
  EXPECT_EQ(j["final_state"]["v"].size(), 8u);
  EXPECT_EQ(j["tip_position"].size(), 3u);
  EXPECT_EQ(j["max_control_bound_violation"].get<double>(), 0.0);
  EXPECT_EQ(j["final_cost_terms"].size(), 7u);
  // mock_solver applies u = 0: the vehicle falls 0.5 g t^2 (semi-implicit Euler: g dt^2 N(N+1)/2).
  EXPECT_NEAR(j["final_state"]["q"][2].get<double>(), 1.0 - 9.81 * 0.06 * 0.06 * 50 * 51 / 2, 1e-6);
  const std::string text = read_file(csv);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 52);  // header + N + 1 rows
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "t,px,py,pz,qw,qx,qy,qz,r1,r2,wx,wy,wz,vx,vy,vz,rd1,rd2,u1,u2,u3,u4,u5,u6,tip_x,tip_y,tip_z");
}

TEST(OcpSolveCli, ExitCodes) {
  const std::string grasp = source_path("configs/problems/grasp.yaml").string();
  const auto diverged = run_cli("solve " + grasp + " --solver mock_solver --set solver.params.status=diverged");
  EXPECT_EQ(diverged.exit_code, 1) << diverged.output;
  EXPECT_NE(diverged.output.find("solver status 'diverged'"), std::string::npos) << diverged.output;
  const auto bad =
      run_cli("solve " + source_path("tests/invalid/problems/unknown_key.yaml").string() + " --solver mock_solver");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("did you mean 'horizon'"), std::string::npos) << bad.output;
  const auto unknown_solver = run_cli("solve " + grasp + " --solver mock_solvr");
  EXPECT_EQ(unknown_solver.exit_code, 2) << unknown_solver.output;
  const auto bad_param = run_cli("solve " + grasp + " --solver mock_solver --set solver.params.statuss=x");
  EXPECT_EQ(bad_param.exit_code, 2) << bad_param.output;
  const auto budget = run_cli("solve " + grasp + " --solver mock_solver --max-iterations 0");
  EXPECT_EQ(budget.exit_code, 0) << budget.output;
  const auto missing = run_cli("solve /no/such/problem.yaml");
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
}

}  // namespace
}  // namespace osprey::test
