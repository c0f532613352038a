osprey_add_plugin(mocap_ekf SOURCES mocap_ekf.cpp error_state_ekf.cpp)
