"""``quad_control.filters.SecondOrderLowPass`` over B cases of 3 channels each.

The coefficients are the scalar filter's own (built per case), the state four (3, B) arrays,
and a step is the scalar's increment form in its operation order:
``y = y1 + (c ((u - y1) + 2 (u1 - y1) + (u2 - y1)) + a2 (y1 - y2)) / a0``.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from quad_control.filters import SecondOrderLowPass


class BatchedLowPass:
    """B three-channel filters with per-case cutoff, damping and time step."""

    def __init__(self, cutoff: Sequence[float], damping: Sequence[float], dt: Sequence[float]
                 ) -> None:
        filters = [SecondOrderLowPass(float(w), float(z), float(h))
                   for w, z, h in zip(cutoff, damping, dt)]
        self.c = np.array([f._c for f in filters])
        self.a0 = np.array([f._a0 for f in filters])
        self.a2 = np.array([f._a2 for f in filters])
        self.cases = len(filters)
        self.reset(np.zeros((3, self.cases)))

    def reset(self, value: np.ndarray) -> None:
        """Settle every channel at ``value`` (3, B): output = input, no transient."""
        v = np.array(value, dtype=float).reshape(3, self.cases)
        self.u1, self.u2, self.y1, self.y2 = v.copy(), v.copy(), v.copy(), v.copy()

    @property
    def output(self) -> np.ndarray:
        """The latest output (3, B)."""
        return self.y1

    def step(self, u: np.ndarray) -> np.ndarray:
        """Feed one (3, B) sample; return the filtered sample (a new array)."""
        y1 = self.y1
        inner = u - y1
        t = self.u1 - y1
        t *= 2.0
        inner += t
        np.subtract(self.u2, y1, out=t)
        inner += t
        inner *= self.c
        np.subtract(y1, self.y2, out=t)
        t *= self.a2
        inner += t
        inner /= self.a0
        inner += y1                                   # y1 + (...) (commutative)
        self.u2, self.u1 = self.u1, np.array(u, dtype=float)
        self.y2, self.y1 = y1, inner
        return inner
