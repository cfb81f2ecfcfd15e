# On the network (the `--network` of `auv launch`): every node on the host's network, discovery
# range SUBNET, so other machines on the LAN (domain 42) see the nodes, e.g. a shore station
# recording or a vehicle driver. SROS2 (compose.yaml) still decides who may publish what:
# a participant without an enclave of this keystore cannot join.
#   docker compose -f docker/compose.yaml -f docker/compose.network.yaml up
x-net: &net
  network_mode: host
  ipc: host
  environment:
    ROS_AUTOMATIC_DISCOVERY_RANGE: SUBNET

services:
  plant_sim: *net
  reference: *net
  controller: *net
  recorder: *net
