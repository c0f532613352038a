// faulty_solver: a solver with a fault injected into it. It wraps the graph's real solver (the
// nested `solver`) and passes every solve through, until solve number `from_solve`; from then on
// (for `solves` solves, 0: the rest of the run) the solve fails the way `fault` says: `diverge`
// (status diverged, the inner solver's trajectory kept), `nan` (a NaN in the middle of the
// returned trajectory with status converged: a solver that breaks Solver::solve's contract), or
// `throw`. The fault injection of the host (`faults:`, docs/reliability.md) reaches a node's
// ports; this wrapper reaches the solver inside a planner, so that what the planner does with a
// failing solver is tested on the real one's plans.
#include <limits>
#include <stdexcept>

#include "osprey/families/solver.hpp"
#include "osprey/plugin.hpp"

namespace {

class FaultySolver final : public osprey::Solver {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "faulty_solver";
    d.version = "1.0.0";
    d.description = "Wraps a solver and makes its solves fail (diverge, NaN, throw) from a given solve on";
    d.params = {
        ParamSpec::plugin("solver", osprey::PluginFamily::Solver, "stagewise_newton").describe("the real solver"),
        ParamSpec::string("fault", "diverge").one_of({"diverge", "nan", "throw"}).describe("how a faulty solve fails"),
        ParamSpec::integer("from_solve", 1).at_least(1).describe("the first faulty solve (1: the first solve)"),
        ParamSpec::integer("solves", 0).at_least(0).describe("faulty solves (0: every one from from_solve on)"),
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    inner_context_ = context().child("solver");
    inner_ = context().plugins().create<osprey::Solver>(p.at("solver"), *inner_context_);
    fault_ = p.get_string("fault");
    from_ = p.get_int("from_solve");
    solves_ = p.get_int("solves");
  }

  osprey::SolverStatistics DoSolve(const osprey::OptimalControlProblem& problem, const osprey::Trajectory& warm,
                                   const osprey::SolverBudget& budget, osprey::Trajectory& out) override {
    ++calls_;
    const bool faulty = calls_ >= from_ && (solves_ == 0 || calls_ < from_ + solves_);
    if (faulty && fault_ == "throw") {
      ++injected_;
      throw std::runtime_error("injected solver fault at solve " + std::to_string(calls_));
    }
    osprey::SolverStatistics stats = inner_->solve(problem, warm, budget, out);
    if (!faulty) return stats;
    ++injected_;
    stats.message = "injected fault '" + fault_ + "' at solve " + std::to_string(calls_);
    if (fault_ == "diverge") {
      stats.status = osprey::SolverStatus::Diverged;
    } else if (!out.x.empty()) {
      out.x[out.x.size() / 2].setConstant(std::numeric_limits<double>::quiet_NaN());
      stats.status = osprey::SolverStatus::Converged;
    }
    return stats;
  }

 private:
  std::unique_ptr<osprey::Context> inner_context_;
  osprey::PluginPtr<osprey::Solver> inner_;
  std::string fault_;
  std::int64_t from_ = 1, solves_ = 0, calls_ = 0, injected_ = 0;
};

}  // namespace

OSPREY_PLUGIN(FaultySolver)
