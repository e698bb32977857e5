"""The batched eso_mpc laws against the scalar ones, step by step, on recorded closed loops.

Tolerance: none.  Every output of every step is compared bit for bit with the scalar law's
(NaN payloads and the sign of zero included): the batched laws do the scalar's IEEE
operations in its order and take sin, cos, arcsin and arctan2 from
``quad_batch.laws.transcendental`` (the math module's floats on every CPU;
test_laws_transcendental checks the fallback used where numpy's differ).
"""
from __future__ import annotations

import numpy as np
import pytest
from batch_law_runs import (
    DRAG,
    PID,
    SE3,
    VIO,
    assert_bits,
    batched_out,
    bits,
    case_of,
    compare,
    fly_all,
    random_inputs,
    replay,
    step_scalars,
)

from quad_batch.laws import BATCHED_ATTITUDE_LAWS, BATCHED_POSITION_LAWS
from quad_batch.laws.eso_mpc import BatchedEsoMpcAttitudeLaw, BatchedEsoMpcPositionLaw
from quad_batch.laws.mpc import BatchedFirstMove
from quad_common.graph import node_parameters
from quad_control.laws.eso_mpc import EsoMpcAttitudeLaw, EsoMpcPositionLaw
from quad_control.mpc import LinearMPC

#: Closed loops whose eso_mpc calls are replayed; each case differs in its numbers.
CASES = [
    {},                                                   # the paper (ESO on)
    {'eso_enabled': False},                               # mpc_no_eso: zero disturbance
    {'mass': 0.9, 'q_z': [30.0, 2.0, 1.0], 'r_z': 0.1, 'q_xy': [50.0, 6.0, 4.0, 80.0, 4.0,
     2.0], 'r_xy': [10.0, 30.0], 'horizon_z': 8, 'control_horizon_z': 5,
     **VIO, 'seed': 3, 'max_tilt': 0.015},
    {'max_thrust': 7.45, 'seed': 2, 'w20': 15.0},          # the thrust clamp hit
    {'horizon_xy': 12, 'control_horizon_xy': 6, **DRAG, 'q_attitude': [20.0, 1.0, 8.0, 0.4,
     40.0, 0.6], 'r_attitude': [2e-3, 1e-3, 5e-4], 'horizon_attitude': 6,
     'control_horizon_attitude': 4, 'inertia_xx': 5e-3, 'inertia_zz': 1.5e-2,
     'attitude_eso_bandwidth': 30.0},
    {**PID, 'attitude_controller': 'eso_mpc', 'eso_enabled': True},    # pid set-points
    {**SE3, 'position_controller': 'eso_mpc', 'w20': 5.0},             # se3 attitude
]


@pytest.fixture(scope='module')
def runs():
    return fly_all(CASES)


def _position_runs(runs):
    return [r for r in runs if r.position_params['position_controller'] == 'eso_mpc']


def _attitude_runs(runs):
    return [r for r in runs if r.attitude_params['attitude_controller'] == 'eso_mpc']


def test_registry():
    assert BATCHED_POSITION_LAWS['eso_mpc'] is BatchedEsoMpcPositionLaw
    assert BATCHED_ATTITUDE_LAWS['eso_mpc'] is BatchedEsoMpcAttitudeLaw


def test_position_law_matches_scalar_on_closed_loops(runs):
    rep = replay(_position_runs(runs), 'position')
    assert rep.out.shape[2] == 6 and rep.steps == 301
    # the inputs exercise what they should: observer estimates, zeros without the ESO, and
    # the tilt and thrust clamps (case 2: max_tilt 0.015 rad, case 3: max_thrust 7.45 N)
    assert np.abs(rep.disturbance[:, :, 0]).max() > 0.1
    assert not rep.disturbance[:, :, 1].any()
    assert (rep.out[:, 3, 3] == 7.45).sum() > 10
    assert (np.abs(rep.out[:, 0:2, 2]) == 0.015).sum() > 10
    law = BatchedEsoMpcPositionLaw(rep.params)
    compare(law, rep)


def test_attitude_law_matches_scalar_on_closed_loops(runs):
    rep = replay(_attitude_runs(runs), 'attitude')
    assert rep.out.shape[2] == 6
    assert np.abs(rep.disturbance[:, :, 0]).max() > 0.1
    assert not rep.disturbance[:, :, 1].any()
    compare(BatchedEsoMpcAttitudeLaw(rep.params), rep)


def test_update_keeps_the_integral_and_takes_new_weights(runs):
    """A run-time weight change in the middle of a replay, made on both sides."""
    base = _position_runs(runs)[:3]
    rep = replay(base, 'position')
    params = [dict(p) for p in rep.params]
    changed = [{**p, 'q_z': [10.0, 3.0, 1.0], 'r_xy': [5.0, 40.0]} for p in params]
    scalars = [EsoMpcPositionLaw(p) for p in params]
    law = BatchedEsoMpcPositionLaw(params)
    for k in range(120):
        if k == 60:
            law.update(changed)
            for s, p in zip(scalars, changed):
                s.update(p)
        meas, ref, dist = rep.inputs(k)
        got = law.step(meas, ref, dist)
        for b, s in enumerate(scalars):
            want = s.step(case_of(meas, b), case_of(ref, b), tuple(float(d[b]) for d in dist))
            assert tuple(float(v[b]) for v in got) == tuple(want)


def test_extreme_inputs_match_scalar():
    """Random inputs, NaN and clamps included: bit-for-bit equality per case."""
    rng = np.random.default_rng(3)
    n = 64
    params = [dict(node_parameters('position_controller', {}), mass=float(rng.uniform(0.5, 1.5)),
                   max_tilt=float(rng.uniform(0.05, 1.2)), min_thrust=float(rng.choice([0, 2])),
                   max_thrust=float(rng.uniform(5, 25))) for _ in range(n)]
    aparams = [node_parameters('attitude_controller', {'inertia_xx': float(rng.uniform(3e-3,
               1e-2))}) for _ in range(n)]
    law, alaw = BatchedEsoMpcPositionLaw(params), BatchedEsoMpcAttitudeLaw(aparams)
    scalars = [EsoMpcPositionLaw(p) for p in params]
    ascalars = [EsoMpcAttitudeLaw(p) for p in aparams]
    level = clamped = 0
    for k in range(20):
        meas, ref, setpoint, dist = random_inputs(rng, n)
        want = step_scalars(scalars, meas, ref, dist)
        assert_bits(batched_out(law.step(meas, ref, dist)), want, f'position step {k}')
        awant = step_scalars(ascalars, meas, setpoint, dist)
        assert_bits(batched_out(alaw.step(meas, setpoint, dist)), awant, f'attitude step {k}')
        level += int((want[3] == 0.0).sum())
        clamped += int((np.abs(want[0]) == law.max_tilt).sum())
    # the thrust <= 0 branch (level attitude) and the tilt clamp occurred; NaN estimates
    # made NaN outputs, which are the same bits as well
    assert level > 20 and clamped > 20


def test_batched_first_move_equals_linear_mpc():
    """The gains and the summation order, on random states, gains and mixed horizons."""
    rng = np.random.default_rng(5)
    a3 = np.array([[1.0, 0.01, 0.0], [0.0, 1.0, 0.0], [0.01, 0.0, 1.0]])
    b3 = np.array([[0.0], [0.01], [0.0]])
    models = [[LinearMPC(a3, b3, rng.uniform(0.1, 50, 3), [rng.uniform(0.01, 20)], n2, nu)
               for n2, nu in ((10, 10), (8, 3), (12, 1), (10, 7))] for _ in range(2)]
    batched = BatchedFirstMove(models)
    x = rng.normal(0.0, 10.0 ** rng.integers(-6, 3, (3, 2, 4)))
    b = rng.uniform(0.2, 30.0, 4)
    got = batched.first_move(tuple(x), b)
    for g in range(2):
        for c in range(4):
            want = models[g][c].first_move(tuple(float(v) for v in x[:, g, c]), float(b[c]))
            assert bits(got[g, c]) == bits(np.float64(want))
    a2 = np.array([[1.0, 0.01], [0.0, 1.0]])
    b2 = np.array([[0.0], [0.01]])
    m2 = [[LinearMPC(a2, b2, rng.uniform(0.1, 50, 2), [1e-3], n2, nu)
           for n2, nu in ((10, 10), (6, 4))]]
    x2 = rng.normal(0.0, 1.0, (2, 1, 2))
    got2 = BatchedFirstMove(m2).first_move_unit(tuple(x2))
    for c in range(2):
        assert got2[0, c] == m2[0][c].first_move(tuple(float(v) for v in x2[:, 0, c]))


def test_outer_axis_reduce_is_sequential():
    """What BatchedFirstMove relies on: an outer-axis add.reduce sums in index order from
    +0.0 (a pairwise or reordered sum would differ on these), so -0.0 terms give +0.0."""
    q = np.array([[1.0, -0.0], [1e16, -0.0], [-1e16, -0.0], [1.0, -0.0]] * 4)[:, :, None]
    total = np.add.reduce(q, axis=0, initial=0.0)
    seq = [0.0, 0.0]
    for j in range(2):
        acc = 0.0
        for v in q[:, j, 0]:
            acc += float(v)
        seq[j] = acc
    assert bits(total[:, 0]).tolist() == bits(np.array(seq)).tolist()


def test_osqp_is_refused():
    p = node_parameters('position_controller', {'mpc_solver': 'osqp'})
    with pytest.raises(ValueError, match='osqp'):
        BatchedEsoMpcPositionLaw([p])
    with pytest.raises(ValueError, match='at least one case'):
        BatchedEsoMpcAttitudeLaw([])
