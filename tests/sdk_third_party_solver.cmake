# Installs the SDK into a temporary prefix, builds examples/third_party_solver/ against it with
# find_package(osprey COMPONENTS solver_conformance), runs the example's test executable (the
# solver conformance suite against tp_ilqr), then solves problems with tp_ilqr from the installed
# host: the example's problem file (solver selected by its `solver:` key) and an installed one
# (solver selected by --solver).
#   -DBUILD_DIR=<osprey build> -DEXAMPLE=<example dir> -DWORK=<scratch dir> [-DLAUNCHER=<ccache>]
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
set(prefix ${WORK}/prefix)
set(build ${WORK}/example)
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "command failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(last_output "${out}${err}" PARENT_SCOPE)
endfunction()
function(expect text what)
  string(FIND "${last_output}" "${text}" found)
  if(found EQUAL -1)
    message(FATAL_ERROR "${what}: expected '${text}' in:\n${last_output}")
  endif()
endfunction()

run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
set(launcher "")
if(LAUNCHER)
  set(launcher -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
endif()
# A sanitized SDK build is consumed by a sanitized example (same instrumentation on both sides).
run(${CMAKE_COMMAND} -S ${EXAMPLE} -B ${build} -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix} ${launcher}
    "-DCMAKE_CXX_FLAGS=${EXAMPLE_CXX_FLAGS}")
run(${CMAKE_COMMAND} --build ${build})

# The conformance suite and tp_ilqr's own tests, linked against the installed osprey::solver_conformance.
run(${build}/tp_ilqr_tests --gtest_brief=1)
expect("14 tests from 2 test suites ran" "the conformance suite did not run in full")
run(${build}/tp_ilqr_tests --gtest_list_tests)
expect("LinearQuadraticReachesTheRiccatiOptimum" "the conformance suite is incomplete")
expect("NonlinearProblemReducesTheCost" "the conformance suite is incomplete")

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
file(REMOVE_RECURSE ${WORK})
