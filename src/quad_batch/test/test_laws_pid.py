"""The batched pid laws against the scalar ones, step by step, on recorded closed loops.

Tolerance: none.  Every output of every step is compared bit for bit with the scalar law's
(NaN payloads and the sign of zero included): the batched laws do the scalar's IEEE
operations in its order and take sin, cos, arcsin and arctan2 from
``quad_batch.laws.transcendental`` (the math module's floats on every CPU;
test_laws_transcendental checks the fallback used where numpy's differ).
"""
from __future__ import annotations

import numpy as np
from batch_law_runs import (
    PID,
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
from quad_batch.laws.pid import BatchedPidAttitudeLaw, BatchedPidPositionLaw
from quad_common.graph import node_parameters
from quad_control.laws.pid import PidAttitudeLaw, PidPositionLaw

CASES = [
    PID,                                                  # the tuned baseline, no ESO
    {**PID, 'eso_enabled': True},                         # observer estimates compensated
    {**PID, **VIO, 'mass': 0.8, 'pid_gains_z': [9.0, 12.0, 2.0],
     'pid_gains_xy': [1.5, 2.0, 0.4], 'pid_gains_attitude': [700.0, 50.0, 20.0],
     'max_tilt': 0.02, 'seed': 4, 'inertia_yy': 5e-3},  # tilt clamp, attitude integral
    {**PID, 'max_thrust': 7.4, 'w20': 15.0, 'eso_enabled': True},    # thrust clamp
    {**PID, 'attitude_controller': 'eso_mpc'},            # pid position, MPC attitude
    {**PID, 'position_controller': 'eso_mpc', 'pid_gains_attitude': [900.0, 60.0, 10.0]},
]


def _runs(loop):
    return [r for r in fly_all(CASES) if getattr(r, f'{loop}_params')[
        f'{loop}_controller'] == 'pid']


def test_registry():
    assert BATCHED_POSITION_LAWS['pid'] is BatchedPidPositionLaw
    assert BATCHED_ATTITUDE_LAWS['pid'] is BatchedPidAttitudeLaw


def test_position_law_matches_scalar_on_closed_loops():
    rep = replay(_runs('position'), 'position')
    assert rep.out.shape[2] == 5
    assert np.abs(rep.disturbance[:, :, 1]).max() > 0.1 and not rep.disturbance[:, :, 0].any()
    assert (np.abs(rep.out[:, 0:2, 2]) == 0.02).sum() > 10       # tilt clamp
    assert (rep.out[:, 3, 3] == 7.4).sum() > 10                  # thrust clamp
    compare(BatchedPidPositionLaw(rep.params), rep)


def test_attitude_law_matches_scalar_on_closed_loops():
    rep = replay(_runs('attitude'), 'attitude')
    assert rep.out.shape[2] == 5
    assert np.abs(rep.disturbance[:, :, 1]).max() > 0.1
    compare(BatchedPidAttitudeLaw(rep.params), rep)


def test_update_takes_new_gains_and_keeps_the_integrals():
    for loop, cls, scalar_cls, key in (
            ('position', BatchedPidPositionLaw, PidPositionLaw, 'pid_gains_z'),
            ('attitude', BatchedPidAttitudeLaw, PidAttitudeLaw, 'pid_gains_attitude')):
        rep = replay(_runs(loop), loop)
        params = [dict(p) for p in rep.params]
        changed = [{**p, key: [2.0 * g + 0.5 for g in p[key]]} for p in params]
        law, scalars = cls(params), [scalar_cls(p) for p in params]
        for k in range(100):
            if k == 50:
                law.update(changed)
                for s, p in zip(scalars, changed):
                    s.update(p)
            meas, command, dist = rep.inputs(k)
            assert_bits(batched_out(law.step(meas, command, dist)),
                        step_scalars(scalars, meas, command, dist), f'{loop} step {k}')


def test_extreme_inputs_match_scalar():
    rng = np.random.default_rng(11)
    n = 48
    params = [dict(node_parameters('position_controller', {}), mass=float(rng.uniform(0.5, 1.5)),
                   max_tilt=float(rng.uniform(0.05, 1.2)), min_thrust=float(rng.choice([0, 2])),
                   max_thrust=float(rng.uniform(5, 25)),
                   pid_gains_xy=list(rng.uniform(0, 3, 3)), pid_gains_z=list(rng.uniform(0, 20, 3)))
              for _ in range(n)]
    aparams = [node_parameters('attitude_controller', {
        'pid_gains_attitude': list(rng.uniform(0, 900, 3)),
        'inertia_zz': float(rng.uniform(5e-3, 1e-2))}) for _ in range(n)]
    law, alaw = BatchedPidPositionLaw(params), BatchedPidAttitudeLaw(aparams)
    scalars, ascalars = [PidPositionLaw(p) for p in params], [PidAttitudeLaw(p) for p in aparams]
    level = 0
    for k in range(20):
        meas, ref, setpoint, dist = random_inputs(rng, n)
        want = step_scalars(scalars, meas, ref, dist)
        assert_bits(batched_out(law.step(meas, ref, dist)), want, f'position step {k}')
        assert_bits(batched_out(alaw.step(meas, setpoint, dist)),
                    step_scalars(ascalars, meas, setpoint, dist), f'attitude step {k}')
        level += int((want[3] == 0.0).sum())
    assert level > 20
