"""``quad_control.so3`` on (B,) and (3, B) arrays: the rotation helpers of the se3 and indi
laws, the scalar functions' operations in their order.

A rotation is a (3, 3, B) array ``R[a, i]`` = ``r[3 a + i]`` of the scalar's row-major
9-tuple.  Python's ``min(1.0, x)`` (``1.0`` unless ``x < 1.0``: a NaN gives 1.0) is
``np.fmin(1.0, x)`` and ``max(-1.0, y)`` is ``np.fmax(-1.0, y)``: they differ from the
builtins only between +0.0 and -0.0, which nonzero bounds never meet.
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from . import transcendental as tx


def rotation_from_euler(roll: np.ndarray, pitch: np.ndarray, yaw: np.ndarray) -> np.ndarray:
    """``quad_common.rotations.rotation_from_euler``: ``Rz(yaw) Ry(pitch) Rx(roll)``, as
    (3, 3, B)."""
    cr, sr = tx.cos(roll), tx.sin(roll)
    cp, sp = tx.cos(pitch), tx.sin(pitch)
    cy, sy = tx.cos(yaw), tx.sin(yaw)
    out = np.empty((3, 3, roll.shape[0]))
    cysp, sysp = cy * sp, sy * sp
    np.multiply(cy, cp, out=out[0, 0])
    np.subtract(cysp * sr, sy * cr, out=out[0, 1])
    np.add(cysp * cr, sy * sr, out=out[0, 2])
    np.multiply(sy, cp, out=out[1, 0])
    np.add(sysp * sr, cy * cr, out=out[1, 1])
    np.subtract(sysp * cr, cy * sr, out=out[1, 2])
    np.negative(sp, out=out[2, 0])
    np.multiply(cp, sr, out=out[2, 1])
    np.multiply(cp, cr, out=out[2, 2])
    return out


def as_matrix(r: Sequence[np.ndarray]) -> np.ndarray:
    """A row-major 9-tuple of (B,) arrays as a (3, 3, B) array."""
    return np.array(r).reshape(3, 3, -1)


#: (i, j) of the entries of R_d^T R that e_R uses: (2,1), (1,2), (0,2), (2,0), (1,0), (0,1)
_E_I = np.array([2, 1, 0, 2, 1, 0])
_E_J = np.array([1, 2, 2, 0, 0, 1])


def attitude_error(r_d: np.ndarray, r: np.ndarray) -> np.ndarray:
    """``so3.attitude_error``: ``vee(R_d^T R - R^T R_d) / 2`` as (3, B); each entry of
    ``R_d^T R`` is ``(rd[0i] r[0j] + rd[1i] r[1j]) + rd[2i] r[2j]``."""
    prod = r_d[:, _E_I] * r[:, _E_J]                 # (3, 6, B)
    e = prod[0] + prod[1]
    e += prod[2]
    out = e[0::2] - e[1::2]
    out *= 0.5
    return out


def angular_velocity_error(rates: np.ndarray, r: np.ndarray, r_d: np.ndarray) -> np.ndarray:
    """``so3.angular_velocity_error`` with ``rates_d = 0`` (the se3 law's): ``rates -
    R^T (R_d 0)``, the zero products kept (they decide the sign of a zero)."""
    p = r_d * 0.0                                    # rd[a, i] * 0.0
    mv = p[:, 0] + p[:, 1]
    mv += p[:, 2]                                    # matvec(r_d, 0), (3, B)
    q = r * mv[:, None, :]                           # r[a, j] * mv[a]
    w = q[0] + q[1]
    w += q[2]                                        # transpose_matvec(r, mv)
    return rates - w


def limit_tilt(b3: np.ndarray, max_tilt: np.ndarray, sin_max: np.ndarray, cos_max: np.ndarray
               ) -> np.ndarray:
    """``so3.limit_tilt`` of (3, B) unit vectors; ``sin_max``, ``cos_max`` are
    ``math.sin(max_tilt)``, ``math.cos(max_tilt)`` per case (what the scalar computes)."""
    horizontal = np.sqrt(b3[0] * b3[0] + b3[1] * b3[1])
    keep = tx.arctan2(horizontal, b3[2]) <= max_tilt
    out = np.empty_like(b3)
    with np.errstate(divide='ignore', invalid='ignore'):
        s = sin_max / horizontal
        np.multiply(b3[0], s, out=out[0])
        np.multiply(b3[1], s, out=out[1])
    out[2] = cos_max
    level = (horizontal == 0.0) & ~keep
    if level.any():                                  # straight down: world z
        out[:2, level] = 0.0
        out[2, level] = 1.0
    np.copyto(out, b3, where=keep)
    return out


def limit_constants(max_tilt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``math.sin`` and ``math.cos`` of each case's ``max_tilt`` (made once)."""
    return (np.array([math.sin(float(v)) for v in max_tilt]),
            np.array([math.cos(float(v)) for v in max_tilt]))


def desired_rotation_euler(b3: np.ndarray, yaw: np.ndarray
                           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``so3.euler_from_rotation(so3.desired_rotation(b3, yaw))``: the ZYX angles of
    ``R_d = [b2 x b3, b2, b3]``, ``b2 = b3 x b1c / |b3 x b1c|`` (only the entries the angles
    read are formed; each is the scalar's expression)."""
    c, s = tx.cos(yaw), tx.sin(yaw)
    b2 = np.empty_like(b3)
    np.subtract(b3[1] * 0.0, b3[2] * s, out=b2[0])    # cross(b3, (c, s, 0.0))
    np.subtract(b3[2] * c, b3[0] * 0.0, out=b2[1])
    np.subtract(b3[0] * s, b3[1] * c, out=b2[2])
    sq = b2 * b2
    n = sq[0] + sq[1]
    n += sq[2]
    np.sqrt(n, out=n)
    b2 /= n
    b1x = b2[1] * b3[2] - b2[2] * b3[1]                 # cross(b2, b3)
    b1y = b2[2] * b3[0] - b2[0] * b3[2]
    b1z = b2[0] * b3[1] - b2[1] * b3[0]
    roll = tx.arctan2(b2[2], b3[2])                     # atan2(r21, r22)
    np.negative(b1z, out=b1z)
    pitch = tx.arcsin(np.fmax(-1.0, np.fmin(1.0, b1z)))  # asin(max(-1, min(1, -r20)))
    yaw_d = tx.arctan2(b1y, b1x)                         # atan2(r10, r00)
    return roll, pitch, yaw_d


def roll_pitch_from_axis(b3: np.ndarray, yaw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``so3.roll_pitch_from_axis`` of (3, B) unit vectors at ``yaw``."""
    s, c = tx.sin(yaw), tx.cos(yaw)
    arg = b3[0] * s
    arg -= b3[1] * c
    roll = tx.arcsin(np.fmax(-1.0, np.fmin(1.0, arg)))
    arg = b3[0] * c
    arg += b3[1] * s
    return roll, tx.arctan2(arg, b3[2])
