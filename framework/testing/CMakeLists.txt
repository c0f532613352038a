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

# osprey::allocation_counter: a counting global operator new compiled into the test executable
# that links it (an interface source), which turns the suite's IterationsDoNotAllocate on. Not
# for sanitized builds (AddressSanitizer owns operator new).
add_library(osprey_allocation_counter INTERFACE)
add_library(osprey::allocation_counter ALIAS osprey_allocation_counter)
set_target_properties(osprey_allocation_counter PROPERTIES EXPORT_NAME allocation_counter)
target_sources(osprey_allocation_counter INTERFACE
  "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src/allocation_counter.cpp>"
  "$<INSTALL_INTERFACE:$<INSTALL_PREFIX>/${CMAKE_INSTALL_DATADIR}/osprey/testing/allocation_counter.cpp>")
target_link_libraries(osprey_allocation_counter INTERFACE osprey_solver_conformance)
install(FILES src/allocation_counter.cpp DESTINATION ${CMAKE_INSTALL_DATADIR}/osprey/testing)

install(TARGETS osprey_solver_conformance osprey_allocation_counter EXPORT ospreySolverConformanceTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT ospreySolverConformanceTargets NAMESPACE osprey:: DESTINATION ${OSPREY_INSTALL_CMAKEDIR})
