"""Direct CDR encoding and decoding of the graph's four message types (no rclpy import).

The rule: only the lockstep topics (and the recorder's stamp reader) go through these codecs;
every other message of the project (parameters, markers, the recorder's bookkeeping) is a
plain rclpy message object.

Converting a ROS message between its C and Python forms costs rclpy tens of microseconds
(an Odometry about 38 us), and the graph moves about 40 messages per step, so the lockstep
nodes publish and subscribe serialized bytes and use these codecs instead.  The format is
plain little-endian CDR (XCDR1, as rmw_fastrtps writes it, OMG DDS-XTypes 1.3 section 7.4.1):
a 4-byte encapsulation header, then fields aligned to their size relative to the end of that
header.  Tests check every codec against ``rclpy.serialization`` both ways.

Decoders return plain tuples and raise ``MessageError`` for truncated or malformed bytes.
"""
from __future__ import annotations

import struct
from typing import Sequence

from quad_common.layouts import Layout, MessageError, field_names

_ENCAPSULATION = b'\x00\x01\x00\x00'  # CDR little endian (representation 0x0001), no options
_HDR = 4
_U32 = struct.Struct('<I')
_TIME = struct.Struct('<iI')
_D3 = struct.Struct('<3d')
_D6 = struct.Struct('<6d')
_D7 = struct.Struct('<7d')
_ZERO_COV = bytes(36 * 8)


def _pad(n: int, align: int) -> int:
    """Bytes of padding after ``n`` body bytes to reach ``align``."""
    return (-n) % align


def _string(text: str, offset: int) -> bytes:
    """A CDR string (uint32 length with NUL, bytes, NUL) starting at body ``offset``."""
    raw = text.encode() + b'\x00'
    return b'\x00' * _pad(offset, 4) + _U32.pack(len(raw)) + raw


class _Reader:
    """Sequential reader over a CDR body with alignment."""

    __slots__ = ('buf', 'pos')

    def __init__(self, buf: bytes) -> None:
        check_encapsulation(buf)
        self.buf = buf
        self.pos = _HDR

    def align(self, n: int) -> None:
        self.pos += (-(self.pos - _HDR)) % n

    def unpack(self, st: struct.Struct, align: int) -> tuple:
        self.align(align)
        end = self.pos + st.size
        if end > len(self.buf):
            raise MessageError('truncated message')
        out = st.unpack_from(self.buf, self.pos)
        self.pos = end
        return out

    def string(self) -> str:
        (n,) = self.unpack(_U32, 4)
        end = self.pos + n
        if n == 0 or end > len(self.buf):
            raise MessageError('truncated or malformed string')
        raw = self.buf[self.pos:end - 1]
        self.pos = end
        try:
            return raw.decode()
        except UnicodeDecodeError:
            raise MessageError('string is not UTF-8') from None

    def skip(self, n: int, align: int) -> None:
        self.align(align)
        self.pos += n
        if self.pos > len(self.buf):
            raise MessageError('truncated message')


def check_encapsulation(buf: bytes) -> None:
    """Accept only plain little-endian CDR (``00 01``) with no options (``00 00``), as
    rmw_fastrtps writes it; anything else is a MessageError."""
    if len(buf) < _HDR:
        raise MessageError(f'message of {len(buf)} bytes has no CDR encapsulation header')
    if buf[:_HDR] != _ENCAPSULATION:
        raise MessageError(f'unsupported CDR encapsulation {bytes(buf[:_HDR]).hex()} '
                           f'(expected {_ENCAPSULATION.hex()}: little endian, no options)')


def _header(sec: int, nanosec: int, frame: str) -> bytes:
    return _TIME.pack(sec, nanosec) + _string(frame, 8)


# --- rosgraph_msgs/Clock ------------------------------------------------------------------------
def encode_clock(sec: int, nanosec: int) -> bytes:
    return _ENCAPSULATION + _TIME.pack(sec, nanosec)


def decode_clock(buf: bytes) -> tuple[int, int]:
    return _Reader(buf).unpack(_TIME, 4)


# --- nav_msgs/Odometry --------------------------------------------------------------------------
def covariance_bytes(values: Sequence[float] | None) -> bytes:
    """Serialized 6x6 covariance (36 doubles, row-major); None gives zeros."""
    if values is None:
        return _ZERO_COV
    if len(values) != 36:
        raise MessageError(f'a covariance has 36 values, not {len(values)}')
    return struct.pack('<36d', *values)


def encode_odometry(row: Sequence[float], sec: int, nanosec: int, frame: str,
                    child: str, pose_covariance: bytes = _ZERO_COV,
                    twist_covariance: bytes = _ZERO_COV) -> bytes:
    """Odometry with pose = row[0:7] (x, y, z, qx, qy, qz, qw), twist = row[7:13]; the
    covariances as ``covariance_bytes`` (zero by default)."""
    body = _header(sec, nanosec, frame)
    body += _string(child, len(body))
    body += b'\x00' * _pad(len(body), 8)
    return b''.join((_ENCAPSULATION, body, _D7.pack(*row[:7]), pose_covariance,
                     _D6.pack(*row[7:13]), twist_covariance))


def decode_odometry(buf: bytes) -> tuple[tuple[int, int], str, str, tuple[float, ...]]:
    """(stamp, frame_id, child_frame_id, 13-value odometry row)."""
    r = _Reader(buf)
    stamp = r.unpack(_TIME, 4)
    frame = r.string()
    child = r.string()
    pose = r.unpack(_D7, 8)
    r.skip(36 * 8, 8)
    twist = r.unpack(_D6, 8)
    r.skip(36 * 8, 8)
    return stamp, frame, child, pose + twist


# --- geometry_msgs/WrenchStamped ----------------------------------------------------------------
def encode_wrench(row: Sequence[float], sec: int, nanosec: int, frame: str) -> bytes:
    body = _header(sec, nanosec, frame)
    body += b'\x00' * _pad(len(body), 8)
    return _ENCAPSULATION + body + _D6.pack(*row)


def decode_wrench(buf: bytes) -> tuple[tuple[int, int], str, tuple[float, ...]]:
    """(stamp, frame_id, [fx, fy, fz, tx, ty, tz])."""
    r = _Reader(buf)
    stamp = r.unpack(_TIME, 4)
    frame = r.string()
    return stamp, frame, r.unpack(_D6, 8)


# --- tf2_msgs/TFMessage ------------------------------------------------------------------------
def encode_transform(pose: Sequence[float], sec: int, nanosec: int, frame: str,
                     child: str) -> bytes:
    """TFMessage with one TransformStamped ``frame`` -> ``child`` at ``pose`` = (x, y, z, qx,
    qy, qz, qw), stamped (sec, nanosec).  No tf2_msgs wheel exists for Jazzy on PyPI; the
    layout (sequence length, header, child frame, Transform) is checked against the rosbags
    type store's serializer."""
    body = _U32.pack(1) + _TIME.pack(sec, nanosec)
    body += _string(frame, len(body))
    body += _string(child, len(body))
    body += b'\x00' * _pad(len(body), 8)
    return _ENCAPSULATION + body + _D7.pack(*pose[:7])


# --- std_msgs/Float64MultiArray -----------------------------------------------------------------
_LAYOUT_BYTES: dict[str, bytes] = {}


def _u32(body: bytes, value: int) -> bytes:
    """``body`` followed by a 4-aligned uint32."""
    return body + b'\x00' * _pad(len(body), 4) + _U32.pack(value)


def _layout_body(layout: Layout) -> bytes:
    """Serialized ``layout`` field: one dimension labelled with the field names, size =
    stride = the number of values; data_offset 0 (``quad_common.layouts``)."""
    cached = _LAYOUT_BYTES.get(layout.name)
    if cached is None:
        body = _U32.pack(1) + _string(layout.label, 4)
        body = _u32(_u32(body, layout.size), layout.size)
        cached = _LAYOUT_BYTES[layout.name] = _u32(body, 0)
    return cached


def encode_array(layout: Layout, values: Sequence[float]) -> bytes:
    """Float64MultiArray with ``values`` (t first) and the layout's labels."""
    if len(values) != layout.size:
        raise MessageError(f'{len(values)} values for the {layout.name} layout of {layout.size}')
    n = len(values)
    body = _u32(_layout_body(layout), n)
    body += b'\x00' * _pad(len(body), 8)
    return _ENCAPSULATION + body + struct.pack(f'<{n}d', *values)


_PREFIXES: dict[str, tuple[bytes, struct.Struct]] = {}


def decode_array_as(layout: Layout, buf: bytes) -> tuple[tuple[str, ...], tuple[float, ...]]:
    """``decode_array`` with a fast path for bytes that carry exactly ``layout``'s labels.

    Our own publishers always write the same layout bytes, so a prefix comparison replaces
    parsing a dozen strings; anything else goes through the general decoder.
    """
    cached = _PREFIXES.get(layout.name)
    if cached is None:
        body = _u32(_layout_body(layout), layout.size)
        body += b'\x00' * _pad(len(body), 8)
        cached = _PREFIXES[layout.name] = (_ENCAPSULATION + body,
                                           struct.Struct(f'<{layout.size}d'))
    prefix, values = cached
    if len(buf) == len(prefix) + values.size and buf.startswith(prefix):
        return layout.fields, values.unpack_from(buf, len(prefix))
    return decode_array(buf)


def decode_array(buf: bytes) -> tuple[tuple[str, ...], tuple[float, ...]]:
    """(field names that layout.dim carries, data), either form (``layouts.field_names``)."""
    r = _Reader(buf)
    (ndim,) = r.unpack(_U32, 4)
    if ndim > 1024:
        raise MessageError(f'implausible layout with {ndim} dimensions')
    labels = []
    for _ in range(ndim):
        labels.append(r.string())
        r.unpack(_U32, 4)
        r.unpack(_U32, 4)
    r.unpack(_U32, 4)              # data_offset
    (n,) = r.unpack(_U32, 4)
    if n > 1 << 20:
        raise MessageError(f'implausible array of {n} values')
    data = r.unpack(struct.Struct(f'<{n}d'), 8) if n else ()
    return field_names(labels), data


# --- step time of any recorded message -----------------------------------------------------
#: Largest bag timestamp (ns) a step time may map to: rosbag2 stores signed 64-bit times.
MAX_STAMP_NS = 2 ** 63 - 1


def time_stamp_ns(buf: bytes) -> int:
    """Nanoseconds of a message whose first field is a builtin_interfaces/Time: a std_msgs/Header
    first (Odometry, WrenchStamped: header.stamp), rosgraph_msgs/Clock (clock) or
    rcl_interfaces/ParameterEvent (stamp).

    Raises MessageError for a malformed header or a negative time (sec < 0).
    """
    check_encapsulation(buf)
    if len(buf) < _HDR + _TIME.size:
        raise MessageError('message too short for a time stamp')
    sec, nsec = _TIME.unpack_from(buf, _HDR)
    if sec < 0 or nsec >= 1_000_000_000:
        raise MessageError(f'time stamp {sec} s {nsec} ns is not a valid simulated time')
    return sec * 1_000_000_000 + nsec


class ArrayStamp:
    """Step time (ns) of Float64MultiArray messages: ``round(data[0] * 1e9)``.

    The bytes before ``data[0]`` depend only on the layout, which is fixed per topic, so the
    offset found by decoding the first message is reused for every message that starts with
    the same bytes (one comparison); any other message is decoded again.
    """

    def __init__(self) -> None:
        self._prefix = b''
        self._f64 = struct.Struct('<d')

    def __call__(self, buf: bytes) -> int:
        off = len(self._prefix)
        if not off or buf[:off] != self._prefix:
            off = _array_data_offset(buf)
            self._prefix = bytes(buf[:off])
        if len(buf) < off + 8:
            raise MessageError('truncated Float64MultiArray')
        (t,) = self._f64.unpack_from(buf, off)
        if not (0.0 <= t <= MAX_STAMP_NS * 1e-9):  # also refuses NaN
            raise MessageError(f'step time {t!r} s is not a valid simulated time')
        return int(round(t * 1e9))


def _array_data_offset(buf: bytes) -> int:
    """Byte offset of ``data[0]`` in a serialized Float64MultiArray with at least one value."""
    r = _Reader(buf)
    (ndim,) = r.unpack(_U32, 4)
    if ndim > 1024:
        raise MessageError(f'implausible layout with {ndim} dimensions')
    for _ in range(ndim):
        r.string()
        r.unpack(_U32, 4)
        r.unpack(_U32, 4)
    r.unpack(_U32, 4)              # data_offset
    (n,) = r.unpack(_U32, 4)
    if n == 0:
        raise MessageError('Float64MultiArray without data (no step time)')
    r.align(8)
    return r.pos


def stamp_reader(msg_type: str):
    """``f(buf) -> ns``: the step time of a serialized message of ``msg_type``."""
    if msg_type == 'std_msgs/msg/Float64MultiArray':
        return ArrayStamp()
    if msg_type in ('nav_msgs/msg/Odometry', 'geometry_msgs/msg/WrenchStamped',
                    'rosgraph_msgs/msg/Clock', 'rcl_interfaces/msg/ParameterEvent'):
        return time_stamp_ns
    raise ValueError(f'no step time for type {msg_type}')
