"""``BatchPlant.check`` as one numba kernel: the same verdicts and state, bit for bit.

Imported only through ``quad_batch.kernels`` (it imports numba at the top): ``BatchPlant``
calls ``check`` here when ``kernels.kernel('check')`` gives this module, and its
numpy path otherwise.

``check_state`` is one loop over the cases doing the numpy path's tests in its order: a
non-finite state; ground contact of a finite state (``z < 0``: the speed
``sqrt(vx^2 + vy^2 + vz^2)`` against the crash speed, then z and the velocity set to 0);
the tilt ``acos`` of the clamped ``1 - 2 (qx^2 + qy^2)`` against ``max_tilt`` for a finite
case that did not crash (skipped where the cosine is clearly above the limit's, see
``work``).  A state is finite when the sum of its components times 0.0 is 0 (an inf or NaN
gives NaN): ``np.isfinite(s).all(axis=0)`` without a branch per component.  Each comparison
and clamp is the numpy path's ``np.where`` with the same comparison (``x ** 2`` is numpy's
square, ``x * x``).  It writes a code per case (``FINE``, ``NON_FINITE``, ``CRASH``,
``TILT``) and the speed and clamped cosine the failure texts print; the texts themselves are
made in ``quad_batch.plant`` (one place for both paths).  No fastmath, no parallel
(``quad_kernels.jit``); it calls nothing defined in another file (numba keys its cache on this
file's contents only).
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from .jit import jit as _jit

FINE, NON_FINITE, CRASH, TILT = 0, 1, 2, 3


@_jit()
def check_state(S, crash_speed, max_tilt, level, code, speed, cos_tilt, zero):
    """Codes, speeds and clamped cosines of the (13, B) state ``S`` into the (B,) arrays
    ``code``, ``speed``, ``cos_tilt``; ground contact clamps ``S``; returns how many cases
    failed.  ``level`` (B,): the cosines above which a case is not tilted (``work``);
    ``zero`` (B,): work."""
    n = S.shape[1]
    # x * 0.0 is +-0 for a finite x, NaN otherwise: a sum of them is 0 iff all 13 are finite.
    # Summed row by row (13 sequential streams one after another; a case at a time, the
    # 13 rows 8 KB apart at B = 1024 share one L1 set: 2-3x slower)
    for i in range(n):
        zero[i] = S[0, i] * 0.0
    for r in range(1, 13):
        for i in range(n):
            zero[i] += S[r, i] * 0.0
    failures = 0
    for i in range(n):
        if not zero[i] == 0.0:
            code[i] = NON_FINITE
            failures += 1
            continue
        crashed = False
        if S[2, i] < 0.0:
            vx, vy, vz = S[3, i], S[4, i], S[5, i]
            sp = math.sqrt(vx * vx + vy * vy + vz * vz)
            speed[i] = sp
            crashed = sp > crash_speed[i]
            S[2, i] = 0.0
            S[3, i] = 0.0
            S[4, i] = 0.0
            S[5, i] = 0.0
        if crashed:
            code[i] = CRASH
            failures += 1
            continue
        qx, qy = S[7, i], S[8, i]
        c = 1.0 - 2.0 * (qx * qx + qy * qy)
        c = c if c < 1.0 else 1.0
        cos_tilt[i] = c
        if c > level[i]:
            code[i] = FINE
        elif math.acos(c if c > -1.0 else -1.0) > max_tilt[i]:
            code[i] = TILT
            failures += 1
        else:
            code[i] = FINE
    return failures


#: the margin in cosine of ``work``'s levels (far above cos and acos's rounding errors)
LEVEL_MARGIN = 1e-6


def work(plant: Any) -> tuple[np.ndarray, ...]:
    """The work arrays of ``check`` for ``plant``: (code, speed, cos_tilt), the levels and
    the finiteness sums.

    ``level[i] = cos(max_tilt) + LEVEL_MARGIN`` for a limit in [0, pi] (else 2: never): a
    clamped cosine c above it has ``acos(c) < max_tilt`` for sure, so the kernel skips the
    acos there (the verdict the numpy path's ``acos(c) > max_tilt`` gives).  Why: acos
    falls at least as fast as its argument rises (``|acos'| >= 1``), so
    ``acos(c) < max_tilt - (LEVEL_MARGIN - e)``, where e (a few 1e-16) bounds the rounding
    of cos, of the sum and of libm's acos, all below 1 ulp."""
    n = plant.n
    m = np.asarray(plant.max_tilt, dtype=np.float64)
    with np.errstate(invalid='ignore'):
        ok = (m >= 0.0) & (m <= math.pi)
        level = np.where(ok, np.cos(np.where(ok, m, 0.0)) + LEVEL_MARGIN, 2.0)
    return np.empty(n, dtype=np.int64), np.empty(n), np.empty(n), level, np.empty(n)


def check(plant: Any, code: np.ndarray, speed: np.ndarray, cos_tilt: np.ndarray,
          level: np.ndarray, zero: np.ndarray) -> int:
    """``check_state`` on ``plant.state`` (clamped in place) into the (B,) work arrays."""
    return check_state(plant.state, plant.crash_speed, plant.max_tilt, level, code, speed,
                       cos_tilt, zero)
