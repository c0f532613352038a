# A third-party osprey dynamics-model plugin, built out of tree against the installed SDK, with its
# own test executable running osprey's dynamics-model conformance suite:
#   cmake -S . -B build -G Ninja -DCMAKE_PREFIX_PATH=<osprey install prefix> && cmake --build build
#   ctest --test-dir build                     # the conformance suite against tp_pendulum
#   OSPREY_PLUGIN_PATH=build osprey plugins --family dynamics_model
cmake_minimum_required(VERSION 3.22)
project(third_party_model LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# The dynamics_conformance component brings osprey::dynamics_conformance and
# osprey::allocation_counter (and finds GoogleTest).
find_package(osprey 0.1 REQUIRED COMPONENTS dynamics_conformance)

# The plugin: libosprey_tp_pendulum.so.
osprey_add_plugin(tp_pendulum SOURCES tp_pendulum.cpp)
target_compile_options(osprey_plugin_tp_pendulum PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Werror)

# Its tests: the conformance suite, in one GoogleTest executable. The allocation counter replaces
# malloc & co. in this executable (glibc; not under AddressSanitizer).
enable_testing()
include(GoogleTest)
add_executable(tp_pendulum_tests tp_pendulum_test.cpp)
target_link_libraries(tp_pendulum_tests PRIVATE osprey::dynamics_conformance osprey::allocation_counter
                      GTest::gtest_main)
target_compile_options(tp_pendulum_tests PRIVATE -Wall -Wextra -Wpedantic -Werror)
# Where the suite finds the plugin under test.
target_compile_definitions(tp_pendulum_tests PRIVATE TP_PENDULUM_PLUGIN_DIR="$<TARGET_FILE_DIR:osprey_plugin_tp_pendulum>")
add_dependencies(tp_pendulum_tests osprey_plugin_tp_pendulum)
gtest_discover_tests(tp_pendulum_tests DISCOVERY_TIMEOUT 60)
