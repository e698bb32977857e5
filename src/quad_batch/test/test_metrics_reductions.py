"""``StreamingMetrics.finish`` reduces many cases at once: the numpy facts that makes exact,
pinned, and the batched values against the per-case reductions, bit for bit.

``finish`` copies the series of the cases that share their row count and wind window into
(cases, steps) C-contiguous rows and calls ``np.sum`` / ``np.mean`` / ``np.max`` once along
the last axis, where ``quad_analysis.metrics`` calls them on each case's 1-D column.  That
gives the same floats only because numpy reduces each row of a C-contiguous array exactly as
it reduces the row alone (the same pairwise summation: blocks of 128 summed in 8 lanes,
halves split at multiples of 8).  numpy does not document this, so the tests below check it
on data where the order of summation changes the result (and check that it does), for
lengths around the pairwise block edges and the lengths of real runs; a numpy upgrade that
changes it fails here by name.  Likewise ``np.sum(a, axis=1)`` of an (n, 3) or (n, 4) array
sums each row from left to right (``finish`` writes that sum out), ``np.sum`` of a whole
C-contiguous (n, 3) array is the pairwise sum of its flat elements, and ``e ** 2`` is
``e * e``.

**Tolerance: exactly 0**, compared as int64 views (so -0.0 against 0.0 and +-inf count); a
NaN must be at the same place, its bits are not compared (IEEE 754 does not fix a NaN
result's sign or payload).  The reductions are the same numpy calls on the same floats in the
same order, so any difference is a bug.  The batched ``finish`` is checked against
``_per_case``, the per-case loop ``finish`` had before (each case's column reduced as
``quad_analysis.metrics`` reduces a record's, which ``tests/test_batch_engine.py`` checks),
with NaN / inf / -0.0 in the series, cases of every row count from 0 to the whole run and
wind windows inside, across, outside and empty; kernels on (``metrics_kernel.gather``) and
off (the numpy copy).
"""
from __future__ import annotations

import math
from typing import Any

# numba is a requirement (requirements.txt): without it these tests fail, they do not skip
import numba  # noqa: F401
import numpy as np
import pytest

from quad_batch import kernels
from quad_batch import metrics as qm

pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")   # NaN / inf inputs

LENGTHS = (1, 2, 7, 8, 9, 15, 16, 17, 127, 128, 129, 255, 256, 257, 1000, 2001, 4001, 8001,
           8192, 8193, 16001)


def _wide(rng: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
    """Floats over 16 decades: the order of summation shows in the last bits."""
    return rng.standard_normal(shape) * 10.0 ** rng.integers(-8, 8, shape)


def _bits_equal(a: Any, b: Any) -> bool:
    """Same float64 bits, or NaN at the same places."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape:
        return False
    na, nb = np.isnan(a), np.isnan(b)
    return bool(np.array_equal(na, nb)
                and np.array_equal(a[~na].view(np.int64), b[~nb].view(np.int64)))


def _sequential(x: np.ndarray) -> float:
    s = 0.0
    for v in x.tolist():
        s += v
    return s


@pytest.mark.parametrize('m', LENGTHS)
def test_rows_of_a_2d_array_reduce_as_1d(m):
    """np.sum / mean / max / min along the last axis of a C-contiguous (c, m) array give, row
    by row, the floats of the same call on the row alone, also with NaN / inf rows and for
    boolean-selected columns (what ``finish`` relies on)."""
    rng = np.random.default_rng(m)
    c = 64 if m <= 4001 else 8
    a = _wide(rng, (c, m))
    a[1, m // 2] = np.nan
    a[2, m - 1] = np.inf
    a[3, 0], a[3, m // 3] = np.inf, -np.inf
    a[4] = -0.0
    assert a.flags.c_contiguous
    for fn in (np.sum, np.mean, np.max, np.min):
        assert _bits_equal(fn(a, axis=-1), [fn(a[i]) for i in range(c)]), (fn.__name__, m)
    mask = rng.random(m) < 0.6
    mask[:m // 4] = False
    sub = np.ascontiguousarray(a[:, mask])     # (a[:, mask] itself is Fortran-ordered)
    for fn in (np.sum, np.mean):
        assert _bits_equal(fn(sub, axis=-1), [fn(a[i][mask]) for i in range(c)]), fn.__name__
    if m > 128:   # the check is not vacuous: pairwise differs from a sequential sum
        assert any(np.sum(a[i]) != _sequential(a[i]) for i in range(5, c))


@pytest.mark.parametrize('k', (3, 4))
@pytest.mark.parametrize('m', (1, 2, 9, 129, 2001))
def test_short_rows_sum_left_to_right(k, m):
    """np.sum(x, axis=1) of an (m, 3) / (m, 4) array is ((x0 + x1) + x2) (+ x3) per row (not
    x0 + (x1 + x2)), also per case of a (c, m, k) array; np.sum of a whole (m, 3) array is
    the pairwise sum of its flat elements; x ** 2 is x * x."""
    rng = np.random.default_rng(10 * k + m)
    x = _wide(rng, (16, m, k))
    left = x[..., 0] + x[..., 1]
    for j in range(2, k):
        left = left + x[..., j]
    right = x[..., 1] + x[..., 2] if k == 3 else (x[..., 1] + x[..., 2]) + x[..., 3]
    right = x[..., 0] + right
    for i in range(16):
        xi = np.ascontiguousarray(x[i])
        assert _bits_equal(np.sum(xi, axis=1), left[i])
        assert _bits_equal(np.sum(xi), np.sum(xi.reshape(-1)))
    assert _bits_equal(np.sum(x, axis=2), left)
    if m > 1:
        assert not _bits_equal(left, right)
    assert _bits_equal(x ** 2, x * x)


def _per_case(sm: qm.StreamingMetrics, rows: np.ndarray, wall_time: float
              ) -> list[dict[str, Any]]:
    """The per-case loop of ``finish`` before it was batched: each case's series reduced as
    ``quad_analysis.metrics`` reduces a record's columns."""
    out: list[dict[str, Any]] = []
    keys_all = sm.keys
    after5 = round(5.0 * 1e6)
    for i in range(sm.n):
        n = int(rows[i])
        if n == 0:
            out.append({})
            continue
        ser = np.ascontiguousarray(sm.series[:n, :, i])
        keys = keys_all[:n]
        e = ser[:, 0:3]
        in_wind = (keys >= sm.w0[i]) & (keys < sm.w1[i])
        norms = np.sqrt(np.sum(e * e, axis=1))
        de = ser[:, 3:6]
        sim_time = float(sm.stamps[n - 1] - sm.stamps[0])
        d: dict[str, Any] = {
            'rmse_3d': qm._rms_norm(e), 'rmse_3d_after_5s': qm._rms_norm(e[keys >= after5]),
            'rmse_3d_wind': qm._rms_norm(e[in_wind]),
            'rmse_3d_calm': qm._rms_norm(e[~in_wind]), 'max_error_wind': qm._max_norm(e[in_wind])}
        for j, a in enumerate('xyz'):
            d[f'rmse_axis.{a}'] = qm._rms(np.ascontiguousarray(e[:, j]))
        for j, a in enumerate(('phi', 'theta', 'psi')):
            d[f'attitude_rmse.{a}'] = qm._rms(np.ascontiguousarray(de[:, j]))
        d['max_tilt'] = float(sm.max_tilt[i])
        u = ser[:n - 1, 12:16]
        if n > 1:
            du = u - np.array([sm.mg_effort[i], 0.0, 0.0, 0.0])
            edges = keys.astype(float) / 1e6
            d['control_effort'] = float(np.sum(np.sum(du * du, axis=1) * np.diff(edges)))
        else:
            d['control_effort'] = 0.0
        d['saturation_steps'] = int(sm.saturated[i])
        obs = ser[:, 6:12]
        names = ('z', 'x', 'y', 'phi', 'theta', 'psi')
        whole = {a: qm._rms(np.ascontiguousarray(obs[:, j])) for j, a in enumerate(names)}
        wind = {a: qm._rms(np.ascontiguousarray(obs[:, j])[in_wind])
                for j, a in enumerate(names)}
        d.update({f'observer_rmse.{a}': v for a, v in whole.items()})
        d.update(steps=n - 1, sim_time=sim_time, wall_time=wall_time,
                 real_time_factor=sim_time / wall_time if wall_time else None,
                 max_error=float(np.max(norms)), final_error=float(norms[-1]))
        d.update({f'observer_rmse_wind.{a}': v for a, v in wind.items()})
        d.update(max_rotor_speed=float(sm.max_w[i]), min_rotor_speed=float(sm.min_w[i]),
                 matched_steps=n, recorder_wall_time=None, recorder_real_time_factor=None,
                 defaulted_parameters=[], absent_topics=[])
        sel = keys >= keys[-1] - round(5.0 * 1e6)
        d['rmse_3d_last_5s'] = float(np.sqrt(np.mean(np.sum(e[sel] ** 2, axis=1))))
        force = u[:, :1] * ser[:n - 1, 16:19]
        force[:, 2] -= sm.mg[i]
        dt = float(sm.params[i]['time_step'])
        d['force_effort'] = float(np.sum(force * force) * dt)
        d['moment_effort'] = float(np.sum(np.abs(u[:, 1:])) * dt)
        out.append(d)
    return out


#: wind windows (start, end) [s]: inside the run, from 0, empty, after the run, reversed
WINDOWS = ((1.0, 4.0), (0.0, 100.0), (2.5, 2.5), (30.0, 40.0), (5.0, 3.0), (0.015, 6.005))


def _streaming(b: int, last: int, dt: float, seed: int, special: bool) -> qm.StreamingMetrics:
    """A StreamingMetrics of ``b`` cases whose series and running extremes are random."""
    params = [{'mass': 1.0 + 0.01 * (i % 7), 'gravity': 9.81 + 0.001 * (i % 3),
               'inertia_xx': 0.01, 'inertia_yy': 0.012, 'inertia_zz': 0.02,
               'wind_start': WINDOWS[i % len(WINDOWS)][0],
               'wind_end': WINDOWS[i % len(WINDOWS)][1], 'time_step': dt}
              for i in range(b)]
    sm = qm.StreamingMetrics(params, last, dt)
    rng = np.random.default_rng(seed)
    sm.series[:] = _wide(rng, sm.series.shape)
    if special:
        flat = sm.series.reshape(-1)
        at = rng.integers(0, flat.size, 400)
        flat[at[:100]] = np.nan
        flat[at[100:200]] = np.inf
        flat[at[200:300]] = -np.inf
        flat[at[300:]] = -0.0
        sm.series[:, :, 0] = -0.0
    sm.max_tilt = rng.uniform(0.0, 1.0, b)
    sm.max_w, sm.min_w = rng.uniform(500.0, 900.0, b), rng.uniform(0.0, 300.0, b)
    sm.saturated = rng.integers(0, 10, b)
    return sm


def _same(x: dict[str, Any], y: dict[str, Any]) -> bool:
    if list(x) != list(y):
        return False
    for k, v in x.items():
        w = y[k]
        if type(v) is not type(w):
            return False
        if isinstance(v, float):
            if not (math.isnan(v) and math.isnan(w)) and \
                    np.float64(v).view(np.int64) != np.float64(w).view(np.int64):
                return False
        elif v != w:
            return False
    return True


@pytest.mark.parametrize('kernel', ('on', 'off'))
@pytest.mark.parametrize('last, dt, special', ((600, 0.01, False), (600, 0.01, True),
                                               (2000, 0.005, True), (0, 0.01, False),
                                               (1, 0.01, True)))
def test_finish_equals_per_case(monkeypatch, kernel, last, dt, special):
    """Batched ``finish`` against the per-case reductions, every key of every case."""
    monkeypatch.setenv(kernels.ENV, '1' if kernel == 'on' else '0')
    b = 40
    sm = _streaming(b, last, dt, seed=last + int(special), special=special)
    assert (sm._kernel is not None) == (kernel == 'on')
    rng = np.random.default_rng(3)
    choices = np.minimum([0, 1, 2, 3, 9, 129, 500, 501, last + 1, last + 1, last + 1],
                         last + 1)
    rows = rng.choice(choices, b)
    rows[:6] = last + 1     # one group of several cases with every window
    monkeypatch.setattr(qm, 'FINISH_ELEMENTS', 19 * (last + 1) * 4)  # groups in chunks
    got = sm.finish(rows, 0.25)
    want = _per_case(sm, rows, 0.25)
    bad = [i for i in range(b) if not _same(want[i], got[i])]
    assert not bad, (bad[:5], [(k, want[bad[0]][k], got[bad[0]].get(k))
                               for k in want[bad[0]] if want[bad[0]][k] != got[bad[0]].get(k)])


def test_gather_kernel_is_the_numpy_copy(monkeypatch):
    """``metrics_kernel.gather`` against the numpy copy, contiguous and scattered cases."""
    monkeypatch.setenv(kernels.ENV, '1')
    sm = _streaming(30, 300, 0.01, seed=5, special=True)
    monkeypatch.setenv(kernels.ENV, '0')
    ref = qm.StreamingMetrics(sm.params, 300, 0.01)
    ref.series = sm.series
    assert sm._kernel is not None and ref._kernel is None
    for idx, n in ((np.arange(30), 301), (np.arange(4, 11), 200), (np.array([2, 3, 17, 29]), 2),
                   (np.array([7]), 1)):
        outs = []
        for part in (sm, ref):
            ser = np.full((len(idx), qm.N_SERIES, n), 1.5)
            lead = np.full((len(idx), n - 1, qm.N_SERIES - qm._U), 1.5)
            part._gather(idx, n, ser, lead)
            outs.append((ser, lead))
        assert np.array_equal(outs[0][0].view(np.int64), outs[1][0].view(np.int64))
        assert np.array_equal(outs[0][1].view(np.int64), outs[1][1].view(np.int64))
        assert np.array_equal(outs[1][0], sm.series[:n, :, idx].transpose(2, 1, 0),
                              equal_nan=True)
