# osprey::vision — the LED model library: the marker-set file format and the forward model (LEDs ->
# image) that led_markers, camera_synthetic, the tests and the benchmark share (docs/vision.md).
# Its own target, so that OpenCV stays out of osprey::framework and its headers; a static library
# (PIC, linked into plugins), installed with the SDK as the component `vision`.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d)
add_library(osprey_vision STATIC src/marker_set.cpp src/led_renderer.cpp)
add_library(osprey::vision ALIAS osprey_vision)
set_target_properties(osprey_vision PROPERTIES EXPORT_NAME vision OUTPUT_NAME osprey_vision
                      POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(osprey_vision PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(osprey_vision SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(osprey_vision PUBLIC osprey_framework opencv_core opencv_imgproc opencv_calib3d
                      PRIVATE $<BUILD_INTERFACE:osprey_compile_options>)
install(TARGETS osprey_vision EXPORT ospreyVisionTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT ospreyVisionTargets NAMESPACE osprey:: DESTINATION ${OSPREY_INSTALL_CMAKEDIR})
