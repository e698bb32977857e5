"""Shared pieces of the batched laws: per-case parameters, the scalar clamps, angle wrapping
and the paper's equations (``quad_control.equations``) on (B,) or (n, B) float64 arrays.

Every function performs the IEEE operations of its scalar model in the same order, so the
results are bit for bit the scalar ones wherever only ``+ - * /`` and ``sqrt`` are involved.
Python's conditionals (``lo if lo > x else x``, ``min``, ``max``) become a comparison and a
``np.where`` with the same comparison, which keeps their NaN and signed-zero behaviour.
"""
from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

Params = Sequence[Mapping[str, Any]]

#: ``quad_common.rotations.wrap_angle``'s constants (the same floats)
PI = math.pi
TAU = 2.0 * math.pi


def check_params(params: Params) -> list[Mapping[str, Any]]:
    """The per-case parameter mappings as a list; refuse an empty batch."""
    out = list(params)
    if not out:
        raise ValueError('a batched law needs at least one case')
    return out


def column(params: Params, name: str) -> np.ndarray:
    """Float parameter ``name`` of every case, shape (B,)."""
    return np.array([float(p[name]) for p in params], dtype=float)


def columns(params: Params, name: str, n: int) -> np.ndarray:
    """List parameter ``name`` (``n`` floats per case) of every case, shape (n, B)."""
    rows = [tuple(float(v) for v in p[name]) for p in params]
    if any(len(r) != n for r in rows):
        raise ValueError(f'parameter {name!r}: expected {n} values per case')
    return np.ascontiguousarray(np.array(rows, dtype=float).T)


def flags(params: Params, name: str) -> np.ndarray:
    """Boolean parameter ``name`` of every case, shape (B,)."""
    return np.array([bool(p[name]) for p in params], dtype=bool)


def same_value(params: Params, name: str) -> Any:
    """A parameter that must be equal in every case of a batch (refused otherwise)."""
    values = {p[name] for p in params}
    if len(values) != 1:
        raise ValueError(f'parameter {name!r} must be the same in every case of a batch, '
                         f'got {sorted(values, key=repr)}')
    return next(iter(values))


def stack(values: Sequence[np.ndarray]) -> np.ndarray:
    """The (B,) arrays ``values`` as one (n, B) array (a copy)."""
    return np.stack(values)


def max_of(x: np.ndarray, lo: Any) -> np.ndarray:
    """``max(x, lo)`` (builtin; ``x`` unless ``lo > x``, so a NaN ``x`` stays NaN)."""
    return np.where(lo > x, lo, x)


def min_of(x: np.ndarray, hi: Any) -> np.ndarray:
    """``min(x, hi)`` (builtin; ``x`` unless ``hi < x``)."""
    return np.where(hi < x, hi, x)


def max_first(lo: Any, x: np.ndarray) -> np.ndarray:
    """``max(lo, x)`` (builtin; ``lo`` unless ``x > lo``, so a NaN ``x`` gives ``lo``)."""
    return np.where(x > lo, x, lo)


def min_first(hi: Any, x: np.ndarray) -> np.ndarray:
    """``min(hi, x)`` (builtin; ``hi`` unless ``x < hi``, so a NaN ``x`` gives ``hi``)."""
    return np.where(x < hi, x, hi)


def clip(v: np.ndarray, lo: Any, hi: Any) -> np.ndarray:
    """``lo if v < lo else (hi if v > hi else v)`` (the laws' ``_clip``; NaN stays NaN)."""
    return np.where(v < lo, lo, np.where(v > hi, hi, v))


def clip_unit(v: np.ndarray) -> np.ndarray:
    """``quad_control.equations.clip_unit``: ``-1 if v < -1 else (1 if v > 1 else v)``."""
    return clip(v, -1.0, 1.0)


def wrap_angle(a: np.ndarray) -> np.ndarray:
    """``(a + pi) % tau - pi`` (``quad_common.rotations.wrap_angle``; numpy's ``%`` of
    floats is Python's: ``fmod``, then the divisor's sign)."""
    out = np.add(a, PI)
    np.remainder(out, TAU, out=out)
    np.subtract(out, PI, out=out)
    return out


def reference_angles(ux: np.ndarray, uy: np.ndarray, yaw: np.ndarray, max_tilt: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray]:
    """``quad_control.equations.reference_angles`` (eq 25) per case."""
    s, c = np.sin(yaw), np.cos(yaw)
    roll = np.arcsin(clip_unit(ux * s - uy * c))
    pitch = np.arcsin(clip_unit((ux * c + uy * s) / np.cos(roll)))
    lo = -max_tilt
    roll = np.where(lo > roll, lo, roll)
    pitch = np.where(lo > pitch, lo, pitch)
    return (np.where(max_tilt < roll, max_tilt, roll),
            np.where(max_tilt < pitch, max_tilt, pitch))


class Inertia:
    """The inertia terms of eq 27 per case: ``I`` (3, B) and the differences
    ``(Iy - Iz, Iz - Ix, Ix - Iy)`` (3, B), which the scalar code forms each step (the same
    floats)."""

    def __init__(self, params: Params) -> None:
        ix, iy, iz = (column(params, n) for n in ('inertia_xx', 'inertia_yy', 'inertia_zz'))
        self.diag = np.stack((ix, iy, iz))
        self.diff = np.stack((iy - iz, iz - ix, ix - iy))


#: eq 27's rate products: V_i couples rates FIRST[i] and SECOND[i]
_FIRST = np.array([1, 0, 0])
_SECOND = np.array([2, 2, 1])


def torques_from_virtual(v: np.ndarray, rates: np.ndarray, inertia: Inertia) -> np.ndarray:
    """``quad_control.equations.torques_from_virtual`` on (3, B) ``v`` and Euler ``rates``:
    ``U_i = I_i V_i - ((I_j - I_k) r_a) r_b``."""
    coupling = inertia.diff * rates[_FIRST]
    coupling *= rates[_SECOND]
    out = inertia.diag * v
    out -= coupling
    return out


def virtual_from_torques(torques: np.ndarray, rates: np.ndarray, inertia: Inertia
                         ) -> np.ndarray:
    """``quad_control.equations.virtual_from_torques`` on (3, B) arrays:
    ``V_i = (((I_j - I_k) r_a) r_b + U_i) / I_i``."""
    out = inertia.diff * rates[_FIRST]
    out *= rates[_SECOND]
    out += torques
    out /= inertia.diag
    return out


def as_tuple(a: np.ndarray) -> tuple[np.ndarray, ...]:
    """The rows of an (n, B) array as a tuple of (B,) arrays (views)."""
    return tuple(a)
