"""Tests of the position and attitude controllers (SPEC.md sections 6 and 7).

* Feedback linearisation (eq 27): under ``torques_from_virtual(V)`` the plant's body angular
  accelerations (Euler's equation with the rotor gyroscopic term, as the plant integrates it)
  are V plus the gyroscopic term that eq 27 leaves to the observers.
* Reference angles (eq 25, typo fixed): the thrust axis of Rz(psi) Ry(theta_r) Rx(phi_r) has
  the requested horizontal part (ux, uy).
* Equilibrium: at the reference, no wind, the controllers command U1 = m g and zero torques.
"""
import math

import numpy as np
import pytest

from quad_bringup import scenario
from quad_common.measurement import Measurement, measure
from quad_control.attitude import AttitudeConfig, AttitudeController, torques_from_virtual
from quad_control.position import PositionConfig, PositionController, reference_angles
from quad_control.reference import Reference, ReferenceConfig
from quad_sim.plant import Plant, PlantConfig, quaternion_from_euler


@pytest.fixture(scope='module')
def params():
    return scenario.load([scenario.scenario_path('paper')], {'trajectory': 'hover'})


def rot(roll, pitch, yaw):
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def test_feedback_linearisation_gives_v_plus_gyro(params):
    # At roll = pitch = 0 (any yaw) the ZYX kinematics give Theta' = eta exactly, so eq 27's
    # Euler rates are the body rates. Euler's equation (SPEC section 2):
    #   I eta' = -eta x (I eta) + Ip (eta x [0, 0, wT]) + tau,
    # so with tau = torques_from_virtual(V, eta) we expect eta' = V + I^-1 Ip (eta x wT e3).
    # (Theta'' itself differs from eta' by W' eta = [q r, -p r, p q] even at zero angles: eq 27
    # is the paper's small-angle model, not exact kinematics, so we test eta'.)
    # Checked twice: against Euler's equation written here, and against the plant's own
    # derivative (rotor aero off, so no wind torque). Tolerance 1e-9 relative to |V| + |gyro|:
    # torques of ~1e-2 N m divided by 4e-3 kg m^2 and rotor speeds recovered through the
    # mixer's sqrt (~1e-16 relative each); any sign or inertia slip is O(1).
    pp = params['plant']
    plant = Plant(PlantConfig.from_params({**pp, 'rotor_aero_enabled': False}))
    v = plant.config.vehicle
    inertia = np.array([v.inertia_xx, v.inertia_yy, v.inertia_zz])
    lam, mu, arm = v.thrust_coefficient, v.torque_coefficient, v.arm_length
    mix = np.array([[lam, lam, lam, lam], [0, -lam * arm, 0, lam * arm],
                    [-lam * arm, 0, lam * arm, 0], [-mu, mu, -mu, mu]])
    rng = np.random.default_rng(9)
    gyro_seen = 0.0
    for _ in range(50):
        yaw = rng.uniform(-3.0, 3.0)
        eta = rng.uniform(-3.0, 3.0, 3)
        vv = rng.uniform(-20.0, 20.0, 3)
        tau = np.array(torques_from_virtual(vv, eta, *inertia))
        s = list(plant.state)
        s[6:10] = quaternion_from_euler(0.0, 0.0, yaw)
        s[10:13] = eta
        plant.state = tuple(float(x) for x in s)
        meas = measure(plant.odometry_row())
        np.testing.assert_allclose(meas.euler_rates, eta, rtol=0, atol=1e-14)  # Theta' = eta
        # unbalanced rotor speeds so that wT = -w1 + w2 - w3 + w4 != 0 (yaw torque)
        control = (v.mass * v.gravity, *tau)
        w_sq = np.linalg.solve(mix, np.array(control))
        assert np.all(w_sq > 0.0) and np.all(w_sq < plant.config.max_rotor_speed ** 2)
        w_t = float(np.dot([-1.0, 1.0, -1.0, 1.0], np.sqrt(w_sq)))
        gyro = v.rotor_inertia * np.cross(eta, [0.0, 0.0, w_t]) / inertia
        expected = vv + gyro
        # Euler's equation, written here
        eta_dot = (-np.cross(eta, inertia * eta) + v.rotor_inertia * np.cross(eta, [0, 0, w_t])
                   + tau) / inertia
        scale = np.abs(vv).max() + np.abs(gyro).max()
        np.testing.assert_allclose(eta_dot, expected, rtol=0, atol=1e-9 * scale)
        # the plant's own derivative
        inputs = plant._inputs(control)
        w_sq_p, _, thrusts, u, _, gyro_p = inputs
        deriv = plant._derivative(plant.state, (0.0, 0.0, 0.0), thrusts, w_sq_p, u, gyro_p)
        np.testing.assert_allclose(deriv[10:13], expected, rtol=0, atol=1e-9 * scale)
        gyro_seen = max(gyro_seen, np.abs(gyro).max())
    assert gyro_seen > 1e-2   # the gyroscopic term was really exercised (rad/s^2)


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
    pos_cfg = PositionConfig.from_params({**params['position_controller'], **over})
    att_cfg = AttitudeConfig.from_params({**params['attitude_controller'], **over})
    pos, att = PositionController(pos_cfg), AttitudeController(att_cfg)
    ref = Reference(ReferenceConfig.from_params(params['reference']))
    m, g = pos_cfg.mass, pos_cfg.gravity
    for k in range(200):
        r = ref.at(k * 0.01)
        meas = _hover_measurement(r[0:3])
        setpoint, pos_obs = pos.step(meas, r)
        control, att_obs = att.step(meas, setpoint)
        assert abs(setpoint[3] - m * g) <= 1e-12 * m * g
        assert max(abs(a) for a in setpoint[:3]) <= 1e-12
        assert control[0] == setpoint[3]
        assert max(abs(t) for t in control[1:]) <= 1e-12
        # the disturbance estimates stay at zero
        assert max(abs(pos_obs[2]), abs(pos_obs[5]), abs(pos_obs[8])) <= 1e-9
    # and with a position error it does react (the test is not vacuous): 0.1 m low -> more thrust
    setpoint, _ = pos.step(_hover_measurement((r[0], r[1], r[2] - 0.1)), r)
    assert setpoint[3] > m * g * 1.01
