// Running a scenario (scenario.hpp): plan one `osprey run` per variant and draw, run them in
// parallel processes, and tabulate their summary.json files (docs/scenarios.md).
#pragma once

#include <atomic>
#include <filesystem>
#include <iosfwd>
#include <map>
#include <string>
#include <vector>

#include "osprey/scenario/scenario.hpp"

namespace osprey::scenario {

/// One `osprey run` of a variant with the draws of run `index`.
struct Job {
  std::string variant;
  int index = 0;
  std::uint64_t seed = 0;
  std::vector<std::string> args;             ///< argv, args[0] the executable
  std::filesystem::path out;                 ///< the run's own folder
  std::map<std::string, std::string> drawn;  ///< draw key -> value as override text
};

/// Per-variant results over its runs.
struct VariantStats {
  std::string name;
  int runs = 0;
  int success = 0;
  int without_summary = 0;                            ///< runs that left no readable summary.json (crashed or refused)
  std::map<std::string, std::vector<double>> values;  ///< metric -> its values over the successful runs
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;

  double success_rate() const { return runs ? static_cast<double>(success) / runs : 0.0; }
};

struct ScenarioResult {
  std::filesystem::path out;
  std::vector<Job> jobs;
  std::vector<int> exit_codes;         ///< per job; -1 when it did not exit normally
  std::vector<VariantStats> variants;  ///< in the scenario's order

  /// Runs without a summary, over all variants: nonzero makes `osprey scenario` exit 1.
  int without_summary() const;
  /// The signal that stopped the scenario (RunOptions::stop), 0 if it ran to its end.
  int stopped_by = 0;
};

struct RunOptions {
  std::filesystem::path executable;  ///< the `osprey` binary the runs use
  std::filesystem::path out;         ///< output folder (created)
  int parallel = 0;                  ///< processes; 0: the scenario's, else the core count
  std::ostream* progress = nullptr;  ///< progress lines ("3/8 runs finished"), or none
  /// When it becomes nonzero (a signal number: `osprey scenario` sets it on SIGINT or SIGTERM),
  /// no further run starts and every running one is sent that signal (each stops cleanly and
  /// writes its summary.json); the tables cover the runs that started. nullptr: never.
  const std::atomic<int>* stop = nullptr;
};

/// The jobs of a scenario: run i of every variant sees the same draws, from a generator seeded by
/// seed + i, and graph seed seed + i. Creates each job's folder under `out`/runs.
std::vector<Job> plan_jobs(const Scenario& s, const std::filesystem::path& out,
                           const std::filesystem::path& executable);
/// Runs the jobs, at most `parallel` at a time, each with stdout and stderr to its stderr.txt and
/// in a process group of its own (a terminal's Ctrl-C reaches only the runner, which passes it on
/// once); returns the exit codes. On `stop` (RunOptions::stop) the jobs not started are removed
/// from `jobs` (and their folders), so the result covers the started ones.
std::vector<int> run_jobs(std::vector<Job>& jobs, int parallel, std::ostream* progress,
                          const std::atomic<int>* stop = nullptr);
/// Reads every job's summary.json into per-variant stats and writes `out`/results.csv (one row
/// per run).
std::vector<VariantStats> tabulate(const Scenario& s, const std::vector<Job>& jobs, const std::vector<int>& exit_codes,
                                   const std::filesystem::path& out);
/// Writes `out`/table.csv and `out`/table.md and prints the per-variant lines to `report`.
void write_tables(const Scenario& s, const std::vector<VariantStats>& stats, const std::filesystem::path& out,
                  std::ostream& report);

/// plan_jobs, run_jobs, tabulate and write_tables.
ScenarioResult run_scenario(const Scenario& s, const RunOptions& options, std::ostream& report);

/// The q-quantile (linear interpolation) of `v`; NaN when empty.
double quantile(std::vector<double> v, double q);

}  // namespace osprey::scenario
