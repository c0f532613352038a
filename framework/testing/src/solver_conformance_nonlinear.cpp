// The solver conformance suite's nonlinear checks on quadrotor_arm: cost and gradient reduction,
// the iteration and wall-time budgets, and warm starts.
#include <Eigen/Core>
#include <cmath>
#include <string>

#include "osprey/ocp/evaluator.hpp"
#include "reference.hpp"
#include "solver_conformance_fixture.hpp"

namespace osprey::conformance {

using Eigen::VectorXd;

void SolverConformanceTest::NonlinearProblemReducesTheCost() {
  auto lp = load(problem_file(config_.nonlinear_problem, "hover_step.yaml"));
  const OptimalControlProblem& p = lp->problem;
  auto solver = make_solver();
  Trajectory out;
  const SolverBudget b = budget();
  const Outcome o = run(*solver, p, {}, b, out);
  if (!expect_well_formed(p, b, o, out)) return;
  expect_status(o, SolverStatus::Converged, lp->name + " from its initial guess");
  ocp::ProblemEvaluator evaluator(p);
  Trajectory guess;
  evaluator.initial_guess(guess);
  const double initial = evaluator.total_cost(guess), final_cost = evaluator.total_cost(out);
  OSPREY_CONFORMANCE_EXPECT(
      o.stats.cost.front() <= initial * (1 + 1e-9),
      "cost[0] = " << o.stats.cost.front() << " but the problem's initial guess (u_guess) costs " << initial);
  OSPREY_CONFORMANCE_EXPECT(final_cost <= config_.nonlinear_cost_ratio * initial,
                            lp->name << ": cost " << initial << " -> " << final_cost << ", required at most "
                                     << config_.nonlinear_cost_ratio << " x the initial cost");
  // First-order optimality, each control scaled by its bound range (rotor speeds squared ~1e6,
  // joint torques ~1).
  const VectorXd range = (evaluator.u_max() - evaluator.u_min()).cwiseMin(1e6);
  const double g0 =
      projected_gradient_norm(rollout_gradient(evaluator, guess), guess, evaluator.u_min(), evaluator.u_max(), range);
  const double g1 =
      projected_gradient_norm(rollout_gradient(evaluator, out), out, evaluator.u_min(), evaluator.u_max(), range);
  OSPREY_CONFORMANCE_EXPECT(g1 <= config_.nonlinear_gradient_ratio * g0,
                            lp->name << ": scaled projected gradient " << g0 << " -> " << g1 << ", required at most "
                                     << config_.nonlinear_gradient_ratio << " x the initial one; "
                                     << describe(o.stats));
}

// ---- budgets -------------------------------------------------------------------------------------

void SolverConformanceTest::IterationBudgetEndsTheSolve() {
  auto lp = load(problem_file(config_.budget_problem, "grasp.yaml"));
  const OptimalControlProblem& p = lp->problem;
  const double initial = initial_guess_cost(p);
  for (int max_iterations : {0, 1, 3}) {
    const Scope scope(*this, "budget.max_iterations = " + std::to_string(max_iterations));
    auto solver = make_solver();
    Trajectory out;
    const SolverBudget b = budget(max_iterations);
    const Outcome o = run(*solver, p, {}, b, out);
    if (!expect_well_formed(p, b, o, out)) continue;
    expect_status(o, SolverStatus::BudgetExhausted, lp->name + " needs more iterations than the budget");
    OSPREY_CONFORMANCE_EXPECT(o.stats.iterations == max_iterations,
                              "expected exactly " << max_iterations << " iterations; " << describe(o.stats));
    OSPREY_CONFORMANCE_EXPECT(o.stats.cost.front() <= initial * (1 + 1e-9),
                              "cost[0] = " << o.stats.cost.front() << " is worse than the initial guess's " << initial);
    if (max_iterations == 0)
      OSPREY_CONFORMANCE_EXPECT(o.stats.final_cost() == o.stats.cost.front(),
                                "no iteration, yet the result is not the initial iterate");
  }
}

void SolverConformanceTest::WallTimeBudgetEndsTheSolve() {
  auto lp = load(problem_file(config_.budget_problem, "grasp.yaml"));
  const OptimalControlProblem& p = lp->problem;
  {
    const Scope scope(*this, "budget.max_time_s = 0");
    auto solver = make_solver();
    Trajectory out;
    SolverBudget b = budget();
    b.max_time_s = 0.0;
    const Outcome o = run(*solver, p, {}, b, out);
    if (!expect_well_formed(p, b, o, out)) return;
    expect_status(o, SolverStatus::BudgetExhausted, "no time for an iteration");
    OSPREY_CONFORMANCE_EXPECT(o.stats.iterations == 0, "no time leaves no iteration; " << describe(o.stats));
  }
  // Full solves (the faster of two, against transient load), then a quarter of that time: the
  // solve must stop early, at most about one iteration late (slack for a loaded machine).
  Trajectory out;
  const SolverBudget full = budget();
  Outcome reference;
  for (int repeat = 0; repeat < 2; ++repeat) {
    auto solver = make_solver();
    const Outcome o = run(*solver, p, {}, full, out);
    if (!expect_well_formed(p, full, o, out)) return;
    if (repeat == 0 || o.wall_s < reference.wall_s) reference = o;
  }
  if (reference.stats.iterations < 8)
    return skip(lp->name + " needs only " + std::to_string(reference.stats.iterations) +
                " iterations: too few to cut short");
  const double per_iteration = reference.wall_s / reference.stats.iterations;
  SolverBudget b = full;
  b.max_time_s = 0.25 * reference.wall_s;
  const Scope scope(*this,
                    "budget.max_time_s = a quarter of a full solve's " + std::to_string(reference.wall_s) + " s");
  auto fresh = make_solver();
  const Outcome o = run(*fresh, p, {}, b, out);
  if (!expect_well_formed(p, b, o, out)) return;
  expect_status(o, SolverStatus::BudgetExhausted, "the time budget ends the solve");
  OSPREY_CONFORMANCE_EXPECT(o.stats.iterations < reference.stats.iterations,
                            "as many iterations as without a time budget; " << describe(o.stats));
  OSPREY_CONFORMANCE_EXPECT(o.wall_s <= b.max_time_s + 3 * per_iteration + 0.25,
                            "the solve took " << o.wall_s << " s with a budget of " << b.max_time_s << " s ("
                                              << per_iteration << " s per iteration)");
}

// ---- warm starts ---------------------------------------------------------------------------------

void SolverConformanceTest::WarmStartNeedsNoMoreIterationsThanCold() {
  const LinearQuadratic lq = LinearQuadratic::standard();
  auto model = make_model(lq.model_spec());
  const OptimalControlProblem linear = lq.problem(*model);
  auto lp = load(problem_file(config_.nonlinear_problem, "hover_step.yaml"));
  const OptimalControlProblem* nonlinear = &lp->problem;
  for (const OptimalControlProblem* p : {&linear, nonlinear}) {
    const Scope scope(*this, p == &linear ? "linear-quadratic problem" : "nonlinear problem " + lp->name);
    auto solver = make_solver();
    Trajectory cold;
    const SolverBudget b = budget();
    const Outcome c = run(*solver, *p, {}, b, cold);
    if (!expect_well_formed(*p, b, c, cold) || !expect_status(c, SolverStatus::Converged, "the cold solve")) continue;

    // MPC style: the same object, the solution as its own warm start (solution aliases warm_start).
    Trajectory warm = cold;
    const Outcome w = run(*solver, *p, warm, b, warm);
    if (!expect_well_formed(*p, b, w, warm)) continue;
    expect_status(w, SolverStatus::Converged, "warm-started from the cold solution (the same object)");
    OSPREY_CONFORMANCE_EXPECT(w.stats.iterations <= c.stats.iterations,
                              "warm: " << describe(w.stats) << "; cold: " << describe(c.stats));
    OSPREY_CONFORMANCE_EXPECT(relative_near(w.stats.cost.front(), c.stats.final_cost(), 1e-9),
                              "a warm start's controls must be the initial iterate: cost[0] = "
                                  << w.stats.cost.front() << ", the warm start costs " << c.stats.final_cost());
    OSPREY_CONFORMANCE_EXPECT(w.stats.final_cost() <= c.stats.final_cost() * (1 + 1e-9) + 1e-12,
                              "warm-started to a worse cost: " << describe(w.stats));

    // A fresh object; the warm start's states are wrong on purpose: only its controls count.
    Trajectory controls_only = cold;
    for (auto& x : controls_only.x) x = VectorXd::Constant(x.size(), 1e3);
    auto fresh = make_solver();
    Trajectory out;
    const Outcome f = run(*fresh, *p, controls_only, b, out);
    if (!expect_well_formed(*p, b, f, out)) continue;
    OSPREY_CONFORMANCE_EXPECT(f.stats.iterations <= c.stats.iterations,
                              "warm (wrong states): " << describe(f.stats) << "; cold: " << describe(c.stats));
    OSPREY_CONFORMANCE_EXPECT(relative_near(f.stats.cost.front(), c.stats.final_cost(), 1e-9),
                              "the warm start's states must be recomputed by rollout: cost[0] = "
                                  << f.stats.cost.front() << ", the warm start's controls cost "
                                  << c.stats.final_cost());
  }
}

}  // namespace osprey::conformance
