// Running a graph in process, through the real loader and executor (OSPREY_BINARY_DIR, a compile
// definition of the test executable, says where the built plugins are), and reading its reports.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "osprey/core/graph.hpp"
#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/runtime.hpp"
#include "osprey/value.hpp"
#include "paths.hpp"

namespace osprey::test {

/// A loader of the built plugins, one per test executable.
inline PluginLoader& built_plugin_loader() {
  static PluginLoader instance({built_plugins()});
  return instance;
}

/// Parses (with `overrides`), validates and runs graph `file` in sim time (real time if asked),
/// recording into `out` when it is not empty; logs go to the run's log, not to stderr.
inline RunResult run_graph(const std::filesystem::path& file, const std::vector<std::string>& overrides = {},
                           const std::filesystem::path& out = {}, bool real_time = false) {
  PluginLoader& loader = built_plugin_loader();
  RunOptions options;
  options.output_dir = out;
  options.log_to_stderr = false;
  options.real_time = real_time;
  Runtime runtime(validate_graph(parse_graph(file, overrides), loader), loader, options);
  return runtime.run();
}

/// The report `key` of node `node` after a run; throws when the node did not report it.
inline const Value& report(const RunResult& r, const std::string& node, const std::string& key) {
  const Value* n = r.reports.find(node);
  if (!n || !n->find(key)) throw std::runtime_error("no report " + node + "." + key);
  return *n->find(key);
}

}  // namespace osprey::test
