# natnet: the OptiTrack / Motive NatNet motion-capture driver (README.md). The protocol and the
# connection are the framework's osprey::natnet codec and Client (shared with `osprey natnet
# listen` and the emulator); this folder is the graph node around them.
osprey_add_plugin(natnet SOURCES natnet.cpp)
