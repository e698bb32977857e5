"""Shared pieces of the batched laws: per-case parameters, the scalar clamps, angle wrapping
and the paper's equations (``quad_control.equations``) on (B,) or (n, B) float64 arrays.

Every function performs the IEEE operations of its scalar model in the same order, so the
results are bit for bit the scalar ones wherever only ``+ - * /`` and ``sqrt`` are involved.
Python's conditionals (``lo if lo > x else x``, ``min``, ``max``) become a comparison and a
``np.where`` with the same comparison, which keeps their NaN and signed-zero behaviour, or,
where the bounds cannot be zero, numpy's ``maximum``/``minimum`` (``clamp_nonzero``).
A (3, B) array is made from three (B,) arrays with ``np.array((a, b, c))`` (a copy; a third
of ``np.stack``'s cost).
"""
from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from quad_common.parameters import resolve

from . import transcendental as tx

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


def law_parameters(params: Params, specs: tuple) -> list[dict[str, Any]]:
    """Each case's law parameters (``specs``), validated and defaulted as the scalar law does."""
    return [resolve(specs, {s.name: p[s.name] for s in specs if s.name in p}) for p in params]


def columns(params: Params, name: str, n: int) -> np.ndarray:
    """List parameter ``name`` (``n`` floats per case) of every case, shape (n, B)."""
    rows = [tuple(float(v) for v in p[name]) for p in params]
    if any(len(r) != n for r in rows):
        raise ValueError(f'parameter {name!r}: expected {n} values per case')
    return np.ascontiguousarray(np.array(rows, dtype=float).T)


def wrap_angle(a: np.ndarray) -> np.ndarray:
    """``(a + pi) % tau - pi`` (``quad_common.rotations.wrap_angle``) as a new array.

    Python's ``x % tau`` is ``fmod(x, tau)``, plus ``tau`` when that is negative, and +0.0
    for a zero.  For ``|x| < tau`` the ``fmod`` is ``x`` itself (exact), so the result is
    ``x`` for ``x >= 0`` and ``x + tau`` (rounded) for ``x < 0``; a zero of either sign
    then gives ``-pi`` after the subtraction, as the scalar's +0.0 does.  Only the rare
    ``|x| >= tau`` (and NaN stays NaN) go through ``np.remainder``, which is Python's
    ``%`` for floats (``fmod``, then the divisor's sign).
    """
    x = np.add(a, PI)
    out = np.add(x, TAU)
    np.copyto(out, x, where=x >= 0.0)
    far = np.abs(x) >= TAU
    if far.any():
        with np.errstate(invalid='ignore'):
            out[far] = np.remainder(x[far], TAU)
    out -= PI
    return out


def clamp_nonzero(x: np.ndarray, lo: Any, hi: Any, out: np.ndarray | None = None
                  ) -> np.ndarray:
    """``hi if hi < x else (lo if lo > x else x)`` for bounds that are not zero (and not NaN):
    ``np.minimum(np.maximum(x, lo), hi)``.  numpy's maximum and minimum propagate a NaN ``x``
    as the conditionals do; they differ from them only between +0.0 and -0.0 (which one is
    returned for equal values), which cannot happen with nonzero bounds."""
    out = np.maximum(x, lo, out=out)
    return np.minimum(out, hi, out=out)


def reference_angles(ux: np.ndarray, uy: np.ndarray, yaw: np.ndarray, max_tilt: np.ndarray,
                     neg_max_tilt: np.ndarray) -> np.ndarray:
    """``quad_control.equations.reference_angles`` (eq 25) per case: a new (2, B) array of
    roll and pitch.  ``max_tilt`` must be positive (the parameter is at least 0.01), so the
    clamps are ``clamp_nonzero``s, as is ``clip_unit``."""
    s, c = tx.sin(yaw), tx.cos(yaw)
    out = np.empty((2, ux.shape[0]))
    arg = np.multiply(ux, s)
    arg -= uy * c
    clamp_nonzero(arg, -1.0, 1.0, out=arg)
    tx.arcsin(arg, out=out[0])
    np.multiply(ux, c, out=arg)
    arg += uy * s
    arg /= tx.cos(out[0])
    clamp_nonzero(arg, -1.0, 1.0, out=arg)
    tx.arcsin(arg, out=out[1])
    return clamp_nonzero(out, neg_max_tilt, max_tilt, out=out)


class Inertia:
    """The inertia terms of eq 27 per case: ``I`` (3, B) and the differences
    ``(Iy - Iz, Iz - Ix, Ix - Iy)`` (3, B), which the scalar code forms each step (the same
    floats)."""

    def __init__(self, params: Params) -> None:
        ix, iy, iz = (column(params, n) for n in ('inertia_xx', 'inertia_yy', 'inertia_zz'))
        self.diag = np.stack((ix, iy, iz))
        self.diff = np.stack((iy - iz, iz - ix, ix - iy))


#: eq 27's rate products: V_i couples the Euler rates _PAIRS[i]
_PAIRS = ((1, 2), (0, 2), (0, 1))


def _coupling(out: np.ndarray, rates: Sequence[np.ndarray], inertia: Inertia) -> np.ndarray:
    """``((I_j - I_k) r_a) r_b`` of eq 27 for the three axes, into ``out`` (3, B)."""
    diff = inertia.diff
    for i, (a, b) in enumerate(_PAIRS):
        row = out[i]
        np.multiply(diff[i], rates[a], out=row)
        row *= rates[b]
    return out


def torques_from_virtual(v: np.ndarray, rates: Sequence[np.ndarray], inertia: Inertia
                         ) -> np.ndarray:
    """``quad_control.equations.torques_from_virtual`` on (3, B) ``v`` and the Euler
    ``rates``: a new (3, B) array ``U_i = I_i V_i - ((I_j - I_k) r_a) r_b``."""
    coupling = _coupling(np.empty_like(v), rates, inertia)
    out = np.multiply(inertia.diag, v)
    out -= coupling
    return out


def virtual_from_torques(torques: np.ndarray, rates: Sequence[np.ndarray], inertia: Inertia
                         ) -> np.ndarray:
    """``quad_control.equations.virtual_from_torques`` on (3, B) arrays: a new (3, B) array
    ``V_i = (((I_j - I_k) r_a) r_b + U_i) / I_i``."""
    out = _coupling(np.empty_like(torques), rates, inertia)
    out += torques
    out /= inertia.diag
    return out


def as_tuple(a: np.ndarray) -> tuple[np.ndarray, ...]:
    """The rows of an (n, B) array as a tuple of (B,) arrays (views)."""
    return tuple(a)


def position_kernel_inputs(kernel: Any, meas: Any, ref: Any, disturbance: Sequence[Any],
                           n: int) -> tuple[np.ndarray, ...]:
    """The 20 (n,) contiguous rows a position law's kernel (``quad_kernels.control``) takes:
    position, velocity, the thrust axis' z, yaw, the reference's position, velocity and
    acceleration, the disturbance estimate."""
    r = kernel.row
    pos, vel = meas.position, meas.velocity
    return (r(pos[0], n), r(pos[1], n), r(pos[2], n), r(vel[0], n), r(vel[1], n),
            r(vel[2], n), r(meas.thrust_axis[2], n), r(meas.euler[2], n), r(ref.x, n),
            r(ref.y, n), r(ref.z, n), r(ref.vx, n), r(ref.vy, n), r(ref.vz, n),
            r(ref.ax, n), r(ref.ay, n), r(ref.az, n), r(disturbance[0], n),
            r(disturbance[1], n), r(disturbance[2], n))


def attitude_kernel_inputs(kernel: Any, meas: Any, setpoint: Sequence[Any],
                           disturbance: Sequence[Any], n: int) -> tuple[np.ndarray, ...]:
    """The 12 (n,) contiguous rows an attitude law's kernel takes: Euler angles, the
    setpoint's angles, Euler rates, the disturbance estimate."""
    r = kernel.row
    angles, rates = meas.euler, meas.euler_rates
    return (r(angles[0], n), r(angles[1], n), r(angles[2], n), r(setpoint[0], n),
            r(setpoint[1], n), r(setpoint[2], n), r(rates[0], n), r(rates[1], n),
            r(rates[2], n), r(disturbance[0], n), r(disturbance[1], n), r(disturbance[2], n))
