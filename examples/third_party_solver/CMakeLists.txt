# A third-party osprey solver plugin, built out of tree against the installed SDK, with its own
# test executable running osprey's solver conformance suite:
#   cmake -S . -B build -G Ninja -DCMAKE_PREFIX_PATH=<osprey install prefix> && cmake --build build
#   ctest --test-dir build                     # the conformance suite against tp_ilqr
#   OSPREY_PLUGIN_PATH=build osprey solve problem.yaml
cmake_minimum_required(VERSION 3.22)
project(third_party_solver LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)  # Eigen without optimization is ~30x slower
endif()

# The solver_conformance component brings osprey::solver_conformance (and finds GoogleTest).
find_package(osprey 0.1 REQUIRED COMPONENTS solver_conformance)

# The plugin: libosprey_tp_ilqr.so, linked to osprey::framework (ProblemEvaluator, the SDK headers).
osprey_add_plugin(tp_ilqr SOURCES tp_ilqr.cpp)
target_compile_options(osprey_plugin_tp_ilqr PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Werror)

# Its tests: the conformance suite plus tp_ilqr's own checks, in one GoogleTest executable.
enable_testing()
include(GoogleTest)
add_executable(tp_ilqr_tests tp_ilqr_test.cpp)
target_link_libraries(tp_ilqr_tests PRIVATE osprey::solver_conformance GTest::gtest_main)
# The SDK's allocation counter for the check IterationsDoNotAllocate (not under AddressSanitizer,
# which owns the allocator; without it the check is skipped).
option(TP_ILQR_COUNT_ALLOCATIONS "Count allocations in the conformance suite (off for sanitized builds)" ON)
if(TP_ILQR_COUNT_ALLOCATIONS)
  target_link_libraries(tp_ilqr_tests PRIVATE osprey::allocation_counter)
  target_compile_definitions(tp_ilqr_tests PRIVATE TP_ILQR_COUNT_ALLOCATIONS)
endif()
target_compile_options(tp_ilqr_tests PRIVATE -Wall -Wextra -Wpedantic -Werror)
# Where the suite finds the plugin under test (the SDK's own plugins it finds by itself).
target_compile_definitions(tp_ilqr_tests PRIVATE TP_ILQR_PLUGIN_DIR="$<TARGET_FILE_DIR:osprey_plugin_tp_ilqr>")
add_dependencies(tp_ilqr_tests osprey_plugin_tp_ilqr)
gtest_discover_tests(tp_ilqr_tests DISCOVERY_TIMEOUT 60)
