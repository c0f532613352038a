# Installs the SDK into a temporary prefix, builds examples/third_party_model/ against it with
# find_package(osprey COMPONENTS dynamics_conformance), runs the example's test executable (the
# dynamics-model conformance suite against tp_pendulum, allocations counted), then checks that
# the installed host finds the model.
#   -DBUILD_DIR=<osprey build> -DEXAMPLE=<example dir> -DWORK=<scratch dir> [-DLAUNCHER=<ccache>]
include(${CMAKE_CURRENT_LIST_DIR}/sdk_common.cmake)
run(${CMAKE_COMMAND} -S ${EXAMPLE} -B ${build} -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix} ${launcher})
run(${CMAKE_COMMAND} --build ${build})

# The conformance suite, linked against the installed osprey::dynamics_conformance: every check of
# both configurations runs and passes, the allocation check included (not skipped).
run(${build}/tp_pendulum_tests)
expect("14 tests from 2 test suites ran" "the conformance suite did not run in full")
expect("[  PASSED  ] 14 tests" "a conformance check was skipped or failed")
expect("TpPendulum/DynamicsConformance.StepAndLinearizeDoNotAllocate" "the allocation check did not run")

# The installed host finds the model.
set(ENV{OSPREY_PLUGIN_PATH} ${build})
run(${prefix}/bin/osprey plugins --family dynamics_model)
expect("tp_pendulum  0.1.0  [dynamics_model]" "the installed host does not list the third-party model")
file(REMOVE_RECURSE ${WORK})
