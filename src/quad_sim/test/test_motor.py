"""First-order motor dynamics of SPEC.md section 11 (quad_sim.plant.motor_response, Plant).

dw/dt = (w_cmd - w) / tau_m with the command held over a step, solved exactly:
w(k+1) = w_cmd + (w(k) - w_cmd) exp(-dt / tau_m), clamped to [0, w_max]; an optional slew
limit |dw/dt| <= S.  Expected values are the closed-form solutions written here.
"""
import math

import numpy as np
import pytest
from section11_helpers import PAPER_PLANT_DIGEST, exercise_plant

from quad_sim.plant import motor_response

TAU = 0.05


def mixer_matrix(v):
    lam, mu, arm = v.thrust_coefficient, v.torque_coefficient, v.arm_length
    return np.array([[lam, lam, lam, lam], [0, -lam * arm, 0, lam * arm],
                     [-lam * arm, 0, lam * arm, 0], [-mu, mu, -mu, mu]])


def control_for(v, speeds):
    """The control whose inverted mix is exactly these rotor speeds (unsaturated)."""
    return tuple(float(x) for x in mixer_matrix(v) @ (np.asarray(speeds, float) ** 2))


def test_step_response_is_the_exact_exponential(new_plant):
    # Rotors start at hover (the reset state); the command jumps to unequal speeds and is
    # held. The reported (start-of-step, actual) speed of step k must be
    # w_cmd + (w_h - w_cmd) exp(-k dt / tau). The plant multiplies by exp(-dt/tau) once per
    # step, so after k steps it differs from exp(-k dt/tau) by ~k ulp: 1e-12 of the jump.
    plant = new_plant(initial_position=(0.0, 0.0, 50.0), motor_time_constant=TAU,
                      max_tilt_crash=math.pi)
    v = plant.config.vehicle
    w_h = v.hover_rotor_speed
    w_cmd = np.array([250.0, 230.0, 260.0, 240.0])
    control = control_for(v, w_cmd)
    dt = plant.config.time_step
    assert plant.rotor_speeds == (w_h,) * 4
    for k in range(60):
        report = plant.step(control, (0.0, 0.0, 0.0))
        expected = w_cmd + (w_h - w_cmd) * math.exp(-k * dt / TAU)
        np.testing.assert_allclose(report.rotor_speeds, expected, rtol=0,
                                   atol=1e-12 * np.abs(w_cmd - w_h).max())
        assert not report.saturated
    # the time constant: after tau (5 steps) 1 - 1/e of the jump is done
    plant.reset()
    for _ in range(5):
        plant.step(control, (0.0, 0.0, 0.0))
    frac = (np.array(plant.rotor_speeds) - w_h) / (w_cmd - w_h)
    np.testing.assert_allclose(frac, 1.0 - math.exp(-1.0), rtol=1e-12)


def test_motor_response_closed_forms():
    # no slew limit: SPEC's formula
    assert motor_response(200.0, 300.0, 0.01, TAU, 0.0) == pytest.approx(
        300.0 + (200.0 - 300.0) * math.exp(-0.01 / TAU), rel=1e-15)
    # tau = 0 and no slew limit: the command
    assert motor_response(200.0, 300.0, 0.01, 0.0, 0.0) == 300.0
    # tau = 0 with a slew limit S: a ramp at S, then the command
    assert motor_response(200.0, 300.0, 0.01, 0.0, 1000.0) == 210.0
    assert motor_response(200.0, 205.0, 0.01, 0.0, 1000.0) == 205.0
    assert motor_response(300.0, 200.0, 0.01, 0.0, 1000.0) == 290.0
    # tau and S: the limit binds while |w_cmd - w| > S tau (= 50 rad/s here), a ramp until
    # the gap is 50 (t1 = 0.05 s from a gap of 100), then the exponential from the boundary
    for t in (0.01, 0.03, 0.05, 0.07, 0.2):
        w = motor_response(200.0, 300.0, t, TAU, 1000.0)
        if t <= 0.05:
            assert w == pytest.approx(200.0 + 1000.0 * t, rel=1e-14)
        else:
            assert w == pytest.approx(300.0 - 50.0 * math.exp(-(t - 0.05) / TAU), rel=1e-14)
    # composition: two half steps give the whole step (the ODE's flow property), which is
    # what lets the plant evaluate its RK4 stages from the same start
    for w0, wc, s in ((200.0, 300.0, 1000.0), (300.0, 120.0, 3000.0), (238.0, 260.0, 0.0)):
        half = motor_response(w0, wc, 0.005, TAU, s)
        assert motor_response(half, wc, 0.005, TAU, s) == pytest.approx(
            motor_response(w0, wc, 0.01, TAU, s), rel=1e-13)


def test_slew_limit(new_plant):
    # tau = 0, S = 2000 rad/s^2: a command 60 rad/s above hover is reached by a ramp of
    # 20 rad/s per step in exactly 3 steps; with tau as well, no step ever changes a speed
    # by more than S dt, and the speeds still converge to the command.
    plant = new_plant(initial_position=(0.0, 0.0, 50.0), motor_slew_limit=2000.0)
    v = plant.config.vehicle
    w_h = v.hover_rotor_speed
    w_cmd = w_h + 60.0
    control = control_for(v, [w_cmd] * 4)
    seen = []
    for _ in range(5):
        seen.append(plant.step(control, (0.0, 0.0, 0.0)).rotor_speeds[0])
    seen.append(plant.rotor_speeds[0])
    np.testing.assert_allclose(seen, [w_h, w_h + 20, w_h + 40, w_cmd, w_cmd, w_cmd],
                               rtol=1e-14)
    plant = new_plant(initial_position=(0.0, 0.0, 50.0), motor_time_constant=TAU,
                      motor_slew_limit=2000.0, max_tilt_crash=math.pi)
    rng = np.random.default_rng(4)
    prev = np.array(plant.rotor_speeds)
    for k in range(300):
        if k % 20 == 0:
            cmd = rng.uniform(150.0, 330.0, 4)
        plant.step(control_for(v, cmd), (0.0, 0.0, 0.0))
        now = np.array(plant.rotor_speeds)
        assert np.all(np.abs(now - prev) <= 2000.0 * 0.01 * (1 + 1e-12))
        prev = now
    # hold the last command 1 s more: at most (180 - 50) / 2000 = 0.065 s of ramp, then
    # > 18 tau of exponential from a gap of S tau = 50 rad/s: within 50 e^-18 = 8e-7 rad/s
    for _ in range(100):
        plant.step(control_for(v, cmd), (0.0, 0.0, 0.0))
    np.testing.assert_allclose(plant.rotor_speeds, cmd, rtol=0, atol=1e-6)


def test_clamped_to_the_speed_range(new_plant):
    # commands beyond w_max are clamped by the mixer (saturated), the lagged speeds never
    # leave [0, w_max]; a zero command decays towards 0 and never goes negative
    plant = new_plant(initial_position=(0.0, 0.0, 50.0), motor_time_constant=TAU)
    w_max = plant.config.max_rotor_speed
    for _ in range(100):
        report = plant.step((1000.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        assert report.saturated
        assert all(0.0 <= w <= w_max for w in plant.rotor_speeds)
    assert plant.rotor_speeds[0] == pytest.approx(w_max, rel=1e-8)
    plant = new_plant(initial_position=(0.0, 0.0, 1000.0), motor_time_constant=TAU)
    for _ in range(100):
        plant.step((0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        assert all(0.0 <= w for w in plant.rotor_speeds)


def test_rk4_stages_use_the_exact_speeds(new_plant):
    # Vertical climb, level, rotor aero off, all four commands equal: the thrust is
    # T(t) = 4 lambda w(t)^2 with w(t) = w_c + e0 exp(-t / tau), e0 = w_h - w_c, so
    #   vz(t) = (4 lambda / m) [w_c^2 t + 2 w_c e0 tau (1 - e^-t/tau) + e0^2 tau/2 (1 - e^-2t/tau)]
    #           - g t,
    # which RK4 with the exact stage speeds integrates to ~1e-8 m/s (Simpson's rule error
    # h^5 f''''/2880 per step with f'''' ~ 2 m/s^2 / tau^4); holding the start-of-step speed
    # over the step instead would be off by ~1e-2 m/s. Bound: 1e-6 m/s.
    plant = new_plant(initial_position=(0.0, 0.0, 3.0), motor_time_constant=TAU,
                      rotor_aero_enabled=False)
    v = plant.config.vehicle
    w_h = v.hover_rotor_speed
    w_c = w_h + 20.0
    e0 = w_h - w_c
    control = control_for(v, [w_c] * 4)
    c = 4.0 * v.thrust_coefficient / v.mass
    dt = plant.config.time_step
    worst = 0.0
    for k in range(1, 101):
        plant.step(control, (0.0, 0.0, 0.0))
        t = k * dt
        vz = c * (w_c ** 2 * t + 2 * w_c * e0 * TAU * (1 - math.exp(-t / TAU))
                  + e0 ** 2 * TAU / 2 * (1 - math.exp(-2 * t / TAU))) - v.gravity * t
        worst = max(worst, abs(plant.state[5] - vz))
    print(f'climb with motor lag: worst |vz - exact| = {worst:.2e} m/s')
    assert worst < 1e-6
    assert plant.state[5] > 1.0   # it really climbed
    assert plant.state[6:10] == (1.0, 0.0, 0.0, 0.0)


def test_hover_equilibrium_with_motors(new_plant):
    # starting in hover (rotors at w_h) and commanding hover keeps the vehicle in place
    plant = new_plant(initial_position=(0.0, 0.0, 3.0), motor_time_constant=TAU,
                      motor_slew_limit=5000.0)
    v = plant.config.vehicle
    for _ in range(1000):
        report = plant.step((v.mass * v.gravity, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    np.testing.assert_allclose(plant.state[0:3], (0.0, 0.0, 3.0), rtol=0, atol=1e-9)
    np.testing.assert_allclose(report.rotor_speeds, v.hover_rotor_speed, rtol=1e-14)


def test_report_and_apply_give_the_actual_speeds(new_plant):
    # the published speeds of a step are the actual ones at its start, not the command;
    # apply() (no integration) reports the same; the saturation flag is the command's
    plant = new_plant(initial_position=(0.0, 0.0, 50.0), motor_time_constant=TAU)
    v = plant.config.vehicle
    control = control_for(v, [260.0, 250.0, 240.0, 230.0])
    before = plant.rotor_speeds
    assert plant.apply(control, (0.0, 0.0, 0.0)).rotor_speeds == before
    report = plant.step(control, (0.0, 0.0, 0.0))
    assert report.rotor_speeds == before
    assert plant.rotor_speeds != before
    assert plant.apply(control, (0.0, 0.0, 0.0)).rotor_speeds == plant.rotor_speeds
    assert plant.apply((1000.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0)).saturated


def test_tau_zero_is_the_paper_plant_bit_for_bit(new_plant):
    # tau_m = 0 and no slew limit: the instantaneous code path, the same bytes as the plant
    # before motor dynamics existed over 2000 steps of a non-trivial input; and the lag
    # really changes the run when it is on
    _, digest = exercise_plant(new_plant(initial_position=(0.0, 0.0, 3.0),
                                         motor_time_constant=0.0, motor_slew_limit=0.0))
    assert digest == PAPER_PLANT_DIGEST
    _, digest = exercise_plant(new_plant(initial_position=(0.0, 0.0, 3.0),
                                         motor_time_constant=TAU))
    assert digest != PAPER_PLANT_DIGEST
    # without motor dynamics the plant's rotor_speeds follow the last command
    plant = new_plant(initial_position=(0.0, 0.0, 3.0))
    v = plant.config.vehicle
    report = plant.step(control_for(v, [250.0, 240.0, 230.0, 220.0]), (0.0, 0.0, 0.0))
    assert plant.rotor_speeds == report.rotor_speeds
    np.testing.assert_allclose(report.rotor_speeds, [250.0, 240.0, 230.0, 220.0], rtol=1e-12)
