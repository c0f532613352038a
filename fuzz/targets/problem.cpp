// Problem files (osprey solve): PROBLEM #%% OVERRIDES, the problem as input/problem.yaml (the
// shipped ../models/ beside it, as from configs/problems/), OVERRIDES are --set texts one a line.
// Loaded with the built dynamics-model plugins; not solved.
#include "fuzz_target.hpp"
#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/standalone_context.hpp"
#include "osprey/ocp/problem_file.hpp"

OSPREY_FUZZ_TARGET(problem) {
  namespace fz = osprey::fuzz;
  static osprey::PluginLoader loader(osprey::PluginLoader::default_search_path());
  const auto parts = fz::split_sections(input, 2);
  const auto file = fz::write_file("problem.yaml", parts[0]);
  const std::vector<std::string> overrides = fz::split_lines(parts[1], 8);
  fz::expect_clean([&] {
    osprey::StandaloneContext context(loader, "fuzz");
    osprey::ocp::load_problem(file, overrides, context);
  });
}
