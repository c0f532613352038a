// Solver benchmarks on the shipped problem files (configs/problems/*.yaml), through the real
// plugin loader: time per iteration of stagewise_newton (DDP) and gauss_newton, a cold DDP solve
// to convergence, and one warm-started NMPC update. What each measures and its target:
// bench/README.md.
#include <benchmark/benchmark.h>
#include <time.h>

#include <chrono>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "../tests/support/paths.hpp"
#include "bench_support.hpp"
#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/standalone_context.hpp"
#include "osprey/core/yaml_value.hpp"
#include "osprey/families/solver.hpp"
#include "osprey/ocp/evaluator.hpp"
#include "osprey/ocp/problem_file.hpp"

namespace {
namespace fs = std::filesystem;
using osprey::bench::elapsed_ns;
using osprey::bench::SteadyClock;
using osprey::bench::thread_cpu_ns;

constexpr int kDdpIterationsPerSolve = 10;  // grasp.yaml needs ~30 cold, so 10 never converge
constexpr int kGaussNewtonIterationsPerSolve = 5;

using osprey::test::source_dir;

fs::path problem_file(const std::string& stem) { return source_dir() / "configs" / "problems" / (stem + ".yaml"); }

/// Loader, context and problem for one benchmark run. Members are destroyed in reverse order, so
/// the problem (and its model plugin) goes before the context and the loader.
struct Setup {
  explicit Setup(const std::string& stem)
      : loader(osprey::PluginLoader::default_search_path()),
        context(loader, "bench_solvers", osprey::LogLevel::Warn),
        loaded(osprey::ocp::load_problem(problem_file(stem), {}, context)) {}

  osprey::PluginPtr<osprey::Solver> solver(const std::string& plugin) {
    return context.create<osprey::Solver>(
        osprey::load_yaml_string("plugin: " + plugin + "\nparams: {}\n", "bench solver spec"));
  }

  osprey::PluginLoader loader;
  osprey::StandaloneContext context;
  osprey::ocp::LoadedProblem loaded;
};

bool failed(osprey::SolverStatus status) {
  return status == osprey::SolverStatus::Diverged || status == osprey::SolverStatus::InvalidProblem;
}

// ---------------------------------------------------------------------------------------------
// BM_DdpIteration/N<N>, BM_GaussNewtonIteration/N50: solves with budget max_iterations = K from
// the solver's own initial guess (the same every time). Setup (problem file, model and solver
// plugins) and the first solve (workspace allocation) are outside the timed region. One
// benchmark iteration = one K-iteration solve; ms_per_iteration = solve time / iterations done.

void solver_iteration(benchmark::State& state, const std::string& stem, const std::string& plugin, int per_solve,
                      bool allow_divergence) {
  try {
    Setup setup(stem);
    auto solver = setup.solver(plugin);
    const osprey::OptimalControlProblem& problem = setup.loaded.problem;
    osprey::SolverBudget budget;
    budget.max_iterations = per_solve;
    const osprey::Trajectory cold;  // empty: the solver's own initial guess
    osprey::Trajectory solution;
    const osprey::SolverStatistics first = solver->solve(problem, cold, budget, solution);  // sizes the workspace
    if (first.status == osprey::SolverStatus::InvalidProblem) {
      state.SkipWithError(("invalid problem: " + first.message).c_str());
      return;
    }
    std::int64_t iterations = 0, solves = 0, halvings = 0;
    double wall_ns = 0.0, cpu_ns = 0.0, final_cost = 0.0;
    for (auto _ : state) {
      const double cpu_begin = thread_cpu_ns();
      const auto begin = SteadyClock::now();
      const osprey::SolverStatistics stats = solver->solve(problem, cold, budget, solution);
      const auto end = SteadyClock::now();
      cpu_ns += thread_cpu_ns() - cpu_begin;
      wall_ns += elapsed_ns(begin, end);
      benchmark::DoNotOptimize(solution.u.data());
      benchmark::ClobberMemory();
      iterations += stats.iterations;
      for (int h : stats.line_search_steps) halvings += h;
      ++solves;
      final_cost = stats.final_cost();
      if (stats.status == osprey::SolverStatus::InvalidProblem ||
          (!allow_divergence && stats.status == osprey::SolverStatus::Diverged)) {
        state.SkipWithError((std::string(osprey::status_name(stats.status)) + ": " + stats.message).c_str());
        return;
      }
    }
    if (iterations == 0) {
      state.SkipWithError("no solver iteration was done");
      return;
    }
    state.SetItemsProcessed(iterations);  // items = solver iterations
    state.counters["ms_per_iteration"] = wall_ns * 1e-6 / static_cast<double>(iterations);
    state.counters["cpu_ms_per_iteration"] = cpu_ns * 1e-6 / static_cast<double>(iterations);
    state.counters["iterations"] = static_cast<double>(iterations) / static_cast<double>(solves);  // per solve
    // Line-search halvings per iteration: each is one more rollout (forward pass) in that iteration.
    state.counters["halvings_per_iteration"] = static_cast<double>(halvings) / static_cast<double>(iterations);
    state.counters["horizon"] = static_cast<double>(problem.horizon);
    state.counters["final_cost"] = final_cost;
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}

// ---------------------------------------------------------------------------------------------
// BM_DdpSolve/grasp: a cold stagewise_newton solve to convergence (the file's budget, 200
// iterations). Each iteration uses a new solver object (created with the timer paused, its
// workspace sized by a 0-iteration solve), so the regularization starts from its initial value
// as in a first solve; only the converging solve is timed.

void BM_DdpSolveGrasp(benchmark::State& state) {
  try {
    Setup setup("grasp");
    const osprey::OptimalControlProblem& problem = setup.loaded.problem;
    osprey::SolverBudget none;
    none.max_iterations = 0;
    const osprey::Trajectory cold;
    osprey::Trajectory solution;
    osprey::SolverStatistics stats;
    for (auto _ : state) {
      state.PauseTiming();
      auto solver = setup.solver("stagewise_newton");
      solver->solve(problem, cold, none, solution);  // workspace allocation, outside the timing
      state.ResumeTiming();
      stats = solver->solve(problem, cold, setup.loaded.budget, solution);
      benchmark::DoNotOptimize(solution.u.data());
      benchmark::ClobberMemory();
      state.PauseTiming();
      solver.reset();
      state.ResumeTiming();
      if (stats.status != osprey::SolverStatus::Converged) {
        state.SkipWithError((std::string(osprey::status_name(stats.status)) + ": " + stats.message).c_str());
        return;
      }
    }
    state.counters["iterations"] = static_cast<double>(stats.iterations);
    state.counters["final_cost"] = stats.final_cost();
    state.counters["initial_cost"] = stats.cost.empty() ? 0.0 : stats.cost.front();
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}

// ---------------------------------------------------------------------------------------------
// BM_NmpcUpdate/N50: after a converged grasp solve, each iteration is one MPC update: x0 moves
// to the predicted next state (x0 = x_1 of the last solution, as if time advanced one step), the
// last solution is shifted one stage (ProblemEvaluator::shift_warm_start: u_k <- u_{k+1}, the
// last repeated, rolled out from the new x0), and ONE stagewise_newton iteration is done.
// The costs stay attached to their stages (the grasp is still at stage N), so the vehicle
// converges onto the object and holds it there over a long run.

void BM_NmpcUpdate(benchmark::State& state) {
  try {
    Setup setup("grasp");
    osprey::OptimalControlProblem& problem = setup.loaded.problem;
    auto solver = setup.solver("stagewise_newton");
    osprey::ocp::ProblemEvaluator evaluator(problem);  // reads problem.x0 at each shift
    osprey::Trajectory solution, warm;
    const osprey::SolverStatistics converged = solver->solve(problem, {}, setup.loaded.budget, solution);
    if (converged.status != osprey::SolverStatus::Converged) {
      state.SkipWithError(("the initial solve did not converge: " + converged.message).c_str());
      return;
    }
    evaluator.shape(warm);
    osprey::SolverBudget one;
    one.max_iterations = 1;
    std::int64_t iterations = 0, updates = 0, halvings = 0;
    double cost_sum = 0.0;
    for (auto _ : state) {
      problem.x0 = solution.x[1];  // same size: no allocation
      evaluator.shift_warm_start(solution, warm);
      const osprey::SolverStatistics stats = solver->solve(problem, warm, one, solution);
      benchmark::DoNotOptimize(solution.u.data());
      benchmark::ClobberMemory();
      iterations += stats.iterations;
      for (int h : stats.line_search_steps) halvings += h;
      ++updates;
      cost_sum += stats.final_cost();
      if (failed(stats.status)) {
        state.SkipWithError((std::string(osprey::status_name(stats.status)) + ": " + stats.message).c_str());
        return;
      }
    }
    if (updates == 0) return;
    state.counters["iterations"] = static_cast<double>(iterations) / static_cast<double>(updates);  // per update
    state.counters["halvings"] = static_cast<double>(halvings) / static_cast<double>(updates);      // per update
    state.counters["mean_cost"] = cost_sum / static_cast<double>(updates);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}

[[maybe_unused]] const bool kRegistered = [] {
  const std::vector<std::pair<std::string, std::string>> ddp = {{"N50", "grasp"}, {"N100", "grasp_n100"}};
  for (const auto& [label, stem] : ddp) {
    benchmark::RegisterBenchmark(("BM_DdpIteration/" + label).c_str(), [stem](benchmark::State& s) {
      solver_iteration(s, stem, "stagewise_newton", kDdpIterationsPerSolve, false);
    })->Unit(benchmark::kMillisecond);
  }
  benchmark::RegisterBenchmark("BM_DdpSolve/grasp", BM_DdpSolveGrasp)->Unit(benchmark::kMillisecond);
  // gauss_newton may end diverged on grasp.yaml; only the time per iteration is of interest.
  benchmark::RegisterBenchmark("BM_GaussNewtonIteration/N50", [](benchmark::State& s) {
    solver_iteration(s, "grasp", "gauss_newton", kGaussNewtonIterationsPerSolve, true);
  })->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_NmpcUpdate/N50", BM_NmpcUpdate)->Unit(benchmark::kMicrosecond);
  return true;
}();

}  // namespace
