#!/usr/bin/env bash
# Build the interface packages of ros2_ws/interfaces (tf2_msgs: no Jazzy wheel on PyPI) into
# a venv made from requirements.txt, so its Python can import them and rclpy can publish them
# (C typesupport extensions included).  Usage: scripts/build_interfaces.sh [VENV]  (.venv)
# Needs a C/C++ compiler and the interpreter's headers; docs/tf2_msgs.md says why and how.
set -euo pipefail
cd "$(dirname "$0")/.."
venv="$(cd "${1:-.venv}" && pwd)"
py="$venv/bin/python"
"$py" -m pip install --quiet -r ros2_ws/interfaces/requirements.txt
for pkg in tf2_msgs; do
    build="$venv/build/$pkg"
    rm -rf "$build" && mkdir -p "$venv/build"
    "$venv/bin/cmake" -S "ros2_ws/interfaces/$pkg" -B "$build" -G Ninja \
        -DCMAKE_MAKE_PROGRAM="$venv/bin/ninja" -DCMAKE_BUILD_TYPE=Release \
        -DCMAKE_INSTALL_PREFIX="$venv" -DCMAKE_PREFIX_PATH="$venv" \
        -DPython3_EXECUTABLE="$py" -DBUILD_TESTING=OFF >"$build.log" 2>&1 \
        || { tail -n 30 "$build.log" >&2; echo "$pkg: cmake configure failed ($build.log)" >&2; exit 1; }
    "$venv/bin/cmake" --build "$build" >>"$build.log" 2>&1 \
        && "$venv/bin/cmake" --install "$build" >>"$build.log" 2>&1 \
        || { tail -n 30 "$build.log" >&2; echo "$pkg: build failed ($build.log)" >&2; exit 1; }
done
# the check that matters: the message imports and rclpy serializes it (C typesupport loaded)
(cd / && "$py" -c 'from rclpy.serialization import serialize_message
from tf2_msgs.msg import TFMessage
serialize_message(TFMessage())') || { echo 'tf2_msgs built but not usable' >&2; exit 1; }
