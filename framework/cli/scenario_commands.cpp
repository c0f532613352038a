// osprey scenario FILE: M seeded randomized runs of one or more graph variants, in parallel
// processes, tabulated from each run's summary.json (docs/scenarios.md). The runner is
// osprey::scenario (framework/include/osprey/scenario/); this file is its command line.
#include <atomic>
#include <filesystem>
#include <iostream>
#include <string>

#include "command.hpp"
#include "numbers.hpp"
#include "osprey/scenario/runner.hpp"
#include "osprey/scenario/scenario.hpp"
#include "stop_signals.hpp"

namespace osprey::cli {
namespace {

namespace fs = std::filesystem;

struct Args {
  std::string file;
  std::string out;
  int parallel = 0;
  int runs = 0;
};

int scenario(const Args& a) {
  scenario::Scenario s = scenario::load_scenario(a.file);
  if (a.runs > 0) s.runs = a.runs;
  scenario::RunOptions options;
  options.executable = fs::read_symlink("/proc/self/exe");
  options.out = a.out.empty() ? fs::path("out") / s.name : fs::path(a.out);
  options.parallel = a.parallel;
  options.progress = &std::cerr;
  // SIGINT or SIGTERM: no further run starts, the running ones get the signal and stop cleanly,
  // and the tables cover the runs that started; exit 128 + the signal (a second one: at once).
  std::atomic<int> stop{0};
  StopSignals signals;
  signals.attach([&stop](int signal_number) { stop.store(signal_number); });
  options.stop = &stop;
  const scenario::ScenarioResult result = scenario::run_scenario(s, options, std::cout);
  signals.attach(std::function<void(int)>());
  if (result.stopped_by != 0) {
    std::cerr << "scenario stopped by " << signal_name(result.stopped_by) << ": the tables cover the "
              << result.jobs.size() << " run(s) that started\n";
    return 128 + result.stopped_by;
  }
  return result.without_summary() == 0 ? 0 : 1;
}

}  // namespace

void add_scenario_commands(CLI::App& app, Action& selected) {
  static Args args;
  CLI::App* sub = add_command(app, "scenario", "Run M seeded randomized starts of graph variants in parallel; tabulate",
                              selected, [] { return scenario(args); });
  sub->add_option("file", args.file, "Scenario file (YAML, docs/scenarios.md)")->required()->check(CLI::ExistingFile);
  sub->add_option("--out", args.out, "Output folder (default out/<name>)");
  sub->add_option("--parallel", args.parallel, "Processes (default: the file's, else the core count)")
      ->check(integer_option(1, 4096));
  sub->add_option("--runs", args.runs, "Randomized starts M (default: the file's)")->check(integer_option(1, 100000));
}

}  // namespace osprey::cli
