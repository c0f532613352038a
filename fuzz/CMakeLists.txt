# The fuzz targets (fuzz/README.md): one executable fuzz_NAME per targets/NAME.cpp, libFuzzer with
# AddressSanitizer and UBSan. Only in the fuzz configuration (-DOSPREY_FUZZ=ON, clang), where the
# top-level CMakeLists.txt compiles everything with -fsanitize=fuzzer-no-link,address,undefined.
# Every build with tests also compiles the same target files into the regression test
# (tests/fuzz_regressions/fuzz_regressions_test.cpp, through osprey_fuzz_targets below).

# What every target may link: the framework, the vision library (marker sets), OpenCV and Cyclone
# DDS, and the input readers of plugins that have their own (camera_folder).
set(OSPREY_FUZZ_LIBRARIES osprey_framework osprey_vision osprey_camera_folder_frames CycloneDDS::ddsc
    opencv_core opencv_imgcodecs)
file(GLOB OSPREY_FUZZ_TARGET_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/targets/*.cpp)

add_library(osprey_fuzz_support STATIC support/fuzz_target.cpp)
target_include_directories(osprey_fuzz_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(osprey_fuzz_support PUBLIC ${OSPREY_FUZZ_LIBRARIES} PRIVATE osprey_compile_options)
target_compile_definitions(osprey_fuzz_support PRIVATE OSPREY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(OSPREY_FUZZ)
  # `osprey_fuzz_all`: what `scripts/osprey-dev fuzz` builds: the targets, the framework, every
  # plugin (graph validation and problem files load them) and the seed tool. The configuration
  # also has the tests (scripts/osprey-dev sanitize unit builds osprey_unit_tests in it), so that
  # CI compiles the instrumented framework once for both.
  get_property(osprey_plugin_targets GLOBAL PROPERTY OSPREY_PLUGIN_TARGETS)
  add_custom_target(osprey_fuzz_all)
  add_dependencies(osprey_fuzz_all ${osprey_plugin_targets})
  foreach(source ${OSPREY_FUZZ_TARGET_SOURCES})
    get_filename_component(name ${source} NAME_WE)
    add_executable(fuzz_${name} ${source})
    target_compile_definitions(fuzz_${name} PRIVATE OSPREY_FUZZ_MAIN)
    target_link_libraries(fuzz_${name} PRIVATE osprey_fuzz_support osprey_compile_options)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(osprey_fuzz_all fuzz_${name})
  endforeach()
  add_executable(osprey_fuzz_seeds tools/fuzz_seeds.cpp)
  target_link_libraries(osprey_fuzz_seeds PRIVATE ${OSPREY_FUZZ_LIBRARIES} osprey_compile_options)
  add_dependencies(osprey_fuzz_all osprey_fuzz_seeds)
endif()
if(OSPREY_BUILD_TESTS)
  # The regression test's side (tests/fuzz_regressions/): every target's body, registered by name.
  add_library(osprey_fuzz_targets OBJECT ${OSPREY_FUZZ_TARGET_SOURCES})
  target_link_libraries(osprey_fuzz_targets PUBLIC osprey_fuzz_support PRIVATE osprey_compile_options)
endif()
