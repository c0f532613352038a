osprey_add_plugin(nmpc SOURCES nmpc.cpp)
