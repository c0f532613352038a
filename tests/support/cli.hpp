// Running the built `osprey` CLI from a test (OSPREY_CLI, a compile definition of the test
// executable): its exit code and output, and `osprey run` of a graph with its summary.json.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "paths.hpp"

namespace osprey::test {

struct CommandResult {
  int exit_code = -1;
  std::string output;  ///< stdout and stderr together
};

/// Runs `sh -c CMD` with stderr merged into stdout.
inline CommandResult run_shell(const std::string& cmd) {
  CommandResult r;
  FILE* pipe = popen((cmd + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

/// Runs `osprey ARGS` (the built CLI) with stderr merged into stdout.
inline CommandResult run_cli(const std::string& args) { return run_shell(std::string(OSPREY_CLI) + " " + args); }

/// `osprey run GRAPH --out OUT SETS` (GRAPH relative to the source tree, SETS more arguments such
/// as "--set a.b=1"): the run's summary.json (null if the run wrote none); the command's exit code
/// and output go to `result` when given.
inline nlohmann::json run_graph_cli(const std::string& graph, const std::filesystem::path& out,
                                    const std::string& sets = "", CommandResult* result = nullptr) {
  const CommandResult r = run_cli("run " + source_path(graph).string() + " --out " + out.string() + " " + sets);
  if (result) *result = r;
  const std::string text = read_file(out / "summary.json");
  return text.empty() ? nlohmann::json() : nlohmann::json::parse(text);
}

}  // namespace osprey::test
