# DDS network config of the vehicle ('air') in a two-host deployment (docs/dds.md):
#   osprey run GRAPH --process air --dds-config configs/dds/two_host_air.yaml
# The vehicle's interface and the ground station's address, both in 198.18.0.0/15 (the range
# reserved for network tests, RFC 2544): replace them with the real hosts' addresses. Multicast
# stays off; discovery goes by unicast to the listed peers only.
osprey_dds: 1
interfaces: [198.18.0.1]
# The other host, and this host's own address: osprey mission resume / topics / echo on this host
# reach the process running here only through it.
peers: [198.18.0.2, 198.18.0.1]
allow_multicast: false
max_auto_participant_index: 32
