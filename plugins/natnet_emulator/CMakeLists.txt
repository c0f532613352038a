# natnet_emulator: a NatNet server (Motive's unicast side) on 127.0.0.1 streaming the plant's rigid
# bodies, for software-in-the-loop (README.md). The codec is the framework's osprey::natnet.
osprey_add_plugin(natnet_emulator SOURCES natnet_emulator.cpp)
