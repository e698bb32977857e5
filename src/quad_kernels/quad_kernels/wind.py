"""``BatchDryden.step`` (an active step) as one numba kernel: the same floats, bit for bit.

Imported only through ``quad_batch.kernels`` (it imports numba at the top): ``BatchDryden``
calls ``step`` here when ``kernels.kernel('wind')`` gives this module, and its numpy
path otherwise.

``dryden_step`` is one loop over the cases.  Inside it, the numpy path's arithmetic
(``quad_batch.wind``: the altitude clamp, the airspeed, ``_coefficients``,
``_first_order``, ``_second_order``, ``_sinh_minus_x``, the filter update and the rotation
to the world frame) is written out on plain float64 scalars in the same order of operations
(``a + b + c`` is ``(a + b) + c``, nothing re-associated, each ``np.where`` restated with the
same comparison so NaN goes the same way).  ``quad_wind.dryden``'s constants (``FEET``, the
altitude bounds, ``sqrt(3)``, ``2 - sqrt(3)``) come in as arguments from ``quad_batch.wind``,
so they are the very floats of the scalar model.

* No ``fastmath``, no ``parallel`` (``quad_kernels.jit``): no FMA, no re-ordering.
* The helpers are restated here (``_first_order``, ``_second_order``, ``_sinh_minus_x``),
  inlined at numba's IR level (``inline='always'``), and the kernel calls nothing defined
  in another file: numba keys its cache on this file's contents only.
* ``math.exp`` / ``expm1`` / ``sinh`` / ``sqrt`` and ``**`` (``pow``) are libm's, as numpy's
  and Python's on this machine (``test_wind_kernel`` holds the kernel to the numpy path).
* Per case the coefficients of the last altitude and airspeed are kept and reused while they
  do not change (``DrydenWind`` does the same): in a hover below 10 ft at an airspeed under
  ``min_airspeed`` no exp, expm1 or pow is left.
* The unit normals are read from the (B, BLOCK * per_step + pad) buffer of ``BatchDryden``
  (each case's block contiguous, as its generator wrote it), at column ``base + j``.
* Layout: the per-case numbers are rows of (B, k) arrays (``P``, ``K``), and the (k, B)
  arrays the kernel writes (``y``, ``out``) have padded rows (``layout.rows``), so its streams
  do not pile into a few cache sets.
"""
from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from . import layout
from .jit import jit as _jit


@_jit(inline='always')
def _first_order(sigma, time_constant, dt):
    """``wind._first_order`` on scalars."""
    a = dt / time_constant
    return math.exp(-a), sigma * math.sqrt(-math.expm1(-2.0 * a))


@_jit(inline='always')
def _sinh_minus_x(x):
    """``wind._sinh_minus_x`` on one element: its series while ``term > 1e-17 total`` and
    ``x < 0.5`` (a NaN runs no term), ``sinh(x) - x`` where ``x >= 0.5``."""
    if x >= 0.5:
        return math.sinh(x) - x
    x2 = x * x
    term = x * x2 / 6.0
    total = term
    if x < 0.5:
        n = 3
        while term > 1e-17 * total:
            term = term * (x2 / ((n + 1) * (n + 2)))
            total = total + term
            n += 2
    return total


@_jit(inline='always')
def _second_order(sigma, tau, dt, c):
    """``wind._second_order`` on scalars (``c``: ``quad_wind.dryden._C``)."""
    th = dt / tau
    e1 = math.exp(-th)
    e2 = e1 * e1
    f11, f12, f21, f22 = e1 * (1.0 - th), e1 * th, -e1 * th, e1 * (1.0 + th)
    one_m_e2 = -math.expm1(-2.0 * th)
    q11 = one_m_e2 + e2 * th * (1.0 - c * th)
    q12 = 0.5 * one_m_e2 + e2 * th * ((1.0 - c) - c * th)
    sm = _sinh_minus_x(th)
    det = c * c * e2 * sm * (sm + 2.0 * th)
    l11 = math.sqrt(q11)
    return (f11, f12, f21, f22, sigma * l11, sigma * q12 / l11, sigma * math.sqrt(det / q11))


# columns of the per-case constants P (B, NP) and of the per-case cache K (B, NK): one row
# per case, so a case's numbers share cache lines (a (k, B) array with B = 1024 puts its k
# rows in one L1 set)
W20, VMIN, MX, MY, MZ, COS, SIN = 0, 1, 2, 3, 4, 5, 6
NP = 8
H, V, LU, LV, LW, SUV, SW, COEF = 0, 1, 2, 3, 4, 5, 6, 8
NK = 24
# the scalars of the constants array Q: dt and quad_wind.dryden's constants
DT, FEET, H_MIN, H_MAX, SQRT3, C2 = 0, 1, 2, 3, 4, 5


@_jit()
def dryden_step(y, out, buf, base, mil, z, vx, vy, vz, P, Q, K):
    """One active step of every case: ``out`` (6, B) gets (vx, vy, vz, u, v, w) of the
    current state ``y`` (5, B: yu, yv, yw, xv, xw), then ``y`` advances with this step's
    coefficients and the normals ``buf[:, base:base + per_step]``.  ``P`` (B, NP): the
    per-case constants; ``Q``: dt and the dryden constants.

    ``K`` (B, NK): per case, the altitude and airspeed of the last computed coefficients, the
    scale lengths and intensities of that altitude, and the coefficients.  As
    ``DrydenWind._reparameterise`` they are recomputed only when h (the lengths) or h or V
    (the coefficients) changed: the same pure functions of the same floats, so a reuse gives
    the floats a recomputation would (a NaN never equals itself, so it is always
    recomputed)."""
    n = y.shape[1]
    dt, feet, h_min, h_max, sqrt3, c2 = Q[DT], Q[FEET], Q[H_MIN], Q[H_MAX], Q[SQRT3], Q[C2]
    for i in range(n):
        mx, my, mz = P[i, MX], P[i, MY], P[i, MZ]
        h = z[i] / feet
        if h < h_min:
            h = h_min
        elif h > h_max:
            h = h_max
        ax = vx[i] - mx
        ay = vy[i] - my
        az = vz[i] - mz
        v = math.sqrt(ax * ax + ay * ay + az * az)
        vmin = P[i, VMIN]
        if v < vmin:
            v = vmin
        new_h = h != K[i, H]
        if new_h:                           # _coefficients: the lengths and intensities
            d = 0.177 + 0.000823 * h
            lu = h / d ** 1.2
            sw = 0.1 * P[i, W20]
            lv, lw, suv = 0.5 * lu, 0.5 * h, sw / d ** 0.4
            lu, lv, lw = lu * feet, lv * feet, lw * feet
            K[i, LU], K[i, LV], K[i, LW], K[i, SUV], K[i, SW] = lu, lv, lw, suv, sw
            K[i, H] = h
        if new_h or v != K[i, V]:           # _coefficients: the filters'
            lu, lv, lw, suv, sw = K[i, LU], K[i, LV], K[i, LW], K[i, SUV], K[i, SW]
            pu, qu = _first_order(suv, lu / v, dt)
            K[i, COEF], K[i, COEF + 1] = pu, qu
            if mil:
                a11, a12, a21, a22, b11, b21, b22 = _second_order(suv, 2.0 * lv / v, dt, c2)
                c11, c12, c21, c22, d11, d21, d22 = _second_order(sw, 2.0 * lw / v, dt, c2)
                K[i, COEF + 2], K[i, COEF + 3], K[i, COEF + 4], K[i, COEF + 5] = \
                    a11, a12, a21, a22
                K[i, COEF + 6], K[i, COEF + 7], K[i, COEF + 8] = b11, b21, b22
                K[i, COEF + 9], K[i, COEF + 10], K[i, COEF + 11], K[i, COEF + 12] = \
                    c11, c12, c21, c22
                K[i, COEF + 13], K[i, COEF + 14], K[i, COEF + 15] = d11, d21, d22
            else:
                k = 2.0 / (sqrt3 * v)
                pv, qv = _first_order(suv, k * lv, dt)
                pw, qw = _first_order(sw, k * lw, dt)
                K[i, COEF + 2], K[i, COEF + 3], K[i, COEF + 4], K[i, COEF + 5] = \
                    pv, qv, pw, qw
            K[i, V] = v
    if mil:
        _update_mil(y, out, buf, base, P, K)
    else:
        _update_paper(y, out, buf, base, P, K)


@_jit(inline='always')
def _update_mil(y, out, buf, base, P, K):
    """The 'mil' filters' step and the outputs (a loop of its own: no branch, no libm)."""
    for i in range(y.shape[1]):
        pu, qu = K[i, COEF], K[i, COEF + 1]
        a11, a12, a21, a22 = K[i, COEF + 2], K[i, COEF + 3], K[i, COEF + 4], K[i, COEF + 5]
        b11, b21, b22 = K[i, COEF + 6], K[i, COEF + 7], K[i, COEF + 8]
        c11, c12, c21, c22 = K[i, COEF + 9], K[i, COEF + 10], K[i, COEF + 11], K[i, COEF + 12]
        d11, d21, d22 = K[i, COEF + 13], K[i, COEF + 14], K[i, COEF + 15]
        yu, yv, yw, xv, xw = y[0, i], y[1, i], y[2, i], y[3, i], y[4, i]
        r0, r1, r2 = buf[i, base], buf[i, base + 1], buf[i, base + 2]
        r3, r4 = buf[i, base + 3], buf[i, base + 4]
        y[0, i] = pu * yu + qu * r0
        y[1, i] = a11 * yv + a12 * xv + b11 * r1
        y[3, i] = a21 * yv + a22 * xv + b21 * r1 + b22 * r2
        y[2, i] = c11 * yw + c12 * xw + d11 * r3
        y[4, i] = c21 * yw + c22 * xw + d21 * r3 + d22 * r4
        _outputs(out, P, i, yu, yv, yw)


@_jit(inline='always')
def _update_paper(y, out, buf, base, P, K):
    """The 'paper' filters' step and the outputs (a loop of its own: no branch, no libm)."""
    for i in range(y.shape[1]):
        pu, qu = K[i, COEF], K[i, COEF + 1]
        pv, qv, pw, qw = K[i, COEF + 2], K[i, COEF + 3], K[i, COEF + 4], K[i, COEF + 5]
        yu, yv, yw = y[0, i], y[1, i], y[2, i]
        y[0, i] = pu * yu + qu * buf[i, base]
        y[1, i] = pv * yv + qv * buf[i, base + 1]
        y[2, i] = pw * yw + qw * buf[i, base + 2]
        _outputs(out, P, i, yu, yv, yw)


@_jit(inline='always')
def _outputs(out, P, i, yu, yv, yw):
    """Case i's (vx, vy, vz, u, v, w) of the state (yu, yv, yw) it had at the step."""
    c, s = P[i, COS], P[i, SIN]
    out[0, i] = P[i, MX] + c * yu - s * yv
    out[1, i] = P[i, MY] + s * yu + c * yv
    out[2, i] = P[i, MZ] + yw
    out[3, i] = yu
    out[4, i] = yv
    out[5, i] = yw


def cache(wind: Any, constants: tuple[float, ...]
          ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(P, Q, K) of ``dryden_step`` for ``wind``: its per-case constants (its own arrays'
    floats), dt and ``constants`` (FEET, the altitude bounds in feet, sqrt(3), 2 - sqrt(3)
    of ``quad_wind.dryden``), and an empty coefficient cache (NaN altitudes and airspeeds:
    the first step computes every case's)."""
    n = wind.n
    P = np.zeros((n, NP))
    P[:, W20], P[:, VMIN] = wind.w20, wind.vmin
    P[:, MX], P[:, MY], P[:, MZ] = wind.mean
    P[:, COS], P[:, SIN] = wind.c, wind.s
    Q = np.array((float(wind.dt), *constants), dtype=np.float64)
    K = np.zeros((n, NK))
    K[:, H] = K[:, V] = np.nan
    return P, Q, K


def _row(x: Any, n: int) -> np.ndarray:
    """``x`` as a contiguous float64 (n,) array (a view when it already is one)."""
    a = np.asarray(x, dtype=np.float64)
    if a.shape != (n,) or not a.flags.c_contiguous:
        a = np.ascontiguousarray(np.broadcast_to(a, (n,)))
    return a


def step(wind: Any, base: int, position: Sequence[Any], velocity: Sequence[Any],
         constants: tuple[float, ...]) -> np.ndarray:
    """An active step of ``wind`` through ``dryden_step``: ``wind.y`` advanced in place;
    returns the step's (6, B) rows (vx, vy, vz, u, v, w), a fresh ``layout.rows`` array.
    ``constants``: (FEET, the altitude bounds in feet, sqrt(3), 2 - sqrt(3)) of
    ``quad_wind.dryden``."""
    n = wind.n
    # padded rows: unpadded, the kernel timed up to 2x slower when ``y`` and ``out`` sat at
    # nearby heap offsets (mod 4 KB)
    out = layout.rows(6, n)
    if wind.kernel_cache is None:
        wind.kernel_cache = cache(wind, constants)
    P, Q, K = wind.kernel_cache
    dryden_step(wind.y, out, wind.buffer, base, wind.mil, _row(position[2], n),
                _row(velocity[0], n), _row(velocity[1], n), _row(velocity[2], n), P, Q, K)
    return out
