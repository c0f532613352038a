# px4_emulator: the PX4 autopilot emulator. Its control core (attitude and rate loops, mixer) is a
# library of its own, tested on the rigid-body model (tests/unit/px4_autopilot_control_test.cpp);
# the plugin around it (MAVLink codec, transport, plant) comes with the codec.
add_library(osprey_px4_autopilot_control STATIC autopilot_control.cpp)
set_target_properties(osprey_px4_autopilot_control PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                      VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(osprey_px4_autopilot_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(osprey_px4_autopilot_control PUBLIC osprey_framework PRIVATE osprey_compile_options)

# The PX4 behaviour (modes, arming, offboard rules, failsafe, commands, telemetry) and the
# position controller of the modes it flies itself: sans I/O, tested with explicit time
# (tests/unit/px4_behavior_test.cpp).
add_library(osprey_px4_behavior STATIC px4_behavior.cpp position_control.cpp)
set_target_properties(osprey_px4_behavior PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                      VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(osprey_px4_behavior PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(osprey_px4_behavior PUBLIC osprey_px4_autopilot_control osprey_framework PRIVATE osprey_compile_options)

# The plugin: the behaviour and the control core between the MuJoCo plant's ports and MAVLink over UDP.
osprey_add_plugin(px4_emulator SOURCES px4_emulator.cpp LIBRARIES osprey_px4_behavior)
