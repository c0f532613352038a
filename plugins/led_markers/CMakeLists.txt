# led_markers: the LED-marker vision plugin. The marker-set format and the forward model it shares
# with camera_synthetic are osprey::vision (framework/vision): no plugin builds against another.
osprey_add_plugin(led_markers SOURCES led_markers.cpp blob_detector.cpp pattern_pose.cpp pose_tracker.cpp
                  LIBRARIES osprey_vision)
