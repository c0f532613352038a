// Scenario sweeps (docs/scenarios.md): M seeded randomized runs of one or more graph variants, in
// parallel `osprey run` processes, tabulated from each run's summary.json. The file format here;
// running and tabulating in runner.hpp. `osprey scenario` is a thin wrapper around both.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace osprey::scenario {

/// One randomized parameter: uniform between lo and hi (component-wise for lists), or normal.
struct Draw {
  std::string key;           ///< a graph override key (--set syntax)
  bool normal = false;       ///< normal(mean = a, std = b), else uniform(lo = a, hi = b)
  std::vector<double> a, b;  ///< lo/hi, or mean/std
  bool list = false;         ///< the value is a list (else a number)
};

/// One graph compared with the others on the same draws.
struct Variant {
  std::string name;
  std::filesystem::path graph;    ///< absolute
  std::vector<std::string> sets;  ///< its own overrides, "KEY=VALUE"
};

struct Scenario {
  std::string name;
  int runs = 10;
  std::uint64_t seed = 1;
  int parallel = 0;       ///< processes; 0: the core count
  double duration = 0.0;  ///< --duration of every run; 0: the graph's
  std::vector<Variant> variants;
  std::vector<Draw> draws;
  std::vector<std::string> sets;  ///< overrides of every run, "KEY=VALUE"
  std::vector<std::string> metrics = {"time_to_grasp_s", "tip_error_at_grasp_m", "placement_error_m", "max_tilt_deg"};
  std::string success_key = "success";
};

/// Reads and checks a scenario file through the YAML document layer: every error is an
/// InputError naming the file, line and column.
Scenario load_scenario(const std::filesystem::path& file);

/// A number as override text ("%.9g": enough digits that the run sees the drawn value).
std::string override_number(double v);

}  // namespace osprey::scenario
