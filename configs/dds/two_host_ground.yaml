# DDS network config of the ground station ('ground') in a two-host deployment (docs/dds.md); the
# counterpart of two_host_air.yaml.
osprey_dds: 1
interfaces: [198.18.0.2]
# The other host, and this host's own address: osprey mission resume / topics / echo on this host
# reach the process running here only through it.
peers: [198.18.0.1, 198.18.0.2]
allow_multicast: false
max_auto_participant_index: 32
