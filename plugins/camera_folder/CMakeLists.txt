# camera_folder: replays recorded frames from a folder, with their timestamps. The reading of its
# input (recorded_frames.*) is a library of its own, which the fuzz target fuzz/targets/camera_folder.cpp
# and the regression test link too.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)
add_library(osprey_camera_folder_frames STATIC recorded_frames.cpp)
set_target_properties(osprey_camera_folder_frames PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                      VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(osprey_camera_folder_frames PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(osprey_camera_folder_frames SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(osprey_camera_folder_frames PUBLIC osprey_framework opencv_core opencv_imgcodecs
                      PRIVATE osprey_compile_options)
osprey_add_plugin(camera_folder SOURCES camera_folder.cpp LIBRARIES osprey_camera_folder_frames)
