// The solver conformance suite's NMPC checks: what the nmpc component (plugins/nmpc) asks of a
// solver in the flagship graph, on its problem template (nmpc_reach.yaml): a cold solve from a
// moving state whose open-loop initial guess diverges, warm-started replans of one iteration from
// a disturbed state, and a goal change in flight (a cold solve from the moving state, then a
// replan). A solver that passes them has what the graph
// needs (docs/solvers.md: "The NMPC checks").
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>

#include "osprey/ocp/evaluator.hpp"
#include "solver_conformance_fixture.hpp"

namespace osprey::conformance {

namespace {

using Eigen::VectorXd;

/// The angular velocity (body-fixed, rad/s) of the moving start: enough that the open-loop
/// rollout of the hover guess leaves every finite number within the template's 3 s horizon.
const Eigen::Vector3d kSpin(0.1, 0.1, 0.0);

/// `x` with the base's angular velocity (the first entries of v, paper order) set to `omega`.
VectorXd with_spin(const DynamicsModel& m, VectorXd x, const Eigen::Vector3d& omega) {
  if (m.floating_base()) x.segment<3>(m.nx() - m.nv()) = omega;
  return x;
}

/// `previous` shifted `stages` stages (u_k <- u_{k+s}, x_k <- x_{k+s}, the last ones repeated):
/// the warm start an MPC passes for a replan `stages` steps later.
Trajectory shifted(const Trajectory& previous, std::size_t stages) {
  Trajectory t = previous;
  const std::size_t N = previous.u.size();
  for (std::size_t k = 0; k < N; ++k) t.u[k] = previous.u[std::min(k + stages, N - 1)];
  for (std::size_t k = 0; k <= N; ++k) t.x[k] = previous.x[std::min(k + stages, N)];
  return t;
}

/// "[a, b, c]" for an override.
std::string list(const Eigen::Ref<const VectorXd>& v) {
  std::ostringstream o;
  o.precision(17);
  o << "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) o << (i ? ", " : "") << v[i];
  o << "]";
  return o.str();
}

}  // namespace

void SolverConformanceTest::OpenLoopUnstableStartIsStabilized() {
  auto lp = load(problem_file(config_.mpc_problem, "nmpc_reach.yaml"));
  OptimalControlProblem& p = lp->problem;
  p.x0 = with_spin(*lp->model, p.x0, kSpin);
  {  // The premise: the open-loop rollout of the problem's own initial guess diverges.
    ocp::ProblemEvaluator evaluator(p);
    Trajectory guess;
    evaluator.initial_guess(guess);
    OSPREY_CONFORMANCE_REQUIRE(!std::isfinite(evaluator.rollout(guess)),
                               "the suite's premise failed: the open-loop rollout of "
                                   << lp->name << "'s initial guess from the spinning start is finite");
  }
  auto solver = make_solver();
  Trajectory out;
  const SolverBudget b = budget();
  const Outcome o = run(*solver, p, {}, b, out);
  if (!expect_well_formed(p, b, o, out)) return;
  if (!expect_usable(o, "a cold solve of " + lp->name +
                            " from a state spinning at 0.1 rad/s about x and y, where the open-loop rollout of the "
                            "hover guess diverges: the initial iterate needs a stabilizing feedback "
                            "(osprey/ocp/stabilized_rollout.hpp)"))
    return;
  OSPREY_CONFORMANCE_EXPECT(o.stats.final_cost() < o.stats.cost.front(),
                            "no progress from the initial iterate; " << describe(o.stats));
}

void SolverConformanceTest::WarmStartedReplansFollowAMovingState() {
  auto lp = load(problem_file(config_.mpc_problem, "nmpc_reach.yaml"));
  OptimalControlProblem& p = lp->problem;
  auto solver = make_solver();  // one object for the whole mission, as the nmpc component keeps it
  Trajectory plan;
  const SolverBudget cold = budget();
  const Outcome first = run(*solver, p, {}, cold, plan);
  if (!expect_well_formed(p, cold, first, plan) || !expect_usable(first, "the cold solve of " + lp->name)) return;
  // Replans every stage, from the plan's next state disturbed (a gust, a model error), each
  // warm-started from the last plan shifted and limited to replan_iterations (the flagship: 1).
  const SolverBudget replan = budget(config_.replan_iterations);
  for (int r = 1; r <= 10; ++r) {
    const Scope scope(*this, "replan " + std::to_string(r) +
                                 " of 10 (budget.max_iterations = " + std::to_string(config_.replan_iterations) + ")");
    const double sign = r % 2 ? 1.0 : -1.0;
    p.x0 =
        with_spin(*lp->model, plan.x[1], sign * 2.0 * kSpin + plan.x[1].segment<3>(lp->model->nx() - lp->model->nv()));
    Trajectory warm = shifted(plan, 1);
    const Outcome o = run(*solver, p, warm, replan, warm);  // the solution aliases the warm start
    if (!expect_well_formed(p, replan, o, warm)) return;
    if (!expect_usable(o,
                       "a warm-started replan from a disturbed state (the open-loop rollout of the shifted plan "
                       "may diverge: the initial iterate needs a stabilizing feedback around the warm start's "
                       "states)"))
      return;
    plan = warm;
  }
}

void SolverConformanceTest::GoalChangeFromAMovingState() {
  auto lp = load(problem_file(config_.mpc_problem, "nmpc_reach.yaml"));
  auto solver = make_solver();
  Trajectory plan;
  const SolverBudget b = budget();
  const Outcome first = run(*solver, lp->problem, {}, b, plan);
  if (!expect_well_formed(lp->problem, b, first, plan) || !expect_usable(first, "the cold solve of " + lp->name))
    return;
  // Half way, a new goal: the template reloaded at the current pose and joints with another
  // target (as the nmpc component does), x0 the moving state of the plan.
  const std::size_t half = plan.u.size() / 2;
  const VectorXd& x = plan.x[half];
  const DynamicsModel& m = *lp->model;
  std::vector<std::string> overrides = config_.mpc_goal_change;
  overrides.push_back("initial_state.position=" + list(x.head(3)));
  if (m.floating_base() && m.nv() > 6) overrides.push_back("initial_state.joints=" + list(x.segment(7, m.nv() - 6)));
  auto next = load(problem_file(config_.mpc_problem, "nmpc_reach.yaml"), overrides);
  next->problem.x0 = x;
  Trajectory replanned;
  {
    const Scope scope(*this, "the new goal, cold (as the nmpc component starts a goal)");
    const Outcome o = run(*solver, next->problem, {}, b, replanned);
    if (!expect_well_formed(next->problem, b, o, replanned) ||
        !expect_usable(o, "a cold solve from the moving state half way through the last plan"))
      return;
  }
  const Scope scope(*this, "the new goal's first replan, warm-started");
  next->problem.x0 = replanned.x[1];
  Trajectory warm = shifted(replanned, 1);
  const SolverBudget replan = budget(config_.replan_iterations);
  const Outcome o = run(*solver, next->problem, warm, replan, warm);
  if (expect_well_formed(next->problem, replan, o, warm))
    expect_usable(o, "a replan warm-started from the new goal's plan");
}

}  // namespace osprey::conformance
