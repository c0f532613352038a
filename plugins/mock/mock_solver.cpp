// mock_solver: returns the rollout of a scripted constant control (or the warm start's controls)
// with a scripted status; counts its calls.
#include <cmath>

#include "osprey/families/solver.hpp"
#include "osprey/plugin.hpp"

namespace {

class MockSolver final : public osprey::Solver {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "mock_solver";
    d.version = "1.0.0";
    d.description = "Rolls out u = u_constant (or the warm start) and reports a scripted status";
    d.params = {
        ParamSpec::real("u_constant", 0.0).describe("control applied at every stage when there is no warm start"),
        ParamSpec::string("status", "converged")
            .one_of({"converged", "budget_exhausted", "diverged"})
            .describe("reported status"),
        ParamSpec::integer("iterations", 1).at_least(0).describe("reported iteration count"),
    };
    return d;
  }
  int calls() const { return calls_; }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    u_ = p.get_double("u_constant");
    status_ = p.get_string("status");
    iterations_ = static_cast<int>(p.get_int("iterations"));
  }
  osprey::SolverStatistics DoSolve(const osprey::OptimalControlProblem& problem, const osprey::Trajectory& warm,
                                   const osprey::SolverBudget&, osprey::Trajectory& out) override {
    ++calls_;
    osprey::SolverStatistics stats;
    // x0 and the warm start are checked by Solver::solve.
    if (!problem.model || problem.horizon <= 0) {
      stats.status = osprey::SolverStatus::InvalidProblem;
      stats.message = "problem has no model or no horizon";
      return stats;
    }
    const auto& m = *problem.model;
    auto data = m.create_data();
    out.x.assign(static_cast<std::size_t>(problem.horizon) + 1, problem.x0);
    out.u.assign(static_cast<std::size_t>(problem.horizon), Eigen::VectorXd::Constant(m.nu(), u_));
    if (warm.u.size() == out.u.size()) out.u = warm.u;
    for (int k = 0; k < problem.horizon; ++k)
      m.step(out.x[static_cast<std::size_t>(k)], out.u[static_cast<std::size_t>(k)], problem.dt,
             out.x[static_cast<std::size_t>(k) + 1], *data);
    bool finite = true;
    for (const auto& x : out.x) finite = finite && x.allFinite();
    stats.iterations = iterations_;
    stats.status = !finite                  ? osprey::SolverStatus::Diverged
                   : status_ == "converged" ? osprey::SolverStatus::Converged
                   : status_ == "diverged"  ? osprey::SolverStatus::Diverged
                                            : osprey::SolverStatus::BudgetExhausted;
    if (!finite) {  // never return NaN: fall back to the initial state held
      for (auto& x : out.x) x = problem.x0;
      stats.message = "rollout produced NaN; returned the initial state";
    }
    return stats;
  }

 private:
  double u_ = 0;
  std::string status_;
  int iterations_ = 1;
  int calls_ = 0;
};

}  // namespace

OSPREY_PLUGIN(MockSolver)
