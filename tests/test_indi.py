"""Tests of the INDI baseline (Smeur, Chu, de Croon, JGCD 2016; Tal and Karaman, IEEE TCST
2021; SPEC.md section 11).

* The Tustin second-order low-pass: its response to a sinusoid matches ``H(j W)`` at the warped
  frequency ``W = (2 / dt) tan(w dt / 2)`` (magnitude and phase) at two frequencies; a settled
  filter holds a constant bit for bit.
* The increment laws: ``tau = tau_f`` when ``alpha_cmd = alpha_f`` (as a function and through
  the attitude law), and the thrust analogue.
* Hover equilibrium: exactly ``U1 = m g`` and zero moments with settled filters.
* Sample alignment: on a plant without aerodynamics the filtered torque and thrust match
  ``I alpha_f`` and ``m (a_f + g e3)`` (the filters are synchronised, as Smeur et al. require).
* The saturation model equals the plant's mixer.
* Closed loop on the plant (no ROS): offset hover, step, the paper's helix without and with the
  paper's Dryden wind.
"""
import copy
import math

import numpy as np
import pytest
from flights import ZERO3, fly, paper_params

from quad_common.graph import parameter_specs
from quad_common.interfaces import AttitudeLaw, PositionLaw
from quad_common.measurement import measure
from quad_common.parameters import defaults
from quad_common.rotations import quaternion_wxyz_from_euler
from quad_common.samples import AttitudeSetpoint, ReferenceSample
from quad_control.filters import FilterError, SecondOrderLowPass, analog_response, warped_frequency
from quad_control.laws.indi import (
    INDI_ATTITUDE_PARAMETERS,
    INDI_POSITION_PARAMETERS,
    PARAMETERS,
    IndiAttitudeLaw,
    IndiPositionLaw,
    indi_thrust,
    indi_torque,
    mixer_applied,
)
from quad_control.references import REFERENCES
from quad_sim import mixer
from quad_sim.plant import Plant, PlantConfig


@pytest.fixture(scope='module')
def params():
    return paper_params(trajectory='hover')


def laws(params, **extra):
    own = {**defaults(PARAMETERS), **extra}
    return (IndiPositionLaw({**params['position_controller'], **own}),
            IndiAttitudeLaw({**params['attitude_controller'], **own}))


def hover_measurement(position=(0.5, 0.0, 3.0), euler=ZERO3, rates=ZERO3):
    qw, qx, qy, qz = quaternion_wxyz_from_euler(*euler)
    return measure((*position, qx, qy, qz, qw, 0.0, 0.0, 0.0, *rates))


def test_registered_and_built_by_the_controller_nodes(params):
    """The registries hold the law; the host node declares its parameters (prefixed, each with
    a description and a valid default) and builds it from its own validated parameters."""
    from quad_control.laws import ATTITUDE_LAWS, POSITION_LAWS
    for registry, proto, node, specs in (
            (POSITION_LAWS, PositionLaw, 'position_controller', INDI_POSITION_PARAMETERS),
            (ATTITUDE_LAWS, AttitudeLaw, 'attitude_controller', INDI_ATTITUDE_PARAMETERS)):
        assert 'indi' in registry
        law = registry.create('indi', params[node])
        assert isinstance(law, proto)
        node_names = {p.name for p in parameter_specs(node)}
        for spec in specs:
            assert spec.name.startswith('indi_') and spec.name in node_names
            assert spec.description and spec.validate(spec.default) == spec.default


# --- the filter ---------------------------------------------------------------------------------

@pytest.mark.parametrize('w', [5.0, 150.0])
def test_filter_frequency_response_matches_warped_analog(w):
    # Drive the filter (wf = 50 rad/s, zeta = 0.55, dt = 0.01 s) with sin(w t) for 8 s, fit
    # a sin + b cos to the last 4 s by least squares: the gain and phase of the steady state.
    # Tustin maps z = exp(j w dt) to s = j (2/dt) tan(w dt / 2), so the discrete response is
    # exactly H(j W) at the warped W. Transients decay as exp(-zeta wf t) = exp(-110) by 4 s,
    # and the fit of an exact sinusoid is exact to rounding: tolerance 1e-9 (relative on the
    # gain, absolute in rad on the phase). At 150 rad/s the unwarped H(j w) is off by > 25 % in
    # gain (checked), so the warping matters; at 5 rad/s both agree to 0.2 %.
    wf, zeta, dt = 50.0, 0.55, 0.01
    filt = SecondOrderLowPass(wf, zeta, dt, channels=1)
    n = 800
    t = np.arange(n) * dt
    y = np.array([filt.step((math.sin(w * tk),))[0] for tk in t])
    sel = t >= 4.0
    basis = np.column_stack([np.sin(w * t[sel]), np.cos(w * t[sel])])
    (a, b), *_ = np.linalg.lstsq(basis, y[sel], rcond=None)
    measured = complex(a, b)            # y = Im(measured exp(j w t)) for an input Im(exp(j w t))
    expected = analog_response(warped_frequency(w, dt), wf, zeta)
    assert abs(measured) == pytest.approx(abs(expected), rel=1e-9)
    assert np.angle(measured) == pytest.approx(np.angle(expected), abs=1e-9)
    assert filt.response(w) == pytest.approx(expected, rel=1e-12)   # coefficient form agrees
    unwarped = analog_response(w, wf, zeta)
    if w > 100.0:
        assert abs(abs(unwarped) / abs(expected) - 1.0) > 0.25
    else:
        assert abs(abs(unwarped) / abs(expected) - 1.0) < 2e-3


def test_filter_dc_and_settling():
    # Unit DC gain: reset at a value holds it bit for bit (the increment form of the
    # recursion); a step input converges to the new value (to 1e-12 after 2 s, exp(-55)).
    filt = SecondOrderLowPass(50.0, 0.55, 0.01)
    filt.reset((1.0, -2.5, 7.26))
    for _ in range(100):
        assert filt.step((1.0, -2.5, 7.26)) == (1.0, -2.5, 7.26)
    for _ in range(200):
        y = filt.step((0.0, 1.0, 2.0))
    np.testing.assert_allclose(y, (0.0, 1.0, 2.0), rtol=0, atol=1e-12)
    with pytest.raises(FilterError):
        SecondOrderLowPass(0.0, 0.5, 0.01)


# --- increments ---------------------------------------------------------------------------------

def test_increment_reduces_to_filtered_torque():
    # tau = tau_f + I (alpha_cmd - alpha_f): with alpha_cmd == alpha_f the bracket is exactly
    # zero, so tau == tau_f bit for bit; likewise T = T_f + m (a_cmd - a_f).
    rng = np.random.default_rng(11)
    inertia = (0.004, 0.004, 0.0084)
    for _ in range(50):
        tau_f, alpha = tuple(rng.normal(size=3)), tuple(rng.normal(size=3) * 50)
        assert indi_torque(tau_f, alpha, alpha, inertia) == tau_f
        t_f, a = tuple(rng.normal(size=3)), tuple(rng.normal(size=3))
        assert indi_thrust(t_f, a, a, 0.74) == t_f
    # and it is an increment: a unit alpha difference adds I
    assert indi_torque((0.1, 0.2, 0.3), (1.0, 1.0, 1.0), ZERO3, inertia) == pytest.approx(
        (0.104, 0.204, 0.3084), rel=1e-15)


def test_attitude_law_reduces_to_filtered_torque(params):
    # Through the law: run it on a moving measurement so that its filters hold non-zero
    # torque and angular acceleration, then pick the set-point that makes alpha_cmd equal the
    # alpha_f this step will compute (found on a copy of the law): Theta_r = Theta +
    # (alpha_f + K_rate eta) / K_att. The torque must then be tau_f. Tolerance 1e-12 N m
    # relative to |tau_f| ~ 1e-2: the set-point passes through a division and a wrap.
    _, att = laws(params)
    rng = np.random.default_rng(12)
    for _ in range(30):
        meas = hover_measurement(euler=rng.uniform(-0.2, 0.2, 3), rates=rng.uniform(-1, 1, 3))
        att.step(meas, AttitudeSetpoint(*rng.uniform(-0.2, 0.2, 3), 7.0), ZERO3)
    meas = hover_measurement(euler=(0.05, -0.03, 0.1), rates=(0.3, -0.2, 0.1))
    probe = copy.deepcopy(att)
    probe.step(meas, AttitudeSetpoint(0.0, 0.0, 0.0, 7.0), ZERO3)
    alpha_f = np.array(probe.filtered_angular_acceleration)
    tau_f = np.array(probe.filtered_torque)
    assert np.abs(tau_f).max() > 1e-3 and np.abs(alpha_f).max() > 1.0   # not vacuous
    target = np.array(meas.euler) + (alpha_f + np.array(att.k_rate) * meas.body_rates) / np.array(
        att.k_att)
    cmd = att.step(meas, AttitudeSetpoint(*target, 7.0), ZERO3)
    np.testing.assert_allclose(att.angular_acceleration_command, alpha_f, rtol=1e-12)
    np.testing.assert_allclose(cmd.control[1:], tau_f, rtol=0, atol=1e-12)


# --- equilibrium --------------------------------------------------------------------------------

def test_hover_equilibrium_is_exact(params):
    # Settled filters (the laws start from a settled hover: a_f = 0, T_f = m g e3, alpha_f = 0,
    # tau_f = 0) at the reference, at rest, level: a_cmd = 0, T_cmd = m g e3, U1 = T_cmd . e3 =
    # m g, b3_d = e3 -> roll = pitch = 0, alpha_cmd = 0 and tau = 0. The filters hold their
    # settled values bit for bit, so equality is exact over many steps (no tolerance).
    pos, att = laws(params)
    m, g = params['position_controller']['mass'], params['position_controller']['gravity']
    ref = ReferenceSample(0.5, 0.0, 3.0, 0, 0, 0, 0, 0, 0, 0, 0)
    meas = hover_measurement()
    for _ in range(300):
        sp = pos.step(meas, ref, ZERO3)
        cmd = att.step(meas, sp, ZERO3)
        assert sp == (0.0, 0.0, 0.0, m * g)
        assert cmd.control == (m * g, 0.0, 0.0, 0.0)
        assert cmd.virtual == (0.0, 0.0, 0.0)
    assert pos.filtered_thrust == (0.0, 0.0, m * g)
    # not vacuous: 0.1 m low asks for more thrust, a roll error for a roll moment
    assert pos.step(hover_measurement(position=(0.5, 0.0, 2.9)), ref, ZERO3).thrust > m * g
    assert att.step(meas, AttitudeSetpoint(0.1, 0.0, 0.0, m * g), ZERO3).control[1] > 0.0


def test_positive_pitch_for_positive_x_acceleration(params):
    # a_ref along +x tilts the thrust vector towards +x: pitch = atan(a / g) > 0 exactly (the
    # exact b3 -> roll, pitch conversion), roll = 0; along +y, roll = -atan(a / g). Tolerance
    # 1e-15: atan2 of the normalised components (a few ulp).
    pos, _ = laws(params)
    g = params['position_controller']['gravity']
    meas = hover_measurement()
    sp = pos.step(meas, ReferenceSample(0.5, 0.0, 3.0, 0, 0, 0, 1.0, 0, 0, 0, 0), ZERO3)
    np.testing.assert_allclose(sp[:3], (0.0, math.atan(1.0 / g), 0.0), rtol=0, atol=1e-15)
    pos, _ = laws(params)
    sp = pos.step(meas, ReferenceSample(0.5, 0.0, 3.0, 0, 0, 0, 0, 1.0, 0, 0, 0), ZERO3)
    np.testing.assert_allclose(sp[:3], (-math.atan(1.0 / g), 0.0, 0.0), rtol=0, atol=1e-15)


# --- synchronisation of the filters --------------------------------------------------------------

def test_filtered_feedback_is_synchronised():
    # Plant without rotor aerodynamics and without the gyroscopic term, a 2 m step: the only
    # unmodelled torque is eta x I eta and the only unmodelled force the rotation of the thrust
    # axis inside a step (averaged over its ends). So with both filters fed samples of the
    # same interval [t_k-1, t_k], tau_f = I alpha_f and T_f = m (a_f + g e3) to within
    # these small terms. Measured: 3.2e-5 N m (of tau_f up to 0.1 N m) and 1.3e-3 N (of T_f - m g
    # up to 2.4 N); a one-step misalignment gives 3.8e-2 N m and 0.37 N. Bounds: 1e-3 of the
    # largest filtered torque / thrust change, and the misaligned residuals at least 10x more.
    p = paper_params(rotor_aero_enabled=False, gyroscopic_enabled=False, trajectory='step',
                     hover_position=[1.0, 0.5, 2.0], duration=10.0)
    pos, att = laws(p)
    plant = Plant(PlantConfig.from_params(p['plant']))
    ref = REFERENCES.create(p['reference']['trajectory'], p['reference'])
    rows = []
    for k in range(1000):
        meas = measure(plant.odometry_row())
        cmd = att.step(meas, pos.step(meas, ref.at(k * 0.01), ZERO3), ZERO3)
        plant.step(cmd.control, ZERO3)
        rows.append((*att.filtered_torque, *att.filtered_angular_acceleration,
                     *pos.filtered_thrust, *pos.filtered_acceleration))
    rows = np.array(rows)
    inertia, m, g = np.array(att.inertia), pos.mass, pos.gravity
    tau_f, alpha_f = rows[:, 0:3], rows[:, 3:6] * inertia
    thrust_f, force_f = rows[:, 6:9], m * rows[:, 9:12] + [0.0, 0.0, m * g]
    tau_scale = np.abs(tau_f).max()
    force_scale = np.abs(thrust_f - [0.0, 0.0, m * g]).max()
    aligned = np.abs(tau_f - alpha_f).max()
    assert aligned <= 1e-3 * tau_scale
    assert np.abs(tau_f[:-1] - alpha_f[1:]).max() >= 10 * aligned
    aligned = np.abs(thrust_f - force_f).max()
    assert aligned <= 1e-3 * force_scale
    assert np.abs(thrust_f[:-1] - force_f[1:]).max() >= 10 * aligned


def test_saturation_model_matches_the_plant_mixer(params):
    # mixer_applied = forward(clamp(inverse(U))) of quad_sim.mixer, for controls inside and
    # outside the rotor limits; unclamped it returns the control itself. Tolerance 1e-12
    # relative: the same sums and products in a different order.
    pa = params['attitude_controller']
    lam, mu, arm = pa['thrust_coefficient'], pa['torque_coefficient'], pa['arm_length']
    w_max_sq = 480.0 ** 2
    rng = np.random.default_rng(13)
    clamped = 0
    for _ in range(500):
        u = (rng.uniform(0.0, 25.0), *rng.uniform(-0.8, 0.8, 2), rng.uniform(-0.15, 0.15))
        got, sat = mixer_applied(u, lam, mu, arm, w_max_sq)
        w_sq, sat_plant = mixer.inverse(lam, mu, arm, w_max_sq, u)
        assert sat == sat_plant
        np.testing.assert_allclose(got, mixer.forward(lam, mu, arm, w_sq), rtol=1e-12,
                                   atol=1e-12)
        if not sat:
            assert got == u
        clamped += sat
    assert 50 < clamped < 450     # both branches were exercised


# --- closed loop (plant, no ROS) ----------------------------------------------------------------

def _overshoot(flight, target, start, after=0.0):
    sel = flight.t >= after
    d = np.asarray(target) - np.asarray(start)
    return np.array([np.max((flight.position[sel, i] - target[i]) * np.sign(d[i]))
                     if d[i] != 0 else 0.0 for i in range(3)]), np.abs(d)


def test_closed_loop_hover_from_offset():
    # Start at (0, 0, 2) at rest, hold (0.5, -0.3, 2.5). INDI inverts the dynamics, so each axis
    # follows s^2 + K_d s + K_p (double pole at 2 rad/s): no overshoot in theory (measured:
    # none; settled within 2 % at 2.9 s). Bounds: overshoot <= 2 % of each offset, within 2 % of
    # the 3-D offset after 4 s and 1 mm at 15 s, where U1 is back at m g, the moments at zero.
    target = (0.5, -0.3, 2.5)
    p = paper_params(trajectory='hover', initial_position=[0.0, 0.0, 2.0],
                     hover_position=list(target), duration=15.0)
    f = fly('indi', p)
    assert f.failure is None and f.saturated == 0
    over, size = _overshoot(f, target, (0.0, 0.0, 2.0))
    assert np.all(over <= 0.02 * size), over
    offset = np.linalg.norm(np.subtract(target, (0.0, 0.0, 2.0)))
    assert f.error()[f.t >= 4.0].max() <= 0.02 * offset
    assert f.error()[-1] <= 1e-3
    m, g = p['position_controller']['mass'], p['position_controller']['gravity']
    assert abs(f.control[-1, 0] - m * g) <= 1e-6 * m * g
    assert np.abs(f.control[-1, 1:]).max() <= 1e-9


def test_closed_loop_step():
    # Hold (0.5, 0, 1) until 5 s, then (1, 0.5, 2). Measured: no overshoot, within 2 % of the
    # step 2.9 s after it. Bounds: overshoot <= 2 %, within 2 % of the step from 4 s after it.
    target = (1.0, 0.5, 2.0)
    p = paper_params(trajectory='step', hover_position=list(target), duration=20.0)
    f = fly('indi', p)
    assert f.failure is None and f.saturated == 0
    over, size = _overshoot(f, target, (0.5, 0.0, 1.0), after=5.0)
    assert np.all(over <= 0.02 * size), over
    assert f.error()[f.t >= 9.0].max() <= 0.02 * np.linalg.norm(size)


@pytest.mark.parametrize('wind', [False, True])
def test_closed_loop_helix(wind):
    # The paper's helix, 40 s, from (0.5, 0, 0.5) at rest; with the paper's Dryden wind
    # (W20 = 10 m/s, [10, 25] s, seed 1). Target RMSE over [5, 40] s: 0.1 m (measured with the
    # defaults: 0.0005 m calm, 0.0105 m in wind; the paper's ESO-MPC in the same loop: 0.0075 m
    # and 0.031 m). No rotor may saturate.
    f = fly('indi', paper_params(), wind=wind)
    assert f.failure is None and f.saturated == 0
    rmse = f.rmse(5.0, 40.0)
    print(f'indi helix wind={wind}: rmse[5,40] = {rmse:.4f} m, sum|U1-mg|dt = '
          f'{f.force_effort():.3f} N s, sum|U2..U4|dt = {f.moment_effort():.5f} N m s')
    assert rmse < 0.1
