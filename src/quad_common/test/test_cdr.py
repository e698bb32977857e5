"""The direct CDR codecs agree with rclpy's serialization both ways.

Bytes are compared through the decoders, not directly: rmw's serializer leaves its padding
bytes uninitialised, so two correct encodings may differ there.
"""
import math
import random

import pytest
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

from quad_common import cdr, layouts
from quad_common.layouts import MessageError
from quad_common.records import odometry_row, wrench_row

rng = random.Random(7)


def rand_row(n):
    return [rng.uniform(-1e3, 1e3) for _ in range(n)]


@pytest.mark.parametrize('frame,child', [('world', 'base_link'), ('', 'b'), ('abc', 'odom12')])
def test_odometry(frame, child):
    for _ in range(20):
        row, sec, ns = rand_row(13), rng.randrange(0, 2**31), rng.randrange(0, 10**9)
        raw = cdr.encode_odometry(row, sec, ns, frame, child)
        msg = deserialize_message(raw, Odometry)
        assert odometry_row(msg) == tuple(row)
        assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (sec, ns)
        assert (msg.header.frame_id, msg.child_frame_id) == (frame, child)
        assert cdr.decode_odometry(serialize_message(msg)) == cdr.decode_odometry(raw)
        assert cdr.decode_odometry(raw) == ((sec, ns), frame, child, tuple(row))


@pytest.mark.parametrize('frame', ['base_link', '', 'xy'])
def test_wrench(frame):
    for _ in range(20):
        row, sec, ns = rand_row(6), rng.randrange(0, 2**31), rng.randrange(0, 10**9)
        raw = cdr.encode_wrench(row, sec, ns, frame)
        msg = deserialize_message(raw, WrenchStamped)
        assert wrench_row(msg) == tuple(row) and msg.header.frame_id == frame
        assert cdr.decode_wrench(serialize_message(msg)) == cdr.decode_wrench(raw)
        assert cdr.decode_wrench(raw) == ((sec, ns), frame, tuple(row))


@pytest.mark.parametrize('layout', layouts.ALL, ids=lambda lay: lay.name)
def test_array(layout):
    values = rand_row(layout.size)
    raw = cdr.encode_array(layout, values)
    msg = deserialize_message(raw, Float64MultiArray)
    assert [d.label for d in msg.layout.dim] == list(layout.fields)
    assert all(d.size == 1 and d.stride == 1 for d in msg.layout.dim)
    assert list(msg.data) == values
    assert cdr.decode_array(serialize_message(msg)) == cdr.decode_array(raw)
    assert cdr.decode_array(raw) == (layout.fields, tuple(values))


@pytest.mark.parametrize('layout', layouts.ALL, ids=lambda lay: lay.name)
def test_array_fast_path_equals_general_decoder(layout):
    values = rand_row(layout.size)
    raw = cdr.encode_array(layout, values)
    assert cdr.decode_array_as(layout, raw) == cdr.decode_array(raw)
    # other layouts, extra bytes or a changed label take the general path and still decode
    other = layouts.REFERENCE if layout is not layouts.REFERENCE else layouts.ROTOR_SPEEDS
    assert cdr.decode_array_as(other, raw) == cdr.decode_array(raw)
    assert cdr.decode_array_as(layout, raw + b'\x00' * 8)[0] == layout.fields
    renamed = raw.replace(b't\x00', b'T\x00', 1)
    assert cdr.decode_array_as(layout, renamed)[0][0] == 'T'


def test_array_decoder_reads_foreign_layouts():
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label='abcde', size=3, stride=3)]
    msg.data = [1.0, math.inf, math.nan]
    labels, data = cdr.decode_array(serialize_message(msg))
    assert labels == ('abcde',) and data[:2] == (1.0, math.inf) and math.isnan(data[2])
    empty = serialize_message(Float64MultiArray())
    assert cdr.decode_array(empty) == ((), ())


def test_clock():
    raw = cdr.encode_clock(12, 340000000)
    msg = deserialize_message(raw, Clock)
    assert (msg.clock.sec, msg.clock.nanosec) == (12, 340000000)
    assert cdr.decode_clock(serialize_message(msg)) == cdr.decode_clock(raw)
    assert cdr.decode_clock(raw) == (12, 340000000)


def test_truncated_bytes_raise_message_error():
    raw = cdr.encode_odometry(rand_row(13), 1, 2, 'world', 'base_link')
    for cut in (0, 3, 10, 40, len(raw) - 1):
        with pytest.raises(MessageError):
            cdr.decode_odometry(raw[:cut])
    arr = cdr.encode_array(layouts.REFERENCE, rand_row(12))
    for cut in (5, 30, len(arr) - 3):
        with pytest.raises(MessageError):
            cdr.decode_array(arr[:cut])
