# px4: the PX4 autopilot driver over MAVLink 2 (README.md). The protocol is the framework's
# osprey::mavlink::px4::Link (shared with `osprey px4`); this folder is the graph node around it.
osprey_add_plugin(px4 SOURCES px4.cpp)
