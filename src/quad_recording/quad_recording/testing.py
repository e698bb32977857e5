"""Synthetic runs for tests of anything that reads bags (shipped like ``numpy.testing``).

``step_values(k)`` gives hand-made values of every topic at step ``k`` (smooth signals, so the
figures have something to show); ``make_messages`` turns them into rclpy messages;
``write_synthetic_bag`` serializes them with ``rclpy.serialization.serialize_message`` and
writes them with ``BagWriter``; ``expected_record`` builds the ``RunRecord`` the reader must
return, from the same values (so equality is exact).
"""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Container, Iterable, Mapping

import numpy as np

from quad_common import layouts, topics
from quad_common.records import RecordBuilder, RunRecord
from quad_common.rotations import quaternion_xyzw_from_euler

DT = 0.01
STEPS = 50           # steps 0..49
MASS = 0.74
GRAVITY = 9.81

#: Parameters stored in the synthetic bags (wind window inside the short run).
SYNTH_PARAMS: dict[str, Any] = {
    'mass': MASS, 'gravity': GRAVITY, 'inertia_xx': 0.004, 'inertia_yy': 0.004,
    'inertia_zz': 0.0084, 'wind_start': 0.1, 'wind_end': 0.3, 'time_step': DT, 'seed': 7,
    'drag_coefficients': [0.0, 0.0, 0.0]}
SYNTH_RUN = {'scenario': 'synthetic', 'seed': 7, 'wall_time': 0.25,
             'parameter_hash': '0123456789abcdef'}


def step_values(k: int) -> dict[str, tuple[float, ...]]:
    """Values of each topic at step ``k``: record rows (arrays without the leading time)."""
    t = k * DT
    w = math.pi / 20.0
    ref = (0.5 * math.cos(w * t), 0.5 * math.sin(w * t), 3.0 - 2.0 * math.cos(w * t),
           -0.5 * w * math.sin(w * t), 0.5 * w * math.cos(w * t), 2.0 * w * math.sin(w * t),
           -0.5 * w * w * math.cos(w * t), -0.5 * w * w * math.sin(w * t),
           2.0 * w * w * math.cos(w * t), 0.0, 0.0)
    roll, pitch, yaw = 0.02 * math.sin(5 * t), -0.01 * math.cos(5 * t), 0.05 * t
    q = tuple(float(v) for v in quaternion_xyzw_from_euler(roll, pitch, yaw))
    pos = (ref[0] + 0.01 * math.sin(7 * t), ref[1] + 0.02, ref[2] - 0.01 * math.cos(3 * t))
    odom = pos + q + (0.1 * t, -0.2, 0.3 + t, 0.01, -0.02, 0.03 * t)
    in_wind = SYNTH_PARAMS['wind_start'] <= t < SYNTH_PARAMS['wind_end']
    uvw = (math.sin(20 * t), 0.5 * math.cos(15 * t), 0.2 * math.sin(31 * t)) if in_wind \
        else (0.0, 0.0, 0.0)
    wind = uvw + uvw
    force = (0.05 * math.sin(9 * t), 0.04 * math.cos(9 * t), 0.1 * math.sin(4 * t))
    torque = (1e-3 * math.sin(6 * t), -1e-3 * math.cos(6 * t), 5e-4)
    rot = (238.0 + k * 0.1, 239.0 - k * 0.05, 238.5, 237.5 + 0.01 * k,
           1.0 if k % 17 == 5 else 0.0)
    setpoint = (roll + 0.001, pitch - 0.002, yaw + 0.003, MASS * GRAVITY + 0.1 * math.sin(t))
    pobs = (pos[0], 0.1, force[0] / MASS + 0.01, pos[1], 0.2, force[1] / MASS - 0.01,
            pos[2], 0.3, force[2] / MASS + 0.02)
    aobs = (roll, 0.0, torque[0] / 0.004 + 0.1, pitch, 0.0, torque[1] / 0.004,
            yaw, 0.05, torque[2] / 0.0084 - 0.05)
    control = (0.0, 0.0, MASS * GRAVITY + 0.2 * math.sin(2 * t), 1e-3 * k, -2e-3, 3e-4)
    return {'ground_truth': odom, 'odometry': odom, 'wind_wrench': force + torque,
            'rotor_speeds': rot,
            'wind_velocity': wind, 'reference': ref, 'attitude_setpoint': setpoint,
            'position_observer': pobs, 'control': control, 'attitude_observer': aobs}


def stamp_ns(k: int) -> int:
    return k * 10_000_000


def _time(msg_time, ns: int) -> None:
    msg_time.sec, msg_time.nanosec = divmod(ns, 1_000_000_000)


def make_messages(k: int, skip: Iterable[str] = (), labels: dict[str, list[str]] | None = None
                  ) -> dict[str, Any]:
    """rclpy messages of step ``k`` by topic short name (plus 'clock')."""
    from geometry_msgs.msg import WrenchStamped
    from nav_msgs.msg import Odometry
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import Float64MultiArray, MultiArrayDimension

    vals = step_values(k)
    ns = stamp_ns(k)
    out: dict[str, Any] = {}
    for topic in topics.STEP_TOPICS:
        if topic.key in skip:
            continue
        v = vals[topic.key]
        if topic.type == 'nav_msgs/msg/Odometry':
            m = Odometry()
            _time(m.header.stamp, ns)
            m.header.frame_id, m.child_frame_id = topics.WORLD_FRAME, topics.BODY_FRAME
            p, q = m.pose.pose.position, m.pose.pose.orientation
            p.x, p.y, p.z, q.x, q.y, q.z, q.w = v[:7]
            lin, ang = m.twist.twist.linear, m.twist.twist.angular
            lin.x, lin.y, lin.z, ang.x, ang.y, ang.z = v[7:]
        elif topic.type == 'geometry_msgs/msg/WrenchStamped':
            m = WrenchStamped()
            _time(m.header.stamp, ns)
            m.header.frame_id = topics.BODY_FRAME
            f, tq = m.wrench.force, m.wrench.torque
            f.x, f.y, f.z, tq.x, tq.y, tq.z = v
        else:
            assert topic.layout is not None, topic.name
            layout: layouts.Layout = topic.layout
            m = Float64MultiArray()
            names = (labels or {}).get(topic.key, list(layout.fields))
            m.data = [k * DT, *v]
            n = len(m.data)     # one dimension, as the graph's publishers write it
            m.layout.dim = [MultiArrayDimension(label=layouts.LABEL_SEPARATOR.join(names),
                                                size=n, stride=n)]
        out[topic.key] = m
    c = Clock()
    _time(c.clock, ns)
    out['clock'] = c
    return out


def write_synthetic_bag(path: Path, steps: int = STEPS, *, storage: str = 'mcap',
                        namespace: str = 'quad', skip: Iterable[str] = (),
                        params: dict | None = SYNTH_PARAMS, run: dict | None = SYNTH_RUN,
                        labels: dict[str, list[str]] | None = None, close: bool = True,
                        omit: Mapping[str, Container[int]] | None = None,
                        names: Mapping[str, str] | None = None, store_names: bool = False,
                        params_at_open: bool = False):
    """Write a bag of ``steps`` synthetic steps; returns the (closed) BagWriter.

    ``skip``: topic keys left out (no channel); ``omit``: per key, the steps not written (all
    of them: a channel without messages, as the recorder leaves a topic nobody published);
    ``names``: per key, the name in the bag (default: resolved under ``namespace``);
    ``store_names``: store the names as the recorder does (custom data ``TOPICS_KEY``);
    ``params_at_open``: also store ``params`` and ``run`` when the bag is opened, as the
    recorder does (``BagWriter.write_run_metadata``); they are stored at close either way."""
    from rclpy.serialization import serialize_message

    from .bag_writer import PARAMETERS_KEY, RUN_KEY, TOPICS_KEY, BagWriter

    skip = tuple(skip)
    omit = omit or {}
    bag_names = {t.key: (names or {}).get(t.key, topics.resolved(t, namespace))
                 for t in topics.ALL if t.key not in skip}
    w = BagWriter(path, storage)
    full = None if params is None else {'duration': round((steps - 1) * DT, 9), **params}
    if params_at_open:
        w.write_run_metadata({key: json.dumps(value) for key, value in
                              ((PARAMETERS_KEY, full), (RUN_KEY, run)) if value is not None})
    for topic in topics.ALL:
        if topic.key in skip:
            continue
        w.add_topic(bag_names[topic.key], topic.type)
    if store_names:
        w.set_custom_data(TOPICS_KEY, {'namespace': '/' + namespace, 'topics': bag_names})
    for k in range(steps):
        for name, msg in make_messages(k, skip, labels).items():
            if k not in omit.get(name, ()):
                w.write(bag_names[name], stamp_ns(k), serialize_message(msg))
    if full is not None:
        w.set_custom_data(PARAMETERS_KEY, json.dumps(full))
    if run is not None:
        w.set_custom_data(RUN_KEY, json.dumps(run))
    if close:
        w.close()
    return w


def expected_record(steps: int = STEPS) -> RunRecord:
    """The record ``read_bag`` must return for ``write_synthetic_bag(steps=steps)``."""
    b = RecordBuilder()
    for k in range(steps):
        vals = step_values(k)
        for topic in topics.STEP_TOPICS:
            b.add(topic.key, k * DT, vals[topic.key])
    return b.build()


def assert_records_equal(got: RunRecord, want: RunRecord, steps: int | None = None) -> None:
    for name in want.data:
        n = len(got.data[name]) if steps is None else steps
        np.testing.assert_array_equal(got.stamps[name], want.stamps[name][:n], err_msg=name)
        np.testing.assert_array_equal(got.data[name], want.data[name][:n], err_msg=name)

