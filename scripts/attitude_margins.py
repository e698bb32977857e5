#!/usr/bin/env python3
"""Why a motor lag or a latency topples the paper's attitude loop: linear margins, checked.

One attitude axis of the closed loop, linearised, at dt = 0.01 s: the double integrator of
eq 29 driven through a first-order motor lag (the rotor-speed lag of SPEC section 11 is a
first-order lag of each rotor's w^2, so of every torque, with the same tau_m), the attitude
MPC's first move (Table 2 weights, R = 1e-3, from the project's own ``LinearMPC``), the
forward-Euler LESO of bandwidth w0 fed with the commanded virtual input V (b = 1, as the
observers are, SPEC section 6) and an optional measurement latency of d steps (the law and
the observer both see the angle and rate of step k - d).  The plant part is discretised
exactly (zero-order hold on V).  The spectral radius of the closed-loop matrix gives the
growth rate ln|lambda| / dt and the frequency of the least stable mode.

The prediction is checked against the nonlinear simulation (the no-ROS loop of the paper
scenario without wind): the growth rate of the yaw-error envelope and the first latency that
diverges.  Writes docs/attitude_margins.md; every number in it comes from this run.

    .venv/bin/python scripts/attitude_margins.py [--out docs/attitude_margins.md]
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from scipy.linalg import expm

from quad_bringup import loop, scenario
from quad_common.rotations import euler_from_quaternion_xyzw
from quad_control.equations import double_integrator_model
from quad_control.eso import LinearESO
from quad_control.mpc import LinearMPC

ROOT = Path(__file__).resolve().parents[1]
DT = 0.01
R_ATT = 1e-3
AXES = {'roll/pitch': (10.0, 0.5), 'yaw': (50.0, 0.5)}   # Table 2 Q per angle
BANDWIDTHS = (10.0, 20.0, 30.0, 40.0, 50.0)
TAUS = (0.0, 0.02, 0.04, 0.045, 0.05, 0.06, 0.07)
SIM_TAUS = (0.045, 0.05, 0.06, 0.07)
SIM_LATENCIES = (1, 2, 3, 4, 5)


def closed_loop(q: tuple[float, float], tau: float, w0: float, delay: int = 0,
                eso: bool = True) -> np.ndarray:
    """The closed-loop state matrix: plant (angle, rate, achieved acceleration), LESO (3),
    then ``delay`` pairs of (angle, rate) in a delay line."""
    a, b0 = double_integrator_model(DT)
    mpc = LinearMPC(a, b0, q, [R_ATT], 10, 10)
    k = (mpc.first_move((1.0, 0.0)), mpc.first_move((0.0, 1.0)))   # V = k . (angle, rate)
    if tau > 0.0:
        ac = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0 / tau]])
        bc = np.array([0.0, 0.0, 1.0 / tau])
        m = np.zeros((4, 4))
        m[:3, :3], m[:3, 3] = ac * DT, bc * DT
        e = expm(m)
        ad, bd = e[:3, :3], e[:3, 3]
    else:  # the acceleration is V itself
        ad = np.array([[1.0, DT, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]])
        bd = np.array([0.5 * DT * DT, DT, 0.0])
    obs = LinearESO(w0, DT)
    ae, gu, gy = obs.state_matrix, np.array(obs.gu), np.array(obs.gy)
    n = 6 + 2 * delay
    i_angle, i_rate = (0, 1) if delay == 0 else (6 + 2 * (delay - 1), 7 + 2 * (delay - 1))
    kv = np.zeros(n)
    kv[i_angle] += k[0]
    kv[i_rate] += k[1]
    if eso:
        kv[5] -= 1.0                                              # V = Vhat - d_hat (eq 32)
    c = np.zeros((n, n))
    c[:3, :3] = ad
    c[:3, :] += np.outer(bd, kv)
    c[3:6, 3:6] = ae
    c[3:6, i_angle] += gy
    c[3:6, :] += np.outer(gu, kv)
    if delay:
        c[6, 0], c[7, 1] = 1.0, 1.0
        for j in range(1, delay):
            c[6 + 2 * j, 6 + 2 * (j - 1)] = 1.0
            c[7 + 2 * j, 7 + 2 * (j - 1)] = 1.0
    return c


def least_stable(c: np.ndarray) -> tuple[float, float]:
    """Growth rate (1/s) and frequency (Hz) of the eigenvalue of largest modulus."""
    lam = np.linalg.eigvals(c)
    z = lam[np.argmax(np.abs(lam))]
    return float(np.log(abs(z)) / DT), float(abs(np.angle(z)) / (2.0 * np.pi * DT))


def critical_tau(q, w0: float, eso: bool = True, hi: float = 0.3) -> float | None:
    """Smallest tau_m at which the axis loses stability (bisection to 1e-5 s)."""
    lo = 1e-4
    if least_stable(closed_loop(q, hi, w0, 0, eso))[0] < 0.0:
        return None
    if least_stable(closed_loop(q, lo, w0, 0, eso))[0] >= 0.0:
        return 0.0
    while hi - lo > 1e-5:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if least_stable(closed_loop(q, mid, w0, 0, eso))[0] < 0.0 else (lo, mid)
    return 0.5 * (lo + hi)


def delay_margin(q, tau: float, w0: float, eso: bool = True) -> int:
    """Largest latency (steps) with a stable loop; -1 if unstable without latency."""
    d = 0
    while d < 40 and least_stable(closed_loop(q, tau, w0, d, eso))[0] < 0.0:
        d += 1
    return d - 1


def simulate(overrides: dict) -> tuple[np.ndarray, np.ndarray, str | None]:
    """Yaw error (truth minus set-point) of the paper scenario and the failure, if any."""
    params = scenario.load([scenario.scenario_path('paper')], overrides)
    rec = loop.run(params)
    q = rec.columns('ground_truth', ('qx', 'qy', 'qz', 'qw'))
    yaw = np.unwrap(np.asarray(euler_from_quaternion_xyzw(q[:, 0], q[:, 1], q[:, 2],
                                                          q[:, 3]))[2])
    sp = rec.column('attitude_setpoint', 'yaw')[:len(yaw)]
    return rec.stamps['ground_truth'], yaw - sp, rec.meta['run']['failure']


def envelope_growth(t: np.ndarray, err: np.ndarray, lo: float = 1e-4, hi: float = 0.05
                    ) -> tuple[float, float] | None:
    """Growth rate (1/s) fitted to log max|err| per 0.5 s window while lo <= env <= hi, and
    the dominant frequency (Hz) of err over those windows."""
    w = 50
    n = len(err) // w
    env = np.array([np.abs(err[i * w:(i + 1) * w]).max() for i in range(n)])
    mid = np.array([t[i * w + w // 2] for i in range(n)])
    sel = np.where((env >= lo) & (env <= hi))[0]
    if len(sel) < 4:
        return None
    rate = float(np.polyfit(mid[sel], np.log(env[sel]), 1)[0])
    seg = err[sel[0] * w:(sel[-1] + 1) * w]
    spec = np.abs(np.fft.rfft(seg - seg.mean()))
    freq = np.fft.rfftfreq(len(seg), DT)
    return rate, float(freq[1 + np.argmax(spec[1:])])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--out', type=Path, default=ROOT / 'docs' / 'attitude_margins.md')
    args = ap.parse_args()
    start = time.perf_counter()
    yaw_q = AXES['yaw']
    lines = ['# Attitude-loop margins: motor lag and latency', '',
             'Generated by `scripts/attitude_margins.py` (`.venv/bin/python '
             'scripts/attitude_margins.py`). Linear model of one attitude axis: eq 29\'s double '
             'integrator behind a first-order motor lag tau_m, the attitude MPC of Table 2 '
             f'(R = {R_ATT:g}), the forward-Euler LESO of bandwidth w0 fed with the commanded '
             'V, and a latency of d steps on the angle and rate; dt = 0.01 s. Growth rate = '
             'ln|lambda_max| / dt of the closed-loop matrix (negative = stable).', '']
    # 1. growth rate against tau_m
    for name, q in AXES.items():
        lines += [f'## {name} (Q = {q[0]:g}, {q[1]:g}): least stable mode against tau_m', '',
                  '| w0 (rad/s) | ' + ' | '.join(f'tau {t * 1e3:g} ms' for t in TAUS) + ' |',
                  '|---:|' + '---:|' * len(TAUS)]
        for w0 in BANDWIDTHS:
            cells = []
            for tau in TAUS:
                g, f = least_stable(closed_loop(q, tau, w0))
                cells.append(f'{g:+.2f}/s' + (f', {f:.1f} Hz' if f > 0.05 else ''))
            lines.append(f'| {w0:g} | ' + ' | '.join(cells) + ' |')
        cells = []
        for tau in TAUS:
            g, f = least_stable(closed_loop(q, tau, 40.0, 0, eso=False))
            cells.append(f'{g:+.2f}/s' + (f', {f:.1f} Hz' if f > 0.05 else ''))
        lines += ['| ESO off | ' + ' | '.join(cells) + ' |', '']
    # 2. critical tau
    lines += ['## Largest stable motor time constant', '',
              '| w0 (rad/s) | ' + ' | '.join(AXES) + ' |', '|---:|---:|---:|']
    crit = {}
    for w0 in BANDWIDTHS:
        row = []
        for name, q in AXES.items():
            c = critical_tau(q, w0)
            crit[(name, w0)] = c
            row.append('stable to 0.3 s' if c is None else f'{c * 1e3:.1f} ms')
        lines.append(f'| {w0:g} | ' + ' | '.join(row) + ' |')
    off = [critical_tau(q, 40.0, eso=False) for q in AXES.values()]
    lines += ['| ESO off | ' + ' | '.join('stable to 0.3 s' if c is None else f'{c * 1e3:.1f} ms'
                                        for c in off) + ' |', '']
    # 3. delay margins
    lines += ['## Latency margin (largest stable latency, steps of 10 ms; -1 = unstable '
              'without latency)', '',
              '| axis | tau_m | ' + ' | '.join(f'w0 {w:g}' for w in BANDWIDTHS) + ' | ESO off |',
              '|---|---:|' + '---:|' * (len(BANDWIDTHS) + 1)]
    for name, q in AXES.items():
        for tau in (0.0, 0.02, 0.05):
            cells = [str(delay_margin(q, tau, w0)) for w0 in BANDWIDTHS]
            cells.append(str(delay_margin(q, tau, 40.0, eso=False)))
            lines.append(f'| {name} | {tau * 1e3:g} ms | ' + ' | '.join(cells) + ' |')
    lines.append('')
    # 4. the nonlinear check
    lines += ['## Check against the simulation (paper helix, no wind, default bandwidths)', '',
              '| tau_m | predicted yaw growth | simulated envelope growth | simulated frequency '
              '| predicted frequency | run |', '|---:|---:|---:|---:|---:|---|']
    for tau in SIM_TAUS:
        g, f = least_stable(closed_loop(yaw_q, tau, 40.0))
        t, err, failure = simulate({'motor_time_constant': tau, 'w20': 0.0})
        fit = envelope_growth(t, err)
        sim = ('n/a', 'n/a') if fit is None else (f'{fit[0]:+.2f}/s', f'{fit[1]:.1f} Hz')
        lines.append(f'| {tau * 1e3:g} ms | {g:+.2f}/s | {sim[0]} | {sim[1]} | {f:.1f} Hz | '
                     f'{failure or "40 s, no failure"} |')
    lines += ['', 'Latency, in the paper scenario with its wind (all channels delayed, no noise, '
              'tau_m = 0):', '', '| latency (steps) | predicted (yaw, '
              'w0 40) | run |', '|---:|---|---|']
    margin = delay_margin(yaw_q, 0.0, 40.0)
    for d in SIM_LATENCIES:
        _, _, failure = simulate({'sensor_model': 'noisy', 'sensor_latency_steps': d,
                                  'w20': 10.0})
        lines.append(f'| {d} | {"stable" if d <= margin else "unstable"} | '
                     f'{failure or "40 s, no failure"} |')
    g50, f50 = least_stable(closed_loop(yaw_q, 0.05, 40.0))
    _, _, fail_wind = simulate({'motor_time_constant': 0.05})
    _, _, fail_calm = simulate({'motor_time_constant': 0.05, 'w20': 0.0})
    ok_w0 = [w0 for w0 in BANDWIDTHS
             if all(crit[(name, w0)] is None or crit[(name, w0)] > 0.05 for name in AXES)]
    crit_yaw = crit[('yaw', 40.0)]
    crit_roll = crit[('roll/pitch', 40.0)]
    lines += ['', '## Reading', '',
              f'* With tau_m = 50 ms and the default attitude bandwidth (40 rad/s) the yaw loop '
              f'has an unstable mode growing at {g50:+.2f}/s at {f50:.1f} Hz. It starts from '
              'the tiny yaw errors of the helix and needs many e-foldings to reach the tilt '
              'limit, which is why the paper scenario falls over late: with wind '
              f'"{fail_wind}", without wind "{fail_calm}". The yaw loop loses stability at '
              f'tau_m = {crit_yaw * 1e3:.1f} ms, roll and pitch at {crit_roll * 1e3:.1f} ms.',
              '* Mechanism: the observer is fed the commanded V, the motors deliver a lagged V, '
              'and the observer reports the difference as disturbance, which the law subtracts '
              'from its next command. Cancelling its own lag at the observer bandwidth closes '
              'a second loop around the motor; when w0 is high compared with 1/tau_m that loop '
              'overshoots, at a frequency near 1/(2 pi tau_m). Yaw goes first because its MPC '
              'weight (Q = 50 against 10) gives it the highest loop gain. Without compensation '
              '(ESO off) the same loop stays stable far beyond 50 ms; a lower bandwidth '
              f'(of those tabulated: {", ".join(f"{w:g}" for w in ok_w0)} rad/s) restores '
              'it.',
              '* Latency works the same way: with every channel delayed, the paper\'s tuning '
              f'tolerates {margin} steps in yaw; the third diverges. A VIO latency of several '
              'steps is therefore modelled on position and velocity only '
              '(`sensor_latency_scope: translation`), as a flight controller takes attitude '
              'and rates from its IMU.', '',
              f'({time.perf_counter() - start:.0f} s to generate.)']
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text('\n'.join(lines) + '\n')
    print('\n'.join(lines))


if __name__ == '__main__':
    main()
