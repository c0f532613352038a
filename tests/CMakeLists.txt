# Tests: unit (framework math and core), integration (whole graphs through the real loader and
# executor, the CLI, invalid graph files), and plugins built only for tests (bad ABI etc.).
# Labels: 'unit' and 'integration' run by default; 'long' scenarios only with `ctest -L long`.
find_package(GTest REQUIRED)
include(GoogleTest)

add_subdirectory(plugins)

file(GLOB OSPREY_UNIT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cpp)
# Tests that replace the global operator new (allocation counting) get an executable each.
list(FILTER OSPREY_UNIT_TEST_SOURCES EXCLUDE REGEX "_allocation_test\\.cpp$")
add_executable(osprey_unit_tests ${OSPREY_UNIT_TEST_SOURCES})
target_link_libraries(osprey_unit_tests PRIVATE osprey_framework osprey_compile_options GTest::gtest_main
                      yaml-cpp urdfdom::urdfdom_model)
target_compile_definitions(osprey_unit_tests PRIVATE OSPREY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# osprey/testing/central_difference.hpp (header-only)
target_include_directories(osprey_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/framework/testing/include)
target_link_libraries(osprey_unit_tests PRIVATE CycloneDDS::ddsc)  # unit/dds_*_test.cpp
target_link_libraries(osprey_unit_tests PRIVATE osprey_px4_autopilot_control)  # unit/px4_autopilot_control_test.cpp
target_link_libraries(osprey_unit_tests PRIVATE spdlog::spdlog fmt::fmt)  # unit/text_log_test.cpp
target_link_libraries(osprey_unit_tests PRIVATE osprey_px4_behavior)  # unit/px4_behavior_test.cpp
gtest_discover_tests(osprey_unit_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# Each counts heap allocations with osprey::allocation_counter (every malloc, Eigen's included):
# not under the sanitizers, which own the allocator, nor where the counter is not built.
file(GLOB OSPREY_ALLOCATION_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_allocation_test.cpp)
if(OSPREY_SANITIZE OR NOT TARGET osprey_allocation_counter)
  set(OSPREY_ALLOCATION_TEST_SOURCES "")
endif()
foreach(source ${OSPREY_ALLOCATION_TEST_SOURCES})
  get_filename_component(stem ${source} NAME_WE)
  add_executable(osprey_${stem} ${source})
  target_include_directories(osprey_${stem} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_link_libraries(osprey_${stem} PRIVATE osprey_framework osprey_allocation_counter osprey_compile_options
                        GTest::gtest_main)
  target_compile_definitions(osprey_${stem} PRIVATE OSPREY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             OSPREY_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(osprey_${stem} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
endforeach()
if(TARGET osprey_px4_behavior_allocation_test)
  target_link_libraries(osprey_px4_behavior_allocation_test PRIVATE osprey_px4_behavior)
endif()
if(TARGET osprey_px4_autopilot_allocation_test)
  target_link_libraries(osprey_px4_autopilot_allocation_test PRIVATE osprey_px4_autopilot_control)
endif()
# The controller's inertial descent, a plugin-internal class: its source is compiled in.
if(TARGET osprey_inertial_descent_allocation_test)
  target_sources(osprey_inertial_descent_allocation_test
                 PRIVATE ${PROJECT_SOURCE_DIR}/plugins/feedback_linearization/inertial_descent.cpp)
endif()

file(GLOB OSPREY_INTEGRATION_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/integration/*_test.cpp)
# Vision tests (OpenCV) get their own executable, osprey_vision_tests, below.
list(FILTER OSPREY_INTEGRATION_TEST_SOURCES EXCLUDE REGEX "/(vision|led_markers)_[^/]*_test\\.cpp$")
# The multi-process missions (dds_mission_*) run in real time: their own executable, run serially.
list(FILTER OSPREY_INTEGRATION_TEST_SOURCES EXCLUDE REGEX "/dds_mission_[^/]*_test\\.cpp$")
# The PX4 emulator's software-in-the-loop runs in real time: its own executable, run serially.
list(FILTER OSPREY_INTEGRATION_TEST_SOURCES EXCLUDE REGEX "/px4_emulator_[^/]*_test\\.cpp$")
list(FILTER OSPREY_INTEGRATION_TEST_SOURCES EXCLUDE REGEX "/px4_driver_emulator_test\\.cpp$")
add_executable(osprey_integration_tests ${OSPREY_INTEGRATION_TEST_SOURCES})
target_link_libraries(osprey_integration_tests PRIVATE osprey_framework osprey_compile_options GTest::gtest_main
                      nlohmann_json::nlohmann_json)
target_compile_definitions(osprey_integration_tests PRIVATE
  OSPREY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  OSPREY_BINARY_DIR="${PROJECT_BINARY_DIR}"
  OSPREY_CLI="$<TARGET_FILE:osprey>"
  OSPREY_TEST_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/plugins")
target_include_directories(osprey_integration_tests PRIVATE ${PROJECT_SOURCE_DIR}/framework/testing/include)
add_dependencies(osprey_integration_tests osprey osprey_test_plugins osprey_plugin_camera_synthetic osprey_plugin_led_markers
                 osprey_plugin_px4)
target_link_libraries(osprey_integration_tests PRIVATE CycloneDDS::ddsc)  # integration/dds_*_test.cpp
add_dependencies(osprey_integration_tests osprey_plugin_dynamixel osprey_plugin_dynamixel_emulator osprey_plugin_sim_mujoco)  # integration/dynamixel_*
add_dependencies(osprey_integration_tests osprey_plugin_natnet osprey_plugin_natnet_emulator)  # integration/natnet_*
gtest_discover_tests(osprey_integration_tests PROPERTIES LABELS integration DISCOVERY_TIMEOUT 60
                     ENVIRONMENT "OSPREY_PLUGIN_PATH=${OSPREY_PLUGIN_OUTPUT_DIRECTORY}")

# A user-space lossy link between two namespaces (TUN devices), for kernels without sch_netem.
add_executable(osprey_link_emulator ${CMAKE_CURRENT_SOURCE_DIR}/tools/link_emulator.cpp)
target_link_libraries(osprey_link_emulator PRIVATE osprey_compile_options)

# The PX4 emulator (plugins/px4_emulator) behind the MuJoCo plant in real time, against a scripted
# MAVLink peer over UDP on 127.0.0.1, and against the px4 driver (issue 14); serial, so that the
# real-time graph gets the CPUs.
add_executable(osprey_px4_emulator_tests ${CMAKE_CURRENT_SOURCE_DIR}/integration/px4_emulator_sitl_test.cpp
               ${CMAKE_CURRENT_SOURCE_DIR}/integration/px4_driver_emulator_test.cpp)
target_link_libraries(osprey_px4_emulator_tests PRIVATE osprey_framework osprey_compile_options GTest::gtest_main)
target_compile_definitions(osprey_px4_emulator_tests PRIVATE OSPREY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           OSPREY_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(osprey_px4_emulator_tests osprey_plugin_px4_emulator osprey_plugin_sim_mujoco osprey_plugin_px4)
gtest_discover_tests(osprey_px4_emulator_tests PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 120
                     DISCOVERY_TIMEOUT 60)

# The split pick-and-place over DDS (issue 6): two or three `osprey run --process` children in real
# time, 15-40 s each; serial, so that the real-time processes get the CPUs.
file(GLOB OSPREY_DDS_MISSION_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/integration/dds_mission_*_test.cpp)
add_executable(osprey_dds_mission_tests ${OSPREY_DDS_MISSION_TEST_SOURCES})
target_link_libraries(osprey_dds_mission_tests PRIVATE osprey_compile_options GTest::gtest_main nlohmann_json::nlohmann_json)
# The secured mission's intruders (tests/dds/intruder.hpp) are DDS participants of the test itself.
target_link_libraries(osprey_dds_mission_tests PRIVATE osprey_framework CycloneDDS::ddsc)
target_compile_definitions(osprey_dds_mission_tests PRIVATE OSPREY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           OSPREY_CLI="$<TARGET_FILE:osprey>" OSPREY_LINK_EMULATOR="$<TARGET_FILE:osprey_link_emulator>"
                           $<$<BOOL:${OSPREY_SANITIZE}>:OSPREY_SANITIZE_BUILD>)
target_include_directories(osprey_dds_mission_tests PRIVATE ${PROJECT_SOURCE_DIR}/framework/include ${PROJECT_SOURCE_DIR}/interfaces/include)
add_dependencies(osprey_dds_mission_tests osprey osprey_link_emulator osprey_plugin_link_failsafe osprey_plugin_nmpc osprey_plugin_pick_and_place
                 osprey_plugin_px4 osprey_plugin_px4_emulator osprey_plugin_feedback_linearization osprey_plugin_mocap_ekf osprey_plugin_joint_pid
                 osprey_plugin_sim_mujoco)
gtest_discover_tests(osprey_dds_mission_tests PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 120 DISCOVERY_TIMEOUT 60
                     ENVIRONMENT "OSPREY_PLUGIN_PATH=${OSPREY_PLUGIN_OUTPUT_DIRECTORY}")

# The solver conformance suite (osprey::solver_conformance) against the built-in solvers.
if(TARGET osprey_solver_conformance)
  add_executable(osprey_solver_conformance_tests ${CMAKE_CURRENT_SOURCE_DIR}/conformance/builtin_solvers_test.cpp)
  target_link_libraries(osprey_solver_conformance_tests PRIVATE osprey_solver_conformance osprey_compile_options
                        GTest::gtest_main)
  if(TARGET osprey_allocation_counter)
    target_link_libraries(osprey_solver_conformance_tests PRIVATE osprey_allocation_counter)
    target_compile_definitions(osprey_solver_conformance_tests PRIVATE OSPREY_COUNT_ALLOCATIONS)
  endif()
  add_dependencies(osprey_solver_conformance_tests osprey_plugin_stagewise_newton osprey_plugin_gauss_newton)
  gtest_discover_tests(osprey_solver_conformance_tests PROPERTIES LABELS integration DISCOVERY_TIMEOUT 60)
  # A solver that would fail the flagship graph fails the suite's NMPC checks first, in plain words.
  add_executable(osprey_solver_conformance_open_loop ${CMAKE_CURRENT_SOURCE_DIR}/conformance/open_loop_start_test.cpp)
  target_link_libraries(osprey_solver_conformance_open_loop PRIVATE osprey_solver_conformance osprey_compile_options
                        GTest::gtest_main)
  add_dependencies(osprey_solver_conformance_open_loop osprey_plugin_stagewise_newton)
  add_test(NAME conformance.open_loop_start_fails
           COMMAND osprey_solver_conformance_open_loop --gtest_filter=*OpenLoopUnstable*:*Replans*:*GoalChange*)
  set_tests_properties(conformance.open_loop_start_fails PROPERTIES LABELS integration
    PASS_REGULAR_EXPRESSION "OpenLoopUnstableStartIsStabilized \\(stagewise_newton\\): Failure\nexpected status 'converged' or 'budget_exhausted' \\(a result an MPC can use\\), returned 'diverged'"
    FAIL_REGULAR_EXPRESSION "\\.cpp:[0-9]+;PASSED  \\] 3 tests")
endif()

# The dynamics-model conformance suite (osprey::dynamics_conformance) against the shipped models,
# counting allocations with osprey::allocation_counter (not built under the sanitizers).
if(TARGET osprey_dynamics_conformance)
  add_executable(osprey_dynamics_conformance_tests ${CMAKE_CURRENT_SOURCE_DIR}/conformance/builtin_models_test.cpp)
  if(TARGET osprey_allocation_counter)
    target_link_libraries(osprey_dynamics_conformance_tests PRIVATE osprey_allocation_counter)
    target_compile_definitions(osprey_dynamics_conformance_tests PRIVATE OSPREY_COUNT_ALLOCATIONS)
  endif()
  target_link_libraries(osprey_dynamics_conformance_tests PRIVATE osprey_dynamics_conformance osprey_compile_options
                        GTest::gtest_main)
  add_dependencies(osprey_dynamics_conformance_tests osprey_plugin_quadrotor_arm osprey_plugin_mock_dynamics)
  gtest_discover_tests(osprey_dynamics_conformance_tests PROPERTIES LABELS integration DISCOVERY_TIMEOUT 60)
endif()

# Invalid input, one folder per format under invalid/ (graphs, problems, models, markers, cameras,
# scenarios): every file must make the `osprey` command for its format exit with code 2 and a
# message containing each of its "# expect: <fragment>" lines (invalid/check_invalid.cmake).
foreach(format graphs problems models markers cameras scenarios)
  file(GLOB fixtures CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/invalid/${format}/*.yaml)
  foreach(fixture ${fixtures})
    get_filename_component(stem ${fixture} NAME_WE)
    add_test(NAME invalid.${format}.${stem}
             COMMAND ${CMAKE_COMMAND} -DOSPREY=$<TARGET_FILE:osprey> -DFORMAT=${format} -DFIXTURE=${fixture}
                     -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DPLUGINS=${OSPREY_PLUGIN_OUTPUT_DIRECTORY}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/invalid/check_invalid.cmake)
    set_tests_properties(invalid.${format}.${stem} PROPERTIES LABELS integration)
  endforeach()
endforeach()

# The installed SDK builds and runs a third-party plugin (examples/third_party_plugin/).
add_test(NAME sdk.third_party_plugin
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DEXAMPLE=${PROJECT_SOURCE_DIR}/examples/third_party_plugin -DWORK=${CMAKE_CURRENT_BINARY_DIR}/sdk_work
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/sdk_third_party.cmake)
set_tests_properties(sdk.third_party_plugin PROPERTIES LABELS integration TIMEOUT 600)

# The installed SDK builds a third-party solver (examples/third_party_solver/) that passes the
# solver conformance suite, and the installed host solves problems with it (~30 s).
if(TARGET osprey_solver_conformance)
  add_test(NAME sdk.third_party_solver
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DEXAMPLE=${PROJECT_SOURCE_DIR}/examples/third_party_solver
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/sdk_solver_work -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
                   "-DEXAMPLE_CXX_FLAGS=$<$<BOOL:${OSPREY_SANITIZE}>:-fsanitize=address,undefined -fno-omit-frame-pointer>"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/sdk_third_party_solver.cmake)
  set_tests_properties(sdk.third_party_solver PROPERTIES LABELS integration TIMEOUT 600)
endif()

# The installed SDK builds a third-party dynamics model (examples/third_party_model/) that passes the
# dynamics-model conformance suite, allocations counted (so not under the sanitizers).
if(TARGET osprey_dynamics_conformance AND TARGET osprey_allocation_counter)
  add_test(NAME sdk.third_party_model
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DEXAMPLE=${PROJECT_SOURCE_DIR}/examples/third_party_model
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/sdk_model_work -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/sdk_third_party_model.cmake)
  set_tests_properties(sdk.third_party_model PROPERTIES LABELS integration TIMEOUT 600)
endif()

# Vision (issue 7): led_markers, the cameras and `osprey vision` on synthetic images rendered by
# osprey::vision (framework/vision).
file(GLOB OSPREY_VISION_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/integration/vision_*_test.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/integration/led_markers_*_test.cpp)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
add_executable(osprey_vision_tests ${OSPREY_VISION_TEST_SOURCES})
target_link_libraries(osprey_vision_tests PRIVATE osprey_vision osprey_framework osprey_compile_options
                      GTest::gtest_main nlohmann_json::nlohmann_json opencv_imgcodecs)
target_compile_definitions(osprey_vision_tests PRIVATE
  OSPREY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  OSPREY_BINARY_DIR="${PROJECT_BINARY_DIR}"
  OSPREY_CLI="$<TARGET_FILE:osprey>")
add_dependencies(osprey_vision_tests osprey osprey_plugin_led_markers osprey_plugin_camera_synthetic
                 osprey_plugin_camera_folder osprey_plugin_camera_v4l2)
gtest_discover_tests(osprey_vision_tests PROPERTIES LABELS integration DISCOVERY_TIMEOUT 60
                     ENVIRONMENT "OSPREY_PLUGIN_PATH=${OSPREY_PLUGIN_OUTPUT_DIRECTORY}")

# The fuzz targets' regression inputs and seed corpora through the Release parsers (fuzz/README.md).
add_executable(osprey_fuzz_regression_tests ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_regressions/fuzz_regressions_test.cpp)
target_include_directories(osprey_fuzz_regression_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(osprey_fuzz_regression_tests PRIVATE osprey_fuzz_targets osprey_compile_options GTest::gtest_main)
target_compile_definitions(osprey_fuzz_regression_tests PRIVATE OSPREY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(osprey_fuzz_regression_tests osprey_plugin_quadrotor_arm osprey_plugin_camera_folder)
gtest_discover_tests(osprey_fuzz_regression_tests PROPERTIES LABELS integration DISCOVERY_TIMEOUT 60)

# The MAVLink codec against node-mavlink over UDP on 127.0.0.1 (peers/mavlink/README.md): Node.js
# and the peer's npm packages (scripts/osprey-dev deps); skips, saying so, when node is absent.
add_executable(osprey_mavlink_peer_tests ${CMAKE_CURRENT_SOURCE_DIR}/peers/mavlink/node_peer_test.cpp)
target_link_libraries(osprey_mavlink_peer_tests PRIVATE osprey_framework osprey_compile_options GTest::gtest_main
                      nlohmann_json::nlohmann_json)
target_compile_definitions(osprey_mavlink_peer_tests PRIVATE OSPREY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(osprey_mavlink_peer_tests PROPERTIES LABELS integration DISCOVERY_TIMEOUT 60)

# MCAP recordings read by @mcap/core (peers/mcap/README.md): Node.js and the peer's npm packages
# (scripts/osprey-dev deps); skips, saying so, when node is absent.
add_executable(osprey_mcap_peer_tests ${CMAKE_CURRENT_SOURCE_DIR}/peers/mcap/mcap_peer_test.cpp)
target_link_libraries(osprey_mcap_peer_tests PRIVATE osprey_framework osprey_compile_options GTest::gtest_main
                      nlohmann_json::nlohmann_json)
target_compile_definitions(osprey_mcap_peer_tests PRIVATE OSPREY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           OSPREY_BINARY_DIR="${PROJECT_BINARY_DIR}" OSPREY_CLI="$<TARGET_FILE:osprey>")
add_dependencies(osprey_mcap_peer_tests osprey osprey_test_plugins)
gtest_discover_tests(osprey_mcap_peer_tests PROPERTIES LABELS integration DISCOVERY_TIMEOUT 60
                     ENVIRONMENT "OSPREY_PLUGIN_PATH=${OSPREY_PLUGIN_OUTPUT_DIRECTORY}")

# The Dynamixel codec and serial transport against a fake servo chain in Python on a pseudo-terminal
# (peers/dynamixel/README.md); the standard library only; skips, saying so, without python3.
add_executable(osprey_dynamixel_peer_tests ${CMAKE_CURRENT_SOURCE_DIR}/peers/dynamixel/python_peer_test.cpp)
target_link_libraries(osprey_dynamixel_peer_tests PRIVATE osprey_framework osprey_compile_options GTest::gtest_main)
target_compile_definitions(osprey_dynamixel_peer_tests PRIVATE OSPREY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(osprey_dynamixel_peer_tests PROPERTIES LABELS integration DISCOVERY_TIMEOUT 60)

# The NatNet codec against an independent NatNet server in Python on 127.0.0.1
# (peers/natnet/README.md); the standard library only; skips, saying so, without python3.
add_executable(osprey_natnet_peer_tests ${CMAKE_CURRENT_SOURCE_DIR}/peers/natnet/python_peer_test.cpp)
target_link_libraries(osprey_natnet_peer_tests PRIVATE osprey_framework osprey_compile_options GTest::gtest_main)
target_compile_definitions(osprey_natnet_peer_tests PRIVATE OSPREY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(osprey_natnet_peer_tests PROPERTIES LABELS integration DISCOVERY_TIMEOUT 60)
