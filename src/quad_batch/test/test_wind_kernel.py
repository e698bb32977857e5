"""The Dryden wind kernel (``quad_kernels.wind``) against ``BatchDryden``'s numpy path,
bit for bit.

Two ``BatchDryden`` s of one batch, one made with the kernels on, one with
``QUAD_BATCH_KERNELS=0``, get the same positions and velocities for 800 steps in both forms
(``paper``, ``mil``): a window with a gap (the state is zeroed and re-grown) and more than
two blocks of normals (``BLOCK`` refills); per-case gust intensity, mean wind (with and
without a horizontal part), minimum airspeed and seed; altitudes below 10 ft and above
1000 ft (both clamps), airspeeds below the minimum (its clamp) and of hundreds of m/s (the
``mil`` filter's ``th >= 0.5`` branch of ``sinh(x) - x``, and its series below it);
stretches of steps at one altitude, one airspeed or both (the kernel's reuse of its
coefficients, and its recomputation when one of them changes); a few columns get NaN / inf /
-0.0 inputs.  After every step the six output rows and the filter
state are compared as int64 views of the float64 arrays.

**Tolerance: exactly 0** on every value that is not a NaN: the same 64 bits, so -0.0 against
0.0 and +-inf count.  The kernel does each case's arithmetic in the numpy path's order of
operations, with the same libm functions (exp, expm1, sinh, sqrt, pow) and without fastmath
(no FMA, no re-association), so any other difference is a bug.  NaNs must sit at the same
elements, but their sign and payload are not compared (IEEE 754 does not specify them and
LLVM may swap a commutative operation's operands); a NaN wind poisons its case either way.
"""
from __future__ import annotations

# numba is a requirement (requirements.txt): without it these tests fail, they do not skip
import numba  # noqa: F401
import numpy as np
import pytest

from quad_batch import kernels, wind
from quad_batch.wind import BLOCK, BatchDryden
from quad_common.graph import node_parameters

B = 48
STEPS = 800
START, END, GAP = 0.05, 7.5, (3.0, 3.4)     # s: active steps 5..749 but for the gap


def _params(seed: int = 5) -> list[dict]:
    rng = np.random.default_rng(seed)
    out = []
    for i in range(B):
        p = dict(node_parameters('wind', {}))
        p.update(wind_start=START, wind_end=END, seed=1000 + i,
                 w20=float(rng.uniform(1.0, 20.0)),
                 min_airspeed=float(rng.uniform(0.5, 3.0)),
                 mean_wind=((0.0, 0.0, float(rng.uniform(-1, 1))) if i % 5 == 0 else
                            tuple(float(x) for x in rng.uniform(-6.0, 6.0, 3))))
        out.append(p)
    return out


def _active(dt: float) -> list[int]:
    steps = wind.window_steps(_params()[0], STEPS)
    return [k for k in steps if not GAP[0] <= k * dt < GAP[1]]


def _inputs(rng: np.random.Generator, k: int, mean: np.ndarray
            ) -> tuple[np.ndarray, np.ndarray]:
    """(3, B) positions and velocities: clamps of altitude and airspeed, fast cases, and
    NaN / inf / -0.0 in columns 1-4 from step 400.  Columns 13-28 repeat their altitude or
    airspeed over stretches of 25 steps (the kernel reuses its coefficients): 13-20 hover
    below 10 ft with no airspeed (both repeat), 21-24 keep their altitude, 25-28 their
    airspeed (under ``min_airspeed``)."""
    pos = rng.uniform(-5.0, 5.0, (3, B))
    pos[2] = rng.uniform(-1.0, 400.0, B)              # z: below 10 ft, above 1000 ft
    vel = rng.normal(0.0, 3.0, (3, B))
    pos[2, 6:12] = rng.uniform(-1.0, 20.0, 6)          # low and fast: th of the mil w
    vel[:, 6:12] *= rng.uniform(50.0, 400.0)          # filter above 0.5
    vel[:, 10] = 0.0                                   # airspeed |mean_z| < 1: below vmin
    if k % 50 < 25:
        pos[2, 13:21] = 1.0
        vel[:, 13:21] = mean[:, 13:21]
        pos[2, 21:25] = 50.0 + np.arange(4)
        vel[:, 25:29] = mean[:, 25:29]
    if k >= 400:
        pos[2, 1] = np.nan
        vel[0, 2] = np.inf
        pos[2, 3] = -0.0
        vel[:, 3] = -0.0
        vel[1, 4] = -np.inf if k % 2 else np.nan
    return pos, vel


def _unequal(x: np.ndarray, y: np.ndarray) -> int:
    """Elements whose 64 bits differ (-0.0 against 0.0 counts), except two NaNs (a NaN
    against a number counts)."""
    x, y = np.ascontiguousarray(x), np.ascontiguousarray(y)
    differ = x.view(np.int64) != y.view(np.int64)
    return int(np.count_nonzero(differ & ~(np.isnan(x) & np.isnan(y))))


def _winds(form: str, monkeypatch) -> tuple[BatchDryden, BatchDryden]:
    params = _params()
    active = _active(params[0]['time_step'])
    monkeypatch.setenv(kernels.ENV, '0')
    a = BatchDryden(params, form, active)
    monkeypatch.delenv(kernels.ENV)
    b = BatchDryden(params, form, active)
    assert a._kernel is None and b._kernel is not None
    return a, b


@pytest.mark.parametrize('form', ['paper', 'mil'])
def test_kernel_equals_numpy_bit_for_bit(form, monkeypatch):
    a, b = _winds(form, monkeypatch)
    assert len(a.active) > 2 * BLOCK
    rng = np.random.default_rng(3)
    mean = np.array([p['mean_wind'] for p in _params()], dtype=float).T
    bad: dict[str, int] = {}
    fast = nan_steps = 0
    with np.errstate(all='ignore'):
        for k in range(STEPS + 1):
            pos, vel = _inputs(rng, k, mean)
            ra = a.step(k, tuple(pos), tuple(vel))
            rb = b.step(k, tuple(pos), tuple(vel))
            assert len(ra) == len(rb) == 6
            for j, (x, y) in enumerate(zip(ra, rb)):
                d = _unequal(np.asarray(x), np.asarray(y))
                if d:
                    bad[f'row {j}'] = bad.get(f'row {j}', 0) + d
            d = _unequal(a.y, b.y)
            if d:
                bad['state'] = bad.get('state', 0) + d
            assert a.row == b.row and a.zero == b.zero
            fast += int(np.count_nonzero(np.abs(vel[:, 6:12]) > 150.0))
            nan_steps += int(np.isnan(a.y[:, 1]).any())
    assert not bad, f'{form}: unequal 64-bit elements {bad}'
    assert fast > 0
    assert nan_steps > 0 and np.isfinite(a.y[:, 0]).all()


def test_the_mil_filter_runs_both_branches_of_sinh_minus_x():
    """The inputs above reach ``th >= 0.5`` (``sinh(x) - x``) and the series below it."""
    th = np.array([1e-4, 0.1, 0.49, 0.5, 0.7, 3.0])
    from quad_kernels import wind as k
    with np.errstate(all='ignore'):
        numpy_values = wind._sinh_minus_x(th)
    kernel_values = np.array([k._sinh_minus_x(x) for x in th])
    assert _unequal(numpy_values, kernel_values) == 0


def test_normals_are_each_case_own_stream():
    """The (B, BLOCK * per_step) buffer holds each case's ``default_rng(seed)`` normals in the
    scalar order (the first active steps' u, v, w of case i are its first three draws)."""
    params = _params()
    w = BatchDryden(params, 'paper', _active(params[0]['time_step']))
    r0 = w._normals()
    r1 = w._normals()
    for i in (0, 7, B - 1):
        want = np.random.default_rng(params[i]['seed']).standard_normal(6)
        assert list(r0[:, i]) + list(r1[:, i]) == list(want)
