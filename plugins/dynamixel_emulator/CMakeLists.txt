# dynamixel_emulator: a chain of XM430 servos on a pseudo-terminal for software-in-the-loop
# (README.md). The chain (control tables, instructions, profile, faults) is a library of its own,
# sans I/O, for the benchmark (bench/bench_dynamixel.cpp) and tests.
add_library(osprey_dynamixel_servo_chain STATIC servo_chain.cpp)
set_target_properties(osprey_dynamixel_servo_chain PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                      VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(osprey_dynamixel_servo_chain PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(osprey_dynamixel_servo_chain PUBLIC osprey_framework PRIVATE osprey_compile_options)

osprey_add_plugin(dynamixel_emulator SOURCES dynamixel_emulator.cpp LIBRARIES osprey_dynamixel_servo_chain)
