# led_markers: the LED-marker vision plugin. osprey_led_model: the marker-set file format and the
# forward model (LEDs -> image) that camera_synthetic, the tests and the benchmark share; a static
# library, not plugin code: no plugin loads another (docs/vision.md).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d)
add_library(osprey_led_model STATIC model/marker_set.cpp model/led_renderer.cpp)
target_include_directories(osprey_led_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/model)
target_include_directories(osprey_led_model SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(osprey_led_model PUBLIC osprey_framework opencv_core opencv_imgproc opencv_calib3d
                      PRIVATE osprey_compile_options)
set_target_properties(osprey_led_model PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                      VISIBILITY_INLINES_HIDDEN ON)

osprey_add_plugin(led_markers SOURCES led_markers.cpp blob_detector.cpp pattern_pose.cpp pose_tracker.cpp
                  LIBRARIES osprey_led_model)
