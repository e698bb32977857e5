"""The direct CDR codecs agree with rclpy's serialization both ways.

Bytes are compared through the decoders, not directly: rmw's serializer leaves its padding
bytes uninitialised, so two correct encodings may differ there.
"""
import math
import random

import pytest
from geometry_msgs.msg import WrenchStamped
from hypothesis import given, settings
from hypothesis import strategies as st
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

from quad_common import layouts
from quad_common.layouts import MessageError
from quad_ros import cdr

rng = random.Random(7)


def odometry_row(msg):
    """The 13 numbers of an rclpy Odometry, read field by field (independent of cdr)."""
    p, q = msg.pose.pose.position, msg.pose.pose.orientation
    v, w = msg.twist.twist.linear, msg.twist.twist.angular
    return (p.x, p.y, p.z, q.x, q.y, q.z, q.w, v.x, v.y, v.z, w.x, w.y, w.z)


def wrench_row(msg):
    f, t = msg.wrench.force, msg.wrench.torque
    return (f.x, f.y, f.z, t.x, t.y, t.z)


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
    # a 1-D array as MultiArrayLayout intends: one dimension, size = stride = the values,
    # labelled with the field names in order
    (dim,) = msg.layout.dim
    assert dim.label == ','.join(layout.fields) and dim.size == dim.stride == layout.size
    assert msg.layout.data_offset == 0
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
    renamed = raw.replace(b't,', b'T,', 1)
    assert cdr.decode_array_as(layout, renamed)[0][0] == 'T'


@pytest.mark.parametrize('layout', layouts.ALL, ids=lambda lay: lay.name)
def test_arrays_of_earlier_bags_one_dimension_per_field_still_read(layout):
    values = rand_row(layout.size)
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=n, size=1, stride=1) for n in layout.fields]
    msg.data = values
    labels, data = cdr.decode_array_as(layout, serialize_message(msg))
    assert labels == layout.fields
    assert layout.check(labels, data) == tuple(values)
    # and both forms give the same values through the checked path
    assert layout.check(*cdr.decode_array(cdr.encode_array(layout, values))) == tuple(values)


def test_array_labels_that_name_other_fields_are_refused():
    layout = layouts.WIND_VELOCITY
    msg = Float64MultiArray()
    swapped = list(layout.fields)
    swapped[1], swapped[2] = swapped[2], swapped[1]
    msg.layout.dim = [MultiArrayDimension(label=','.join(swapped), size=layout.size,
                                          stride=layout.size)]
    msg.data = rand_row(layout.size)
    with pytest.raises(MessageError, match='is not the wind_velocity layout'):
        layout.check(*cdr.decode_array(serialize_message(msg)))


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


def test_odometry_covariances_are_written():
    pose = [float(i) for i in range(36)]
    twist = [0.5 * i for i in range(36)]
    raw = cdr.encode_odometry(rand_row(13), 1, 2, 'world', 'base_link',
                              cdr.covariance_bytes(pose), cdr.covariance_bytes(twist))
    msg = deserialize_message(raw, Odometry)
    assert list(msg.pose.covariance) == pose and list(msg.twist.covariance) == twist
    with pytest.raises(MessageError, match='36 values'):
        cdr.covariance_bytes([0.0] * 35)


@pytest.mark.parametrize('header', [b'\x00\x00\x00\x00', b'\x00\x01\x00\x01',
                                    b'\x00\x02\x00\x00', b'\x01\x01\x00\x00'])
def test_only_plain_little_endian_cdr_is_accepted(header):
    raw = cdr.encode_wrench(rand_row(6), 1, 2, 'base_link')
    with pytest.raises(MessageError, match='unsupported CDR encapsulation'):
        cdr.decode_wrench(header + raw[4:])
    with pytest.raises(MessageError, match='unsupported CDR encapsulation'):
        cdr.time_stamp_ns(header + raw[4:])


def test_stamp_reader_agrees_with_rclpy():
    for _ in range(20):
        sec, ns = rng.randrange(0, 2**31), rng.randrange(0, 10**9)
        msg = WrenchStamped()
        msg.header.stamp.sec, msg.header.stamp.nanosec = sec, ns
        assert cdr.stamp_reader('geometry_msgs/msg/WrenchStamped')(serialize_message(msg)) == \
            sec * 10**9 + ns
        clock = Clock()
        clock.clock.sec, clock.clock.nanosec = sec, ns
        assert cdr.stamp_reader('rosgraph_msgs/msg/Clock')(serialize_message(clock)) == \
            sec * 10**9 + ns
    read = cdr.stamp_reader('std_msgs/msg/Float64MultiArray')
    for layout in layouts.ALL:
        t = rng.uniform(0, 1e4)
        assert read(cdr.encode_array(layout, [t] + rand_row(layout.size - 1))) == round(t * 1e9)
    foreign = Float64MultiArray(data=[2.5, 1.0])
    assert read(serialize_message(foreign)) == 2_500_000_000


@pytest.mark.parametrize('t', [-1.0, 1e308, math.inf, math.nan])
def test_stamp_reader_refuses_times_a_bag_cannot_hold(t):
    with pytest.raises(MessageError, match='not a valid simulated time'):
        cdr.stamp_reader('std_msgs/msg/Float64MultiArray')(
            cdr.encode_array(layouts.REFERENCE, [t] + rand_row(11)))


def test_negative_header_stamp_is_refused():
    msg = WrenchStamped()
    msg.header.stamp.sec = -5
    with pytest.raises(MessageError, match='not a valid simulated time'):
        cdr.time_stamp_ns(serialize_message(msg))
    with pytest.raises(MessageError, match='no step time'):
        cdr.stamp_reader('std_msgs/msg/Float64MultiArray')(
            serialize_message(Float64MultiArray()))


# ---- step time from raw bytes (the recorder's bag timestamps) -------------------------------

labels = st.text(alphabet=st.characters(codec='utf-8', exclude_characters='\x00'), max_size=9)


@settings(max_examples=300, deadline=None)
@given(names=st.lists(labels, max_size=12),
       data=st.lists(st.floats(allow_nan=False, allow_infinity=False, width=64,
                               min_value=0.0, max_value=1e6), min_size=1, max_size=14),
       offset=st.integers(0, 2**31 - 1), size=st.integers(0, 2**31 - 1))
def test_array_stamp_matches_deserializer(names, data, offset, size):
    from std_msgs.msg import Float64MultiArray, MultiArrayDimension
    m = Float64MultiArray()
    m.layout.dim = [MultiArrayDimension(label=n, size=size, stride=size) for n in names]
    m.layout.data_offset = offset
    m.data = data
    raw = serialize_message(m)
    stamp = cdr.ArrayStamp()
    assert stamp(raw) == int(round(data[0] * 1e9))
    assert stamp(raw) == int(round(data[0] * 1e9))  # cached offset path


def test_array_stamp_cache_follows_layout_changes():
    from std_msgs.msg import Float64MultiArray, MultiArrayDimension
    stamp = cdr.ArrayStamp()
    for n, t in ((3, 0.5), (5, 1.25), (3, 2.0), (0, 3.0)):
        m = Float64MultiArray()
        m.layout.dim = [MultiArrayDimension(label='abcdefg'[:i + 1]) for i in range(n)]
        m.data = [t] + [9.0] * n
        assert stamp(serialize_message(m)) == int(round(t * 1e9))
    with pytest.raises(MessageError):
        stamp(serialize_message(Float64MultiArray()))  # no data: no step time
    with pytest.raises(MessageError):
        stamp(b'\x07\x07garbage')


@settings(max_examples=100, deadline=None)
@given(sec=st.integers(0, 2**31 - 1), nsec=st.integers(0, 999_999_999))
def test_header_and_clock_stamps(sec, nsec):
    from geometry_msgs.msg import WrenchStamped
    from nav_msgs.msg import Odometry
    from rosgraph_msgs.msg import Clock
    for msg in (Odometry(), WrenchStamped()):
        msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nsec
        msg.header.frame_id = 'base_link'
        assert cdr.time_stamp_ns(serialize_message(msg)) == sec * 1_000_000_000 + nsec
    c = Clock()
    c.clock.sec, c.clock.nanosec = sec, nsec
    assert cdr.time_stamp_ns(serialize_message(c)) == sec * 1_000_000_000 + nsec
