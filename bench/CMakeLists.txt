# osprey_bench: Google Benchmark executable, one source file per area (bench_core.cpp: graph
# loading, port delivery, executor overhead; later dynamics, solvers, DDS), globbed below.
# Built into build/bin/osprey_bench. Benchmark-only plugins go to build/bench/plugins/ and are
# never installed. See bench/README.md.
find_package(benchmark REQUIRED)

# ---- Plugins that exist only for the benchmarks (bench/plugins/<name>.cpp). ----
set(OSPREY_BENCH_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/plugins)
set(OSPREY_PLUGIN_OUTPUT_DIRECTORY ${OSPREY_BENCH_PLUGIN_DIR})
unset(OSPREY_INSTALL_PLUGINDIR)  # directory scope only: bench plugins are not installed
file(GLOB OSPREY_BENCH_PLUGIN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/plugins/*.cpp)
set(OSPREY_BENCH_PLUGIN_TARGETS)
foreach(source ${OSPREY_BENCH_PLUGIN_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  osprey_add_plugin(${name} SOURCES ${source})
  list(APPEND OSPREY_BENCH_PLUGIN_TARGETS osprey_plugin_${name})
endforeach()

# ---- The executable. ----
file(GLOB OSPREY_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(osprey_bench ${OSPREY_BENCH_SOURCES})
target_link_libraries(osprey_bench PRIVATE osprey_framework osprey_compile_options benchmark::benchmark_main)
# Fallback only; the benchmark finds its plugins relative to its own location first
# (<exe dir>/../bench/plugins), so it runs from any working directory.
target_compile_definitions(osprey_bench PRIVATE OSPREY_BENCH_PLUGIN_DIR="${OSPREY_BENCH_PLUGIN_DIR}")
target_compile_definitions(osprey_bench PRIVATE OSPREY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The graphs it runs use the in-tree mock plugins and the bench plugins: build them with it.
add_dependencies(osprey_bench ${OSPREY_BENCH_PLUGIN_TARGETS} osprey_plugin_mock_source osprey_plugin_mock_sink)
# bench_vision.cpp: renders frames with osprey::vision and loads the led_markers plugin.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d)
target_link_libraries(osprey_bench PRIVATE osprey_vision)
add_dependencies(osprey_bench osprey_plugin_led_markers)
# bench_dds.cpp: the Cyclone C API, the `osprey dds-echo` far end, and ddsperf for reference.
target_link_libraries(osprey_bench PRIVATE CycloneDDS::ddsc)
target_link_libraries(osprey_bench PRIVATE osprey_dynamixel_servo_chain)  # bench_dynamixel.cpp: the emulator's servo chain
target_compile_definitions(osprey_bench PRIVATE OSPREY_CLI="$<TARGET_FILE:osprey>")
add_dependencies(osprey_bench osprey)
