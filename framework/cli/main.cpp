// osprey — the command-line host. Exit codes: 0 success, 2 invalid input, 1 runtime failure.
#include <iostream>

#include "command.hpp"
#include "osprey/value.hpp"

int main(int argc, char** argv) {
  CLI::App app{"osprey: aerial manipulation with NMPC on full multibody dynamics"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Print help for every command");
  osprey::cli::Action selected;
  osprey::cli::add_run_commands(app, selected);
  osprey::cli::add_plugin_commands(app, selected);
  osprey::cli::add_model_commands(app, selected);
  osprey::cli::add_solve_commands(app, selected);
  osprey::cli::add_scenario_commands(app, selected);
  osprey::cli::add_vision_commands(app, selected);
  osprey::cli::add_dds_commands(app, selected);
  osprey::cli::add_px4_commands(app, selected);
  osprey::cli::add_servos_commands(app, selected);
  osprey::cli::add_log_commands(app, selected);
  osprey::cli::add_natnet_commands(app, selected);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const osprey::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  if (!selected) return 2;
  try {
    return selected();
  } catch (const osprey::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}
