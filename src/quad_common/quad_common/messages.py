"""Conversions between the graph's ROS messages and plain float rows.

Builders take the rows the cores produce; parsers validate what arrives and raise
``MessageError`` (from ``layouts``) for anything that must be rejected: wrong layout or
length, non-finite values, a non-unit quaternion, a stamp off the step grid.  Each parser
exists for rclpy message objects and, with the ``_raw`` suffix, for serialized CDR bytes
(what the lockstep nodes use: see ``cdr``); both run the same checks.
"""
from __future__ import annotations

import math
from typing import Sequence

from builtin_interfaces.msg import Time
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray, MultiArrayDimension, MultiArrayLayout

from . import cdr
from .layouts import Layout, MessageError
from .measurement import Measurement, measure
from .records import odometry_row, wrench_row
from .topics import BODY_FRAME, WORLD_FRAME

#: A stamp further than this from the step grid (in steps) is not a step of this run.
GRID_TOLERANCE = 1e-6

_LAYOUTS: dict[str, MultiArrayLayout] = {}


def stamp_of_step(k: int, dt: float) -> Time:
    """builtin_interfaces/Time of step ``k`` (nanoseconds rounded from k dt)."""
    sec, ns = stamp_parts(k, dt)
    return Time(sec=sec, nanosec=ns)


def step_of_time(t: float, dt: float) -> int:
    """Step index of a time on the grid; MessageError when off the grid or negative."""
    q = t / dt
    if not math.isfinite(q):
        raise MessageError(f'step time {t} is not a finite step')
    k = round(q)
    if k < 0 or abs(q - k) > GRID_TOLERANCE:
        raise MessageError(f'time {t!r} s is not on the {dt:g} s step grid')
    return int(k)


def step_of_stamp(stamp: Time, dt: float) -> int:
    return step_of_time(stamp.sec + stamp.nanosec * 1e-9, dt)


def stamp_parts(k: int, dt: float) -> tuple[int, int]:
    """(sec, nanosec) of step ``k``, as ``stamp_of_step``."""
    ns = int(round(k * dt * 1e9))
    return ns // 1_000_000_000, ns % 1_000_000_000


def _layout(layout: Layout) -> MultiArrayLayout:
    cached = _LAYOUTS.get(layout.name)
    if cached is None:
        dims = [MultiArrayDimension(label=f, size=1, stride=1) for f in layout.fields]
        cached = _LAYOUTS[layout.name] = MultiArrayLayout(dim=dims, data_offset=0)
    return cached


def array_msg(layout: Layout, t: float, values: Sequence[float]) -> Float64MultiArray:
    """Float64MultiArray ``[t, *values]`` with the layout's field names in ``layout.dim``."""
    if len(values) + 1 != layout.size:
        raise MessageError(f'{len(values) + 1} values for the {layout.name} layout of '
                           f'{layout.size}')
    msg = Float64MultiArray()
    msg.layout = _layout(layout)
    msg.data = [t, *values]
    return msg


def _checked_array(layout: Layout, labels, data, dt: float) -> tuple[int, tuple]:
    values = layout.check(labels, data)
    return step_of_time(values[0], dt), values[1:]


def parse_array(layout: Layout, msg: Float64MultiArray, dt: float) -> tuple[int, tuple]:
    """(step, values without t) of a received array; MessageError if it must be rejected."""
    return _checked_array(layout, [d.label for d in msg.layout.dim], msg.data, dt)


def parse_array_raw(layout: Layout, buf: bytes, dt: float) -> tuple[int, tuple]:
    """``parse_array`` of a serialized Float64MultiArray."""
    labels, data = cdr.decode_array_as(layout, buf)
    return _checked_array(layout, labels, data, dt)


def array_bytes(layout: Layout, t: float, values: Sequence[float]) -> bytes:
    """Serialized ``array_msg``."""
    return cdr.encode_array(layout, (t, *values))


def odometry_msg(row: Sequence[float], stamp: Time) -> Odometry:
    """Odometry: pose in ``world``, twist in ``base_link`` (REP 105)."""
    msg = Odometry()
    msg.header.stamp = stamp
    msg.header.frame_id = WORLD_FRAME
    msg.child_frame_id = BODY_FRAME
    pose, twist = msg.pose.pose, msg.twist.twist
    (pose.position.x, pose.position.y, pose.position.z,
     pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w,
     twist.linear.x, twist.linear.y, twist.linear.z,
     twist.angular.x, twist.angular.y, twist.angular.z) = row
    return msg


def parse_odometry(msg: Odometry, dt: float) -> tuple[int, tuple, Measurement]:
    """(step, row, measurement) of a received odometry; MessageError if rejected."""
    row = odometry_row(msg)
    return step_of_stamp(msg.header.stamp, dt), row, measure(row)


def parse_odometry_raw(buf: bytes, dt: float) -> tuple[int, tuple, Measurement]:
    """``parse_odometry`` of a serialized Odometry."""
    (sec, ns), _, _, row = cdr.decode_odometry(buf)
    return step_of_time(sec + ns * 1e-9, dt), row, measure(row)


def odometry_bytes(row: Sequence[float], k: int, dt: float) -> bytes:
    """Serialized ``odometry_msg`` of step ``k``."""
    return cdr.encode_odometry(row, *stamp_parts(k, dt), WORLD_FRAME, BODY_FRAME)


def wrench_msg(row: Sequence[float], stamp: Time, frame: str = BODY_FRAME) -> WrenchStamped:
    msg = WrenchStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = frame
    f, tq = msg.wrench.force, msg.wrench.torque
    f.x, f.y, f.z, tq.x, tq.y, tq.z = row
    return msg


_WRENCH_FIELDS = ('force.x', 'force.y', 'force.z', 'torque.x', 'torque.y', 'torque.z')


def _checked_wrench(t: float, row: tuple, dt: float) -> tuple[int, tuple]:
    for name, v in zip(_WRENCH_FIELDS, row):
        if not math.isfinite(v):
            raise MessageError(f'{name} is not finite ({v})')
    return step_of_time(t, dt), row


def parse_wrench(msg: WrenchStamped, dt: float) -> tuple[int, tuple]:
    """(step, [fx, fy, fz, tx, ty, tz]) of a received wrench; MessageError if rejected."""
    stamp = msg.header.stamp
    return _checked_wrench(stamp.sec + stamp.nanosec * 1e-9, wrench_row(msg), dt)


def parse_wrench_raw(buf: bytes, dt: float) -> tuple[int, tuple]:
    """``parse_wrench`` of a serialized WrenchStamped."""
    (sec, ns), _, row = cdr.decode_wrench(buf)
    return _checked_wrench(sec + ns * 1e-9, row, dt)


def wrench_bytes(row: Sequence[float], k: int, dt: float, frame: str = BODY_FRAME) -> bytes:
    """Serialized ``wrench_msg`` of step ``k``."""
    return cdr.encode_wrench(row, *stamp_parts(k, dt), frame)


def clock_msg(stamp: Time) -> Clock:
    return Clock(clock=stamp)


def clock_bytes(k: int, dt: float) -> bytes:
    """Serialized /clock of step ``k``."""
    return cdr.encode_clock(*stamp_parts(k, dt))


def parse_clock_raw(buf: bytes, dt: float) -> int:
    """Step of a serialized /clock message."""
    sec, ns = cdr.decode_clock(buf)
    return step_of_time(sec + ns * 1e-9, dt)
