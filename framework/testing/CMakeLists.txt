# osprey::solver_conformance — the solver conformance suite (GoogleTest), part of the SDK:
# third-party solver projects link it into their own test executables (docs/solvers.md).
# A static library: GoogleTest's registry must exist once per test executable, and Debian ships
# GoogleTest as static libraries only. The suite finds the SDK's plugins (mock_dynamics,
# quadrotor_arm) and configs (models/, problems/) through the compile definitions below, which
# the installed package rewrites to its (relocatable) prefix.
file(GLOB OSPREY_SOLVER_CONFORMANCE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/solver_conformance*.cpp)
add_library(osprey_solver_conformance STATIC ${OSPREY_SOLVER_CONFORMANCE_SOURCES} src/reference.cpp)
add_library(osprey::solver_conformance ALIAS osprey_solver_conformance)
set_target_properties(osprey_solver_conformance PROPERTIES EXPORT_NAME solver_conformance
                      OUTPUT_NAME osprey_solver_conformance POSITION_INDEPENDENT_CODE ON)
target_include_directories(osprey_solver_conformance
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(osprey_solver_conformance PUBLIC osprey_framework GTest::gtest
                      PRIVATE $<BUILD_INTERFACE:osprey_compile_options>)
target_compile_definitions(osprey_solver_conformance INTERFACE
  "$<BUILD_INTERFACE:OSPREY_SOLVER_CONFORMANCE_PLUGIN_DIR=\"${OSPREY_PLUGIN_OUTPUT_DIRECTORY}\">"
  "$<BUILD_INTERFACE:OSPREY_SOLVER_CONFORMANCE_CONFIG_DIR=\"${PROJECT_SOURCE_DIR}/configs\">"
  "$<INSTALL_INTERFACE:OSPREY_SOLVER_CONFORMANCE_PLUGIN_DIR=\"$<INSTALL_PREFIX>/${OSPREY_INSTALL_PLUGINDIR}\">"
  "$<INSTALL_INTERFACE:OSPREY_SOLVER_CONFORMANCE_CONFIG_DIR=\"$<INSTALL_PREFIX>/${CMAKE_INSTALL_DATADIR}/osprey/configs\">")
# A sanitized build installs an instrumented static library: whoever links it needs the runtime.
if(OSPREY_SANITIZE)
  target_link_options(osprey_solver_conformance INTERFACE -fsanitize=address,undefined)
endif()
# The suite loads plugins: make sure the ones it uses are built with it.
add_dependencies(osprey_solver_conformance osprey_plugin_mock_dynamics osprey_plugin_quadrotor_arm)

install(TARGETS osprey_solver_conformance EXPORT ospreySolverConformanceTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT ospreySolverConformanceTargets NAMESPACE osprey:: DESTINATION ${OSPREY_INSTALL_CMAKEDIR})

# osprey::dynamics_conformance — the dynamics-model conformance suite (GoogleTest), part of the
# SDK beside the solver one (docs/dynamics_models.md), with the header-only central-difference
# helper (osprey/testing/central_difference.hpp, installed with the headers above). The suite
# loads the model under test by name, from the SDK's plugin folder among others.
add_library(osprey_dynamics_conformance STATIC src/dynamics_conformance.cpp)
add_library(osprey::dynamics_conformance ALIAS osprey_dynamics_conformance)
set_target_properties(osprey_dynamics_conformance PROPERTIES EXPORT_NAME dynamics_conformance
                      OUTPUT_NAME osprey_dynamics_conformance POSITION_INDEPENDENT_CODE ON)
target_include_directories(osprey_dynamics_conformance
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(osprey_dynamics_conformance PUBLIC osprey_framework GTest::gtest
                      PRIVATE $<BUILD_INTERFACE:osprey_compile_options>)
target_compile_definitions(osprey_dynamics_conformance INTERFACE
  "$<BUILD_INTERFACE:OSPREY_DYNAMICS_CONFORMANCE_PLUGIN_DIR=\"${OSPREY_PLUGIN_OUTPUT_DIRECTORY}\">"
  "$<BUILD_INTERFACE:OSPREY_DYNAMICS_CONFORMANCE_CONFIG_DIR=\"${PROJECT_SOURCE_DIR}/configs\">"
  "$<INSTALL_INTERFACE:OSPREY_DYNAMICS_CONFORMANCE_PLUGIN_DIR=\"$<INSTALL_PREFIX>/${OSPREY_INSTALL_PLUGINDIR}\">"
  "$<INSTALL_INTERFACE:OSPREY_DYNAMICS_CONFORMANCE_CONFIG_DIR=\"$<INSTALL_PREFIX>/${CMAKE_INSTALL_DATADIR}/osprey/configs\">")
if(OSPREY_SANITIZE)
  target_link_options(osprey_dynamics_conformance INTERFACE -fsanitize=address,undefined)
endif()
# osprey::allocation_counter: counts the process's heap allocations (malloc and the like, over
# glibc's), for the suites' allocation checks. Linked into test executables only; not built under
# the sanitizers, which own the allocator.
set(OSPREY_ALLOCATION_COUNTER_TARGETS "")
if(NOT OSPREY_SANITIZE AND CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_library(osprey_allocation_counter STATIC src/allocation_counter.cpp)
  add_library(osprey::allocation_counter ALIAS osprey_allocation_counter)
  set_target_properties(osprey_allocation_counter PROPERTIES EXPORT_NAME allocation_counter
                        OUTPUT_NAME osprey_allocation_counter POSITION_INDEPENDENT_CODE ON)
  target_include_directories(osprey_allocation_counter
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(osprey_allocation_counter PRIVATE $<BUILD_INTERFACE:osprey_compile_options>)
  set(OSPREY_ALLOCATION_COUNTER_TARGETS osprey_allocation_counter)
endif()
install(TARGETS osprey_dynamics_conformance ${OSPREY_ALLOCATION_COUNTER_TARGETS} EXPORT ospreyDynamicsConformanceTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT ospreyDynamicsConformanceTargets NAMESPACE osprey:: DESTINATION ${OSPREY_INSTALL_CMAKEDIR})
