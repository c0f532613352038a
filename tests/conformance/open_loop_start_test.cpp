// The conformance suite against a solver that would fail the flagship graph: stagewise_newton
// with its stabilized start off (its initial iterate is then the open-loop rollout of the guess,
// and the NMPC's first solve in sim_pick_and_place.yaml diverges at t = 0.1 s). The ctest
// conformance.open_loop_start_fails runs the NMPC checks of this executable and passes only when
// they fail, in plain words (expected vs returned status), without pointing at a source line.
#include "osprey/testing/solver_conformance.hpp"

OSPREY_INSTANTIATE_SOLVER_CONFORMANCE(OpenLoopStart,
                                      {.plugin = "stagewise_newton", .params = "{stabilized_start: false}"});
