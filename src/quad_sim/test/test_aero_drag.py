"""Rotor drag (H-force) and parasitic drag of SPEC.md section 11 (quad_sim.aerodynamics, plant).

Reference values are computed here with numpy straight from the SPEC's formulas
(a_i = R^T (v - v_wind) + eta x r_i, F_i = -k_d w_i P a_i, M = sum r_i x F_i,
F_par = -diag(c) |a| a), not with the module's functions.
"""
import math

import numpy as np
import pytest
from section11_helpers import PAPER_PLANT_DIGEST, exercise_plant

from quad_common.rotations import quaternion_wxyz_from_euler, rotation_from_quaternion_wxyz
from quad_sim.aerodynamics import parasitic_drag, rotor_drag

#: the drag preset's values (ros2_ws/config/presets/drag.yaml)
K_D = 3.47e-4
C_D = (7.63e-3, 7.63e-3, 1.53e-2)
ARM = 0.21
HUBS = ARM * np.array([[1, 0, 0], [0, -1, 0], [-1, 0, 0], [0, 1, 0]], float)


def spec_drag(R, vel, rates, wind, speeds, k_d=K_D, c=C_D):
    """SPEC section 11 with numpy: (total body force of both terms, rotor-drag moment)."""
    a = R.T @ (np.asarray(vel, float) - np.asarray(wind, float))
    eta = np.asarray(rates, float)
    P = np.diag([1.0, 1.0, 0.0])
    force, moment = np.zeros(3), np.zeros(3)
    for i in range(4):
        a_i = a + np.cross(eta, HUBS[i])
        f_i = -k_d * speeds[i] * (P @ a_i)
        force += f_i
        moment += np.cross(HUBS[i], f_i)
    force += -np.asarray(c) * np.linalg.norm(a) * a
    return force, moment


def module_drag(R, vel, rates, wind, speeds, k_d=K_D, c=C_D):
    air = R.T @ (np.asarray(wind, float) - np.asarray(vel, float))   # the plant's sign
    hx, hy, mz = rotor_drag(k_d, ARM, tuple(air), tuple(rates), tuple(speeds))
    px, py, pz = parasitic_drag(c, tuple(air))
    return np.array([hx + px, hy + py, pz]), np.array([0.0, 0.0, mz])


def random_case(rng):
    q = quaternion_wxyz_from_euler(*rng.uniform(-0.8, 0.8, 3))
    R = np.array(rotation_from_quaternion_wxyz(*q)).reshape(3, 3)
    return (R, rng.uniform(-5, 5, 3), rng.uniform(-3, 3, 3), rng.uniform(-5, 5, 3),
            rng.uniform(150, 350, 4))


def test_matches_spec_formula():
    # 1000 random attitudes, velocities, rates, winds and unequal rotor speeds. Tolerance
    # 1e-12 of the force scale (|k_d w a| ~ 1e-1 N, |c a^2| ~ 1e-1 N): the two evaluate the
    # same sums in different orders (round-off ~1e-16 relative); a sign, frame or lever-arm
    # slip is O(1). The moment of the in-plane H-forces is pure yaw (rotors in the x-y plane).
    rng = np.random.default_rng(7)
    for _ in range(1000):
        case = random_case(rng)
        f_ref, m_ref = spec_drag(*case)
        f, m = module_drag(*case)
        assert abs(m_ref[0]) < 1e-15 and abs(m_ref[1]) < 1e-15
        np.testing.assert_allclose(f, f_ref, rtol=0, atol=1e-12)
        np.testing.assert_allclose(m, m_ref, rtol=0, atol=1e-12 * ARM)


def test_drag_opposes_relative_motion():
    # Level, no rotation: the H-force and the parasitic drag each point against the
    # vehicle's motion relative to the air, so they take power from it: F . a < 0 for any
    # a, and exactly  F . a = -k_d (sum w) |P a|^2 - |a| sum c_j a_j^2.
    rng = np.random.default_rng(8)
    R = np.eye(3)
    for _ in range(500):
        vel, wind, speeds = rng.uniform(-5, 5, 3), rng.uniform(-5, 5, 3), rng.uniform(150, 350, 4)
        f, _ = module_drag(R, vel, (0.0, 0.0, 0.0), wind, speeds)
        a = vel - wind
        expected = (-K_D * speeds.sum() * (a[0] ** 2 + a[1] ** 2)
                    - np.linalg.norm(a) * np.dot(C_D, a * a))
        assert f @ a < 0.0
        assert f @ a == pytest.approx(expected, rel=1e-12)
    # flying +x in still air: drag along -x; at rest in a +x wind: pushed along +x
    speeds = (238.0,) * 4
    f_fly, _ = module_drag(R, (1.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), speeds)
    f_wind, _ = module_drag(R, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (1.0, 0.0, 0.0), speeds)
    assert f_fly[0] < 0.0 and f_wind[0] > 0.0
    np.testing.assert_array_equal(f_fly, -f_wind)
    # a yaw rate in still air: the hub velocities are tangential, the H-forces oppose them
    # and the moment damps the rate: M_z = -k_d l^2 (sum w) r, no net force
    f, m = module_drag(R, (0.0, 0.0, 0.0), (0.0, 0.0, 2.0), (0.0, 0.0, 0.0), speeds)
    assert f[0] == 0.0 and f[1] == 0.0 and f[2] == 0.0
    assert m[2] == pytest.approx(-K_D * ARM ** 2 * 4 * 238.0 * 2.0, rel=1e-14)


def test_mirror_symmetry():
    # Mirror in the body x-z plane (y -> -y): rotor 2 (-y) and rotor 4 (+y) swap, the
    # airspeed's y and the yaw rate change sign; then the force's y and the yaw moment
    # change sign and the force's x and z stay. Likewise x -> -x swaps rotors 1 and 3.
    # Exact equality is expected only up to the order of the sums (1e-15 N).
    rng = np.random.default_rng(9)
    R = np.eye(3)
    for _ in range(300):
        vel, rates, speeds = rng.uniform(-5, 5, 3), rng.uniform(-3, 3, 3), rng.uniform(150, 350, 4)
        f, m = module_drag(R, vel, rates, (0.0, 0.0, 0.0), speeds)
        my = np.array([1.0, -1.0, 1.0])
        # y -> -y: a vector v -> My v; the pseudovector eta -> -My eta (p, r flip; q stays)
        f_y, m_y = module_drag(R, my * vel, -my * rates, (0.0, 0.0, 0.0),
                               speeds[[0, 3, 2, 1]])
        np.testing.assert_allclose(f_y, my * f, rtol=0, atol=1e-15)
        np.testing.assert_allclose(m_y[2], -m[2], rtol=0, atol=1e-15)
        mx = np.array([-1.0, 1.0, 1.0])
        f_x, m_x = module_drag(R, mx * vel, -mx * rates, (0.0, 0.0, 0.0),
                               speeds[[2, 1, 0, 3]])
        np.testing.assert_allclose(f_x, mx * f, rtol=0, atol=1e-15)
        np.testing.assert_allclose(m_x[2], -m[2], rtol=0, atol=1e-15)


def test_hand_computed_values():
    # Rotor drag, level, equal speeds w = 250 rad/s, flying at (2, 1, -0.5) m/s in still air,
    # no rotation: each rotor feels a = (2, 1, -0.5), P a = (2, 1, 0), so
    #   F = -4 k_d w (2, 1, 0) = -4 * 3.47e-4 * 250 * (2, 1, 0) = (-0.694, -0.347, 0) N.
    # Parasitic drag at a = (3, 4, 0) m/s, |a| = 5:  F = -(c_x 15, c_y 20, 0)
    #   = (-0.11445, -0.1526, 0) N.
    hx, hy, mz = rotor_drag(K_D, ARM, (-2.0, -1.0, 0.5), (0.0, 0.0, 0.0), (250.0,) * 4)
    assert hx == pytest.approx(-0.694, rel=1e-14)
    assert hy == pytest.approx(-0.347, rel=1e-14)
    assert mz == 0.0
    px, py, pz = parasitic_drag(C_D, (-3.0, -4.0, 0.0))
    assert (px, py) == (pytest.approx(-0.11445, rel=1e-14), pytest.approx(-0.1526, rel=1e-14))
    assert pz == 0.0
    # Unequal speeds and a yaw rate: r = 1 rad/s, w = (200, 220, 240, 260), at rest, wind 0.
    # Hub velocities eta x r_i (in plane): (0, l), (l, 0), (0, -l), (-l, 0) m/s with l = 0.21,
    # F_i = -k_d w_i (those), M_z = sum x_i F_iy - y_i F_ix = -k_d l^2 (sum w) r
    #   = -3.47e-4 * 0.0441 * 920 = -0.014078...; net force = -k_d l (w2 - w4, w1 - w3, 0)
    #   = -3.47e-4 * 0.21 * (-40, -40) = (2.9148e-3, 2.9148e-3) N.
    hx, hy, mz = rotor_drag(K_D, ARM, (0.0, 0.0, 0.0), (0.0, 0.0, 1.0),
                            (200.0, 220.0, 240.0, 260.0))
    assert mz == pytest.approx(-3.47e-4 * 0.0441 * 920.0, rel=1e-14)
    assert hx == pytest.approx(2.9148e-3, rel=1e-12) and hy == pytest.approx(2.9148e-3, rel=1e-12)


def test_zero_relative_air_gives_exactly_zero(new_plant):
    # The hidden-state check: moving with the wind, not rotating, the drag terms are exactly
    # 0.0 (every product has a 0.0 factor), so with drag on the reported wind force is
    # exactly zero and the torque is the still-air rotor torque (x, y exactly 0; the yaw
    # part is the k_drag Vd^2 - mu w^2 round-off of section 3, < 1e-15 N m).
    plant = new_plant(initial_position=(0.0, 0.0, 3.0), rotor_drag_coefficient=K_D,
                      parasitic_drag_coefficients=C_D, drag_coefficients=(0.1, 0.2, 0.3))
    s = list(plant.state)
    s[3:6] = (1.0, -2.0, 0.5)
    s[6:10] = quaternion_wxyz_from_euler(0.2, 0.1, -0.4)
    plant.state = tuple(s)
    report = plant.apply((7.5, 0.01, -0.02, 0.003), (1.0, -2.0, 0.5))
    assert report.wind_force_body == (0.0, 0.0, 0.0)
    assert report.wind_torque[:2] == (0.0, 0.0) and abs(report.wind_torque[2]) < 1e-15
    # hover in still air with all drag on is still an exact equilibrium (cf. test_plant)
    plant = new_plant(initial_position=(0.0, 0.0, 3.0), rotor_drag_coefficient=K_D,
                      parasitic_drag_coefficients=C_D)
    v = plant.config.vehicle
    for _ in range(1000):
        plant.step((v.mass * v.gravity, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    np.testing.assert_allclose(plant.state[0:3], (0.0, 0.0, 3.0), rtol=0, atol=1e-9)
    np.testing.assert_allclose(plant.state[3:6], 0.0, atol=1e-10)


def test_plant_applies_the_drag(new_plant):
    # Through the plant, at a generic state: the reported force and torque with drag on,
    # minus those with drag off (same state, same control, same wind), is the SPEC
    # formula's drag at the rotor speeds the mixer gives. Tolerance 1e-12 N as above.
    euler, vel, rates = (0.15, -0.1, 0.6), (0.4, -0.3, 0.2), (0.3, -0.5, 0.2)
    wind = (3.0, -1.0, 1.5)
    on = new_plant(initial_position=(0.0, 0.0, 3.0), rotor_drag_coefficient=K_D,
                   parasitic_drag_coefficients=C_D)
    off = new_plant(initial_position=(0.0, 0.0, 3.0))
    for plant in (on, off):
        s = list(plant.state)
        s[3:6], s[6:10], s[10:13] = vel, quaternion_wxyz_from_euler(*euler), rates
        plant.state = tuple(float(x) for x in s)
    control = (7.3, 0.01, -0.015, 0.002)
    r_on, r_off = on.apply(control, wind), off.apply(control, wind)
    R = np.array(rotation_from_quaternion_wxyz(*on.state[6:10])).reshape(3, 3)
    f_ref, m_ref = spec_drag(R, vel, rates, wind, np.array(r_on.rotor_speeds))
    np.testing.assert_allclose(np.subtract(r_on.wind_force_body, r_off.wind_force_body), f_ref,
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.subtract(r_on.wind_torque, r_off.wind_torque), m_ref,
                               rtol=0, atol=1e-12)
    assert np.linalg.norm(f_ref) > 0.1 and abs(m_ref[2]) > 1e-4   # really exercised


def test_lateral_velocity_decays_at_the_hover_drag_rate(new_plant):
    # Level hover thrust (U1 = m g, no moments), rotor aero and gyro off, rotor drag only,
    # initial vx0 = 1 m/s in still air. The H-forces act in the rotor plane through the CoM,
    # so they neither tilt the body nor change the thrust: exactly m vx' = -4 k_d w_h vx,
    # an exponential at D/m = 4 k_d w_h / m = 0.4467 /s (the drag preset's design value).
    # The only error is RK4's, (D/m dt)^5 / 120 ~ 1e-15 per step: 1e-9 relative on the rate.
    plant = new_plant(initial_position=(0.0, 0.0, 3.0), rotor_aero_enabled=False,
                      gyroscopic_enabled=False, rotor_drag_coefficient=K_D)
    v = plant.config.vehicle
    s = list(plant.state)
    s[3] = 1.0
    plant.state = tuple(s)
    for _ in range(300):
        plant.step((v.mass * v.gravity, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    rate = -math.log(plant.state[3]) / 3.0
    expected = 4.0 * K_D * v.hover_rotor_speed / v.mass
    print(f'lateral drag rate {rate:.12f} /s, 4 k_d w_h / m = {expected:.12f} /s')
    assert expected == pytest.approx(0.4467, abs=1e-4)
    assert rate == pytest.approx(expected, rel=1e-9)
    assert plant.state[6:10] == (1.0, 0.0, 0.0, 0.0)      # never tilted
    assert plant.state[5] == 0.0 and plant.state[1] == 0.0


def test_yaw_rate_decays_at_the_rotor_drag_rate(new_plant):
    # Same, with an initial yaw rate r0 instead: Iz r' = -k_d l^2 (4 w_h) r exactly (the
    # tangential hub velocities; the net force cancels for equal speeds), rate 1.735 /s.
    plant = new_plant(initial_position=(0.0, 0.0, 3.0), rotor_aero_enabled=False,
                      gyroscopic_enabled=False, rotor_drag_coefficient=K_D)
    v = plant.config.vehicle
    s = list(plant.state)
    s[12] = 0.5
    plant.state = tuple(s)
    for _ in range(100):
        plant.step((v.mass * v.gravity, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    rate = -math.log(plant.state[12] / 0.5) / 1.0
    expected = K_D * v.arm_length ** 2 * 4.0 * v.hover_rotor_speed / v.inertia_zz
    assert rate == pytest.approx(expected, rel=1e-9)
    np.testing.assert_allclose(plant.state[0:6], (0.0, 0.0, 3.0, 0.0, 0.0, 0.0), atol=1e-12)


def test_parasitic_drag_quadratic_decay(new_plant):
    # Parasitic drag only, level hover thrust, vx0 = 2 m/s: m vx' = -c_x vx |vx|, so
    # vx(t) = vx0 / (1 + c_x vx0 t / m). RK4 error ~ (c vx0 dt / m)^5 per step, far below
    # the 1e-9 relative bound; a missing |a| (linear drag) would miss by 1 %.
    plant = new_plant(initial_position=(0.0, 0.0, 3.0), rotor_aero_enabled=False,
                      gyroscopic_enabled=False, parasitic_drag_coefficients=C_D)
    v = plant.config.vehicle
    s = list(plant.state)
    s[3] = 2.0
    plant.state = tuple(s)
    for _ in range(500):
        plant.step((v.mass * v.gravity, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    expected = 2.0 / (1.0 + C_D[0] * 2.0 * 5.0 / v.mass)
    assert plant.state[3] == pytest.approx(expected, rel=1e-9)


def test_coefficients_zero_is_the_paper_plant_bit_for_bit(new_plant):
    # 2000 steps of a non-trivial input (conftest.exercise_plant): with the section 11
    # coefficients absent, or given explicitly as 0, every state, rotor speed and reported
    # wrench has exactly the bytes of the plant before these terms existed.
    for overrides in ({}, {'rotor_drag_coefficient': 0.0,
                           'parasitic_drag_coefficients': (0.0, 0.0, 0.0)}):
        _, digest = exercise_plant(new_plant(initial_position=(0.0, 0.0, 3.0), **overrides))
        assert digest == PAPER_PLANT_DIGEST
    # and the drag really changes the run when it is on
    _, digest = exercise_plant(new_plant(initial_position=(0.0, 0.0, 3.0),
                                         rotor_drag_coefficient=K_D))
    assert digest != PAPER_PLANT_DIGEST
