// CLI command registration. Each command family lives in its own file and registers itself in
// main.cpp; its callback returns the process exit code (0 ok, 2 invalid input, 1 runtime failure).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace osprey::cli {

using Action = std::function<int()>;

/// Adds a subcommand whose callback stores its action in `selected`, run by main after parsing.
inline CLI::App* add_command(CLI::App& parent, const std::string& name, const std::string& help, Action& selected,
                             Action action) {
  CLI::App* sub = parent.add_subcommand(name, help);
  sub->callback([&selected, action = std::move(action)] { selected = action; });
  return sub;
}

/// Options every graph command shares: --set, --plugin-path.
struct GraphOptions {
  std::string graph;
  std::vector<std::string> overrides;
  std::vector<std::string> faults;  ///< --fault KEY=VALUE,... (docs/reliability.md, "Fault injection")
  std::vector<std::string> plugin_path;
};
void add_graph_options(CLI::App& sub, GraphOptions& options);

void add_run_commands(CLI::App& app, Action& selected);       // run, check, graph dot
void add_plugin_commands(CLI::App& app, Action& selected);    // plugins, version
void add_model_commands(CLI::App& app, Action& selected);     // model info / eval / simulate
void add_solve_commands(CLI::App& app, Action& selected);     // solve
void add_scenario_commands(CLI::App& app, Action& selected);  // scenario
void add_vision_commands(CLI::App& app, Action& selected);    // vision detect
void add_dds_commands(CLI::App& app, Action& selected);       // topics, echo (DDS introspection)
void add_px4_commands(CLI::App& app, Action& selected);       // px4 status / listen (MAVLink bring-up)
void add_servos_commands(CLI::App& app, Action& selected);    // servos scan / move (Dynamixel bring-up)
void add_log_commands(CLI::App& app, Action& selected);       // log info / convert (MCAP and CSV logs)
void add_natnet_commands(CLI::App& app, Action& selected);    // natnet listen (NatNet motion-capture bring-up)

}  // namespace osprey::cli
