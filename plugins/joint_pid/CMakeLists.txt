osprey_add_plugin(joint_pid SOURCES joint_pid.cpp)
