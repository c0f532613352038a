# camera_folder: replays recorded frames from a folder, with their timestamps.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)
osprey_add_plugin(camera_folder SOURCES camera_folder.cpp LIBRARIES opencv_core opencv_imgcodecs)
target_include_directories(osprey_plugin_camera_folder SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
