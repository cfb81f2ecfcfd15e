# One service per node, one network: the nodes talk over DDS between containers, as a
# vehicle and a shore station would. Realtime mode (wall clock); swap `plant_sim` for a
# vehicle driver that speaks the same topics (docs/interfaces.md) and nothing else changes.
x-node: &node
  image: auv-rnf
  build:
    context: ..
    dockerfile: docker/Dockerfile
  networks: [auvnet]
  environment:
    ROS_DOMAIN_ID: "42"
    SCENARIO: /ws/install/share/auv_bringup/scenarios/yaw-random-rnf.yaml
  volumes:
    - ./bags:/bags

services:
  plant_sim:
    <<: *node
    command: ["bash", "-c", "ros2 run auv_plant_sim plant_sim --ros-args -r __ns:=/auv
      --params-file /ws/install/share/auv_bringup/config/realtime.yaml -p scenario:=$$SCENARIO"]
  reference:
    <<: *node
    command: ["bash", "-c", "ros2 run auv_reference reference --ros-args -r __ns:=/auv
      --params-file /ws/install/share/auv_bringup/config/realtime.yaml -p scenario:=$$SCENARIO"]
  controller:
    <<: *node
    command: ["bash", "-c", "ros2 run auv_rnf_controller controller --ros-args -r __ns:=/auv
      --params-file /ws/install/share/auv_bringup/config/realtime.yaml -p scenario:=$$SCENARIO"]
  recorder:
    <<: *node
    command: ["ros2", "run", "auv_bag", "recorder", "-o", "/bags/run", "--all"]

networks:
  auvnet: {}
