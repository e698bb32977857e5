"""Serialized lockstep messages of one topic <-> (step, value), through ``cdr``.

Encoders take the value a core produced (its named step type) and the step ``k``; decoders
validate what arrives and return ``(k, value)`` or raise ``MessageError`` for anything that
must be rejected: malformed bytes, wrong layout or length, a non-finite value, a stamp off the
step grid.  ``topic_encoder`` / ``topic_decoder`` pick the codec from the topic table, so a
node never names a message type itself.
"""
from __future__ import annotations

import math
from typing import Any, Callable, Sequence

from quad_common import topics
from quad_common.layouts import Layout, MessageError
from quad_common.measurement import input_view
from quad_common.topics import BODY_FRAME, WORLD_FRAME, Topic

from . import cdr

#: A stamp further than this from the step grid (in steps) is not a step of this run.
GRID_TOLERANCE = 1e-6
#: Largest step index a stamp may give (far beyond any run; keeps arithmetic in range).
MAX_STEP = 2 ** 53

Encoder = Callable[[int, Any], bytes]
Decoder = Callable[[bytes], tuple[int, Any]]


def step_ns(k: int, dt: float) -> int:
    """Nanoseconds of step ``k``, rounded from ``k dt`` (every stamp of the graph)."""
    return int(round(k * dt * 1e9))


def stamp_parts(k: int, dt: float) -> tuple[int, int]:
    """(sec, nanosec) of step ``k``: nanoseconds rounded from ``k dt``."""
    ns = step_ns(k, dt)
    return ns // 1_000_000_000, ns % 1_000_000_000


def step_of_time(t: float, dt: float) -> int:
    """Step index of a time on the grid; MessageError when off the grid, negative or huge."""
    q = t / dt
    if not math.isfinite(q) or q > MAX_STEP:
        raise MessageError(f'step time {t!r} s is not a step of a run')
    k = round(q)
    if k < 0 or abs(q - k) > GRID_TOLERANCE:
        raise MessageError(f'time {t!r} s is not on the {dt:g} s step grid')
    return int(k)


def _finite(names: Sequence[str], row: Sequence[float]) -> None:
    for name, v in zip(names, row):
        if not math.isfinite(v):
            raise MessageError(f'{name} is not finite ({v})')


# --- encoders ---------------------------------------------------------------------------------
def clock_bytes(k: int, dt: float) -> bytes:
    return cdr.encode_clock(*stamp_parts(k, dt))


def odometry_bytes(row: Sequence[float], k: int, dt: float,
                   covariance: tuple[bytes, bytes] | None = None) -> bytes:
    """Odometry of step ``k``: pose in ``world``, twist in ``base_link`` (REP 105)."""
    pose_cov, twist_cov = covariance or (cdr.covariance_bytes(None),) * 2
    return cdr.encode_odometry(row, *stamp_parts(k, dt), WORLD_FRAME, BODY_FRAME,
                               pose_cov, twist_cov)


def wrench_bytes(row: Sequence[float], k: int, dt: float, frame: str = BODY_FRAME) -> bytes:
    return cdr.encode_wrench(row, *stamp_parts(k, dt), frame)


def array_bytes(layout: Layout, t: float, values: Sequence[float]) -> bytes:
    """Float64MultiArray ``[t, *values]`` with the layout's field names."""
    return cdr.encode_array(layout, (t, *values))


# --- decoders ---------------------------------------------------------------------------------
def parse_clock(buf: bytes, dt: float) -> int:
    sec, ns = cdr.decode_clock(buf)
    return step_of_time(sec + ns * 1e-9, dt)


def parse_odometry(buf: bytes, dt: float) -> tuple[int, tuple[float, ...]]:
    (sec, ns), _, _, row = cdr.decode_odometry(buf)
    _finite(topics.ODOMETRY.fields, row)
    return step_of_time(sec + ns * 1e-9, dt), row


def parse_wrench(buf: bytes, dt: float) -> tuple[int, tuple[float, ...]]:
    (sec, ns), _, row = cdr.decode_wrench(buf)
    _finite(('force.x', 'force.y', 'force.z', 'torque.x', 'torque.y', 'torque.z'), row)
    return step_of_time(sec + ns * 1e-9, dt), row


def parse_array(layout: Layout, buf: bytes, dt: float) -> tuple[int, tuple[float, ...]]:
    """(step, values without t) of a serialized array of ``layout``."""
    labels, data = cdr.decode_array_as(layout, buf)
    values = layout.check(labels, data)
    return step_of_time(values[0], dt), values[1:]


# --- by topic ---------------------------------------------------------------------------------
def topic_encoder(topic: Topic, dt: float, covariance: tuple[bytes, bytes] | None = None
                  ) -> Encoder:
    """``f(k, value) -> bytes`` for ``topic`` (``value`` is ignored for /clock)."""
    if topic.type == topics.CLOCK_TYPE:
        return lambda k, _value: clock_bytes(k, dt)
    if topic.type == topics.ODOMETRY_TYPE:
        return lambda k, row: odometry_bytes(row, k, dt, covariance)
    if topic.type == topics.WRENCH_TYPE:
        return lambda k, row: wrench_bytes(row, k, dt)
    if topic.type == topics.ARRAY_TYPE and topic.layout is not None:
        layout = topic.layout
        return lambda k, row: array_bytes(layout, k * dt, row)
    raise ValueError(f'no lockstep encoder for {topic.name} ({topic.type})')


def topic_decoder(topic: Topic, dt: float) -> Decoder:
    """``f(bytes) -> (k, value)`` for ``topic``; the value is the topic's named step type."""
    if topic.type == topics.CLOCK_TYPE:
        return lambda buf: (parse_clock(buf, dt), None)
    sample: Any = topic.sample            # the named step type (a NamedTuple class)
    if topic.type == topics.ODOMETRY_TYPE:
        def odometry(buf: bytes) -> tuple[int, Any]:
            k, row = parse_odometry(buf, dt)
            return k, sample(*row)
        return odometry
    if topic.type == topics.WRENCH_TYPE:
        def wrench(buf: bytes) -> tuple[int, Any]:
            k, row = parse_wrench(buf, dt)
            return k, sample(*row)
        return wrench
    if topic.type == topics.ARRAY_TYPE and topic.layout is not None:
        layout = topic.layout

        def array(buf: bytes) -> tuple[int, Any]:
            k, row = parse_array(layout, buf, dt)
            return k, sample(*row)
        return array
    raise ValueError(f'no lockstep decoder for {topic.name} ({topic.type})')


def free_decoder(topic: Topic) -> Decoder:
    """``f(bytes) -> (stamp ns, value)`` for ``topic``, any stamp (``sync: free`` takes the
    newest message, on or off the step grid); the content is checked as in the lockstep."""
    if topic.type == topics.CLOCK_TYPE:
        def clock(buf: bytes) -> tuple[int, Any]:
            sec, ns = cdr.decode_clock(buf)
            return _stamp_ns(sec, ns), None
        return clock
    sample: Any = topic.sample            # the named step type (a NamedTuple class)
    if topic.type == topics.ODOMETRY_TYPE:
        def odometry(buf: bytes) -> tuple[int, Any]:
            (sec, ns), _, _, row = cdr.decode_odometry(buf)
            _finite(topics.ODOMETRY.fields, row)
            return _stamp_ns(sec, ns), sample(*row)
        return odometry
    if topic.type == topics.WRENCH_TYPE:
        def wrench(buf: bytes) -> tuple[int, Any]:
            (sec, ns), _, row = cdr.decode_wrench(buf)
            _finite(('force.x', 'force.y', 'force.z', 'torque.x', 'torque.y', 'torque.z'), row)
            return _stamp_ns(sec, ns), sample(*row)
        return wrench
    if topic.type == topics.ARRAY_TYPE and topic.layout is not None:
        layout = topic.layout

        def array(buf: bytes) -> tuple[int, Any]:
            values = layout.check(*cdr.decode_array_as(layout, buf))
            t = values[0]
            if not 0.0 <= t <= MAX_STEP:   # seconds: far beyond any run
                raise MessageError(f'step time {t!r} s is not a time of a run')
            return int(round(t * 1e9)), sample(*values[1:])
        return array
    raise ValueError(f'no free-running decoder for {topic.name} ({topic.type})')


def _stamp_ns(sec: int, ns: int) -> int:
    if sec < 0 or not 0 <= ns < 1_000_000_000:
        raise MessageError(f'time stamp {sec} s {ns} ns is not a valid time')
    return sec * 1_000_000_000 + ns


def sink_decoder(topic: Topic, dt: float) -> Decoder:
    """``topic_decoder`` plus every check a lockstep node makes on the input (e.g. a unit
    quaternion): what sinks (collector, bag reader) use, so that they keep exactly the
    messages the nodes accept."""
    decode = topic_decoder(topic, dt)
    view = input_view(topic.type)
    if view is None:
        return decode

    def checked(buf: bytes) -> tuple[int, Any]:
        k, value = decode(buf)
        view(value)
        return k, value
    return checked
