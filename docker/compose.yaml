# One service per node, each its own container, and private by default: the nodes share the
# plant_sim container's network namespace (loopback only, no network interface) and IPC
# namespace (Fast DDS's shared memory), discover each other on localhost only, and run with
# SROS2 enforced: every node has its own enclave in a keystore the `keystore` service makes
# once (docker/security/keystore.sh from docker/security/policy.xml), and only the
# controller's may publish cmd/fins. Realtime mode (wall clock); swap `plant_sim` for a
# vehicle driver that speaks the same topics (docs/interfaces.md) and give it the plant's
# enclave.
#   docker compose -f docker/compose.yaml up                                     # private
#   docker compose -f docker/compose.yaml -f docker/compose.network.yaml up      # on the network
x-env: &env
  ROS_DOMAIN_ID: "42"
  ROS_AUTOMATIC_DISCOVERY_RANGE: LOCALHOST
  ROS_SECURITY_KEYSTORE: /keystore
  ROS_SECURITY_ENABLE: "true"
  ROS_SECURITY_STRATEGY: Enforce
  SCENARIO: /ws/install/share/auv_bringup/scenarios/yaw-random-rnf.yaml
x-node: &node
  image: auv-rnf
  build:
    context: ..
    dockerfile: docker/Dockerfile
  network_mode: service:plant_sim
  ipc: service:plant_sim
  volumes:
    - ./bags:/bags
    - keystore:/keystore:ro
  depends_on:
    keystore:
      condition: service_completed_successfully
    plant_sim:
      condition: service_started

services:
  keystore:
    image: auv-rnf
    build:
      context: ..
      dockerfile: docker/Dockerfile
    network_mode: none
    environment:
      ROS_DOMAIN_ID: "42"
    volumes:
      - keystore:/keystore
    command: ["/ws/security/keystore.sh", "/keystore"]
  plant_sim:
    <<: *node
    network_mode: none
    ipc: shareable
    depends_on:
      keystore:
        condition: service_completed_successfully
    environment:
      <<: *env
      ROS_SECURITY_ENCLAVE_OVERRIDE: /auv/plant_sim
    command: ["bash", "-c", "ros2 run auv_plant_sim plant_sim --ros-args -r __ns:=/auv
      --params-file /ws/install/share/auv_bringup/config/realtime.yaml -p scenario:=$$SCENARIO"]
  reference:
    <<: *node
    environment:
      <<: *env
      ROS_SECURITY_ENCLAVE_OVERRIDE: /auv/reference
    command: ["bash", "-c", "ros2 run auv_reference reference --ros-args -r __ns:=/auv
      --params-file /ws/install/share/auv_bringup/config/realtime.yaml -p scenario:=$$SCENARIO"]
  controller:
    <<: *node
    environment:
      <<: *env
      ROS_SECURITY_ENCLAVE_OVERRIDE: /auv/controller
    command: ["bash", "-c", "ros2 run auv_rnf_controller controller --ros-args -r __ns:=/auv
      --params-file /ws/install/share/auv_bringup/config/realtime.yaml -p scenario:=$$SCENARIO"]
  recorder:
    <<: *node
    environment:
      <<: *env
      ROS_SECURITY_ENCLAVE_OVERRIDE: /auv/recorder
    command: ["ros2", "run", "auv_bag", "recorder", "-o", "/bags/run", "--all"]

volumes:
  keystore: {}
