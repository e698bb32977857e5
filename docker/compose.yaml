# Each node of the graph in its own container, on one ROS domain (host network and IPC, so
# DDS discovery and shared memory work as on one machine).
#   docker compose -f docker/compose.yaml up
# 'prepare' writes the run's resolved parameters the way the launcher does (quad-run
# --prepare: parameters.yaml for every node, with wait_for_recorder, and recorder.yaml with
# the bag path, the run metadata and stop_after) into out/compose/, replacing an earlier
# compose run there (--force); then every node starts from those files.  Each node exits 0
# at the end of the run (the recorder once the bag is complete), so `up` returns then.
# Analyse the bag afterwards: quad-analyze out/compose/bag --out out/compose/analysis (add
# --force to replace the analysis of an earlier compose run).
x-node: &node
  image: quad-eso-mpc
  network_mode: host
  ipc: host
  restart: "no"
  environment:
    ROS_DOMAIN_ID: "42"
    ROS_AUTOMATIC_DISCOVERY_RANGE: LOCALHOST
  volumes:
    - ../out:/ws/out
  depends_on:
    prepare:
      condition: service_completed_successfully

services:
  prepare:
    image: quad-eso-mpc
    build:
      context: ..
      dockerfile: docker/Dockerfile
    volumes:
      - ../out:/ws/out
    command: ["ros2", "run", "quad_bringup", "quad-run", "--scenario", "paper", "--seed", "1",
              "--out", "out/compose", "--force", "--prepare"]
  recorder:
    <<: *node
    command: ["ros2", "run", "quad_recording", "recorder", "--ros-args", "-r", "__ns:=/quad",
              "--params-file", "out/compose/recorder.yaml"]
  visualizer:
    <<: *node
    command: ["ros2", "run", "quad_viz", "visualizer", "--ros-args", "-r", "__ns:=/quad",
              "--params-file", "out/compose/parameters.yaml"]
  plant:
    <<: *node
    command: ["ros2", "run", "quad_sim", "plant", "--ros-args", "-r", "__ns:=/quad",
              "--params-file", "out/compose/parameters.yaml"]
  wind:
    <<: *node
    command: ["ros2", "run", "quad_wind", "wind", "--ros-args", "-r", "__ns:=/quad",
              "--params-file", "out/compose/parameters.yaml"]
  reference:
    <<: *node
    command: ["ros2", "run", "quad_control", "reference", "--ros-args", "-r", "__ns:=/quad",
              "--params-file", "out/compose/parameters.yaml"]
  position_controller:
    <<: *node
    command: ["ros2", "run", "quad_control", "position_controller", "--ros-args", "-r",
              "__ns:=/quad", "--params-file", "out/compose/parameters.yaml"]
  attitude_controller:
    <<: *node
    command: ["ros2", "run", "quad_control", "attitude_controller", "--ros-args", "-r",
              "__ns:=/quad", "--params-file", "out/compose/parameters.yaml"]
