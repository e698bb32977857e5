"""The metrics kernels (``quad_kernels.metrics``) against ``StreamingMetrics``' numpy
path, bit for bit.

Two ``StreamingMetrics`` of one batch, one made with the kernels on, one with
``QUAD_BATCH_KERNELS=0``, get the same step rows; after every step (a flush happens every
``block`` steps) their series, running extremes (largest tilt, fastest / slowest rotor) and
saturation counts are compared, and at the end their ``finish`` (the gather kernel).  The
rows are random in several conditions: hover-like and arbitrary attitudes, unnormalised and
zero quaternions, attitudes at gimbal lock (the pitch argument clipped at +-1), NaN / inf /
-0.0 inputs, cases inactive at some steps, rotor speeds with 0.0 / -0.0 and saturation
flags; for B = 1024 (rows padded), 1000 and 3 (one block of 64 steps).

**Tolerance: exactly 0** on every value that is not a NaN, compared as int64 views (so -0.0
against 0.0 and +-inf count).  The kernels do each element's arithmetic in the numpy path's
order on the same floats, call numpy's arctan2 / arcsin / arccos on the same arguments,
and restate np.clip, np.maximum, np.minimum and ``%`` with numpy's rules, without fastmath,
so any other difference is a bug.  NaNs must sit at the same places; their sign and payload
are not compared (IEEE 754 does not fix them for a NaN result, and LLVM may swap the
operands of a commutative operation).
"""
from __future__ import annotations

import math

# numba is a requirement (requirements.txt): without it these tests fail, they do not skip
import numba  # noqa: F401
import numpy as np
import pytest

from quad_batch import kernels
from quad_batch import metrics as qm
from quad_kernels import layout
from quad_kernels.metrics import _clip, _maximum, _minimum, _wrap

pytestmark = pytest.mark.filterwarnings('ignore::RuntimeWarning')   # NaN / inf inputs

SPECIAL = np.array([0.0, -0.0, 1.0, -1.0, 0.5, -0.5, 1.0 + 2.0 ** -52, -1.0 - 2.0 ** -52,
                    np.nextafter(1.0, 0.0), np.pi, -np.pi, 2 * np.pi, -2 * np.pi, 3 * np.pi,
                    1e300, -1e300, 5e-324, -5e-324, np.inf, -np.inf, np.nan])


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    na, nb = np.isnan(a), np.isnan(b)
    return bool(a.shape == b.shape and np.array_equal(na, nb)
                and np.array_equal(a[~na].view(np.int64), b[~nb].view(np.int64)))


def test_restated_numpy_rules():
    """``_wrap`` (numba's float %), ``_clip``, ``_maximum``, ``_minimum`` against numpy on
    edge values and random ones, negative operands included."""
    rng = np.random.default_rng(0)
    x = np.concatenate([SPECIAL, rng.uniform(-50.0, 50.0, 20000),
                        rng.standard_normal(2000) * 10.0 ** rng.integers(-300, 300, 2000)])
    want = (x + np.pi) % (2.0 * np.pi) - np.pi
    assert _same_bits(np.array([_wrap(v) for v in x.tolist()]), want)
    # the bounds _flush uses (with signed-zero bounds np.clip's ties differ: not restated)
    assert _same_bits(np.array([_clip(v, -1.0, 1.0) for v in x.tolist()]),
                      np.clip(x, -1.0, 1.0))
    y = rng.permutation(x)
    for fn, ref in ((_maximum, np.maximum), (_minimum, np.minimum)):
        for a, b in ((x, y), (SPECIAL, SPECIAL[::-1]), (SPECIAL, np.full(SPECIAL.size, -0.0)),
                     (np.full(SPECIAL.size, -0.0), SPECIAL)):
            assert _same_bits(np.array([fn(p, q) for p, q in zip(a.tolist(), b.tolist())]),
                              ref(a, b)), fn


def _params(b: int, rng: np.random.Generator) -> list[dict]:
    return [{'mass': float(rng.uniform(0.5, 2.0)), 'gravity': 9.81,
             'inertia_xx': float(rng.uniform(0.005, 0.02)),
             'inertia_yy': float(rng.uniform(0.005, 0.02)),
             'inertia_zz': float(rng.uniform(0.01, 0.04)), 'wind_start': 0.05,
             'wind_end': 0.4, 'time_step': 0.01} for _ in range(b)]


def _rows(condition: str, b: int, rng: np.random.Generator) -> dict:
    """One step's topic rows (the fields ``StreamingMetrics.step`` reads)."""
    q = rng.standard_normal((4, b))
    if condition == 'hover':
        q[:3] *= 0.05
    if condition != 'unnormalised':
        q /= np.sqrt((q * q).sum(0))
    if condition == 'gimbal':
        # x z - w y = +-1/2: pitch argument -+1, beyond it by rounding
        s = np.sqrt(0.5) * (1.0 + rng.uniform(-1e-15, 1e-15, b))
        sign = rng.choice([-1.0, 1.0], b)
        q = np.array([s, np.zeros(b), sign * s, np.zeros(b)]) if rng.random() < 0.5 else \
            np.array([np.zeros(b), s, np.zeros(b), -sign * s])
    truth = np.vstack([rng.standard_normal((3, b)), q, rng.standard_normal((6, b))])
    rows = {'ground_truth': truth, 'reference': rng.standard_normal((9, b)),
            'attitude_setpoint': rng.uniform(-4.0, 4.0, (4, b)),
            'wind_wrench': rng.standard_normal((6, b)),
            'position_observer': rng.standard_normal((9, b)),
            'attitude_observer': rng.standard_normal((9, b)),
            'control': tuple(rng.standard_normal((6, b))),
            'rotor_speeds': np.vstack([rng.uniform(0.0, 900.0, (4, b)),
                                       rng.integers(0, 2, (1, b)).astype(float)])}
    w = rows['rotor_speeds'][:4]
    w[rng.random((4, b)) < 0.05] = 0.0
    w[rng.random((4, b)) < 0.05] = -0.0
    if condition == 'special':
        for key in ('ground_truth', 'reference', 'attitude_setpoint', 'wind_wrench',
                    'position_observer', 'attitude_observer', 'rotor_speeds'):
            a = rows[key]
            hit = rng.random(a.shape) < 0.02
            a[hit] = rng.choice(SPECIAL, int(hit.sum()))
        truth[3:7, rng.random(b) < 0.02] = 0.0      # zero quaternion: NaN attitude
    return rows


def _pair(b: int, last: int, monkeypatch) -> tuple[qm.StreamingMetrics, qm.StreamingMetrics]:
    params = _params(b, np.random.default_rng(b))
    monkeypatch.setenv(kernels.ENV, '1')
    on = qm.StreamingMetrics(params, last, 0.01)
    monkeypatch.setenv(kernels.ENV, '0')
    off = qm.StreamingMetrics(params, last, 0.01)
    assert on._kernel is not None and off._kernel is None
    return on, off


def _assert_same(on: qm.StreamingMetrics, off: qm.StreamingMetrics, k: int) -> None:
    rows = on.block_start
    assert rows == off.block_start, k
    assert _same_bits(on.series[:rows], off.series[:rows]), f'series, step {k}'
    for name in ('max_tilt', 'max_w', 'min_w'):
        assert _same_bits(getattr(on, name), getattr(off, name)), f'{name}, step {k}'
    assert np.array_equal(on.saturated, off.saturated), f'saturated, step {k}'


@pytest.mark.parametrize('b', (1024, 1000, 3))
@pytest.mark.parametrize('condition', ('hover', 'attitudes', 'unnormalised', 'gimbal',
                                       'special'))
def test_flush_kernel_equals_numpy(monkeypatch, condition, b):
    """Series, extremes and counts after every step; then ``finish``, key for key."""
    last = 70 if b == 3 else 20
    on, off = _pair(b, last, monkeypatch)
    rng = np.random.default_rng(hash(condition) % 2 ** 32)
    active = np.ones(b, dtype=bool)
    for k in range(last + 1):
        if k == last // 2:
            active[rng.random(b) < 0.3] = False     # cases that ended
        v = _rows(condition, b, rng)
        on.step(k, v, active)
        off.step(k, v, active)
        _assert_same(on, off, k)
    rows = np.where(active, last + 1, last // 2)
    got, want = on.finish(rows, 0.5), off.finish(rows, 0.5)
    _assert_same(on, off, last + 1)
    for g, w in zip(got, want):
        assert list(g) == list(w)
        for key, value in w.items():
            if isinstance(value, float):
                assert _same_bits(np.float64(g[key]), np.float64(value)), key
            else:
                assert g[key] == value, key


def test_padded_rows():
    """The series' and inputs' rows are padded (``layout.rows``: cache sets)."""
    sm = qm.StreamingMetrics(_params(1024, np.random.default_rng(0)), 10, 0.01)
    assert sm.series.strides[-2] == sm.inputs.strides[-2] == 8 * (1024 + layout.PAD)
    sm = qm.StreamingMetrics(_params(32, np.random.default_rng(0)), 4, 0.01)
    assert sm.series.shape == (5, qm.N_SERIES, 32) and sm.series.strides[1] == 40 * 8
    assert not math.isnan(float(sm.series.sum()))
