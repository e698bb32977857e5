"""The batched indi laws and filters against the scalar ones, on recorded closed loops.

Tolerance: none.  Every output of every step is compared bit for bit with the scalar law's
(NaN payloads and the sign of zero included): the batched laws do the scalar's IEEE
operations in its order and take sin, cos, arcsin and arctan2 from
``quad_batch.laws.transcendental`` (the math module's floats on every CPU;
test_laws_transcendental checks the fallback used where numpy's differ).
"""
from __future__ import annotations

import numpy as np
from batch_law_runs import (
    INDI,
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
from quad_batch.laws.filters import BatchedLowPass
from quad_batch.laws.indi import BatchedIndiAttitudeLaw, BatchedIndiPositionLaw
from quad_common.graph import node_parameters
from quad_control.filters import SecondOrderLowPass
from quad_control.laws.indi import IndiAttitudeLaw, IndiPositionLaw, mixer_applied

CASES = [
    INDI,                                                 # the tuned baseline
    {**INDI, **VIO, 'mass': 0.8, 'indi_kp_pos': [3.0, 2.0, 5.0], 'indi_kd_pos': [3.5, 3.0, 6.0],
     'indi_accel_filter_cutoff': 20.0, 'indi_accel_filter_damping': 0.9, 'max_tilt': 0.03,
     'indi_k_att': [500.0, 600.0, 90.0], 'indi_filter_cutoff': 40.0,
     'indi_filter_damping': 0.7, 'seed': 6, 'inertia_yy': 5e-3},   # tilt limit
    {**INDI, 'max_rotor_speed': 250.0, 'w20': 15.0, 'max_thrust': 7.4},  # rotors, thrust clamp
    {**INDI, 'max_rotor_speed': 250.0, 'indi_model_saturation': False, 'eso_enabled': True},
    {**INDI, 'attitude_controller': 'eso_mpc', 'eso_enabled': True},
    {**INDI, 'position_controller': 'pid', 'eso_enabled': True},
]


def _runs(loop):
    return [r for r in fly_all(CASES) if getattr(r, f'{loop}_params')[
        f'{loop}_controller'] == 'indi']


def test_registry():
    assert BATCHED_POSITION_LAWS['indi'] is BatchedIndiPositionLaw
    assert BATCHED_ATTITUDE_LAWS['indi'] is BatchedIndiAttitudeLaw


def test_position_law_matches_scalar_on_closed_loops():
    rep = replay(_runs('position'), 'position')
    assert rep.out.shape[2] == 5
    assert (rep.out[:, 3, 2] == 7.4).sum() > 10                  # thrust clamp
    tilt = np.hypot(np.tan(rep.out[:, 0, 1]), np.tan(rep.out[:, 1, 1]))
    assert (tilt > 0.025).sum() > 10                             # limit_tilt's branch
    compare(BatchedIndiPositionLaw(rep.params), rep)


def test_attitude_law_matches_scalar_on_closed_loops():
    rep = replay(_runs('attitude'), 'attitude')
    assert rep.out.shape[2] == 5
    # the rotor clamp of case 2 (modelled) and case 3 (not) is hit
    p = rep.params[2]
    clipped = [mixer_applied(rep.out[k, 0:4, b], p['thrust_coefficient'],
                             p['torque_coefficient'], p['arm_length'], 250.0 ** 2)[1]
               for k in range(rep.steps) for b in (2, 3)]
    assert sum(clipped) > 10
    compare(BatchedIndiAttitudeLaw(rep.params), rep)


def test_update_takes_new_gains_and_keeps_the_filters():
    for loop, cls, scalar_cls, key in (
            ('position', BatchedIndiPositionLaw, IndiPositionLaw, 'indi_kp_pos'),
            ('attitude', BatchedIndiAttitudeLaw, IndiAttitudeLaw, 'indi_k_att')):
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


def test_filter_matches_scalar():
    rng = np.random.default_rng(8)
    n = 20
    cutoff, damping = rng.uniform(1.0, 200.0, n), rng.uniform(0.05, 3.0, n)
    dt = rng.choice([0.01, 0.005, 0.002], n)
    batched = BatchedLowPass(cutoff, damping, dt)
    scalars = [SecondOrderLowPass(cutoff[b], damping[b], dt[b]) for b in range(n)]
    start = rng.normal(0.0, 1.0, (3, n))
    batched.reset(start)
    for b, f in enumerate(scalars):
        f.reset(tuple(start[:, b]))
    for _ in range(200):
        u = rng.normal(0.0, 10.0, (3, n))
        got = batched.step(u)
        assert_bits(got, np.array([f.step(tuple(u[:, b])) for b, f in enumerate(scalars)]).T)


def test_extreme_inputs_match_scalar():
    rng = np.random.default_rng(17)
    n = 48
    params = [dict(node_parameters('position_controller', {}), mass=float(rng.uniform(0.5, 1.5)),
                   max_tilt=float(rng.uniform(0.05, 1.2)), min_thrust=float(rng.choice([0, 2])),
                   max_thrust=float(rng.uniform(5, 25)), indi_kp_pos=list(rng.uniform(0, 10, 3)),
                   indi_accel_filter_cutoff=float(rng.uniform(5, 100))) for _ in range(n)]
    aparams = [node_parameters('attitude_controller', {
        'indi_k_att': list(rng.uniform(0, 900, 3)), 'indi_model_saturation': bool(b),
        'max_rotor_speed': float(rng.choice([250.0, 300.0, 600.0])),
        'inertia_zz': float(rng.uniform(5e-3, 1e-2))}) for b in rng.integers(0, 2, n)]
    law, alaw = BatchedIndiPositionLaw(params), BatchedIndiAttitudeLaw(aparams)
    scalars, ascalars = [IndiPositionLaw(p) for p in params], [IndiAttitudeLaw(p) for p in aparams]
    for k in range(20):
        meas, ref, setpoint, dist = random_inputs(rng, n)
        assert_bits(batched_out(law.step(meas, ref, dist)),
                    step_scalars(scalars, meas, ref, dist), f'position step {k}')
        assert_bits(batched_out(alaw.step(meas, setpoint, dist)),
                    step_scalars(ascalars, meas, setpoint, dist), f'attitude step {k}')
