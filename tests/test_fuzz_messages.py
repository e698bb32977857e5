"""Fuzz the message parsers and the parameter specs (hypothesis, no graph).

Every parser either returns a usable value (finite floats, the right number of them, a step
index >= 0) or raises the project's own error (``MessageError`` for messages,
``ParameterError`` for parameters), never anything else: a node's subscription callback only
turns those into a logged rejection, anything else would escape into the executor.  Conversely
a well-formed message on the step grid must be accepted.
"""
from __future__ import annotations

import math

import pytest
from builtin_interfaces.msg import Time
from geometry_msgs.msg import WrenchStamped
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

from quad_common import graph, layouts
from quad_common.layouts import MessageError
from quad_common.measurement import Measurement, measure
from quad_common.parameters import ParameterError, ParamSpec
from quad_ros import codecs


# The nodes parse serialized bytes (quad_ros.codecs); a well-formed rclpy message is
# serialized by rclpy itself first, so these cases test the whole path a message takes.
def parse_array_raw(layout, buf, dt):
    return codecs.parse_array(layout, buf, dt)


def parse_odometry_raw(buf, dt):
    k, row = codecs.parse_odometry(buf, dt)
    return k, row, measure(row)


def parse_wrench_raw(buf, dt):
    return codecs.parse_wrench(buf, dt)


def parse_clock_raw(buf, dt):
    return codecs.parse_clock(buf, dt)


def parse_array(layout, msg, dt):
    return parse_array_raw(layout, serialize_message(msg), dt)


def parse_odometry(msg, dt):
    return parse_odometry_raw(serialize_message(msg), dt)


def parse_wrench(msg, dt):
    return parse_wrench_raw(serialize_message(msg), dt)


def odometry_msg(row, stamp):
    msg = Odometry()
    msg.header.stamp = stamp
    msg.header.frame_id, msg.child_frame_id = 'world', 'base_link'
    p, q = msg.pose.pose.position, msg.pose.pose.orientation
    v, w = msg.twist.twist.linear, msg.twist.twist.angular
    (p.x, p.y, p.z, q.x, q.y, q.z, q.w, v.x, v.y, v.z, w.x, w.y, w.z) = row
    return msg

SETTINGS = settings(max_examples=300, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])

#: Any double: finite of every magnitude, NaN, +-inf, subnormals, -0.0.
any_float = st.floats(allow_nan=True, allow_infinity=True)
finite = st.floats(allow_nan=False, allow_infinity=False)
#: Mostly finite (so that the deeper checks are reached), sometimes not.
mostly_finite = st.one_of(finite, finite, finite, any_float)
time_steps = st.sampled_from([1e-4, 1e-3, 0.005, 0.01, 0.02, 0.1])
uint32 = st.integers(0, 2**32 - 1)
int32 = st.integers(-2**31, 2**31 - 1)


def _all_finite(values) -> bool:
    return all(isinstance(v, float) and math.isfinite(v) for v in values)


def _array(labels, data) -> Float64MultiArray:
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=lb, size=1, stride=1) for lb in labels]
    msg.data = [float(v) for v in data]
    return msg


def _stamp(sec: int, nanosec: int) -> Time:
    return Time(sec=sec, nanosec=nanosec)


def _check_step(k) -> None:
    assert isinstance(k, int) and k >= 0


# --- Float64MultiArray ------------------------------------------------------------------------
@st.composite
def labels_for(draw, layout: layouts.Layout):
    """The layout's labels, a mutation of them, or random text."""
    fields = list(layout.fields)
    kind = draw(st.sampled_from(['exact', 'exact', 'shuffled', 'dropped', 'extra', 'renamed',
                                 'random', 'other_layout']))
    if kind == 'exact':
        return fields
    if kind == 'shuffled':
        return draw(st.permutations(fields))
    if kind == 'dropped':
        i = draw(st.integers(0, len(fields) - 1))
        return fields[:i] + fields[i + 1:]
    if kind == 'extra':
        return fields + [draw(st.text(max_size=8))]
    if kind == 'renamed':
        i = draw(st.integers(0, len(fields) - 1))
        return fields[:i] + [draw(st.text(max_size=8))] + fields[i + 1:]
    if kind == 'other_layout':
        return list(draw(st.sampled_from(layouts.ALL)).fields)
    return draw(st.lists(st.text(max_size=8), max_size=14))


@st.composite
def array_cases(draw):
    layout = draw(st.sampled_from(layouts.ALL))
    labels = draw(labels_for(layout))
    n = draw(st.one_of(st.just(layout.size), st.integers(0, 16)))
    data = draw(st.lists(mostly_finite, min_size=n, max_size=n))
    if data and draw(st.booleans()):  # a time on the grid, most of the time
        data[0] = draw(st.integers(-3, 10**6)) * draw(time_steps)
    return layout, labels, data


@SETTINGS
@given(array_cases(), time_steps)
@example((layouts.ATTITUDE_SETPOINT, list(layouts.ATTITUDE_SETPOINT.fields),
          [1e305, 0.0, 0.0, 0.0, 0.0]), 1e-4)          # t / dt overflows to inf
def test_parse_array_returns_valid_values_or_raises_message_error(case, dt):
    layout, labels, data = case
    try:
        k, values = parse_array(layout, _array(labels, data), dt)
    except MessageError:
        return
    _check_step(k)
    assert len(values) == layout.size - 1
    assert _all_finite(values)
    # only a message with exactly the layout's labels (or none: read by position, as a
    # plain Float64MultiArray(data=...) comes) and length may pass
    assert list(labels) in (list(layout.fields), []) and len(data) == layout.size


@SETTINGS
@given(st.sampled_from(layouts.ALL), time_steps, st.integers(0, 10**6), st.data())
def test_a_plain_array_without_layout_is_read_by_position(layout, dt, k, data):
    """What plain rclpy sends (``Float64MultiArray(data=[...])``, no ``layout.dim``): the
    values in the documented field order; a wrong length or a non-finite value is still
    refused."""
    values = data.draw(st.lists(finite, min_size=layout.size - 1, max_size=layout.size - 1))
    plain = Float64MultiArray(data=[k * dt, *values])
    step, parsed = parse_array(layout, plain, dt)
    assert step == k and parsed == tuple(values)
    with pytest.raises(MessageError, match='values'):
        parse_array(layout, Float64MultiArray(data=[k * dt, *values, 0.0]), dt)
    with pytest.raises(MessageError, match='not finite'):
        parse_array(layout, Float64MultiArray(data=[k * dt, *values[:-1], math.nan]), dt)


@SETTINGS
@given(st.sampled_from(layouts.ALL), time_steps, st.integers(0, 10**6), st.data())
def test_parse_array_accepts_every_well_formed_message(layout, dt, k, data):
    values = data.draw(st.lists(finite, min_size=layout.size - 1, max_size=layout.size - 1))
    step, parsed = parse_array(layout, _array(layout.fields, [k * dt, *values]), dt)
    assert step == k
    assert parsed == tuple(values)


# --- Odometry ---------------------------------------------------------------------------------
@st.composite
def quaternions(draw):
    """Unit quaternions (incl. gimbal lock), near-unit, and arbitrary four floats."""
    kind = draw(st.sampled_from(['unit', 'unit', 'gimbal', 'scaled', 'raw']))
    if kind == 'raw':
        return tuple(draw(st.lists(mostly_finite, min_size=4, max_size=4)))
    if kind == 'gimbal':  # pitch exactly +-90 degrees (cos(pitch) ~ 0 in the Euler rates)
        s = draw(st.sampled_from([1.0, -1.0]))
        h = math.sqrt(0.5)
        return (0.0, s * h, 0.0, h)
    v = draw(st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4))
    norm = math.sqrt(sum(c * c for c in v))
    assume(norm > 1e-3)
    scale = 1.0 if kind == 'unit' else draw(st.floats(0.5, 1.5))
    return tuple(c * scale / norm for c in v)


@st.composite
def odometry_rows(draw):
    position = draw(st.lists(mostly_finite, min_size=3, max_size=3))
    q = draw(quaternions())
    rest = draw(st.lists(mostly_finite, min_size=6, max_size=6))
    return (*position, *q, *rest)


def _odometry(row, stamp: Time) -> Odometry:
    return odometry_msg(tuple(float(v) for v in row), stamp)


def _check_measurement(meas: Measurement) -> None:
    for name in ('position', 'velocity', 'euler', 'euler_rates', 'body_rates', 'thrust_axis'):
        value = getattr(meas, name)
        assert len(value) == 3, name
        assert _all_finite(value), f'{name} = {value}'


@SETTINGS
@given(odometry_rows(), int32, uint32, time_steps)
def test_parse_odometry_returns_valid_values_or_raises_message_error(row, sec, nanosec, dt):
    try:
        k, parsed_row, meas = parse_odometry(_odometry(row, _stamp(sec, nanosec)), dt)
    except MessageError:
        return
    _check_step(k)
    assert len(parsed_row) == 13 and _all_finite(parsed_row)
    _check_measurement(meas)


@SETTINGS
@given(st.one_of(odometry_rows(), st.lists(any_float, max_size=20)))
@example((0.0, 0.0, 0.0, 0.0, 0.7043607250604991, 0.08804509063256238, 0.7043607250604991,
          0.0, 0.0, 0.0, 0.0, 2.2384066650175022e307, 0.0))   # finite, but the rates overflow
def test_measure_returns_finite_values_or_raises_message_error(row):
    try:
        meas = measure(row)
    except MessageError:
        return
    assert len(row) == 13
    _check_measurement(meas)


@SETTINGS
@given(st.lists(st.floats(-100.0, 100.0), min_size=3, max_size=3), st.data())
def test_measure_accepts_a_unit_quaternion_and_moderate_rates(position, data):
    q = data.draw(quaternions().filter(lambda q: _all_finite(q) and
                                       abs(math.sqrt(sum(c * c for c in q)) - 1.0) < 1e-9))
    rates = data.draw(st.lists(st.floats(-1e3, 1e3), min_size=6, max_size=6))
    meas = measure((*position, *q, *rates))
    _check_measurement(meas)


# --- WrenchStamped ----------------------------------------------------------------------------
@SETTINGS
@given(st.lists(mostly_finite, min_size=6, max_size=6), int32, uint32, time_steps)
def test_parse_wrench_returns_valid_values_or_raises_message_error(row, sec, nanosec, dt):
    msg = WrenchStamped()
    msg.header.stamp = _stamp(sec, nanosec)
    f, t = msg.wrench.force, msg.wrench.torque
    f.x, f.y, f.z, t.x, t.y, t.z = (float(v) for v in row)
    try:
        k, parsed = parse_wrench(msg, dt)
    except MessageError:
        return
    _check_step(k)
    assert len(parsed) == 6 and _all_finite(parsed)


# --- parameters -------------------------------------------------------------------------------
SPECS = sorted(graph.all_parameter_specs().values(), key=lambda s: s.name)

scalars = st.one_of(st.none(), st.booleans(), st.integers(), st.integers(-10**400, 10**400),
                    any_float, st.text(max_size=10), st.binary(max_size=4))
values = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=7),
                                                      st.tuples(inner, inner, inner),
                                                      st.dictionaries(st.text(max_size=3),
                                                                      inner, max_size=3)),
                      max_leaves=10)


def _in_range(spec: ParamSpec, v: float) -> bool:
    return ((spec.low is None or v >= spec.low) and (spec.high is None or v <= spec.high))


def _check_valid(spec: ParamSpec, out) -> None:
    if spec.type == 'bool':
        assert isinstance(out, bool)
    elif spec.type == 'str':
        assert isinstance(out, str) and (not spec.choices or out in spec.choices)
    elif spec.type == 'int':
        assert isinstance(out, int) and not isinstance(out, bool) and _in_range(spec, out)
    elif spec.type == 'float':
        assert isinstance(out, float) and math.isfinite(out) and _in_range(spec, out)
    else:
        assert isinstance(out, tuple)
        assert spec.length is None or len(out) == spec.length
        assert all(isinstance(v, float) and math.isfinite(v) and _in_range(spec, v)
                   for v in out)


def _validate(spec: ParamSpec, value) -> None:
    try:
        out = spec.validate(value)
    except ParameterError as err:
        assert err.name == spec.name
        assert str(err).startswith(f"invalid parameter '{spec.name}' = ")
        return
    _check_valid(spec, out)


@pytest.mark.parametrize('spec', SPECS, ids=[s.name for s in SPECS])
@settings(max_examples=60, deadline=None)
@given(value=values)
@example(value=10**400)                               # an int beyond the float range
@example(value=[10**400, 0, 0])
def test_param_spec_validate_returns_valid_value_or_raises_parameter_error(spec, value):
    _validate(spec, value)


@pytest.mark.parametrize('spec', SPECS, ids=[s.name for s in SPECS])
@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_param_spec_validate_near_its_range(spec, data):
    """Values of the right shape around the bounds (where off-by-one mistakes live)."""
    edges = [v for v in (spec.low, spec.high) if v is not None]
    near = st.one_of(any_float, st.sampled_from(edges) if edges else finite,
                     st.sampled_from([math.nextafter(e, d) for e in edges
                                      for d in (-math.inf, math.inf)] or [0.0]))
    if spec.type == 'float_list':
        n = spec.length if spec.length is not None else 3
        value = data.draw(st.one_of(st.lists(near, min_size=n, max_size=n),
                                    st.lists(near, max_size=n + 2)))
    elif spec.type == 'int':
        value = data.draw(st.one_of(st.integers(-5, 300), near))
    elif spec.type == 'str':
        value = data.draw(st.one_of(st.sampled_from(spec.choices or ('',)), st.text(max_size=8)))
    else:
        value = data.draw(near)
    _validate(spec, value)


def test_param_spec_validate_accepts_its_default():
    for spec in SPECS:
        assert spec.validate(spec.default) == spec.default, spec.name


# --- serialized CDR, as the lockstep nodes receive it -----------------------------------------
@st.composite
def mutated(draw, valid: bytes):
    """``valid`` bytes, truncated, extended, or with a few bytes overwritten."""
    buf = bytearray(valid)
    kind = draw(st.sampled_from(['same', 'truncate', 'extend', 'flip', 'flip', 'random']))
    if kind == 'truncate':
        del buf[draw(st.integers(0, max(len(buf) - 1, 0))):]
    elif kind == 'extend':
        buf += draw(st.binary(min_size=1, max_size=64))
    elif kind == 'flip':
        for _ in range(draw(st.integers(1, 4))):
            if buf:
                buf[draw(st.integers(0, len(buf) - 1))] = draw(st.integers(0, 255))
    elif kind == 'random':
        return draw(st.binary(max_size=700))
    return bytes(buf)


def _serialized(msg) -> bytes:
    return serialize_message(msg)


@SETTINGS
@given(array_cases(), time_steps, st.data())
def test_parse_array_raw_returns_valid_values_or_raises_message_error(case, dt, data):
    layout, labels, values = case
    buf = data.draw(mutated(_serialized(_array(labels, values))))
    try:
        k, parsed = parse_array_raw(layout, buf, dt)
    except MessageError:
        return
    _check_step(k)
    assert len(parsed) == layout.size - 1 and _all_finite(parsed)


@SETTINGS
@given(odometry_rows(), int32, uint32, time_steps, st.data())
def test_parse_odometry_raw_returns_valid_values_or_raises_message_error(row, sec, nanosec, dt,
                                                                         data):
    msg = _odometry(row, _stamp(sec, nanosec))
    msg.header.frame_id = data.draw(st.sampled_from(['world', '', 'x' * 9]))
    buf = data.draw(mutated(_serialized(msg)))
    try:
        k, parsed_row, meas = parse_odometry_raw(buf, dt)
    except MessageError:
        return
    _check_step(k)
    assert len(parsed_row) == 13 and _all_finite(parsed_row)
    _check_measurement(meas)


@SETTINGS
@given(st.lists(mostly_finite, min_size=6, max_size=6), int32, uint32, time_steps, st.data())
def test_parse_wrench_raw_returns_valid_values_or_raises_message_error(row, sec, nanosec, dt,
                                                                       data):
    msg = WrenchStamped()
    msg.header.stamp = _stamp(sec, nanosec)
    msg.header.frame_id = data.draw(st.sampled_from(['base_link', '', 'abc']))
    f, t = msg.wrench.force, msg.wrench.torque
    f.x, f.y, f.z, t.x, t.y, t.z = (float(v) for v in row)
    buf = data.draw(mutated(_serialized(msg)))
    try:
        k, parsed = parse_wrench_raw(buf, dt)
    except MessageError:
        return
    _check_step(k)
    assert len(parsed) == 6 and _all_finite(parsed)


@SETTINGS
@given(int32, uint32, time_steps, st.data())
def test_parse_clock_raw_returns_a_step_or_raises_message_error(sec, nanosec, dt, data):
    from rosgraph_msgs.msg import Clock

    buf = data.draw(mutated(_serialized(Clock(clock=_stamp(sec, nanosec)))))
    try:
        k = parse_clock_raw(buf, dt)
    except MessageError:
        return
    _check_step(k)


@SETTINGS
@given(st.sampled_from(layouts.ALL), time_steps, st.integers(0, 10**6), st.data())
def test_parse_array_raw_accepts_every_well_formed_message(layout, dt, k, data):
    values = data.draw(st.lists(finite, min_size=layout.size - 1, max_size=layout.size - 1))
    step, parsed = parse_array_raw(layout, _serialized(_array(layout.fields, [k * dt, *values])),
                                   dt)
    assert step == k and parsed == tuple(values)


def test_parse_array_raw_rejects_a_step_time_that_overflows():
    layout = layouts.WIND_VELOCITY
    buf = _serialized(_array(layout.fields, [1e305, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]))
    with pytest.raises(MessageError):
        parse_array_raw(layout, buf, 1e-4)
