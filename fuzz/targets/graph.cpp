// Graph files (osprey check): GRAPH #%% INCLUDED #%% OVERRIDES. The graph is input/graph.yaml, beside
// it input/included.yaml (for `include: [{file: included.yaml}]`) and ../models, ../problems, ...
// (the shipped configs/, as from configs/graphs/); OVERRIDES are --set texts, one a line. Parsed
// with includes, ${ENV} and overrides, then validated against the built plugins.
#include "osprey/core/graph.hpp"
#include "fuzz_target.hpp"
#include "osprey/core/plugin_loader.hpp"

OSPREY_FUZZ_TARGET(graph) {
  namespace fz = osprey::fuzz;
  static osprey::PluginLoader loader(osprey::PluginLoader::default_search_path());
  const auto parts = fz::split_sections(input, 3);
  const auto file = fz::write_file("graph.yaml", parts[0]);
  fz::write_file("included.yaml", parts[1]);
  const std::vector<std::string> overrides = fz::split_lines(parts[2], 8);
  fz::expect_clean([&] { osprey::validate_graph(osprey::parse_graph(file, overrides), loader); });
}
