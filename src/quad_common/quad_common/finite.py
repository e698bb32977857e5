"""Finiteness checks of the hot path (odometry to Measurement, the plant's state): one way;
and the one clamp (``clamp``).

The sum of the values is tested first: a NaN or an infinity among them makes it NaN or
infinite, so in the usual case (all finite) one C call stands in for a Python loop over the
values, and only a sum that is not finite has each value tested.  Finite values whose sum
overflows then pass, as each of them does.  No ROS import.
"""
from __future__ import annotations

import math
from typing import Sequence


def first_non_finite(values: Sequence[float]) -> float | None:
    """The first value that is NaN or infinite, or None when every value is finite."""
    if math.isfinite(sum(values)):
        return None
    return next((v for v in values if not math.isfinite(v)), None)


def clamp(v: float, lo: float, hi: float) -> float:
    """``v`` limited to ``[lo, hi]`` (``lo <= hi``): the one clamp of the stack.

    The same float as ``min(max(v, lo), hi)`` for every ``v``, NaN (kept) and signed zeros
    included: ``lo`` only when ``v < lo``, ``hi`` only when ``v > hi``, else ``v`` itself.
    (``max(lo, min(hi, v))`` differs for NaN: it gives ``hi``.)
    """
    return lo if v < lo else (hi if v > hi else v)
