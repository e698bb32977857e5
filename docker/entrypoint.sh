#!/bin/bash
# Source ROS 2 and the workspace, then run the command (default: the paper scenario).
set -e
source /opt/ros/jazzy/setup.bash
source /ws/ros2_ws/install/setup.bash
exec "$@"
