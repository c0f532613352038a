cmake_minimum_required(VERSION 3.22)
project(osprey VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Aerial manipulation with NMPC on full multibody dynamics")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(OSPREY_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(OSPREY_BUILD_TESTS "Build the test suite" ON)
option(OSPREY_BUILD_BENCH "Build the benchmarks" ON)
option(OSPREY_WERROR "Treat warnings in project code as errors" ON)
option(OSPREY_FUZZ "Build the libFuzzer targets of fuzz/ (clang; everything with ASan and UBSan)" OFF)

find_program(OSPREY_CCACHE ccache)
if(OSPREY_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${OSPREY_CCACHE})
  set(CMAKE_C_COMPILER_LAUNCHER ${OSPREY_CCACHE})
endif()

include(GNUInstallDirs)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(OSPREY_PLUGIN_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/plugins)
set(OSPREY_INSTALL_PLUGINDIR ${CMAKE_INSTALL_LIBDIR}/osprey/plugins)
set(OSPREY_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/osprey)
# Installed binaries find the framework library next to them.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR};$ORIGIN/../..")

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
if(OSPREY_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "OSPREY_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  # The fuzz configuration is also a sanitizer build: its tests (what `osprey-dev sanitize unit`
  # and CI run) are configured as under OSPREY_SANITIZE (no allocation counter, sanitized SDK).
  set(OSPREY_SANITIZE ON)
endif()
include(OspreyCompileOptions)
if(OSPREY_FUZZ)
  # Every object (framework, plugins, generated DDS types) gets the coverage instrumentation and the
  # sanitizers; only the fuzz executables link libFuzzer itself (fuzz/CMakeLists.txt).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED COMPONENTS filesystem)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(urdfdom REQUIRED)
# TinyXML, urdfdom's own XML parser: the loader checks with it that the joints make a tree before
# urdfdom links them (framework/src/multibody/urdf_text.hpp).
find_package(PkgConfig REQUIRED)
pkg_check_modules(TINYXML REQUIRED IMPORTED_TARGET tinyxml)
find_package(nlohmann_json 3 REQUIRED)

add_subdirectory(interfaces)
add_subdirectory(framework)
include(cmake/OspreyPlugin.cmake)
add_subdirectory(plugins)
add_subdirectory(fuzz)

if(OSPREY_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(OSPREY_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# ---- Installed SDK: find_package(osprey) gives osprey::interfaces and osprey::framework. ----
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/ospreyConfig.cmake.in
  ${PROJECT_BINARY_DIR}/ospreyConfig.cmake INSTALL_DESTINATION ${OSPREY_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/ospreyConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/ospreyConfig.cmake ${PROJECT_BINARY_DIR}/ospreyConfigVersion.cmake
        cmake/OspreyPlugin.cmake DESTINATION ${OSPREY_INSTALL_CMAKEDIR})
install(EXPORT ospreyTargets NAMESPACE osprey:: DESTINATION ${OSPREY_INSTALL_CMAKEDIR})
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/osprey/configs)
# The docs and the out-of-tree examples go with the SDK (docs/sdk.md).
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)
install(DIRECTORY examples/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
