# px4_emulator: the PX4 autopilot emulator. Its control core (attitude and rate loops, mixer) is a
# library of its own, tested on the rigid-body model (tests/unit/px4_autopilot_control_test.cpp);
# the plugin around it (MAVLink codec, transport, plant) comes with the codec.
add_library(osprey_px4_autopilot_control STATIC autopilot_control.cpp)
set_target_properties(osprey_px4_autopilot_control PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                      VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(osprey_px4_autopilot_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(osprey_px4_autopilot_control PUBLIC osprey_framework PRIVATE osprey_compile_options)
