# Shared by the tests/sdk_third_party*.cmake scripts (cmake -P): a fresh scratch folder WORK with
# the SDK installed into WORK/prefix, `run(COMMAND...)` (fails the test with the command's output
# when it exits non-zero; sets last_output) and `expect(TEXT WHAT)` (fails unless last_output
# contains TEXT). Needs BUILD_DIR (the osprey build) and WORK.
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
# The example's build uses the SDK build's compiler launcher (ccache) when it is given.
set(launcher "")
if(LAUNCHER)
  set(launcher -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
endif()
