# Each node in its own container on one ROS domain (host network so DDS discovery works).
# Start: docker compose -f docker/compose.yaml up   (the recorder writes ./out/compose/bag)
x-node: &node
  image: quad-eso-mpc
  build:
    context: ..
    dockerfile: docker/Dockerfile
  network_mode: host
  ipc: host
  environment:
    ROS_DOMAIN_ID: "42"
    ROS_AUTOMATIC_DISCOVERY_RANGE: LOCALHOST
  volumes:
    - ../out:/ws/out

services:
  recorder:
    <<: *node
    command: ["ros2", "run", "quad_bringup", "recorder", "--ros-args", "-r", "__ns:=/quad",
              "-p", "bag_path:=out/compose/bag", "-p", "stop_after:=40.0"]
  plant:
    <<: *node
    depends_on: [recorder]
    command: ["ros2", "run", "quad_sim", "plant", "--ros-args", "-r", "__ns:=/quad",
              "--params-file", "ros2_ws/config/paper.yaml"]
  wind:
    <<: *node
    command: ["ros2", "run", "quad_wind", "wind", "--ros-args", "-r", "__ns:=/quad",
              "--params-file", "ros2_ws/config/paper.yaml"]
  reference:
    <<: *node
    command: ["ros2", "run", "quad_control", "reference", "--ros-args", "-r", "__ns:=/quad",
              "--params-file", "ros2_ws/config/paper.yaml"]
  position_controller:
    <<: *node
    command: ["ros2", "run", "quad_control", "position_controller", "--ros-args", "-r",
              "__ns:=/quad", "--params-file", "ros2_ws/config/paper.yaml"]
  attitude_controller:
    <<: *node
    command: ["ros2", "run", "quad_control", "attitude_controller", "--ros-args", "-r",
              "__ns:=/quad", "--params-file", "ros2_ws/config/paper.yaml"]
