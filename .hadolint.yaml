# DL3008: apt packages of the rolling ros:jazzy image are not pinned on purpose (the image
# tag pins the distribution; pinning debs breaks on every ROS sync).
ignored:
  - DL3008
