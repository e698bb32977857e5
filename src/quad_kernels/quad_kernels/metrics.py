"""Compiled (numba) parts of ``quad_batch.metrics.StreamingMetrics``: the same floats, bit
for bit, as its numpy path.

Imported only through ``quad_batch.kernels`` (it imports numba at the top):
``StreamingMetrics`` asks ``kernels.kernel('metrics')`` when it is made and uses the
numpy path when that is None (``QUAD_BATCH_KERNELS=0``).

* ``gather``: the copy ``finish`` reduces, a few cases' series turned from the kept (steps,
  series, cases) layout into per-case rows, in tiles of ``TILE`` steps (numpy's strided
  copy of the transposed view took 2-4x longer).  Only copies: the floats cannot change.
* ``flush_rows`` / ``flush_angles``: ``_flush``'s arithmetic in two passes over the cases
  and steps, with numpy's ``arctan2`` / ``arcsin`` / ``arccos`` between them: the very calls
  of the numpy path on the same arguments (numpy's loops were 1.5-2.5x faster than libm
  called per element; a single fused kernel was slower than the numpy path).  The rest is
  the numpy path's element-wise operations in its order, ``np.clip`` / ``np.maximum`` /
  ``np.minimum`` / ``%`` restated with numpy's rules for NaN and for equal values 0.0 /
  -0.0 (``_clip``, ``_maximum``, ``_minimum``, ``_wrap``).  They read and write ~60 rows
  of B doubles at once: ``layout.rows`` keeps those rows out of one cache set.

Same rules as ``quad_kernels.plant``: ``quad_kernels.jit`` (no fastmath, no parallel, cache=True),
and nothing here calls a function defined in another file (numba keys its cache on this
file's contents).
"""
from __future__ import annotations

import math

import numpy as np

from .jit import jit as _jit

#: Steps per tile of ``gather``: a tile's rows of the series stay in the caches while each
#: case's part of them is copied out (3x faster than step by step for all cases).
TILE = 32


@_jit()
def gather(series: np.ndarray, n: int, idx: np.ndarray, out: np.ndarray,
           lead0: int, lead: np.ndarray) -> None:
    """``out[r, j, k] = series[k, j, idx[r]]`` for steps k < n, every series j; and
    ``lead[r, k, j - lead0] = series[k, j, idx[r]]`` for k < n - 1 and the series
    ``lead0 ..`` (the control inputs and thrust axis, step by step as the efforts sum them).
    """
    c = idx.shape[0]
    n_series = series.shape[1]
    n_lead = lead.shape[2]
    for k0 in range(0, n, TILE):
        k1 = min(n, k0 + TILE)
        k1_lead = min(n - 1, k1)
        for r in range(c):
            i = idx[r]
            for j in range(n_series):
                for k in range(k0, k1):
                    out[r, j, k] = series[k, j, i]
            for k in range(k0, k1_lead):
                for j in range(n_lead):
                    lead[r, k, j] = series[k, lead0 + j, i]


_PI = math.pi
_TWO_PI = 2.0 * math.pi


@_jit(inline='always')
def _clip(v: float, lo: float, hi: float) -> float:
    """``np.clip(v, lo, hi)`` of a float: max then min, each keeping a NaN first operand
    (numpy's ``_NPY_MIN(_NPY_MAX(v, lo), hi)``)."""
    if not (math.isnan(v) or v > lo):
        v = lo
    if not (math.isnan(v) or v < hi):
        v = hi
    return v


@_jit(inline='always')
def _maximum(a: float, b: float) -> float:
    """``np.maximum(a, b)``: ``a`` if ``a > b`` or ``a`` is NaN, else ``b`` (a NaN spreads;
    of equal values, 0.0 and -0.0, numpy returns ``b``)."""
    return a if (a > b or math.isnan(a)) else b


@_jit(inline='always')
def _minimum(a: float, b: float) -> float:
    """``np.minimum(a, b)``: ``a`` if ``a < b`` or ``a`` is NaN, else ``b``."""
    return a if (a < b or math.isnan(a)) else b


@_jit(inline='always')
def _wrap(a: float) -> float:
    """``metrics._wrap``: ``(a + pi) % (2 pi) - pi``; numba's float ``%`` is Python's, which
    is ``np.remainder``'s (``src/quad_batch/test/test_metrics_kernel.py`` checks it)."""
    return (a + _PI) % _TWO_PI - _PI


@_jit()
def flush_rows(inp: np.ndarray, active: np.ndarray, n: int, s: np.ndarray, mass: np.ndarray,
               inertia: np.ndarray, args: np.ndarray, max_w: np.ndarray, min_w: np.ndarray,
               saturated: np.ndarray) -> None:
    """The arithmetic of ``StreamingMetrics._flush`` for its ``n`` kept steps ``inp``
    ((steps, 34, B), ``active`` (steps, B)), in the numpy path's order per case and step:
    the series rows ``s`` ((n, 19, B)) but the Euler errors; in ``args`` ((6, steps, B)) the
    arguments of the roll, pitch, yaw and tilt functions (numpy's ``arctan2`` / ``arcsin`` /
    ``arccos`` take them next, then ``flush_angles``); the rotor extremes (the block's first,
    then combined with the running ones, as numpy reduces) and the saturation counts, in
    place."""
    b = inp.shape[2]
    w_max = np.full(b, -math.inf)
    w_min = np.full(b, math.inf)
    for t in range(n):
        for i in range(b):
            qx, qy, qz, qw = inp[t, 3, i], inp[t, 4, i], inp[t, 5, i], inp[t, 6, i]
            nrm = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
            x, y, z, w = qx / nrm, qy / nrm, qz / nrm, qw / nrm
            s[t, 0, i] = inp[t, 0, i] - inp[t, 7, i]
            s[t, 1, i] = inp[t, 1, i] - inp[t, 8, i]
            s[t, 2, i] = inp[t, 2, i] - inp[t, 9, i]
            xx_yy = x * x + y * y
            r00 = 1.0 - 2.0 * (y * y + z * z)
            r01 = 2.0 * (x * y - w * z)
            r02 = 2.0 * (x * z + w * y)
            r10 = 2.0 * (x * y + w * z)
            r11 = 1.0 - 2.0 * (x * x + z * z)
            r12 = 2.0 * (y * z - w * x)
            r20 = 2.0 * (x * z - w * y)
            r21 = 2.0 * (y * z + w * x)
            r22 = 1.0 - 2.0 * xx_yy
            # roll, pitch, yaw, tilt as metrics._flush writes them (the same sub-terms)
            args[0, t, i] = 2.0 * (y * z + w * x)
            args[1, t, i] = 1.0 - 2.0 * (x * x + y * y)
            args[2, t, i] = _clip(-2.0 * (x * z - w * y), -1.0, 1.0)
            args[3, t, i] = 2.0 * (x * y + w * z)
            args[4, t, i] = 1.0 - 2.0 * (y * y + z * z)
            args[5, t, i] = _clip(1.0 - 2.0 * xx_yy, -1.0, 1.0)
            f0, f1, f2 = inp[t, 13, i], inp[t, 14, i], inp[t, 15, i]
            m = mass[i]
            # einsum's order: first + last, then the middle one (metrics._flush)
            ax = (r00 * f0 + r02 * f2 + r01 * f1) / m
            ay = (r10 * f0 + r12 * f2 + r11 * f1) / m
            az = (r20 * f0 + r22 * f2 + r21 * f1) / m
            s[t, 6, i] = inp[t, 21, i] - az
            s[t, 7, i] = inp[t, 19, i] - ax
            s[t, 8, i] = inp[t, 20, i] - ay
            s[t, 9, i] = inp[t, 22, i] - inp[t, 16, i] / inertia[0, i]
            s[t, 10, i] = inp[t, 23, i] - inp[t, 17, i] / inertia[1, i]
            s[t, 11, i] = inp[t, 24, i] - inp[t, 18, i] / inertia[2, i]
            s[t, 12, i] = inp[t, 25, i]
            s[t, 13, i] = inp[t, 26, i]
            s[t, 14, i] = inp[t, 27, i]
            s[t, 15, i] = inp[t, 28, i]
            s[t, 16, i] = r02
            s[t, 17, i] = r12
            s[t, 18, i] = r22
            on = active[t, i]
            if inp[t, 33, i] > 0 and on:
                saturated[i] += 1
            for r in range(4):
                v = inp[t, 29 + r, i]
                w_max[i] = _maximum(w_max[i], v if on else -math.inf)
                w_min[i] = _minimum(w_min[i], v if on else math.inf)
    for i in range(b):
        max_w[i] = _maximum(max_w[i], w_max[i])
        min_w[i] = _minimum(min_w[i], w_min[i])


@_jit()
def flush_angles(inp: np.ndarray, active: np.ndarray, n: int, s: np.ndarray,
                 angles: np.ndarray, max_tilt: np.ndarray) -> None:
    """The rest of ``_flush`` once ``angles`` ((4, steps, B)) holds roll, pitch, yaw and
    tilt: the wrapped Euler errors into ``s`` and the running largest tilt."""
    b = inp.shape[2]
    tilt_max = np.full(b, -math.inf)
    for t in range(n):
        for i in range(b):
            s[t, 3, i] = _wrap(angles[0, t, i] - inp[t, 10, i])
            s[t, 4, i] = _wrap(angles[1, t, i] - inp[t, 11, i])
            s[t, 5, i] = _wrap(angles[2, t, i] - inp[t, 12, i])
            tilt_max[i] = _maximum(tilt_max[i], angles[3, t, i] if active[t, i] else -math.inf)
    for i in range(b):
        max_tilt[i] = _maximum(max_tilt[i], tilt_max[i])
