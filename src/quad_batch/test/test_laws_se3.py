"""The batched se3 laws against the scalar ones, step by step, on recorded closed loops.

Tolerance: none.  Every output of every step is compared bit for bit with the scalar law's
(NaN payloads and the sign of zero included): the batched laws do the scalar's IEEE
operations in its order and take sin, cos, arcsin and arctan2 from
``quad_batch.laws.transcendental`` (the math module's floats on every CPU;
test_laws_transcendental checks the fallback used where numpy's differ).
"""
from __future__ import annotations

import numpy as np
from batch_law_runs import (
    SE3,
    VIO,
    assert_bits,
    batched_out,
    compare,
    fly_all,
    random_inputs,
    replay,
    step_scalars,
)

from quad_batch.laws import BATCHED_ATTITUDE_LAWS, BATCHED_POSITION_LAWS
from quad_batch.laws.se3 import BatchedSE3AttitudeLaw, BatchedSE3PositionLaw
from quad_common.graph import node_parameters
from quad_control.laws.se3 import SE3AttitudeLaw, SE3PositionLaw

CASES = [
    SE3,                                                  # the tuned baseline, no ESO
    {**SE3, 'eso_enabled': True, 'se3_use_disturbance': True,
     'se3_attitude_use_disturbance': True},               # estimates subtracted
    {**SE3, **VIO, 'mass': 0.8, 'se3_kx': [3.0, 2.5, 8.0], 'se3_kv': [2.5, 2.0, 12.0],
     'se3_ki': [1.0, 1.0, 1.5], 'se3_integral_limit': 0.02, 'max_tilt': 0.03, 'seed': 5,
     'se3_kr': [2.0, 1.5, 3.0], 'se3_kw': [0.2, 0.15, 0.3], 'inertia_xx': 5e-3},
    {**SE3, 'max_thrust': 7.4, 'w20': 15.0, 'se3_integral_limit': 0.0,
     'eso_enabled': True, 'se3_use_disturbance': True},   # thrust clamp, zero integral bound
    {**SE3, 'attitude_controller': 'eso_mpc', 'eso_enabled': True},
    {**SE3, 'position_controller': 'pid', 'eso_enabled': True,
     'se3_attitude_use_disturbance': True},
]


def _runs(loop):
    return [r for r in fly_all(CASES) if getattr(r, f'{loop}_params')[
        f'{loop}_controller'] == 'se3']


def test_registry():
    assert BATCHED_POSITION_LAWS['se3'] is BatchedSE3PositionLaw
    assert BATCHED_ATTITUDE_LAWS['se3'] is BatchedSE3AttitudeLaw


def test_position_law_matches_scalar_on_closed_loops():
    rep = replay(_runs('position'), 'position')
    assert rep.out.shape[2] == 5
    assert np.abs(rep.disturbance[:, :, 1]).max() > 0.1 and not rep.disturbance[:, :, 0].any()
    law = BatchedSE3PositionLaw(rep.params)
    assert law.use_disturbance.tolist() == [False, True, False, True, False]
    hit = []
    compare(law, rep,
            before_step=lambda k, law: hit.append(np.abs(law._integral[:, 2]).max()))
    assert max(hit) == 0.02                                      # the integral clamp
    assert (rep.out[:, 3, 3] == 7.4).sum() > 10                  # the thrust clamp
    tilt = np.hypot(np.tan(rep.out[:, 0, 2]), np.tan(rep.out[:, 1, 2]))
    assert (tilt > 0.025).sum() > 10                             # limit_tilt's branch


def test_attitude_law_matches_scalar_on_closed_loops():
    rep = replay(_runs('attitude'), 'attitude')
    assert rep.out.shape[2] == 5
    assert np.abs(rep.disturbance[:, :, 1]).max() > 0.1
    compare(BatchedSE3AttitudeLaw(rep.params), rep)


def test_update_takes_new_gains_and_keeps_the_integral():
    for loop, cls, scalar_cls, key in (
            ('position', BatchedSE3PositionLaw, SE3PositionLaw, 'se3_kx'),
            ('attitude', BatchedSE3AttitudeLaw, SE3AttitudeLaw, 'se3_kr')):
        rep = replay(_runs(loop), loop)
        params = [dict(p) for p in rep.params]
        changed = [{**p, key: [1.5 * g + 0.1 for g in p[key]]} for p in params]
        law, scalars = cls(params), [scalar_cls(p) for p in params]
        for k in range(100):
            if k == 50:
                law.update(changed)
                for s, p in zip(scalars, changed):
                    s.update(p)
            meas, command, dist = rep.inputs(k)
            got = batched_out(law.step(meas, command, dist))
            want = step_scalars(scalars, meas, command, dist)
            assert_bits(got, want, f'{loop} step {k}')


def test_extreme_inputs_match_scalar():
    rng = np.random.default_rng(13)
    n = 48
    params = [dict(node_parameters('position_controller', {}), mass=float(rng.uniform(0.5, 1.5)),
                   max_tilt=float(rng.uniform(0.05, 1.2)), min_thrust=float(rng.choice([0, 2])),
                   max_thrust=float(rng.uniform(5, 25)), se3_kx=list(rng.uniform(0, 10, 3)),
                   se3_integral_limit=float(rng.choice([0.0, 0.05, 1.0])),
                   se3_use_disturbance=bool(rng.integers(2))) for _ in range(n)]
    aparams = [node_parameters('attitude_controller', {
        'se3_kr': list(rng.uniform(0, 3, 3)), 'se3_attitude_use_disturbance': bool(b),
        'inertia_zz': float(rng.uniform(5e-3, 1e-2))}) for b in rng.integers(0, 2, n)]
    law, alaw = BatchedSE3PositionLaw(params), BatchedSE3AttitudeLaw(aparams)
    scalars, ascalars = [SE3PositionLaw(p) for p in params], [SE3AttitudeLaw(p) for p in aparams]
    for k in range(20):
        meas, ref, setpoint, dist = random_inputs(rng, n)
        want = step_scalars(scalars, meas, ref, dist)
        assert_bits(batched_out(law.step(meas, ref, dist)), want, f'position step {k}')
        assert_bits(batched_out(alaw.step(meas, setpoint, dist)),
                    step_scalars(ascalars, meas, setpoint, dist), f'attitude step {k}')
