# Quadrotor ESO-MPC graph on ROS 2 Jazzy, installed with colcon as a ROS 2 user installs it.
# Not built on the development machines (no Docker engine there): kept correct by reading,
# linted with hadolint, and tests/test_docker.py checks every path and command it names.
#   docker build -f docker/Dockerfile -t quad-eso-mpc .
#   docker run --rm -v "$PWD/out:/ws/out" quad-eso-mpc     # paper scenario -> out/paper-<time>/
# The default command is the path tests/test_installed.py covers: the installed quad-run,
# run from outside the source tree, scenario files from share/quad_bringup/config.
FROM ros:jazzy

SHELL ["/bin/bash", "-o", "pipefail", "-c"]
ENV DEBIAN_FRONTEND=noninteractive \
    PYTHONUNBUFFERED=1 \
    ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST \
    VIRTUAL_ENV=/opt/venv \
    PATH=/opt/venv/bin:$PATH

WORKDIR /ws
COPY src ./src

# rosdep installs what the package.xml files declare (rclpy, the message packages, numpy,
# scipy, matplotlib, pandas, ...).  The two keys that rosdep would install with pip are
# skipped here and go into the virtual environment below instead (PEP 668: no pip into the
# system Python).
RUN apt-get update \
    && apt-get install -y --no-install-recommends python3-venv python3-colcon-common-extensions \
    && rosdep update --rosdistro jazzy \
    && rosdep install --from-paths src --ignore-src -y --rosdistro jazzy \
       --skip-keys "python3-rosbags-pip mcap-ros2-support" \
    && rm -rf /var/lib/apt/lists/*

# What apt lacks: rosbags, mcap (bags), osqp (only for mpc_solver: osqp), numba (quad_kernels:
# quad_batch's compiled kernels), dask and pyarrow (quad-sweep).  The venv sees the system packages, so rclpy
# from /opt/ros stays in use.
COPY docker/requirements-venv.txt /tmp/requirements-venv.txt
RUN python3 -m venv --system-site-packages /opt/venv \
    && pip install --no-cache-dir -r /tmp/requirements-venv.txt

# Build with the venv's interpreter, so the installed executables run in it.
COPY ros2_ws/launch.py ./ros2_ws/launch.py
RUN ln -s ../src ros2_ws/src && ln -s ../src/quad_bringup/config ros2_ws/config
WORKDIR /ws/ros2_ws
RUN . /opt/ros/jazzy/setup.sh && python -m colcon build

RUN useradd --create-home --uid 1001 quad && mkdir -p /ws/out && chown quad /ws/out
COPY docker/entrypoint.sh /entrypoint.sh
USER 1001
WORKDIR /ws
ENTRYPOINT ["/entrypoint.sh"]
CMD ["ros2", "run", "quad_bringup", "quad-run", "--scenario", "paper"]
