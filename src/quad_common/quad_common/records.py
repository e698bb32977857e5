"""The run record: one table per topic, the common currency of the runner, bags and metrics.

A ``RunRecord`` holds, for each step topic, the step stamps and an ``(n, k)`` array whose
columns are ``RECORD_FIELDS[topic]``.  The no-ROS loop fills it from the values it would
publish, the bag reader fills it from decoded messages with the ``*_row`` functions below
(which read attribute names shared by rclpy messages and rosbags' decoded dataclasses), and
the metrics read it, so both routes give the same numbers.  No ROS import.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from . import layouts

ODOMETRY_FIELDS = ('x', 'y', 'z', 'qx', 'qy', 'qz', 'qw', 'vx', 'vy', 'vz', 'wx', 'wy', 'wz')
WRENCH_FIELDS = ('fx', 'fy', 'fz', 'tx', 'ty', 'tz')

#: Record columns by topic short name (the topic's relative name in ``topics``).
RECORD_FIELDS: dict[str, tuple[str, ...]] = {
    'odometry': ODOMETRY_FIELDS,
    'wind_wrench': WRENCH_FIELDS,
    'control': WRENCH_FIELDS,
    'rotor_speeds': layouts.ROTOR_SPEEDS.fields[1:],
    'wind_velocity': layouts.WIND_VELOCITY.fields[1:],
    'reference': layouts.REFERENCE.fields[1:],
    'attitude_setpoint': layouts.ATTITUDE_SETPOINT.fields[1:],
    'position_observer': layouts.POSITION_OBSERVER.fields[1:],
    'attitude_observer': layouts.ATTITUDE_OBSERVER.fields[1:],
}


def control_row(control: Sequence[float]) -> tuple[float, ...]:
    """The control wrench of [U1, U2, U3, U4]: force (0, 0, U1), torque (U2, U3, U4)."""
    return (0.0, 0.0, control[0], control[1], control[2], control[3])


def control_inputs(row: Sequence[float]) -> tuple[float, float, float, float]:
    """[U1, U2, U3, U4] of a control wrench row (inverse of ``control_row``)."""
    return (row[2], row[3], row[4], row[5])


def stamp_seconds(stamp: Any) -> float:
    """A builtin_interfaces/Time (rclpy or rosbags) as float seconds."""
    return stamp.sec + stamp.nanosec * 1e-9


def odometry_row(msg: Any) -> tuple[float, ...]:
    """Record row of a nav_msgs/Odometry."""
    p, q = msg.pose.pose.position, msg.pose.pose.orientation
    v, w = msg.twist.twist.linear, msg.twist.twist.angular
    return (p.x, p.y, p.z, q.x, q.y, q.z, q.w, v.x, v.y, v.z, w.x, w.y, w.z)


def wrench_row(msg: Any) -> tuple[float, ...]:
    """Record row of a geometry_msgs/WrenchStamped."""
    f, t = msg.wrench.force, msg.wrench.torque
    return (f.x, f.y, f.z, t.x, t.y, t.z)


def array_row(msg: Any) -> tuple[float, ...]:
    """Record row of a Float64MultiArray (its data without the leading step time)."""
    return tuple(float(v) for v in msg.data[1:])


@dataclass
class RunRecord:
    """Per-topic stamps (s) and data rows; ``meta`` carries the scenario parameters."""

    stamps: dict[str, np.ndarray] = field(default_factory=dict)
    data: dict[str, np.ndarray] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)

    def column(self, topic: str, name: str) -> np.ndarray:
        """One named column of a topic's table."""
        return self.data[topic][:, RECORD_FIELDS[topic].index(name)]

    def columns(self, topic: str, names: Sequence[str]) -> np.ndarray:
        """Several named columns of a topic's table, as an (n, len(names)) array."""
        idx = [RECORD_FIELDS[topic].index(n) for n in names]
        return self.data[topic][:, idx]


class RecordBuilder:
    """Appends rows per topic, then freezes them into a ``RunRecord``."""

    def __init__(self) -> None:
        self._stamps: dict[str, list[float]] = {t: [] for t in RECORD_FIELDS}
        self._rows: dict[str, list[Sequence[float]]] = {t: [] for t in RECORD_FIELDS}

    def add(self, topic: str, t: float, row: Sequence[float]) -> None:
        self._stamps[topic].append(t)
        self._rows[topic].append(row)

    def build(self, meta: dict[str, Any] | None = None) -> RunRecord:
        rec = RunRecord(meta=dict(meta or {}))
        for topic, fields in RECORD_FIELDS.items():
            rec.stamps[topic] = np.asarray(self._stamps[topic], dtype=float)
            rows = self._rows[topic]
            rec.data[topic] = (np.asarray(rows, dtype=float) if rows
                               else np.zeros((0, len(fields))))
        return rec
