"""Tests of the position and attitude controllers (SPEC.md sections 6 and 7).

(The feedback-linearisation check against the plant's own dynamics is in
tests/test_cross_package.py: it needs quad_sim.)

* Reference angles (eq 25, typo fixed): the thrust axis of Rz(psi) Ry(theta_r) Rx(phi_r) has
  the requested horizontal part (ux, uy).
* Equilibrium: at the reference, no wind, the controllers command U1 = m g and zero torques.
"""
import math

import numpy as np
import pytest

from quad_common.graph import node_parameters
from quad_common.measurement import Measurement
from quad_control.attitude import AttitudeCore
from quad_control.equations import reference_angles
from quad_control.position import PositionCore
from quad_control.references import REFERENCES


@pytest.fixture(scope='module')
def params():
    return {n: node_parameters(n, {'trajectory': 'hover'})
            for n in ('reference', 'position_controller', 'attitude_controller')}


def rot(roll, pitch, yaw):
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def test_reference_angles_give_requested_thrust_direction():
    # eq 25 (typo fixed) inverts the thrust axis of Rz(psi) Ry(theta) Rx(phi); with |ux|, |uy|
    # < 0.5 the tilt stays below asin(sqrt(0.5)) = 0.79 rad, so a 1.5 rad limit never clips.
    # Tolerance 1e-12: asin/cos/sin round trips of O(1) numbers (a few ulp); the paper's
    # untyped formula (no 1 / cos(phi_r)) misses by O(1e-2) at these tilts.
    rng = np.random.default_rng(1)
    for _ in range(500):
        ux, uy = rng.uniform(-0.5, 0.5, 2)
        psi = rng.uniform(-math.pi, math.pi)
        roll, pitch = reference_angles(ux, uy, psi, 1.5)
        axis = rot(roll, pitch, psi)[:, 2]
        np.testing.assert_allclose(axis[:2], [ux, uy], rtol=0, atol=1e-12)
        assert axis[2] > 0.0
    # and the tilt limit clips
    roll, pitch = reference_angles(0.0, -0.9, 0.0, 0.3)
    assert roll == 0.3 and pitch == 0.0


def _hover_measurement(position):
    return Measurement(tuple(position), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
                       (0.0, 0.0, 0.0), (0.0, 0.0, 1.0))


@pytest.mark.parametrize('solver', ['closed_form', 'osqp'])
def test_controllers_at_hover_equilibrium(params, solver):
    # At the hover reference, at rest, level, no wind: every error is zero and the observers
    # see exactly the model's prediction (applied thrust m g along e3 balances g), so over many
    # steps the position controller must command U1 = m g (eq 15 with zr'' = 0, uz = 1) and
    # zero tilt, and the attitude controller zero torques. Tolerances: U1 to 1e-12 relative
    # (m (0 + g) / 1 is one or two roundings), angles and torques to 1e-12 absolute (measured
    # exactly 0.0 for both solvers: with a zero linear term OSQP's warm-started iterate stays
    # at 0). Any constant bias (e.g. g counted twice in the z observer) is O(1) here.
    over = {'mpc_solver': solver}
    pp = {**params['position_controller'], **over}
    pos = PositionCore(pp)
    att = AttitudeCore({**params['attitude_controller'], **over})
    ref = REFERENCES.create('hover', params['reference'])
    m, g = pp['mass'], pp['gravity']
    for k in range(200):
        r = ref.at(k * 0.01)
        meas = _hover_measurement(r[0:3])
        out = pos.step(k, {'odometry': meas, 'reference': r})
        setpoint, pos_obs = out['attitude_setpoint'], out['position_observer']
        out = att.step(k, {'odometry': meas, 'attitude_setpoint': setpoint})
        control = out['control']
        assert abs(setpoint.thrust - m * g) <= 1e-12 * m * g
        assert max(abs(a) for a in setpoint[:3]) <= 1e-12
        assert control.fz == setpoint.thrust and control.fx == control.fy == 0.0
        assert max(abs(t) for t in (control.tx, control.ty, control.tz)) <= 1e-12
        # the disturbance estimates stay at zero
        assert max(abs(pos_obs.dx), abs(pos_obs.dy), abs(pos_obs.dz)) <= 1e-9
    # and with a position error it does react (the test is not vacuous): 0.1 m low -> more thrust
    out = pos.step(200, {'odometry': _hover_measurement((r[0], r[1], r[2] - 0.1)),
                         'reference': r})
    assert out['attitude_setpoint'].thrust > m * g * 1.01


@pytest.mark.parametrize('solver', ['closed_form', 'osqp'])
def test_eso_mpc_position_law_with_no_thrust_asks_for_level_attitude(params, solver):
    # 1 m above a hover reference, climbing at 5 m/s, with the helix's horizontal reference
    # acceleration: the altitude MPC asks for negative thrust, clipped to min_thrust = 0, and
    # eq 15 / eq 24 would divide by U1 = 0 (the ZeroDivisionError seen under GNSS noise).
    # With no thrust there is no direction to steer: level attitude (roll = pitch = 0), the
    # reference yaw, U1 = min_thrust; the same measurement 1 m below gives a tilt and thrust.
    from quad_common.samples import ReferenceSample
    from quad_control.laws.eso_mpc import EsoMpcPositionLaw
    law = EsoMpcPositionLaw({**params['position_controller'], 'mpc_solver': solver})
    ref = ReferenceSample(0.5, 0.0, 3.0, 0.0, 0.0, 0.0, 0.05, 0.05, 0.0, 0.3, 0.0)
    high = Measurement((0.5, 0.0, 4.0), (0.0, 0.0, 5.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
                       (0.0, 0.0, 0.0), (0.0, 0.0, 1.0))
    out = law.step(high, ref, (0.0, 0.0, 0.0))
    assert out.thrust == 0.0 and out.roll == 0.0 and out.pitch == 0.0 and out.yaw == 0.3
    low = high._replace(position=(0.5, 0.0, 2.0), velocity=(0.0, 0.0, 0.0))
    out = EsoMpcPositionLaw({**params['position_controller'], 'mpc_solver': solver}).step(
        low, ref, (0.0, 0.0, 0.0))
    assert out.thrust > 0.0 and (out.roll != 0.0 or out.pitch != 0.0)
