// The dynamics-model conformance suite (osprey/testing/dynamics_conformance.hpp,
// docs/dynamics_models.md) against the shipped models: quadrotor_arm with each model of
// configs/models/ (its exact linearization, and once its finite-difference one) and mock_dynamics.
#include "osprey/testing/dynamics_conformance.hpp"

#ifdef OSPREY_COUNT_ALLOCATIONS
#include "osprey/testing/allocation_counter.hpp"
#define OSPREY_ALLOCATION_COUNTER (&::osprey::testing::allocation_count)
#else
#define OSPREY_ALLOCATION_COUNTER nullptr
#endif

OSPREY_INSTANTIATE_DYNAMICS_CONFORMANCE(QuadrotorArm, {.plugin = "quadrotor_arm",
                                                       .params = "{model: ${config_dir}/models/quadrotor_arm.yaml}",
                                                       .allocation_count = OSPREY_ALLOCATION_COUNTER});
OSPREY_INSTANTIATE_DYNAMICS_CONFORMANCE(Quadrotor, {.plugin = "quadrotor_arm",
                                                    .params = "{model: ${config_dir}/models/quadrotor.yaml}",
                                                    .allocation_count = OSPREY_ALLOCATION_COUNTER});
OSPREY_INSTANTIATE_DYNAMICS_CONFORMANCE(HexarotorArm, {.plugin = "quadrotor_arm",
                                                       .params = "{model: ${config_dir}/models/hexarotor_arm.yaml}",
                                                       .allocation_count = OSPREY_ALLOCATION_COUNTER});
// The paper's finite-difference linearization (§III-D) and a held payload.
OSPREY_INSTANTIATE_DYNAMICS_CONFORMANCE(QuadrotorArmFiniteDifference,
                                        {.plugin = "quadrotor_arm",
                                         .params = "{model: ${config_dir}/models/quadrotor_arm.yaml, "
                                                   "linearization: finite_difference, payload_mass: 0.2}",
                                         .allocation_count = OSPREY_ALLOCATION_COUNTER});
OSPREY_INSTANTIATE_DYNAMICS_CONFORMANCE(MockDynamics, {.plugin = "mock_dynamics",
                                                       .params = "{size: 3, damping: 0.5, u_limit: 20}",
                                                       .allocation_count = OSPREY_ALLOCATION_COUNTER});
