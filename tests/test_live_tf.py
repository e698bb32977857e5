"""Live /tf (issue 22 item 8): tf2_msgs built by ``make setup`` (scripts/build_interfaces.sh,
docs/tf2_msgs.md) lets the visualizer publish world -> base_link as RViz reads it.

The graph runs as a user starts it (``ros2_ws/launch.py``, one process per node) on ROS domain
230 while a plain rclpy node in this process subscribes to /tf with tf2_ros's QoS (reliable,
volatile).  The visualizer publishes every ``publish_every_steps`` = 10 steps, so 3 s of
simulated time give the frames of steps 0, 10, ..., 300.  Each transform is a float64 copy of
the ground truth (no arithmetic), so it is compared exactly with the bag's ground truth at the
same stamp.  The subscriber exists before the graph, but the graph's participants may find
an older participant only at its next discovery announcement (a CI run got frames from 1.1 s
on), and a volatile subscription misses what is published before the match.  So the run
flies at real time, the frames from the first received to the last step must all arrive
(none lost once matched), and the first must come by step 200 (at least 1 s of frames).
"""
from __future__ import annotations

import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOMAIN = 230           # this test's own ROS domain (graph tests here: 230..232)
DURATION = 3.0
EVERY = 10             # the visualizer's publish_every_steps
DT = 0.01


@pytest.mark.ros
def test_live_tf_reaches_a_plain_rclpy_subscriber(tmp_path):
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from tf2_msgs.msg import TFMessage  # built by make setup; an ImportError fails the test

    from quad_recording.bag_reader import read_bag

    ctx = Context()
    rclpy.init(context=ctx, domain_id=DOMAIN)
    got: list = []
    stop = threading.Event()
    try:
        node = rclpy.create_node('tf_listener', context=ctx)
        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)
        node.create_subscription(TFMessage, '/tf', got.append, qos)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(node)

        def spin() -> None:
            while not stop.is_set():
                ex.spin_once(timeout_sec=0.05)
        spinner = threading.Thread(target=spin, daemon=True)
        spinner.start()
        time.sleep(0.5)
        out = tmp_path / 'run'
        env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
        env.pop('ROS_DOMAIN_ID', None)
        proc = subprocess.run(
            [sys.executable, str(ROOT / 'ros2_ws' / 'launch.py'), '--scenario', 'paper',
             '--duration', str(DURATION), '--domain-id', str(DOMAIN), '--out', str(out),
             '--quiet', '--timeout', '120', '--real-time-factor', '1'],
            cwd=ROOT, env=env, capture_output=True, text=True, timeout=180)
        assert proc.returncode == 0, proc.stderr[-2000:]
        deadline = time.monotonic() + 5.0
        last_ns = int(round(DURATION / DT)) * 10_000_000
        while time.monotonic() < deadline and not any(
                _stamp_ns(m.transforms[0]) == last_ns for m in got if m.transforms):
            time.sleep(0.05)
    finally:
        stop.set()
        time.sleep(0.2)
        rclpy.shutdown(context=ctx)

    record = read_bag(out / 'bag')
    truth = record.data['ground_truth']            # rows x, y, z, qx, qy, qz, qw, ...
    frames = {}
    for m in got:
        assert len(m.transforms) == 1
        tr = m.transforms[0]
        assert (tr.header.frame_id, tr.child_frame_id) == ('world', 'base_link')
        frames[_stamp_ns(tr)] = tr.transform
    last = int(round(DURATION / DT))
    steps = sorted(t // 10_000_000 for t in frames)
    assert all(t % 10_000_000 == 0 for t in frames) and all(k % EVERY == 0 for k in steps)
    assert steps and steps[0] <= 200, steps
    assert set(range(steps[0], last + 1, EVERY)) <= set(steps), steps
    for t_ns, tf in frames.items():
        row = truth[t_ns // 10_000_000]
        assert (tf.translation.x, tf.translation.y, tf.translation.z) == tuple(row[:3])
        assert (tf.rotation.x, tf.rotation.y, tf.rotation.z, tf.rotation.w) == tuple(row[3:7])


def _stamp_ns(tr) -> int:
    return tr.header.stamp.sec * 1_000_000_000 + tr.header.stamp.nanosec
