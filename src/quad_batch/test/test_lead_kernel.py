"""The lead kernels (``quad_kernels.lead``) against the numpy path, bit for bit: the
batched ``measurement.measure``, ``BatchPlant.odometry`` fused with it, the noisy sensor
(``BatchNoisy``: draws, ``corrupt``, latency and ``_translation_from``; ``BatchMixed``) and
``engine._Lead``.

Each kernel gets the inputs its numpy counterpart gets (one made with the kernels on, one
with ``QUAD_BATCH_KERNELS=0``), every output is compared after every call: plain rows of
random unit quaternions, body velocities and rates, plus edge columns (NaN / +-inf in each of
the 13 fields, quaternion norms on both sides of the tolerance, -0.0 everywhere, pitch at
+-90 degrees where ``-r20`` rounds past 1 and the clamp acts, gimbal lock with overflowing
rates, velocities that overflow), and noisy sensors over more than two draw blocks in each
latency condition, with zero attitude noise in some columns (no turn) and NaN / inf truth.

**Tolerance: exactly 0** on every value that is not a NaN (int64 views: -0.0 against 0.0
and +-inf count), and the bad masks equal.  The kernels do each case's arithmetic in the
numpy path's order of operations on the same inputs, without fastmath (no FMA, no
re-association), and their sin / cos / tan / asin / atan2 / sqrt are the libm numpy calls
here, so any other difference is a bug.  NaNs must sit at the same elements, their sign and
payload are not compared (IEEE 754 leaves them open for a NaN result; nothing reads them: a
non-finite row is flagged bad either way).
"""
from __future__ import annotations

import math
from typing import Any

# numba is a requirement (requirements.txt): without it these tests fail, they do not skip
import numba  # noqa: F401
import numpy as np
import pytest

from quad_batch import engine, kernels
from quad_batch.measurement import measure as numpy_measure
from quad_batch.plant import BatchPlant, plant_configs
from quad_batch.sensors import BLOCK, BatchMixed, BatchNoisy, batch_sensor
from quad_common.graph import node_parameters
from quad_common.measurement import QUATERNION_NORM_TOLERANCE, Measurement
from quad_kernels import lead as lead_kernel

B = 96


def _unequal(x: Any, y: Any) -> int:
    """Elements whose 64 bits differ (-0.0 against 0.0 counts), except two NaNs (a NaN
    against a number counts)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    assert x.shape == y.shape
    differ = x.view(np.int64) != y.view(np.int64)
    return int(np.count_nonzero(differ & ~(np.isnan(x) & np.isnan(y))))


def _leaves(m: Measurement) -> dict[str, np.ndarray]:
    return {f'{name}[{j}]': np.asarray(v) for name, vs in zip(m._fields, m)
            for j, v in enumerate(vs)}


def _assert_same(a: tuple[Measurement, np.ndarray], b: tuple[Measurement, np.ndarray],
                 what: str) -> None:
    (ma, bad_a), (mb, bad_b) = a, b
    la, lb = _leaves(ma), _leaves(mb)
    assert la.keys() == lb.keys()
    for key in la:
        assert la[key].shape == (bad_a.shape[0],), key
        assert _unequal(la[key], lb[key]) == 0, f'{what}: {key}'
    assert bad_a.dtype == bad_b.dtype == np.bool_
    assert (bad_a == bad_b).all(), f'{what}: bad {np.flatnonzero(bad_a != bad_b)}'


def _unit_quaternions(rng: np.random.Generator, n: int) -> np.ndarray:
    q = rng.standard_normal((4, n))
    return q / np.sqrt((q * q).sum(axis=0))


def _rows(rng: np.random.Generator, n: int = B) -> np.ndarray:
    """(13, n) odometry rows: the first columns random, the rest edge cases."""
    row = np.empty((13, n))
    row[0:3] = rng.uniform(-5, 5, (3, n))
    row[3:7] = _unit_quaternions(rng, n)            # qx, qy, qz, qw
    row[7:10] = rng.uniform(-3, 3, (3, n))
    row[10:13] = rng.uniform(-2, 2, (3, n))
    edges: list[dict[int, float]] = []
    for j in range(13):                             # a non-finite value in each field
        edges.append({j: (np.nan, np.inf, -np.inf)[j % 3]})
    s = math.sqrt(0.5)
    for tol in (0.5, 0.99, 1.01, 2.0):              # norms either side of the tolerance
        f = 1.0 + tol * QUATERNION_NORM_TOLERANCE
        edges.append({3: 0.0, 4: 0.0, 5: 0.0, 6: f})
        edges.append({3: 0.0, 4: 0.0, 5: 0.0, 6: -f})
    edges += [
        {k: -0.0 for k in range(13)} | {6: 1.0},                  # -0.0 everywhere
        {k: 0.0 for k in range(13)} | {6: -1.0},
        {3: 0.0, 4: s, 5: 0.0, 6: s},                             # pitch +90: clamp
        {3: 0.0, 4: -s, 5: 0.0, 6: s},                            # pitch -90
        {3: s * 1e-9, 4: s, 5: 0.0, 6: s, 10: 1e300, 11: 1e300, 12: 1e300},
        {10: 1e285, 11: -1e285, 12: 1e285},                       # large, finite rates
        {3: 0.0, 4: s, 5: 0.0, 6: s, 11: 1e285},
        {10: 1e279, 11: -1e279, 12: 1e279},                       # below RATE_BOUND
        {3: 0.0, 4: s, 5: 0.0, 6: s, 12: 1.2e292},  # pitch 90: the rates just overflow (bad)
        {3: 0.0, 4: s, 5: 0.0, 6: s, 12: 1e292},    # ... and just do not
        {3: 0.0, 4: s, 5: 0.0, 6: s, 11: 1e308, 12: -1e308},      # rates overflow
        {7: 1e308, 8: 1e308, 9: 1e308},                           # velocity overflows
        {3: 1.0, 4: 0.0, 5: 0.0, 6: 0.0},                         # roll 180
        {3: 0.0, 4: 0.0, 5: 1.0, 6: 0.0},                         # yaw 180
        {3: -0.0, 4: -0.0, 5: -1.0, 6: -0.0},
        {3: np.nan, 4: np.nan, 5: np.nan, 6: np.nan},
        {6: 0.0, 3: 0.0, 4: 0.0, 5: 0.0},                         # zero quaternion
    ]
    # (a quaternion is set whole: the fields not named keep the random row's values)
    start = n - len(edges)
    assert start > n // 3
    for c, values in enumerate(edges):
        for field, v in values.items():
            row[field, start + c] = v
    return row


@pytest.mark.parametrize('seed', [1, 2, 3])
def test_measure_equals_numpy(seed):
    rng = np.random.default_rng(seed)
    row = _rows(rng)
    with np.errstate(all='ignore'):
        want = numpy_measure(row)
        got = lead_kernel.measure_row(row)
    _assert_same(got, want, 'measure')
    bad = want[1]
    assert bad.any() and not bad.all()
    # the clamp acted: a pitch of exactly +-pi/2 from a -r20 that rounded past 1
    m20 = -np.asarray(want[0].rotation[6])
    assert (m20 > 1.0).any() and (m20 < -1.0).any()
    # a strided (gathered) row too
    wide = np.empty((13, 2 * B))
    wide[:, ::2] = row
    with np.errstate(all='ignore'):
        _assert_same(lead_kernel.measure_row(wide[:, ::2]), want, 'measure, strided row')


def _numpy_plant(monkeypatch, n: int) -> BatchPlant:
    monkeypatch.setenv(kernels.ENV, '0')
    plant = BatchPlant(plant_configs([node_parameters('plant', {})] * n))
    monkeypatch.delenv(kernels.ENV)
    assert plant.kernel_constants is None
    return plant


@pytest.mark.parametrize('seed', [1, 2])
def test_fused_odometry_and_truth_check_equal_numpy(seed, monkeypatch):
    """``truth_motion``: ``BatchPlant.odometry``, then the position, world velocity and bad
    mask of ``measure(truth, rotation_of_state())``."""
    rng = np.random.default_rng(seed)
    plant = _numpy_plant(monkeypatch, B)
    row = _rows(rng)
    state = np.empty((13, B))          # the state layout: position, world velocity, q wxyz
    state[0:3], state[3:6], state[6] = row[0:3], row[7:10], row[6]
    state[7:10], state[10:13] = row[3:6], row[10:13]
    plant.state = state
    want_row = np.empty((13, B))
    got_row = np.full((13, B), 7.0)
    with np.errstate(all='ignore'):
        plant.odometry(want_row)
        want, want_bad = numpy_measure(want_row, plant.rotation_of_state())
        got, got_bad = lead_kernel.truth_motion(state, got_row)
    assert _unequal(got_row, want_row) == 0
    assert got._fields == Measurement._fields[:2]
    for j in range(3):
        assert _unequal(got.position[j], want.position[j]) == 0
        assert _unequal(got.velocity[j], want.velocity[j]) == 0
    assert (got_bad == want_bad).all(), np.flatnonzero(got_bad != want_bad)
    # rates past RATE_BOUND: the Euler rates were computed, some finite, some not
    big = (np.abs(want_row[10:13]) >= lead_kernel.RATE_BOUND).any(axis=0)
    assert (big & want_bad).any() and (big & ~want_bad).any()


def _sensor_params(rng: np.random.Generator, n: int, latency: int, scope: str) -> list[dict]:
    out = []
    for i in range(n):
        still = i % 5 == 0            # no attitude noise nor bias: no turn (angle 0)
        out.append({
            'sensor_model': 'noisy',
            'sensor_position_noise': float(rng.uniform(0, 0.05)),
            'sensor_velocity_noise': float(rng.uniform(0, 0.1)) if i % 7 else 0.0,
            'sensor_attitude_noise': 0.0 if still else float(rng.uniform(0, 0.02)),
            'sensor_rate_noise': float(rng.uniform(0, 0.05)),
            'sensor_position_bias': [float(x) for x in rng.uniform(-0.1, 0.1, 3)],
            'sensor_velocity_bias': [float(x) for x in rng.uniform(-0.1, 0.1, 3)],
            'sensor_attitude_bias': ([-0.0, 0.0, -0.0] if still else
                                     [float(x) for x in rng.uniform(-0.05, 0.05, 3)]),
            'sensor_rate_bias': [float(x) for x in rng.uniform(-0.1, 0.1, 3)],
            'sensor_latency_steps': latency,
            'sensor_latency_scope': scope,
            'seed': 1000 + 17 * i,
        })
    return out


def _pair(monkeypatch, make):
    monkeypatch.setenv(kernels.ENV, '0')
    numpy_one = make()
    monkeypatch.delenv(kernels.ENV)
    return numpy_one, make()


def _truth_rows(rng: np.random.Generator, k: int, n: int) -> np.ndarray:
    row = _rows(rng, n) if k % 50 == 7 else np.empty((13, n))
    if k % 50 != 7:                     # mostly plain rows; every 50 steps the edge rows
        row[0:3] = rng.uniform(-5, 5, (3, n))
        row[3:7] = _unit_quaternions(rng, n)
        row[7:13] = rng.uniform(-3, 3, (6, n))
    return row


CONDITIONS = [(0, 'all'), (1, 'translation'), (3, 'all'), (3, 'translation')]


@pytest.mark.parametrize('latency, scope', CONDITIONS)
def test_noisy_sensor_equals_numpy(latency, scope, monkeypatch):
    rng = np.random.default_rng(latency * 10 + len(scope))
    params = _sensor_params(rng, B, latency, scope)
    a, b = _pair(monkeypatch, lambda: BatchNoisy(params))
    assert a._kernel is None and b._kernel is not None
    steps = 2 * BLOCK + 40
    with np.errstate(all='ignore'):
        for k in range(steps):
            truth = _truth_rows(rng, k, B)
            keep = truth.copy()
            got, want = b.measure(k, truth), a.measure(k, truth)
            assert _unequal(truth, keep) == 0        # the truth is not touched
            assert got is not truth and got.shape == (13, B)
            assert _unequal(got, want) == 0, (k, np.argwhere(got != want)[:5])
            if k == BLOCK + 3:       # the draws: the same stream, in the kernel's layout
                assert _unequal(b.buffer, np.moveaxis(a.buffer, 2, 0)) == 0
    turned = params[1]['sensor_attitude_noise'] > 0
    assert turned and params[0]['sensor_attitude_noise'] == 0.0


def test_mixed_sensors_equal_numpy(monkeypatch):
    """``BatchMixed``: identity and noisy sensors of two latencies, columns interleaved."""
    rng = np.random.default_rng(5)
    params: list[dict] = []
    for i, p in enumerate(_sensor_params(rng, B, 2, 'translation')):
        if i % 3 == 0:
            params.append({'sensor_model': 'identity'})
        elif i % 3 == 1:
            params.append(p)
        else:
            params.append({**p, 'sensor_latency_steps': 0})
    a, b = _pair(monkeypatch, lambda: BatchMixed(params))
    assert len(b.blocks) == 2 and all(s._kernel is not None for _, s in b.blocks)
    with np.errstate(all='ignore'):
        for k in range(BLOCK + 20):
            truth = _truth_rows(rng, k, B)
            assert _unequal(b.measure(k, truth), a.measure(k, truth)) == 0, k


@pytest.mark.parametrize('sensor', ['identity', 'noisy'])
def test_lead_equals_numpy(sensor, monkeypatch):
    """``engine._Lead`` with the kernels (fused odometry and measure, kernel sensor) against
    the numpy lead, on a kernel plant whose state is set each step."""
    rng = np.random.default_rng(9)
    monkeypatch.delenv(kernels.ENV, raising=False)      # on, even in a QUAD_BATCH_KERNELS=0 run
    plant = BatchPlant(plant_configs([node_parameters('plant', {})] * B))
    assert plant.kernel_constants is not None
    if sensor == 'noisy':
        params = _sensor_params(rng, B, 2, 'translation')
        sa, sb = _pair(monkeypatch, lambda: BatchNoisy(params))
    else:
        sa = sb = batch_sensor([{'sensor_model': 'identity'}] * B)
    monkeypatch.setenv(kernels.ENV, '0')
    lead_a = engine._Lead(plant, sa)
    monkeypatch.delenv(kernels.ENV)
    lead_b = engine._Lead(plant, sb)
    assert lead_a._kernel is None and lead_b._kernel is not None
    with np.errstate(all='ignore'):
        for k in range(60):
            row = _truth_rows(rng, k, B)
            state = np.empty((13, B))
            state[0:3], state[3:6], state[6] = row[0:3], row[7:10], row[6]
            state[7:10], state[10:13] = row[3:6], row[10:13]
            plant.state = state
            want = lead_a(k)
            got = lead_b(k)
            assert _unequal(got[0], want[0]) == 0 and _unequal(got[1], want[1]) == 0
            _assert_same((got[3], got[4]), (want[3], want[4]), f'lead {k} odometry')
            if sensor == 'identity':
                assert got[2] is got[3]
            else:       # the truth's view: position and velocity (what the wind reads)
                assert isinstance(got[2], lead_kernel.Motion)
                for j in range(3):
                    assert _unequal(got[2].position[j], want[2].position[j]) == 0
                    assert _unequal(got[2].velocity[j], want[2].velocity[j]) == 0
            assert (got[1] is got[0]) == (want[1] is want[0]) == (sensor == 'identity')


def test_the_lead_kernel_is_registered(monkeypatch):
    monkeypatch.delenv(kernels.ENV, raising=False)
    assert 'lead' in kernels.KERNEL_MODULES
    assert kernels.kernel('lead') is lead_kernel
