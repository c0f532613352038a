# osprey::framework — the host (loader, graph, executor, recorder, logging) and the math every
# plugin shares (geometry, multibody). A shared library, so the host and all plugins use one copy.
file(GLOB OSPREY_FRAMEWORK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/core/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/geometry/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/multibody/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/ocp/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/scenario/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/dds/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/mavlink/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/transport/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/dynamixel/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/mcap/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/natnet/*.cpp)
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
          Boost::filesystem urdfdom::urdfdom_model PkgConfig::TINYXML ${CMAKE_DL_LIBS} Threads::Threads)
# DDS transport (docs/dds.md): the Cyclone DDS C API, and the C types idlc generates from
# interfaces/idl/osprey/*.idl in a static library of their own (generated code is built with
# Cyclone's warning level, not the project's). Targets that include osprey/dds/ link
# CycloneDDS::ddsc themselves; the installed SDK does not depend on Cyclone.
find_package(CycloneDDS 0.10 REQUIRED)
set_target_properties(CycloneDDS::ddsc PROPERTIES IMPORTED_GLOBAL TRUE)
file(GLOB OSPREY_IDL_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/interfaces/idl/osprey/*.idl)
idlc_generate(TARGET osprey_idl_generated FILES ${OSPREY_IDL_FILES} BASE_DIR ${PROJECT_SOURCE_DIR}/interfaces
              DEFAULT_EXTENSIBILITY final)
add_library(osprey_dds_types STATIC)
target_link_libraries(osprey_dds_types PUBLIC CycloneDDS::ddsc PRIVATE osprey_idl_generated)
target_include_directories(osprey_dds_types PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(osprey_framework PRIVATE osprey_dds_types CycloneDDS::ddsc)
# DDS Security checks (src/dds/security_check.cpp, `osprey check`): OpenSSL's libcrypto, the
# library Cyclone's security plugins use too (Debian libssl-dev).
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)
target_link_libraries(osprey_framework PRIVATE OpenSSL::Crypto)
# MCAP recordings (src/mcap/): zlib's CRC-32, chunk compression with Debian's libzstd and liblz4.
find_package(ZLIB REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
target_link_libraries(osprey_framework PRIVATE ZLIB::ZLIB PkgConfig::ZSTD PkgConfig::LZ4)
# The plugin folder relative to the framework library itself (plugin_loader.cpp), installed and in
# the build tree: a host searches the plugins of the install it runs from, wherever that now is.
file(RELATIVE_PATH OSPREY_PLUGINDIR_FROM_LIBDIR /${CMAKE_INSTALL_LIBDIR} /${OSPREY_INSTALL_PLUGINDIR})
file(RELATIVE_PATH OSPREY_BUILD_PLUGINDIR_FROM_LIBDIR ${CMAKE_LIBRARY_OUTPUT_DIRECTORY} ${OSPREY_PLUGIN_OUTPUT_DIRECTORY})
target_compile_definitions(osprey_framework PRIVATE OSPREY_PLUGIN_DIR_FROM_LIBRARY="${OSPREY_PLUGINDIR_FROM_LIBDIR}"
                           OSPREY_BUILD_PLUGIN_DIR_FROM_LIBRARY="${OSPREY_BUILD_PLUGINDIR_FROM_LIBDIR}")
install(TARGETS osprey_framework EXPORT ospreyTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# The CLI. One file per command family in cli/.
file(GLOB OSPREY_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(osprey ${OSPREY_CLI_SOURCES})
target_link_libraries(osprey PRIVATE osprey_framework osprey_compile_options CLI11::CLI11 nlohmann_json::nlohmann_json
                      spdlog::spdlog fmt::fmt)
target_link_libraries(osprey PRIVATE CycloneDDS::ddsc)  # cli/dds_commands.cpp
# cli/vision_commands.cpp: images (OpenCV core + imgcodecs); only the CLI, not the framework library.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)
target_include_directories(osprey SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(osprey PRIVATE opencv_core opencv_imgcodecs)
install(TARGETS osprey RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The LED model library (osprey::vision): OpenCV, kept out of the framework library.
add_subdirectory(vision)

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
