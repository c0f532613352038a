// tp_pendulum's tests: osprey's dynamics-model conformance suite (every check, as
// TpPendulum*/DynamicsConformance.*), on two configurations, counting heap allocations with the
// SDK's osprey::allocation_counter.
#include <osprey/testing/allocation_counter.hpp>
#include <osprey/testing/dynamics_conformance.hpp>

OSPREY_INSTANTIATE_DYNAMICS_CONFORMANCE(TpPendulum, {.plugin = "tp_pendulum",
                                                     .allocation_count = &osprey::testing::allocation_count,
                                                     .plugin_path = {TP_PENDULUM_PLUGIN_DIR}});
// A long, heavily damped pendulum swung far from its rest state.
OSPREY_INSTANTIATE_DYNAMICS_CONFORMANCE(TpPendulumDamped, {.plugin = "tp_pendulum",
                                                           .params = "{length: 2.0, damping: 3.0}",
                                                           .state_spread = 2.0,
                                                           .allocation_count = &osprey::testing::allocation_count,
                                                           .plugin_path = {TP_PENDULUM_PLUGIN_DIR}});
