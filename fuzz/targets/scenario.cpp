// Scenario files (osprey scenario): input/scenario.yaml, with the shipped ../graphs/ beside it.
#include "osprey/scenario/scenario.hpp"
#include "fuzz_target.hpp"

OSPREY_FUZZ_TARGET(scenario) {
  namespace fz = osprey::fuzz;
  const auto file = fz::write_file("scenario.yaml", input);
  fz::expect_clean([&] { osprey::scenario::load_scenario(file); });
}
