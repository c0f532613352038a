// The solver conformance suite's robustness and reuse checks: dynamics that return NaN, absurd
// weights, invalid problems, one object across problem shapes, determinism, and no allocation
// inside iterations.
#include <Eigen/Core>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "reference.hpp"
#include "solver_conformance_fixture.hpp"

namespace osprey::conformance {

using Eigen::VectorXd;

namespace {

long (*g_allocation_count)() = nullptr;

}  // namespace

void set_allocation_counter(long (*count)()) { g_allocation_count = count; }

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
    const Scope scope(*this, "mock_dynamics returning NaN after " + std::to_string(after) + " steps");
    auto model = make_model(lq.model_spec(after));
    const OptimalControlProblem p = lq.problem(*model);
    Trajectory out;
    const SolverBudget b = budget();
    const Outcome o = run(*solver, p, {}, b, out);
    if (!expect_well_formed(p, b, o, out, clean.get())) continue;
    const SolverStatus s = o.stats.status;
    if (after < N) {
      expect_status(o, SolverStatus::Diverged, "the rollout of the initial guess cannot finish");
    } else if (s != SolverStatus::Diverged && s != SolverStatus::Converged) {
      fail("dynamics that return NaN must end the solve 'diverged' (or it converged before): " + describe(o.stats));
    } else if (s == SolverStatus::Converged) {
      OSPREY_CONFORMANCE_EXPECT(std::abs(lq.cost(out.u) - optimum) <= config_.lq_relative_tolerance * optimum,
                                "converged away from the LQR optimum " << optimum << ": " << describe(o.stats));
    }
  }
  const OptimalControlProblem p = lq.problem(*clean);
  Trajectory out;
  const SolverBudget b = budget();
  const Outcome o = run(*solver, p, {}, b, out);
  if (!expect_well_formed(p, b, o, out)) return;
  expect_status(o, SolverStatus::Converged, "the same object on a clean problem after the failures");
  OSPREY_CONFORMANCE_EXPECT(std::abs(lq.cost(out.u) - optimum) <= config_.lq_relative_tolerance * optimum,
                            "after the failures, away from the LQR optimum " << optimum << ": " << describe(o.stats));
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
    const Scope scope(*this, c.what);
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
    expect_well_formed(p, b, o, out);
    OSPREY_CONFORMANCE_EXPECT(o.stats.status != SolverStatus::InvalidProblem,
                              "the problem is valid, yet: " << describe(o.stats));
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
    const Scope scope(*this, c.what);
    Trajectory out;
    Outcome o;
    try {
      o.stats = solver->solve(c.problem, c.warm, budget(), out);
    } catch (const std::exception& e) {
      fail(std::string("solve() threw instead of reporting invalid_problem: ") + e.what());
      continue;
    }
    expect_status(o, SolverStatus::InvalidProblem, "the problem or the warm start is invalid");
    OSPREY_CONFORMANCE_EXPECT(!o.stats.message.empty(), "the message must say what is wrong");
  }
  Trajectory out;
  const SolverBudget b = budget();
  const Outcome o = run(*solver, valid, {}, b, out);
  if (!expect_well_formed(valid, b, o, out)) return;
  expect_status(o, SolverStatus::Converged, "the same object on a valid problem after the invalid ones");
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
    const Scope scope(*this, "solve " + std::to_string(i) + " of the sequence (N = " + std::to_string(p->horizon) +
                                 ", nu = " + std::to_string(p->model ? p->model->nu() : 0) + ")");
    const Outcome o = run(*solver, *p, {}, b, out);
    if (!expect_well_formed(*p, b, o, out)) continue;
    expect_status(o, SolverStatus::Converged, "each problem of the sequence");
    if (lq) {
      const double optimum = lq->cost(lq->lqr().u);
      OSPREY_CONFORMANCE_EXPECT(std::abs(lq->cost(out.u) - optimum) <= config_.lq_relative_tolerance * optimum,
                                "away from the LQR optimum " << optimum << ": " << describe(o.stats));
    } else {
      OSPREY_CONFORMANCE_EXPECT(o.stats.final_cost() <= config_.nonlinear_cost_ratio * initial,
                                "cost " << o.stats.final_cost() << ", required at most " << config_.nonlinear_cost_ratio
                                        << " x the initial " << initial);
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
  if (!expect_well_formed(p, b, oa, a) || !expect_well_formed(p, b, oc, c)) return;
  OSPREY_CONFORMANCE_EXPECT(oa.stats.iterations == oc.stats.iterations && oa.stats.cost == oc.stats.cost,
                            "two fresh solvers on one problem must give bit-identical results: "
                                << describe(oa.stats) << " vs " << describe(oc.stats));
  for (std::size_t k = 0; k < a.u.size(); ++k)
    OSPREY_CONFORMANCE_EXPECT(a.u[k] == c.u[k], "two fresh solvers returned different controls at stage " << k);
}

void SolverConformanceTest::IterationsDoNotAllocate() {
  if (g_allocation_count == nullptr)
    return skip("no allocation counter in this test executable: link osprey::allocation_counter (docs/solvers.md)");
  // Budgets that end both solves early, with as many digits (messages of the same length).
  auto lp = load(problem_file(config_.budget_problem, "grasp.yaml"));
  const OptimalControlProblem& p = lp->problem;
  auto solver = make_solver();
  Trajectory out;
  const Outcome sizing = run(*solver, p, {}, budget(2), out);  // sizes the workspace
  if (!expect_well_formed(p, budget(2), sizing, out)) return;
  long counted[2] = {0, 0};
  Outcome outcome[2];
  const int budgets[2] = {2, 6};
  for (int i = 0; i < 2; ++i) {
    const Scope scope(*this, "budget.max_iterations = " + std::to_string(budgets[i]));
    const long before = g_allocation_count();
    outcome[i] = run(*solver, p, {}, budget(budgets[i]), out);
    counted[i] = g_allocation_count() - before;
    if (!expect_well_formed(p, budget(budgets[i]), outcome[i], out)) return;
    if (!expect_status(outcome[i], SolverStatus::BudgetExhausted, "an early end by the budget")) return;
  }
  OSPREY_CONFORMANCE_EXPECT(counted[1] == counted[0], "a solve of 6 iterations allocated "
                                                          << counted[1] << " times, one of 2 iterations " << counted[0]
                                                          << " times: the solver allocates inside "
                                                          << "its iterations (size the workspace once per problem "
                                                          << "shape)");
}

}  // namespace osprey::conformance
