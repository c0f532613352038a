# osprey::framework — the host (loader, graph, executor, recorder, logging) and the math every
# plugin shares (geometry, multibody). A shared library, so the host and all plugins use one copy.
file(GLOB OSPREY_FRAMEWORK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/core/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/geometry/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/multibody/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/ocp/*.cpp)
add_library(osprey_framework SHARED ${OSPREY_FRAMEWORK_SOURCES})
add_library(osprey::framework ALIAS osprey_framework)
set_target_properties(osprey_framework PROPERTIES EXPORT_NAME framework OUTPUT_NAME osprey_framework
                      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(osprey_framework PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(osprey_framework
  PUBLIC osprey::interfaces
  PRIVATE osprey_compile_options yaml-cpp spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json
          Boost::filesystem urdfdom::urdfdom_model ${CMAKE_DL_LIBS} Threads::Threads)
target_compile_definitions(osprey_framework PRIVATE
  OSPREY_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_PREFIX}/${OSPREY_INSTALL_PLUGINDIR}")
install(TARGETS osprey_framework EXPORT ospreyTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# The CLI. One file per command family in cli/.
file(GLOB OSPREY_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(osprey ${OSPREY_CLI_SOURCES})
target_link_libraries(osprey PRIVATE osprey_framework osprey_compile_options CLI11::CLI11 nlohmann_json::nlohmann_json
                      spdlog::spdlog fmt::fmt)
install(TARGETS osprey RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The solver conformance suite (osprey::solver_conformance), built where GoogleTest is available.
option(OSPREY_BUILD_SOLVER_CONFORMANCE "Build and install the solver conformance suite (needs GoogleTest)" ON)
if(OSPREY_BUILD_SOLVER_CONFORMANCE)
  find_package(GTest)
  if(GTest_FOUND)
    add_subdirectory(testing)
  else()
    message(STATUS "GoogleTest not found: the solver conformance suite is not built")
  endif()
endif()
