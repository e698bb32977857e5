"""``BatchPlant.check`` as one numba kernel: the same verdicts and state, bit for bit.

Imported only through ``quad_batch.kernels`` (it imports numba at the top): ``BatchPlant``
calls ``check`` here when ``kernels.kernel('check_kernel')`` gives this module, and its
numpy path otherwise.

``check_state`` is one loop over the cases doing the numpy path's tests in its order: a
non-finite state; ground contact of a finite state (``z < 0``: the speed
``sqrt(vx^2 + vy^2 + vz^2)`` against the crash speed, then z and the velocity set to 0);
the tilt ``acos`` of the clamped ``1 - 2 (qx^2 + qy^2)`` against ``max_tilt`` for a finite
case that did not crash.  Each comparison and clamp is the numpy path's ``np.where`` with
the same comparison (``x ** 2`` is numpy's square, ``x * x``).  It writes a code per case
(``FINE``, ``NON_FINITE``, ``CRASH``, ``TILT``) and the speed and clamped cosine the failure
texts print; the texts themselves are made in ``quad_batch.plant`` (one place for both
paths).  No fastmath, no parallel (``quad_batch.jit``); it calls nothing defined in another
file (numba keys its cache on this file's contents only).
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .jit import jit as _jit

if TYPE_CHECKING:   # pragma: no cover
    from .plant import BatchPlant

FINE, NON_FINITE, CRASH, TILT = 0, 1, 2, 3


@_jit()
def check_state(S, crash_speed, max_tilt, code, speed, cos_tilt):
    """Codes, speeds and clamped cosines of the (13, B) state ``S`` into the (B,) arrays
    ``code``, ``speed``, ``cos_tilt``; ground contact clamps ``S``; returns how many cases
    failed."""
    n = S.shape[1]
    failures = 0
    for i in range(n):
        finite = True
        for r in range(13):
            if not math.isfinite(S[r, i]):
                finite = False
                break
        if not finite:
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
        if math.acos(c if c > -1.0 else -1.0) > max_tilt[i]:
            code[i] = TILT
            failures += 1
        else:
            code[i] = FINE
    return failures


def check(plant: 'BatchPlant', code: np.ndarray, speed: np.ndarray, cos_tilt: np.ndarray
          ) -> int:
    """``check_state`` on ``plant.state`` (clamped in place) into the (B,) work arrays."""
    return check_state(plant.state, plant.crash_speed, plant.max_tilt, code, speed, cos_tilt)
