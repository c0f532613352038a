# dynamixel: the Dynamixel XM430 servo bus driver (README.md). The protocol is the framework's
# osprey::dynamixel codec and Bus (shared with `osprey servos` and the emulator); this folder is the
# graph node around it.
osprey_add_plugin(dynamixel SOURCES dynamixel.cpp)
