# camera_v4l2: a real camera through OpenCV's VideoCapture (V4L2 backend).
find_package(OpenCV 4 REQUIRED COMPONENTS core videoio imgproc)
osprey_add_plugin(camera_v4l2 SOURCES camera_v4l2.cpp LIBRARIES opencv_core opencv_videoio opencv_imgproc)
target_include_directories(osprey_plugin_camera_v4l2 SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
