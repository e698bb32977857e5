"""Tests of the geometric SE(3) baseline (Lee, Leok, McClamroch, CDC 2010; SPEC.md section 11).

* The attitude error ``e_R = vee(R_d^T R - R^T R_d) / 2`` and ``e_W`` on hand-built rotations
  with exact answers, and on random ones against an independent axis-angle computation (scipy).
* Hover equilibrium: exactly ``U1 = m g``, level set-point and zero moments.
* The desired attitude of a pure x (y) acceleration has the sign that accelerates the plant
  that way (checked on the plant's own derivative), and the attitude law turns towards it.
* The set-point's ZYX transport of ``R_d`` is exact; ``virtual_from_torques`` inverts eq 27.
* Closed loop on the plant (no ROS): offset hover, step, and the paper's helix without and
  with the paper's Dryden wind.
"""
import math

import numpy as np
import pytest
from flights import fly, paper_params
from scipy.spatial.transform import Rotation

from quad_common.graph import parameter_specs
from quad_common.interfaces import AttitudeLaw, PositionLaw
from quad_common.measurement import measure
from quad_common.parameters import defaults
from quad_common.rotations import quaternion_wxyz_from_euler, rotation_from_euler
from quad_common.samples import AttitudeSetpoint, ReferenceSample
from quad_control import so3
from quad_control.equations import torques_from_virtual, virtual_from_torques
from quad_control.laws.se3 import (
    PARAMETERS,
    SE3_ATTITUDE_PARAMETERS,
    SE3_POSITION_PARAMETERS,
    SE3AttitudeLaw,
    SE3PositionLaw,
)
from quad_sim.plant import Plant, PlantConfig

ZERO3 = (0.0, 0.0, 0.0)


@pytest.fixture(scope='module')
def params():
    return paper_params(trajectory='hover')


def laws(params, **extra):
    own = {**defaults(PARAMETERS), **extra}
    return (SE3PositionLaw({**params['position_controller'], **own}),
            SE3AttitudeLaw({**params['attitude_controller'], **own}))


def rz(a):
    return rotation_from_euler(0.0, 0.0, a)


def rx(a):
    return rotation_from_euler(a, 0.0, 0.0)


def state_measurement(position=(0.0, 0.0, 0.0), velocity=ZERO3, euler=ZERO3, rates=ZERO3):
    """A Measurement built through ``measure`` from a plant-like odometry row."""
    qw, qx, qy, qz = quaternion_wxyz_from_euler(*euler)
    r = np.array(rotation_from_euler(*euler)).reshape(3, 3)
    vb = r.T @ np.asarray(velocity, float)
    return measure((*position, qx, qy, qz, qw, *vb, *rates))


def test_registered_and_built_by_the_controller_nodes(params):
    """The registries hold the law; the host node declares its parameters (prefixed, each with
    a description and a valid default) and builds it from its own validated parameters."""
    from quad_control.laws import ATTITUDE_LAWS, POSITION_LAWS
    for registry, proto, node, specs in (
            (POSITION_LAWS, PositionLaw, 'position_controller', SE3_POSITION_PARAMETERS),
            (ATTITUDE_LAWS, AttitudeLaw, 'attitude_controller', SE3_ATTITUDE_PARAMETERS)):
        assert 'se3' in registry
        law = registry.create('se3', params[node])
        assert isinstance(law, proto)
        node_names = {p.name for p in parameter_specs(node)}
        for spec in specs:
            assert spec.name.startswith('se3_') and spec.name in node_names
            assert spec.description and spec.validate(spec.default) == spec.default


# --- attitude and rate errors -------------------------------------------------------------------

def test_attitude_error_of_a_pure_yaw():
    # R = Rz(a), R_d = I: R_d^T R - R^T R_d = Rz(a) - Rz(-a) has (1,0) entry 2 sin a and (0,1)
    # entry -2 sin a and nothing else, so e_R = (0, 0, sin a). Swapping R and R_d flips the sign.
    # Tolerance 1e-15: e_R's entry is 0.5 (sin a - (-sin a)), exact up to one rounding of sin.
    a = 0.3
    np.testing.assert_allclose(so3.attitude_error(so3.IDENTITY, rz(a)), (0, 0, math.sin(a)),
                               rtol=0, atol=1e-15)
    np.testing.assert_allclose(so3.attitude_error(rz(a), so3.IDENTITY), (0, 0, -math.sin(a)),
                               rtol=0, atol=1e-15)


def test_attitude_error_of_a_pure_roll():
    # R = Rx(a), R_d = Rx(b): R_d^T R = Rx(a - b), so e_R = (sin(a - b), 0, 0) exactly in
    # exact arithmetic. Tolerance 1e-15: the product forms cos a cos b + sin a sin b etc., a few
    # roundings of O(1) numbers (ulp 1.1e-16).
    for a, b in ((0.4, 0.0), (0.4, -0.25), (-1.0, 0.3)):
        np.testing.assert_allclose(so3.attitude_error(rx(b), rx(a)), (math.sin(a - b), 0, 0),
                                   rtol=0, atol=1e-15)


def test_attitude_error_against_axis_angle():
    # Independent check: if R_d^T R = exp(theta hat(n)) then R_d^T R - (R_d^T R)^T =
    # 2 sin(theta) hat(n) (Rodrigues), so e_R = sin(theta) n; theta n is scipy's rotation vector
    # of R_d^T R (computed by scipy through quaternions, not by the vee map). Tolerance 1e-12:
    # scipy's matrix -> quaternion -> rotvec round trip loses a few ulp (more near theta = pi).
    rng = np.random.default_rng(3)
    for _ in range(200):
        r = Rotation.random(random_state=rng).as_matrix()
        r_d = Rotation.random(random_state=rng).as_matrix()
        rv = Rotation.from_matrix(r_d.T @ r).as_rotvec()
        theta = np.linalg.norm(rv)
        expected = math.sin(theta) * rv / theta
        got = so3.attitude_error(tuple(r_d.ravel()), tuple(r.ravel()))
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)


def test_hat_and_vee():
    # hat(w) v = w x v and vee(hat(w)) = w (definitions, Lee et al. 2010 section II); exact.
    rng = np.random.default_rng(4)
    for _ in range(20):
        w, v = rng.normal(size=3), rng.normal(size=3)
        np.testing.assert_allclose(so3.matvec(so3.hat(w), v), np.cross(w, v), rtol=0,
                                   atol=1e-15)
        assert so3.vee(so3.hat(w)) == tuple(w)


def test_angular_velocity_error():
    # e_W = eta - R^T R_d eta_d (Lee et al. 2010 eq 11). eta_d = 0 gives eta exactly (what the
    # attitude law uses); R = R_d gives eta - eta_d; a general case against numpy.
    # Tolerance 1e-14: two 3x3 products of O(1) numbers.
    rng = np.random.default_rng(5)
    for _ in range(20):
        r = Rotation.random(random_state=rng).as_matrix()
        r_d = Rotation.random(random_state=rng).as_matrix()
        eta, eta_d = rng.normal(size=3), rng.normal(size=3)
        rt, rdt = tuple(r.ravel()), tuple(r_d.ravel())
        assert so3.angular_velocity_error(eta, rt, rdt) == tuple(eta)
        np.testing.assert_allclose(so3.angular_velocity_error(eta, rt, rt, eta_d), eta - eta_d,
                                   rtol=0, atol=1e-14)
        np.testing.assert_allclose(so3.angular_velocity_error(eta, rt, rdt, eta_d),
                                   eta - r.T @ r_d @ eta_d, rtol=0, atol=1e-14)


# --- equilibrium and signs ----------------------------------------------------------------------

def test_hover_equilibrium_is_exact(params):
    # At the reference, at rest, level: e_x = e_v = 0, the integral stays 0, so
    # F_d = m g e3 exactly, U1 = F_d . e3 = m g, b3_d = e3, R_d = I (yaw 0) and e_R = e_W = 0,
    # eta x I eta = 0: zero moments. Every operation is on exact zeros or one product m * g,
    # so equality is exact (no tolerance).
    pos, att = laws(params)
    m, g = params['position_controller']['mass'], params['position_controller']['gravity']
    ref = ReferenceSample(0.5, 0.0, 3.0, 0, 0, 0, 0, 0, 0, 0, 0)
    meas = state_measurement(position=(0.5, 0.0, 3.0))
    for _ in range(200):
        sp = pos.step(meas, ref, ZERO3)
        cmd = att.step(meas, sp, ZERO3)
        assert sp == (0.0, 0.0, 0.0, m * g)
        assert cmd.control == (m * g, 0.0, 0.0, 0.0)
        assert cmd.virtual == (0.0, 0.0, 0.0)
    # not vacuous: 0.1 m low asks for more thrust
    assert pos.step(state_measurement(position=(0.5, 0.0, 2.9)), ref, ZERO3).thrust > m * g


def _plant_derivative(plant, control):
    return plant.derivative(control, ZERO3)


def test_pure_x_and_y_acceleration_attitude_signs(params):
    # A reference acceleration a along +x (no error): F_d = m (a e1 + g e3), b3_d tilts towards
    # +x, R_d = Ry(theta) with theta = atan(a / g) > 0 (positive pitch accelerates +x in FLU/ZYX:
    # R e3 = (sin theta, 0, cos theta)). Along +y: roll = -atan(a / g) (R e3 = (0, -sin phi, ..)).
    # Checked on the plant's own derivative (rotor aero off, so no wind force): set to R_d and
    # given |F_d| it accelerates by a e1 (e2) and not vertically. Tolerances 1e-12: sums of
    # products of O(10) numbers through the mixer's inverse and forward (ulp ~1e-15).
    a = 1.0
    pos, att = laws(params)
    m, g = params['position_controller']['mass'], params['position_controller']['gravity']
    pp = {**params['plant'], 'rotor_aero_enabled': False}
    meas = state_measurement(position=(0.5, 0.0, 3.0))
    for axis, expected in ((0, (0.0, math.atan(a / g), 0.0)), (1, (-math.atan(a / g), 0.0, 0.0))):
        acc = [0.0, 0.0, 0.0]
        acc[axis] = a
        sp = pos.step(meas, ReferenceSample(0.5, 0.0, 3.0, 0, 0, 0, *acc, 0, 0), ZERO3)
        np.testing.assert_allclose(sp[:3], expected, rtol=0, atol=1e-15)
        assert sp.thrust == pytest.approx(m * g, rel=1e-15)   # F_d . e3 of the level vehicle
        plant = Plant(PlantConfig.from_params({**pp, 'initial_euler': list(sp[:3]),
                                               'initial_position': [0.5, 0.0, 3.0]}))
        d = _plant_derivative(plant, (m * math.hypot(a, g), 0.0, 0.0, 0.0))
        np.testing.assert_allclose(d[3:6], acc, rtol=0, atol=1e-12)
        # the attitude law, still level, turns towards R_d: positive pitch (negative roll)
        # moment, and the level plant's body angular acceleration has that sign
        cmd = att.step(meas, sp, ZERO3)
        plant = Plant(PlantConfig.from_params({**pp, 'initial_position': [0.5, 0.0, 3.0]}))
        dw = _plant_derivative(plant, cmd.control)[10:13]
        if axis == 0:
            assert cmd.control.pitch_moment > 0.0 and dw[1] > 0.0
            assert abs(cmd.control.roll_moment) < 1e-15
        else:
            assert cmd.control.roll_moment < 0.0 and dw[0] < 0.0
            assert abs(cmd.control.pitch_moment) < 1e-15


def test_tilt_limit(params):
    # A horizontal acceleration of 5 g asks for a tilt atan(5) = 1.37 rad; R_d's thrust axis is
    # clipped to max_tilt (0.6 rad default) in the same vertical plane. Tolerance 1e-12: acos of
    # a cosine near 0.8 (condition ~2) of products of O(1) numbers.
    pos, _ = laws(params)
    max_tilt = params['position_controller']['max_tilt']
    meas = state_measurement(position=(0.5, 0.0, 3.0))
    g = params['position_controller']['gravity']
    sp = pos.step(meas, ReferenceSample(0.5, 0.0, 3.0, 0, 0, 0, 3 * g, 4 * g, 0, 0, 0), ZERO3)
    b3 = np.array(rotation_from_euler(*sp[:3])).reshape(3, 3)[:, 2]
    assert math.acos(b3[2]) == pytest.approx(max_tilt, abs=1e-12)
    assert math.atan2(b3[1], b3[0]) == pytest.approx(math.atan2(4, 3), abs=1e-12)


def test_setpoint_transport_rebuilds_r_d(params):
    # The position node sends R_d as ZYX roll, pitch, yaw; the attitude law rebuilds
    # Rz Ry Rx from them. For tilts below 90 degrees the ZYX angles are unique, so the round trip
    # is exact up to rounding (1e-12: atan2/asin/sin/cos of O(1) numbers, well conditioned for
    # pitch < 0.6 rad). Random desired forces and yaws, tilt within max_tilt.
    pos, _ = laws(params)
    rng = np.random.default_rng(6)
    meas = state_measurement(position=(0.5, 0.0, 3.0))
    for _ in range(100):
        acc = rng.uniform(-4.0, 4.0, 3)
        yaw = rng.uniform(-math.pi, math.pi)
        sp = pos.step(meas, ReferenceSample(0.5, 0.0, 3.0, 0, 0, 0, *acc, yaw, 0), ZERO3)
        np.testing.assert_allclose(rotation_from_euler(*sp[:3]), pos.desired_rotation,
                                   rtol=0, atol=1e-12)
        # and R_d is a rotation whose b1 lies in the plane of b3_d and b1_c (Lee's construction)
        r_d = np.array(pos.desired_rotation).reshape(3, 3)
        np.testing.assert_allclose(r_d.T @ r_d, np.eye(3), rtol=0, atol=1e-12)
        b1c = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        assert abs(np.dot(r_d[:, 1], b1c)) < 1e-12


def test_virtual_from_torques_inverts_torques_from_virtual():
    # Eq 27 and its inverse: V -> U -> V and U -> V -> U at random Euler rates and the Table 1
    # inertias. Tolerance 1e-12 relative to the largest term (|U| / I ~ 1e3 rad/s^2 here):
    # one product and one division each way.
    rng = np.random.default_rng(7)
    inertia = (0.004, 0.004, 0.0084)
    for _ in range(200):
        rates = rng.uniform(-5.0, 5.0, 3)
        v = rng.uniform(-100.0, 100.0, 3)
        u = torques_from_virtual(v, rates, *inertia)
        np.testing.assert_allclose(virtual_from_torques(u, rates, *inertia), v, rtol=0,
                                   atol=1e-12 * 100)
        u2 = rng.uniform(-0.5, 0.5, 3)
        np.testing.assert_allclose(torques_from_virtual(virtual_from_torques(u2, rates, *inertia),
                                                        rates, *inertia), u2, rtol=0,
                                   atol=1e-12)


def test_disturbance_options_are_off_by_default_and_act_when_on(params):
    # Default: the observer estimates change nothing. On: F_d loses m d and tau loses I d.
    m = params['position_controller']['mass']
    ref = ReferenceSample(0.5, 0.0, 3.0, 0, 0, 0, 0, 0, 0, 0, 0)
    meas = state_measurement(position=(0.5, 0.0, 3.0))
    d = (0.0, 0.0, 0.5)
    pos, att = laws(params)
    assert pos.step(meas, ref, d) == pos.step(meas, ref, ZERO3)
    sp = AttitudeSetpoint(0.0, 0.0, 0.0, m * 9.81)
    assert att.step(meas, sp, (1.0, 2.0, 3.0)) == att.step(meas, sp, ZERO3)
    pos, att = laws(params, se3_use_disturbance=True, se3_attitude_use_disturbance=True)
    assert pos.step(meas, ref, d).thrust == pytest.approx(m * (9.81 - 0.5), rel=1e-15)
    cmd = att.step(meas, sp, (1.0, 2.0, 3.0))
    np.testing.assert_allclose(cmd.control[1:], (-0.004, -0.008, -3 * 0.0084), rtol=1e-15)


# --- closed loop (plant, no ROS) ----------------------------------------------------------------

def _overshoot(flight, target, start, after=0.0):
    """Largest excursion past the target along each axis's step direction (m)."""
    sel = flight.t >= after
    d = np.asarray(target) - np.asarray(start)
    return np.array([np.max((flight.position[sel, i] - target[i]) * np.sign(d[i]))
                     if d[i] != 0 else 0.0 for i in range(3)]), np.abs(d)


def test_closed_loop_hover_from_offset():
    # Start at (0, 0, 2) at rest, hold (0.5, -0.3, 2.5). The PID-like loops (x, y: triple pole
    # 2 rad/s; z: poles 10, 1, 1 rad/s) have zeros, so they overshoot; the integral clip
    # (0.1 m s) limits it (measured 10.1 %, 17.7 %, 7.2 % of the x, y, z offsets; settled
    # within 2 % at 4.5 s).
    # Bounds: overshoot <= 25 % of each axis's offset, within 2 % of the 3-D offset (1.5 cm)
    # after 6 s and within 1 mm at 15 s, where U1 is back at m g and the moments at zero.
    target = (0.5, -0.3, 2.5)
    p = paper_params(trajectory='hover', initial_position=[0.0, 0.0, 2.0],
                     hover_position=list(target), duration=15.0)
    f = fly('se3', p)
    assert f.failure is None and f.saturated == 0
    over, size = _overshoot(f, target, (0.0, 0.0, 2.0))
    assert np.all(over <= 0.25 * size), over
    offset = np.linalg.norm(np.subtract(target, (0.0, 0.0, 2.0)))
    assert f.error()[f.t >= 6.0].max() <= 0.02 * offset
    assert f.error()[-1] <= 1e-3
    m, g = p['position_controller']['mass'], p['position_controller']['gravity']
    assert abs(f.control[-1, 0] - m * g) <= 1e-6 * m * g   # back at the hover thrust
    assert np.abs(f.control[-1, 1:]).max() <= 1e-9


def test_closed_loop_step():
    # The 'step' reference: hold (0.5, 0, 1) until 5 s, then (1, 0.5, 2). Measured overshoot
    # 10.0 %, 10.1 %, 3.6 % of the x, y, z steps, within 2 % of the step 4.1 s after it.
    # Bounds: overshoot <= 25 %, within 2 % of the step (2.3 cm) from 6 s after it on.
    target = (1.0, 0.5, 2.0)
    p = paper_params(trajectory='step', hover_position=list(target), duration=20.0)
    f = fly('se3', p)
    assert f.failure is None and f.saturated == 0
    over, size = _overshoot(f, target, (0.5, 0.0, 1.0), after=5.0)
    assert np.all(over <= 0.25 * size), over
    assert f.error()[f.t >= 11.0].max() <= 0.02 * np.linalg.norm(size)


@pytest.mark.parametrize('wind', [False, True])
def test_closed_loop_helix(wind):
    # The paper's helix, 40 s, from (0.5, 0, 0.5) at rest; with the paper's Dryden wind
    # (W20 = 10 m/s, [10, 25] s, seed 1). Target RMSE over [5, 40] s: 0.1 m (measured with the
    # default gains: 0.0036 m calm, 0.045 m in wind; the paper's ESO-MPC in the same loop:
    # 0.0075 m and 0.031 m). No rotor may saturate.
    f = fly('se3', paper_params(), wind=wind)
    assert f.failure is None and f.saturated == 0
    rmse = f.rmse(5.0, 40.0)
    print(f'se3 helix wind={wind}: rmse[5,40] = {rmse:.4f} m, sum|U1-mg|dt = '
          f'{f.force_effort():.3f} N s, sum|U2..U4|dt = {f.moment_effort():.5f} N m s')
    assert rmse < 0.1
