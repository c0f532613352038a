// The solver conformance suite (osprey/testing/solver_conformance.hpp, docs/solvers.md) against
// the built-in solvers. mock_solver is left out on purpose: it rolls out a scripted control and
// reports a scripted status, so it does not solve anything the suite could check.
#include "osprey/testing/solver_conformance.hpp"

#ifdef OSPREY_COUNT_ALLOCATIONS
#include "osprey/testing/allocation_counter.hpp"
// IterationsDoNotAllocate counts every heap allocation (malloc and so operator new and Eigen).
[[maybe_unused]] static const bool kCounting =
    (osprey::conformance::set_allocation_counter(&osprey::testing::allocation_count), true);
#endif

using osprey::conformance::ControlBounds;

OSPREY_INSTANTIATE_SOLVER_CONFORMANCE(StagewiseNewton,
                                      {.plugin = "stagewise_newton", .bounds = ControlBounds::Optimal});
OSPREY_INSTANTIATE_SOLVER_CONFORMANCE(GaussNewton, {.plugin = "gauss_newton",
                                                    .params = "{parametrization: controls}",
                                                    .bounds = ControlBounds::Optimal});
