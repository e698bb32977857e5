"""Speed of the batched laws (quad_batch.laws): microseconds per step and per case-step.

Not a test.  Each law is built for B cases (default gains, mass and inertia varied per case)
and stepped on hover-like inputs with small random perturbations; the best of the repeats
of the mean step time is reported.  The scalar law's step on one case is timed beside it.

    .venv/bin/python benchmarks/batched_laws.py [--cases 1024] [--steps 300] [--repeats 5]
        [--math-fallback]
"""
from __future__ import annotations

import argparse
import time
from typing import Any

import numpy as np

from quad_batch.laws import BATCHED_ATTITUDE_LAWS, BATCHED_POSITION_LAWS, transcendental
from quad_common.graph import node_parameters
from quad_common.measurement import Measurement
from quad_common.samples import AttitudeSetpoint, ReferenceSample
from quad_control.laws import ATTITUDE_LAWS, POSITION_LAWS


def _inputs(rng: np.random.Generator, n: int) -> tuple[Measurement, ReferenceSample,
                                                         AttitudeSetpoint, tuple]:
    def vec(scale: float) -> tuple[np.ndarray, ...]:
        return tuple(rng.normal(0.0, scale, n) for _ in range(3))
    angles = rng.normal(0.0, 0.05, (3, n))
    cr, sr = np.cos(angles[0]), np.sin(angles[0])
    cp, sp = np.cos(angles[1]), np.sin(angles[1])
    cy, sy = np.cos(angles[2]), np.sin(angles[2])
    rot = (cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
           sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr, -sp, cp * sr, cp * cr)
    meas = Measurement(vec(0.1), vec(0.1), tuple(angles), vec(0.1), vec(0.1),
                       (rot[2], rot[5], rot[8]), rot)
    ref = ReferenceSample(*vec(0.1), *vec(0.1), *vec(0.1), rng.normal(0, 0.05, n),
                          np.zeros(n))
    setpoint = AttitudeSetpoint(*tuple(rng.normal(0.0, 0.05, (3, n))),
                                np.full(n, 7.26) + rng.normal(0, 0.1, n))
    return meas, ref, setpoint, vec(0.1)


def _params(node: str, law_key: str, name: str, n: int, rng: np.random.Generator
            ) -> list[dict[str, Any]]:
    out = []
    for _ in range(n):
        p = dict(node_parameters(node, {law_key: name}))
        p['mass'] = float(rng.uniform(0.7, 0.8))
        p['inertia_xx'] = float(rng.uniform(3.5e-3, 4.5e-3))
        out.append(p)
    return out


def _time(fn: Any, steps: int, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(steps):
            fn()
        times.append((time.perf_counter() - t0) / steps)
    return min(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--cases', type=int, default=1024)
    ap.add_argument('--steps', type=int, default=300)
    ap.add_argument('--repeats', type=int, default=5)
    ap.add_argument('--math-fallback', action='store_true',
                    help="force the math module's sin/cos/arcsin/arctan2 per element (what "
                         "the laws use where numpy's differ, e.g. on AVX-512 CPUs)")
    args = ap.parse_args()
    if args.math_fallback:
        for name, fn in transcendental.ELEMENTWISE.items():
            setattr(transcendental, name, fn)
    print(f'numpy is math: {transcendental.NUMPY_IS_MATH}; '
          f'math fallback forced: {args.math_fallback}')
    rng = np.random.default_rng(1)
    n = args.cases
    meas, ref, setpoint, dist = _inputs(rng, n)
    one = _inputs(np.random.default_rng(1), 1)
    scalar_meas = Measurement(*(tuple(float(v[0]) for v in f) for f in one[0]))
    scalar_ref = ReferenceSample(*(float(v[0]) for v in one[1]))
    scalar_sp = AttitudeSetpoint(*(float(v[0]) for v in one[2]))
    scalar_dist = tuple(float(v[0]) for v in one[3])
    print(f'B = {n}, {args.steps} steps x {args.repeats} repeats (best of repeats)')
    print(f'{"law":<18}{"us/step":>10}{"us/case-step":>14}{"scalar us/step":>16}')
    table = (('position', 'position_controller', 'position_controller', BATCHED_POSITION_LAWS,
              POSITION_LAWS, ref, scalar_ref),
             ('attitude', 'attitude_controller', 'attitude_controller', BATCHED_ATTITUDE_LAWS,
              ATTITUDE_LAWS, setpoint, scalar_sp))
    for loop, node, key, batched, registry, command, scalar_command in table:
        for name, cls in batched.items():
            params = _params(node, key, name, n, rng)
            law = cls(params)
            scalar = registry.create(name, params[0])
            t = _time(lambda: law.step(meas, command, dist), args.steps, args.repeats)
            ts = _time(lambda: scalar.step(scalar_meas, scalar_command, scalar_dist),
                       args.steps, args.repeats)
            print(f'{loop + " " + name:<18}{t * 1e6:>10.1f}{t * 1e6 / n:>14.4f}'
                  f'{ts * 1e6:>16.2f}')


if __name__ == '__main__':
    main()
