"""Tests of the plant core (quad_sim.plant, .aerodynamics, .mixer): SPEC.md sections 2 and 3.

Every expected value is computed here from the SPEC's formulas with numpy (rotation matrices
built from eq 1, Euler's equation, momentum theory), not with the modules' own helpers, except
where a test says it checks the module against itself (the mixer round trip).
"""
import math

import numpy as np
import pytest

from quad_common.graph import node_parameters
from quad_common.rotations import quaternion_wxyz_from_euler, rotation_from_quaternion_wxyz
from quad_sim import mixer
from quad_sim.aerodynamics import rotor_wind_effect
from quad_sim.plant import Plant, PlantConfig, PlantError

EPS = np.finfo(float).eps


@pytest.fixture(scope='module')
def plant_params():
    return node_parameters('plant', {})


def make_plant(plant_params, **overrides):
    return Plant(PlantConfig.from_params({**plant_params, **overrides}))


def set_state(plant, position=None, velocity=None, euler=None, rates=None):
    s = list(plant.state)
    if position is not None:
        s[0:3] = position
    if velocity is not None:
        s[3:6] = velocity
    if euler is not None:
        s[6:10] = quaternion_wxyz_from_euler(*euler)
    if rates is not None:
        s[10:13] = rates
    plant.state = tuple(float(v) for v in s)


def euler_matrix(roll, pitch, yaw):
    """R = Rz(yaw) Ry(pitch) Rx(roll), SPEC section 1 (built independently of the plant)."""
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def state_matrix(plant):
    return np.array(rotation_from_quaternion_wxyz(*plant.state[6:10])).reshape(3, 3)


def mixer_matrix(v):
    lam, mu, arm = v.thrust_coefficient, v.torque_coefficient, v.arm_length
    return np.array([[lam, lam, lam, lam], [0, -lam * arm, 0, lam * arm],
                     [-lam * arm, 0, lam * arm, 0], [-mu, mu, -mu, mu]])


# --- frames ------------------------------------------------------------------------------------

def test_quaternion_rotation_is_eq1(plant_params):
    # The plant's quaternion from Euler angles must give eq 1's R = Rz Ry Rx, and the third
    # column must be SPEC section 1's (ux, uy, uz). Tolerance 1e-14: both are a handful of
    # trig products of O(1) numbers, so they agree to a few ulp; a wrong order (e.g. Rx Ry Rz)
    # or sign differs at O(0.1) for these angles.
    rng = np.random.default_rng(11)
    for _ in range(50):
        roll, pitch, yaw = rng.uniform(-1.2, 1.2, 3)
        q = quaternion_wxyz_from_euler(roll, pitch, yaw)
        r = np.array(rotation_from_quaternion_wxyz(*q)).reshape(3, 3)
        np.testing.assert_allclose(r, euler_matrix(roll, pitch, yaw), rtol=0, atol=1e-14)
        ux = math.sin(roll) * math.sin(yaw) + math.cos(roll) * math.cos(yaw) * math.sin(pitch)
        uy = math.cos(roll) * math.sin(yaw) * math.sin(pitch) - math.cos(yaw) * math.sin(roll)
        uz = math.cos(roll) * math.cos(pitch)
        np.testing.assert_allclose(r[:, 2], [ux, uy, uz], rtol=0, atol=1e-14)


def test_odometry_body_velocity_is_rt_v(plant_params):
    # REP 105: the twist is in base_link, so the published linear velocity is R^T v.
    # Tolerance 1e-14 m/s: a 3x3 product of O(1) numbers (round-off ~1e-16); publishing R v
    # or the world v instead differs by O(1) at this attitude.
    plant = make_plant(plant_params)
    euler, vel, rates = (0.4, -0.3, 2.0), (1.0, -2.0, 0.5), (0.1, 0.2, -0.3)
    set_state(plant, position=(1.0, 2.0, 3.0), velocity=vel, euler=euler, rates=rates)
    row = plant.odometry_row()
    r = euler_matrix(*euler)
    np.testing.assert_allclose(row[7:10], r.T @ np.array(vel), rtol=0, atol=1e-14)
    assert row[0:3] == (1.0, 2.0, 3.0)
    assert row[10:13] == rates
    q = quaternion_wxyz_from_euler(*euler)
    assert row[3:7] == (q[1], q[2], q[3], q[0])   # (x, y, z, w) order of geometry_msgs


# --- integration ----------------------------------------------------------------------------

def test_hover_stays_put(plant_params):
    # w_i = w_hover (U = [m g, 0, 0, 0]), no wind, rotor aero and gyro on: the equilibrium is
    # exact up to round-off (thrust sum vs m g ~1e-16 relative; still-air wind force is 0.0),
    # so 1000 steps move the vehicle far less than 1e-9 m. Any stray force of 1e-9 N would
    # already move it 1e-9 / 0.74 * 10^2 / 2 = 7e-8 m, so this bound is sensitive.
    plant = make_plant(plant_params, initial_position=(0.0, 0.0, 3.0))
    v = plant.config.vehicle
    u = (v.mass * v.gravity, 0.0, 0.0, 0.0)
    for _ in range(1000):
        report = plant.step(u, (0.0, 0.0, 0.0))
    assert not report.saturated
    # the inverted mixer gives the hover speed sqrt(m g / (4 lambda)) ~ 238 rad/s on every rotor
    np.testing.assert_allclose(report.rotor_speeds, [v.hover_rotor_speed] * 4, rtol=1e-14)
    assert 237.0 < v.hover_rotor_speed < 239.0
    s = np.array(plant.state)
    np.testing.assert_allclose(s[0:3], [0.0, 0.0, 3.0], rtol=0, atol=1e-9)
    np.testing.assert_allclose(s[3:6], 0.0, atol=1e-10)
    np.testing.assert_allclose(s[10:13], 0.0, atol=1e-12)
    np.testing.assert_allclose(s[6:10], [1.0, 0.0, 0.0, 0.0], atol=1e-12)
    assert plant.failure is None


@pytest.mark.parametrize('aero', [False, True])
def test_free_fall_is_exact(plant_params, aero):
    # Zero thrust: z = z0 - g t^2 / 2, which RK4 integrates exactly (polynomial of degree 2).
    # Only round-off is left: 1000 additions of O(1e3) numbers, ~1000 * 1e3 * eps = 2e-10 m,
    # hence the 1e-9 m bound (a first-order integrator would be off by g t dt / 2 = 0.5 m).
    # With rotor aero on and w = 0 the thrust, Vd and fw are all 0, but Mw_i = k Vhat^2 =
    # k vz^2 is not: it is the same on all four rotors, so the yaw sum -Mw1+Mw2-Mw3+Mw4 cancels
    # exactly and the body must not start to spin (rates stay exactly 0).
    z0 = 1000.0
    plant = make_plant(plant_params, initial_position=(0.0, 0.0, z0), rotor_aero_enabled=aero)
    g, dt = plant.config.vehicle.gravity, plant.config.time_step
    n = 1000
    for _ in range(n):
        plant.step((0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    t = n * dt
    assert abs(plant.state[2] - (z0 - 0.5 * g * t * t)) < 1e-9
    assert abs(plant.state[5] + g * t) < 1e-9
    assert plant.state[0] == 0.0 and plant.state[1] == 0.0
    assert plant.state[10:13] == (0.0, 0.0, 0.0)
    if aero:   # the per-rotor torque really is there, it only cancels in the sum
        report = plant.apply((0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        assert report.wind_force_body == (0.0, 0.0, 0.0)
        assert report.wind_torque == (0.0, 0.0, 0.0)


def test_heave_damping_rate(plant_params):
    # Linearisation of SPEC section 3 at hover with a vertical velocity vz (no wind, level):
    # a_i = R^T (0 - v) has Vax = -vz, Vlat = 0, so Vhat = Vd - vz and
    # fr_i = 2 rho A Vd (Vd - vz): sum fw = -8 rho A Vd vz, i.e. vz' = -(8 rho A Vd / m) vz
    # with Vd = sqrt(m g / 4 / (2 rho A)) = 8.38 m/s, rate 1.171 /s (SPEC's "1.2 /s", with the
    # sign that damps). The model is exactly linear in vz here (no Vlat), so the only error is
    # RK4's, (k dt)^4 / 120 ~ 2e-10 relative in the rate; we allow 1e-6 (the brief's 5 % would
    # pass a wrong Vd), and the wrong sign of Vax would make |vz| grow, not decay.
    plant = make_plant(plant_params, initial_position=(0.0, 0.0, 3.0))
    v = plant.config.vehicle
    vd = math.sqrt(v.mass * v.gravity / 4.0 / (2.0 * v.air_density * v.rotor_area))
    k_lin = 8.0 * v.air_density * v.rotor_area * vd / v.mass
    assert abs(k_lin - 1.171) < 1e-3
    vz0 = 0.1
    set_state(plant, velocity=(0.0, 0.0, vz0))
    for _ in range(200):
        plant.step((v.mass * v.gravity, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    vz = plant.state[5]
    assert 0.0 < vz < vz0
    rate = -math.log(vz / vz0) / 2.0
    print(f'heave rate measured {rate:.9f} /s, linearised {k_lin:.9f} /s')
    assert abs(rate / k_lin - 1.0) < 1e-6


def test_roll_rate_damping(plant_params):
    # A roll rate p moves rotor 4 (+y) up and rotor 2 (-y) down: a_i gets -eta x r_i, i.e.
    # Vax_4 = -p l, Vax_2 = +p l, so tau_x = l (fw4 - fw2) = -4 rho A Vd l^2 p and
    # p' = -(4 rho A Vd l^2 / Ix) p = -4.777 p (SPEC's "4.8 /s"). Unlike heave this is only the
    # linearisation: the roll angle (~p0 / k = 0.02 rad) tilts the thrust and the vehicle drifts
    # sideways, adding second-order Vlat terms and a second-order yaw torque. Measured: rate
    # within 3e-4 of the linear value; we allow 1e-3 (a factor 2 in l, Vd or Ix is far outside).
    plant = make_plant(plant_params, initial_position=(0.0, 0.0, 3.0))
    v = plant.config.vehicle
    vd = math.sqrt(v.mass * v.gravity / 4.0 / (2.0 * v.air_density * v.rotor_area))
    k_lin = 4.0 * v.air_density * v.rotor_area * vd * v.arm_length ** 2 / v.inertia_xx
    p0 = 0.1
    set_state(plant, rates=(p0, 0.0, 0.0))
    for _ in range(200):
        plant.step((v.mass * v.gravity, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    p = plant.state[10]
    assert 0.0 < p < p0
    rate = -math.log(p / p0) / 2.0
    print(f'roll-rate decay measured {rate:.6f} /s, linearised {k_lin:.6f} /s')
    assert abs(rate / k_lin - 1.0) < 1e-3
    # the other rates stay second-order small (measured ~1e-5 rad/s)
    assert max(abs(plant.state[11]), abs(plant.state[12])) < 1e-4


def test_torque_free_tumbling_conserves_momentum_and_energy(plant_params):
    # Zero thrust, rotor aero and gyroscopic torque off: I eta' = -eta x (I eta). The world
    # angular momentum R I eta and the energy eta . I eta / 2 are invariants. A generic body
    # (Ix != Iy != Iz) so that all three Euler terms matter. RK4 local error ~ (|eta| dt)^5 / 120
    # relative; with |eta| dt = 0.026 that is ~1e-10 per step, ~1e-7 worst case over 1000
    # steps if it all added up; measured 1.4e-9 (momentum) and 2e-11 (energy). We allow 1e-8:
    # a sign slip in one Euler term, or in the quaternion kinematics, breaks these at O(1e-2).
    plant = make_plant(plant_params, initial_position=(0.0, 0.0, 5000.0),
                       gyroscopic_enabled=False, rotor_aero_enabled=False,
                       max_tilt_crash=math.pi, inertia_yy=0.006)
    set_state(plant, position=(0.0, 0.0, 5000.0), euler=(0.3, -0.2, 1.0), rates=(2.0, 1.5, -1.0))
    v = plant.config.vehicle
    inertia = np.diag([v.inertia_xx, v.inertia_yy, v.inertia_zz])

    def invariants():
        eta = np.array(plant.state[10:13])
        return state_matrix(plant) @ inertia @ eta, 0.5 * eta @ inertia @ eta

    l0, e0 = invariants()
    worst_l = worst_e = 0.0
    for _ in range(1000):
        plant.step((0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        l1, e1 = invariants()
        worst_l = max(worst_l, np.linalg.norm(l1 - l0) / np.linalg.norm(l0))
        worst_e = max(worst_e, abs(e1 / e0 - 1.0))
    print(f'tumbling: max relative momentum drift {worst_l:.2e}, energy drift {worst_e:.2e}')
    assert worst_l < 1e-8
    assert worst_e < 1e-8
    # and it really tumbled (the body rates changed direction substantially)
    eta = np.array(plant.state[10:13])
    assert np.linalg.norm(eta - np.array([2.0, 1.5, -1.0])) > 0.5


# --- mixer ----------------------------------------------------------------------------------

def test_mixer_round_trip(plant_params):
    # U -> w^2 -> U within saturation: M^-1 then M, a few flops each, so 1e-12 relative to the
    # input's own scale (|U1| ~ 7 N, moments ~1e-2 N m, each compared to its own magnitude
    # plus the scale of the other entries' contribution) is many ulp of slack but catches any
    # wrong entry of M or M^-1. Also check against numpy's solve of SPEC's M.
    v = make_plant(plant_params).config.vehicle
    lam, mu, arm = v.thrust_coefficient, v.torque_coefficient, v.arm_length
    w_max_sq = 480.0 ** 2
    m_mat = mixer_matrix(v)
    rng = np.random.default_rng(5)
    checked = 0
    for _ in range(500):
        w_sq = rng.uniform(0.2, 0.9, 4) * w_max_sq
        u = m_mat @ w_sq
        out, saturated = mixer.inverse(lam, mu, arm, w_max_sq, tuple(u))
        assert not saturated
        np.testing.assert_allclose(out, np.linalg.solve(m_mat, u), rtol=1e-12)
        back = np.array(mixer.forward(lam, mu, arm, out))
        scale = np.abs(m_mat) @ w_sq          # magnitude of the sums forming each U
        assert np.all(np.abs(back - u) <= 1e-12 * scale)
        checked += 1
    assert checked == 500


def test_mixer_saturation_hand_cases(plant_params):
    v = make_plant(plant_params).config.vehicle
    lam, mu, arm = v.thrust_coefficient, v.torque_coefficient, v.arm_length
    w_max_sq = 480.0 ** 2
    # Huge U1, no moments: every w^2 = U1 / (4 lambda) = 1000 / 1.28e-4 >> w_max^2 -> clamp.
    out, saturated = mixer.inverse(lam, mu, arm, w_max_sq, (1000.0, 0.0, 0.0, 0.0))
    assert saturated and out == (w_max_sq,) * 4
    # Negative yaw moment cancelling the even rotors' share, plus a roll moment:
    # total = U1 / lam = 4 s_h, yaw = U4 / mu = -4 s_h  =>  s1 + s3 = 4 s_h, s2 + s4 = 0,
    # roll = U2 / (lam l) = s4 - s2 = 2 s_h  =>  s2 = -s_h (clamped to 0), s4 = +s_h,
    # pitch = 0  =>  s1 = s3 = 2 s_h.  (s_h = w_hover^2 = 56 728 rad^2/s^2.)
    s_h = v.hover_rotor_speed ** 2
    u = (4 * s_h * lam, 2 * s_h * lam * arm, 0.0, -4 * s_h * mu)
    out, saturated = mixer.inverse(lam, mu, arm, w_max_sq, u)
    assert saturated
    assert out[1] == 0.0
    # the unclamped ones are exactly the hand values up to round-off (1e-12 relative)
    np.testing.assert_allclose([out[0], out[2], out[3]], [2 * s_h, 2 * s_h, s_h], rtol=1e-12)
    # And the plant reports it.
    plant = make_plant(plant_params, initial_position=(0.0, 0.0, 3.0))
    assert plant.apply(u, (0.0, 0.0, 0.0)).saturated
    assert not plant.apply((v.mass * v.gravity, 0, 0, 0), (0.0, 0.0, 0.0)).saturated


# --- rotor-level wind effect (SPEC section 3) -----------------------------------------------

def spec_wind_effect(v, R, vel, rates, wind, speeds):
    """SPEC section 3 steps 1-7 with numpy vectors, independently of aerodynamics.py."""
    rho, area, lam, mu, arm = (v.air_density, v.rotor_area, v.thrust_coefficient,
                               v.torque_coefficient, v.arm_length)
    hubs = arm * np.array([[1, 0, 0], [0, -1, 0], [-1, 0, 0], [0, 1, 0]], float)
    eta = np.asarray(rates, float)
    e3 = np.array([0.0, 0.0, 1.0])
    fw, mw = np.zeros(4), np.zeros(4)
    for i in range(4):
        a = R.T @ (np.asarray(wind, float) - np.asarray(vel, float)) - np.cross(eta, hubs[i])
        v_ax = a @ e3
        v_lat = np.linalg.norm(a - v_ax * e3)
        ft = lam * speeds[i] ** 2
        vd = math.sqrt(ft / (2 * rho * area))
        vhat = math.hypot(v_ax + vd, v_lat)
        fw[i] = 2 * rho * area * vhat * vd - ft
        mw[i] = v.wind_torque_coefficient * vhat ** 2 - mu * speeds[i] ** 2
    tau = np.array([arm * (fw[3] - fw[1]), arm * (fw[2] - fw[0]),
                    -mw[0] + mw[1] - mw[2] + mw[3]])
    return fw, tau


def test_still_air_gives_zero_wind_effect(plant_params):
    # No relative air: Vax = Vlat = 0, Vhat = Vd, so fw = 2 rho A Vd (Vd - Vd) = 0.0 exactly
    # (sqrt(Vd^2) == Vd holds exactly in IEEE double arithmetic), hence the roll and pitch
    # wind torques are exactly 0.0 too. The yaw torque is k Vd^2 - mu w^2 per rotor, zero only
    # because k = 2 rho A mu / lambda; in floating point k Vd^2 and mu w^2 (~5e-2 N m) each
    # carry ~1 ulp (~1e-17 N m) of round-off, so |tau_z| < 1e-15 is the right bound.
    v = make_plant(plant_params).config.vehicle
    assert v.wind_torque_coefficient == pytest.approx(
        2 * v.air_density * v.rotor_area * v.torque_coefficient / v.thrust_coefficient, rel=1e-15)
    rng = np.random.default_rng(3)
    for _ in range(2000):
        w_sq = tuple(float(x) for x in rng.uniform(100.0, 400.0, 4) ** 2)
        thrusts = tuple(v.thrust_coefficient * s for s in w_sq)
        fw, tx, ty, tz = rotor_wind_effect(2 * v.air_density * v.rotor_area,
                                           v.wind_torque_coefficient, v.torque_coefficient,
                                           v.arm_length, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
                                           thrusts, w_sq)
        assert fw == 0.0 and tx == 0.0 and ty == 0.0
        assert abs(tz) < 1e-15
    # Through the plant: moving with the wind (same velocity) is still air.
    plant = make_plant(plant_params, initial_position=(0.0, 0.0, 3.0))
    set_state(plant, velocity=(1.0, -2.0, 0.5), euler=(0.2, 0.1, -0.4))
    report = plant.apply((7.5, 0.01, -0.02, 0.003), (1.0, -2.0, 0.5))
    assert report.wind_force_body == (0.0, 0.0, 0.0)
    assert report.wind_torque[:2] == (0.0, 0.0) and abs(report.wind_torque[2]) < 1e-15


def test_wind_effect_hand_case(plant_params):
    # One case with everything non-zero, worked out step by step from SPEC section 3 in
    # spec_wind_effect (numpy, R from eq 1). Tolerance: relative 1e-9 on the force and
    # 1e-9 of the per-rotor force scale on the torques. The module and this code evaluate the
    # same formulas in different orders; fw is a difference of ~2 N numbers of size ~0.3 N, so
    # round-off is ~1e-15 N; 1e-9 leaves room and still catches any sign or frame slip (which
    # changes these numbers at O(1e-2) or more).
    plant = make_plant(plant_params, initial_position=(0.0, 0.0, 3.0))
    v = plant.config.vehicle
    speeds = np.array([230.0, 250.0, 241.0, 226.0])
    euler, vel = (0.15, -0.1, 0.6), (0.4, -0.3, 0.2)
    rates, wind = (0.3, -0.5, 0.2), (3.0, -1.0, 1.5)
    set_state(plant, velocity=vel, euler=euler, rates=rates)
    R = euler_matrix(*euler)
    fw, tau = spec_wind_effect(v, R, vel, rates, wind, speeds)
    # the hand case is far from trivial: every rotor's wind force differs
    assert np.min(np.abs(np.diff(np.sort(fw)))) > 1e-3
    u = mixer_matrix(v) @ speeds ** 2
    report = plant.apply(tuple(u), wind)
    np.testing.assert_allclose(report.rotor_speeds, speeds, rtol=1e-12)
    assert report.wind_force_body[0] == 0.0 and report.wind_force_body[1] == 0.0   # D = 0
    assert report.wind_force_body[2] == pytest.approx(fw.sum(), rel=1e-9)
    np.testing.assert_allclose(report.wind_torque, tau, rtol=0, atol=1e-9 * v.arm_length)
    print('hand case: sum fw =', fw.sum(), 'tau_w =', tau)


def _wind_force(plant_params, wind, velocity=(0.0, 0.0, 0.0)):
    plant = make_plant(plant_params, initial_position=(0.0, 0.0, 3.0))
    set_state(plant, velocity=velocity)
    v = plant.config.vehicle
    return plant.apply((v.mass * v.gravity, 0.0, 0.0, 0.0), wind).wind_force_body[2]


def test_wind_direction_effects(plant_params):
    # At hover, level: lateral wind adds Vlat^2 under the root -> Vhat > Vd -> more thrust;
    # an updraft (air up through the disk, Vax > 0) adds thrust; a downdraft or climbing
    # (air down through the disk, Vax < 0) removes it (SPEC section 3 step 2: the damping sign).
    # Each is compared to the momentum-theory value 4 * 2 rho A Vd (Vhat - Vd) with rotor-level
    # Vhat, to 1e-9 relative (same formula, different evaluation order).
    plant = make_plant(plant_params)
    v = plant.config.vehicle
    c = 2 * v.air_density * v.rotor_area
    vd = math.sqrt(v.mass * v.gravity / 4 / c)

    def expected(v_ax, v_lat):
        return 4 * c * vd * (math.hypot(v_ax + vd, v_lat) - vd)

    lateral = _wind_force(plant_params, (3.0, 0.0, 0.0))
    updraft = _wind_force(plant_params, (0.0, 0.0, 1.0))
    downdraft = _wind_force(plant_params, (0.0, 0.0, -1.0))
    climbing = _wind_force(plant_params, (0.0, 0.0, 0.0), velocity=(0.0, 0.0, 1.0))
    assert lateral > 0.0 and updraft > 0.0 and downdraft < 0.0 and climbing < 0.0
    assert lateral == pytest.approx(expected(0.0, 3.0), rel=1e-9)
    assert updraft == pytest.approx(expected(1.0, 0.0), rel=1e-9)
    assert downdraft == pytest.approx(expected(-1.0, 0.0), rel=1e-9)
    assert climbing == downdraft   # only the relative air matters


# --- ground contact -------------------------------------------------------------------------

def test_gentle_ground_contact(plant_params):
    # From z = 0.1 m with zero thrust the impact speed is sqrt(2 g 0.1) = 1.4 m/s, below the
    # 2 m/s crash speed: the vehicle rests on the ground (z == 0, never below) without failure.
    plant = make_plant(plant_params, initial_position=(0.0, 0.0, 0.1))
    lowest = 1.0
    for _ in range(100):
        plant.step((0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        lowest = min(lowest, plant.state[2])
    assert lowest == 0.0
    assert plant.state[2] == 0.0 and plant.state[3:6] == (0.0, 0.0, 0.0)
    assert plant.failure is None


def test_crash_sets_failure_and_stops(plant_params):
    # From z = 1 m: impact at sqrt(2 g) = 4.4 m/s > 2 m/s -> failure, and step refuses to go on.
    plant = make_plant(plant_params, initial_position=(0.0, 0.0, 1.0))
    for _ in range(100):
        plant.step((0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        if plant.failure is not None:
            break
    assert plant.failure is not None and 'ground contact' in plant.failure
    assert plant.state[2] == 0.0
    with pytest.raises(PlantError, match='ground contact'):
        plant.step((0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0))


def test_a_non_finite_state_is_a_failure_and_a_huge_finite_one_is_not(plant_params):
    # The finiteness check tests the sum of the state first (inf or nan when an entry is):
    # a NaN velocity must still be caught, and finite entries whose sum overflows (1e308 + 1e308)
    # must not be called non-finite.
    hover = (plant_params['mass'] * plant_params['gravity'], 0.0, 0.0, 0.0)
    plant = make_plant(plant_params, initial_position=(0.0, 0.0, 3.0))
    set_state(plant, velocity=(math.nan, 0.0, 0.0))
    plant.step(hover, (0.0, 0.0, 0.0))
    assert plant.failure == 'non-finite state'
    plant = make_plant(plant_params, initial_position=(0.0, 0.0, 3.0))
    set_state(plant, position=(1e308, 1e308, 3.0))
    plant.step(hover, (0.0, 0.0, 0.0))
    assert math.isinf(sum(plant.state)) and all(math.isfinite(v) for v in plant.state)
    assert plant.failure is None


def test_mixer_clamp_is_min_max_for_special_inputs(plant_params):
    # The inverse mixer clamps with conditionals, not min/max: the same floats, NaN and
    # signed zeros included (the reference below is min(max(s, 0), w_max^2) on M^-1 U).
    v = PlantConfig.from_params(plant_params).vehicle
    lam, mu, arm = v.thrust_coefficient, v.torque_coefficient, v.arm_length
    w_max_sq = 1000.0 ** 2
    specials = (math.nan, math.inf, -math.inf, 0.0, -0.0, 1e300, -1e300, 5.0, -5.0)
    rng = np.random.default_rng(3)
    for _ in range(300):
        u = tuple(float(rng.choice(specials)) if rng.random() < 0.4 else float(rng.normal(5, 3))
                  for _ in range(4))
        out, saturated = mixer.inverse(lam, mu, arm, w_max_sq, u)
        total, roll, pitch, yaw = u[0] / lam, u[1] / (lam * arm), u[2] / (lam * arm), u[3] / mu
        odd, even = 0.5 * (total - yaw), 0.5 * (total + yaw)
        raw = (0.5 * (odd - pitch), 0.5 * (even - roll), 0.5 * (odd + pitch), 0.5 * (even + roll))
        want = tuple(min(max(s, 0.0), w_max_sq) for s in raw)
        assert np.array(out).tobytes() == np.array(want).tobytes(), u
        assert saturated == (want != raw)
