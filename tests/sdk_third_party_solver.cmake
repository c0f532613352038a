# Installs the SDK into a temporary prefix, builds examples/third_party_solver/ against it with
# find_package(osprey COMPONENTS solver_conformance), runs the example's test executable (the
# solver conformance suite against tp_ilqr), then solves problems with tp_ilqr from the installed
# host: the example's problem file (solver selected by its `solver:` key) and an installed one
# (solver selected by --solver); last, tp_ilqr flies the flagship graph (sim_pick_and_place.yaml
# with planner.solver.plugin=tp_ilqr) from the installed host and the mission must succeed.
#   -DBUILD_DIR=<osprey build> -DEXAMPLE=<example dir> -DWORK=<scratch dir> [-DLAUNCHER=<ccache>]
include(${CMAKE_CURRENT_LIST_DIR}/sdk_common.cmake)
# A sanitized SDK build is consumed by a sanitized example (same instrumentation on both sides).
# A sanitized build does not count allocations (AddressSanitizer owns operator new).
set(count_allocations ON)
if(EXAMPLE_CXX_FLAGS)
  set(count_allocations OFF)
endif()
run(${CMAKE_COMMAND} -S ${EXAMPLE} -B ${build} -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix} ${launcher}
    "-DCMAKE_CXX_FLAGS=${EXAMPLE_CXX_FLAGS}" -DTP_ILQR_COUNT_ALLOCATIONS=${count_allocations})
run(${CMAKE_COMMAND} --build ${build})

# The conformance suite and tp_ilqr's own tests, linked against the installed osprey::solver_conformance.
run(${build}/tp_ilqr_tests --gtest_brief=1)
expect("18 tests from 2 test suites ran" "the conformance suite did not run in full")
run(${build}/tp_ilqr_tests --gtest_list_tests)
expect("LinearQuadraticReachesTheRiccatiOptimum" "the conformance suite is incomplete")
expect("NonlinearProblemReducesTheCost" "the conformance suite is incomplete")
expect("OpenLoopUnstableStartIsStabilized" "the conformance suite has no NMPC checks")
expect("WarmStartedReplansFollowAMovingState" "the conformance suite has no NMPC checks")

# The installed host finds and runs the solver.
set(ENV{OSPREY_PLUGIN_PATH} ${build})
set(ENV{OSPREY_CONFIGS} ${prefix}/share/osprey/configs)
run(${prefix}/bin/osprey plugins --family solver)
expect("tp_ilqr  0.1.0  [solver]" "the installed host does not list the third-party solver")
run(${prefix}/bin/osprey solve ${EXAMPLE}/problem.yaml)
expect("\"solver\": \"tp_ilqr\"" "problem.yaml did not select tp_ilqr")
expect("\"status\": \"converged\"" "tp_ilqr did not converge on problem.yaml")
run(${prefix}/bin/osprey solve ${prefix}/share/osprey/configs/problems/hover_step.yaml --solver tp_ilqr)
expect("\"solver\": \"tp_ilqr\"" "--solver tp_ilqr was not used")
expect("\"status\": \"converged\"" "tp_ilqr did not converge on the installed hover_step.yaml")

# A solver that passes the conformance suite flies the flagship graph: the NMPC with tp_ilqr.
set(flight ${WORK}/flight)
run(${prefix}/bin/osprey run ${prefix}/share/osprey/configs/graphs/sim_pick_and_place.yaml --out ${flight}
    --set planner.solver.plugin=tp_ilqr)
file(READ ${flight}/summary.json summary)
string(JSON success GET "${summary}" success)
string(JSON failures GET "${summary}" nmpc_failures)
string(JSON grasp GET "${summary}" time_to_grasp_s)
string(JSON tip GET "${summary}" tip_error_at_grasp_m)
string(JSON placement GET "${summary}" placement_error_m)
if(NOT success OR NOT failures EQUAL 0)
  message(FATAL_ERROR "the flagship graph with tp_ilqr: success ${success}, nmpc_failures ${failures}:\n${summary}")
endif()
message(STATUS "tp_ilqr flew sim_pick_and_place: grasp at ${grasp} s, tip error ${tip} m, placement error ${placement} m")
file(REMOVE_RECURSE ${WORK})
