"""The plant-check kernel (``quad_kernels.check``) against ``BatchPlant.check``'s numpy
path, bit for bit.

Two ``BatchPlant`` s of one batch, one made with the kernels on, one with
``QUAD_BATCH_KERNELS=0``, get the same states (per-case crash speeds and tilt limits), and
each is checked: the failed mask, the failure texts and the state after the check (ground
contact clamps it) must be equal.  The states cover every verdict and its edges: NaN / +-inf
in any component; z = -0.0 (not below ground) and z < 0 at a speed below, exactly at and
above the crash speed, or overflowing to inf; a crash that is also tilted (the crash is
named); crash speeds equal to the case's speed and one ulp below it; tilts at 0 and pi, an
overflowing ``qx * qx``, and limits equal to the case's own tilt and one ulp below it, at 0
and pi, and outside [0, pi] (the kernel's shortcut for a clearly level case, off there).

**Tolerance: exactly 0**: the state as int64 views (-0.0 against 0.0 counts; no NaN is
written by the check, and the NaNs of the input are left as they are, so their bits are
compared too), the mask and the texts equal.  The kernel makes the numpy path's tests in its
order with the same operations (``x * x`` for ``x ** 2``, libm's sqrt and acos), so any
other difference is a bug.
"""
from __future__ import annotations

import math

# numba is a requirement (requirements.txt): without it these tests fail, they do not skip
import numba  # noqa: F401
import numpy as np

from quad_batch import kernels
from quad_batch.plant import BatchPlant, plant_configs
from quad_common.graph import node_parameters

B = 64
ROUNDS = 60


def _plants(crash_speed: np.ndarray, max_tilt: np.ndarray, monkeypatch
            ) -> tuple[BatchPlant, BatchPlant]:
    """A numpy and a kernel plant of B cases with these limits."""
    base = node_parameters('plant', {})
    configs = plant_configs([{**base, 'crash_speed': float(c), 'max_tilt_crash': float(m)}
                             for c, m in zip(crash_speed, max_tilt)])
    monkeypatch.setenv(kernels.ENV, '0')
    a = BatchPlant(configs)
    monkeypatch.delenv(kernels.ENV)
    b = BatchPlant(configs)
    assert a._check_kernel is None and b._check_kernel is not None
    return a, b


def _state(rng: np.random.Generator, crash_speed: np.ndarray, max_tilt: np.ndarray
           ) -> np.ndarray:
    s = np.empty((13, B))
    s[0:2] = rng.uniform(-3.0, 3.0, (2, B))
    s[2] = rng.uniform(-0.5, 1.0, B)
    s[3:6] = rng.normal(0.0, 2.0, (3, B))
    q = rng.normal(0.0, 1.0, (4, B))
    s[6:10] = q / np.sqrt((q * q).sum(axis=0))
    s[10:13] = rng.normal(0.0, 1.0, (3, B))
    s[rng.integers(0, 13), 0] = np.nan
    s[rng.integers(0, 13), 1] = np.inf
    s[rng.integers(0, 13), 2] = -np.inf
    s[2, 3] = -0.0
    s[2, 4:8] = -0.1
    s[3:6, 4] = (crash_speed[4], 0.0, 0.0)              # exactly the crash speed: no crash
    s[6:10, 4] = (1.0, 0.0, 0.0, 0.0)                   # (and level)
    s[3:6, 5] = (0.0, 0.0, 1e200)                        # speed overflows: a crash at inf
    s[3:6, 6] = (0.0, 0.0, np.nextafter(crash_speed[6], np.inf))    # just above it
    s[3:6, 7] = (5.0, 0.0, 0.0)                         # crash and tilted: the crash
    s[6:10, 7] = (0.0, 1.0, 0.0, 0.0)
    s[2, 8:13] = 0.5                                    # above ground: the tilt cases
    s[2, 21:27] = 0.5                                   # the limits of the levels' edges
    s[6:10, 21:27] = ((0.0,), (0.6,), (0.8,), (0.0,))   # tilted, but for 24: level
    s[6:10, 24] = (1.0, 0.0, 0.0, 0.0)
    s[6:10, 8] = (1.0, 0.0, 0.0, 0.0)                   # tilt 0
    s[6:10, 9] = (0.0, 1.0, 0.0, 0.0)                   # tilt pi
    s[7, 10] = 1e200                                    # qx * qx overflows: cos -inf
    s[2, 13:21] = -0.2                                  # crash speeds at the speed and
    s[6:10, 13:21] = ((1.0,), (0.0,), (0.0,), (0.0,))   # an ulp below it
    for i in range(13, 21):
        vx, vy, vz = s[3, i], s[4, i], s[5, i]
        speed = math.sqrt(vx ** 2 + vy ** 2 + vz ** 2)
        crash_speed[i] = speed if i % 2 else np.nextafter(speed, -np.inf)
    for i in (11, 12):                                   # limits an ulp around the tilt
        qx, qy = s[7, i], s[8, i]
        tilt = math.acos(max(-1.0, min(1.0, 1.0 - 2.0 * (qx * qx + qy * qy))))
        max_tilt[i] = tilt if i == 11 else np.nextafter(tilt, -np.inf)
    return s


def test_check_equals_numpy_bit_for_bit(monkeypatch):
    rng = np.random.default_rng(9)
    seen: dict[str, int] = {}
    with np.errstate(all='ignore'):
        for _ in range(ROUNDS):
            crash_speed = rng.uniform(0.5, 4.0, B)
            max_tilt = rng.uniform(0.3, 3.0, B)
            max_tilt[21:24] = (0.0, math.pi, 1e-9)          # the levels' edges
            max_tilt[24:27] = (-0.5, 4.0, np.nan)           # outside [0, pi]: no level
            s = _state(rng, crash_speed, max_tilt)
            a, b = _plants(crash_speed, max_tilt, monkeypatch)
            a.state[:] = s
            b.state[:] = s
            fa, ra = a.check()
            fb, rb = b.check()
            assert fa.dtype == fb.dtype == bool
            assert (fa == fb).all()
            assert ra == rb
            assert (a.state.view(np.int64) == b.state.view(np.int64)).all()
            for r in ra:
                key = 'fine' if r is None else r.split(' ')[0]
                seen[key] = seen.get(key, 0) + 1
            assert ra[4] is None and ra[11] is None and ra[13] is None
            assert ra[14] is not None and ra[14].startswith('ground')
            assert ra[5] is not None and ra[5].startswith('ground contact at inf m/s')
            assert ra[7] is not None and ra[7].startswith('ground')
            assert ra[10] is not None and ra[10].startswith('tilt 3.14')
            assert ra[12] is not None and ra[12].startswith('tilt')
            assert ra[21] is not None and ra[24] is not None     # level, limit <= 0
            assert ra[22] is None and ra[25] is None and ra[26] is None
            assert (a.state[2:6, 4:8] == 0.0).all()
            fb &= False                             # the engine masks it in place: not
            b.state[:] = s                          # a work array of the next check
            assert (b.check()[0] == fa).all()
    assert {'fine', 'non-finite', 'ground', 'tilt'} <= set(seen), seen
    assert seen['ground'] > ROUNDS * 3 and seen['tilt'] > ROUNDS * 3, seen


def test_a_fine_batch_has_no_texts(monkeypatch):
    a, b = _plants(np.full(B, 2.0), np.full(B, 1.4), monkeypatch)
    fa, ra = a.check()
    fb, rb = b.check()
    assert not fa.any() and not fb.any() and ra == rb == [None] * B


def test_levels_skip_only_clear_cases():
    """``check_kernel.work``'s level: a cosine above it is below the limit by far more than
    acos's rounding; no level outside [0, pi]."""
    from quad_kernels import check as check_kernel
    m = np.array([0.0, 1e-9, 0.3, 1.4, 3.0, math.pi, -0.5, 4.0, np.nan])

    class Plant:
        n = len(m)
        max_tilt = m
    level = check_kernel.work(Plant())[3]  # type: ignore[arg-type]
    assert (level[6:] == 2.0).all()
    for lv, lim in zip(level[:6], m[:6]):
        c = np.nextafter(lv, 2.0)
        if c <= 1.0:
            assert math.acos(c) < lim - 0.9 * check_kernel.LEVEL_MARGIN
