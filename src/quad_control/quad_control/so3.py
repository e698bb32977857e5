"""Rotation helpers of the baseline laws on plain floats (no numpy in the hot path).

Conventions (SPEC.md section 1): ``R`` maps ``base_link`` (FLU) to ``world`` (ENU) and is
stored row-major as 9 floats ``(r00, r01, r02, r10, ..., r22)``, like
``Measurement.rotation``; Euler angles are ZYX, ``R = Rz(yaw) Ry(pitch) Rx(roll)`` (eq 1 of
Lv, Yang, Chai 2019).  The hat map takes ``w`` to the skew matrix with ``hat(w) v = w x v``
and ``vee`` is its inverse on skew matrices (the notation of Lee, Leok, McClamroch, CDC 2010).
Equation numbers (eq N) are those of Lv, Yang, Chai (CCC 2019), as in SPEC.md.
"""
from __future__ import annotations

import math
from typing import Sequence

Vec = tuple[float, float, float]
Mat = tuple[float, float, float, float, float, float, float, float, float]

IDENTITY: Mat = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)


def dot(a: Sequence[float], b: Sequence[float]) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a: Sequence[float], b: Sequence[float]) -> Vec:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def norm(a: Sequence[float]) -> float:
    return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


def hat(w: Sequence[float]) -> Mat:
    """Skew matrix of ``w``: ``hat(w) v = w x v``."""
    return (0.0, -w[2], w[1], w[2], 0.0, -w[0], -w[1], w[0], 0.0)


def vee(m: Sequence[float]) -> Vec:
    """Inverse of ``hat`` on a skew matrix (entries (2,1), (0,2), (1,0))."""
    return (m[7], m[2], m[3])


def transpose(a: Sequence[float]) -> Mat:
    return (a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8])


def transpose_times(a: Sequence[float], b: Sequence[float]) -> Mat:
    """``a^T b`` without forming the transpose."""
    return tuple(a[i] * b[j] + a[3 + i] * b[3 + j] + a[6 + i] * b[6 + j]
                 for i in range(3) for j in range(3))  # type: ignore[return-value]


def matvec(a: Sequence[float], v: Sequence[float]) -> Vec:
    return (a[0] * v[0] + a[1] * v[1] + a[2] * v[2],
            a[3] * v[0] + a[4] * v[1] + a[5] * v[2],
            a[6] * v[0] + a[7] * v[1] + a[8] * v[2])


def transpose_matvec(a: Sequence[float], v: Sequence[float]) -> Vec:
    """``a^T v``."""
    return (a[0] * v[0] + a[3] * v[1] + a[6] * v[2],
            a[1] * v[0] + a[4] * v[1] + a[7] * v[2],
            a[2] * v[0] + a[5] * v[1] + a[8] * v[2])


def euler_from_rotation(r: Sequence[float]) -> Vec:
    """ZYX roll, pitch, yaw of ``r`` (the same formulas as ``quad_common.measurement``)."""
    return (math.atan2(r[7], r[8]), math.asin(max(-1.0, min(1.0, -r[6]))),
            math.atan2(r[3], r[0]))


def attitude_error(r_d: Sequence[float], r: Sequence[float]) -> Vec:
    """``e_R = vee(R_d^T R - R^T R_d) / 2`` (the attitude error of Lee, Leok, McClamroch 2010).

    For ``R_d^T R = exp(theta hat(n))`` this is ``sin(theta) n``.
    """
    e = transpose_times(r_d, r)            # R_d^T R; R^T R_d is its transpose
    return (0.5 * (e[7] - e[5]), 0.5 * (e[2] - e[6]), 0.5 * (e[3] - e[1]))


def angular_velocity_error(rates: Sequence[float], r: Sequence[float], r_d: Sequence[float],
                           rates_d: Sequence[float] = (0.0, 0.0, 0.0)) -> Vec:
    """``e_W = eta - R^T R_d eta_d`` (the angular-velocity error of Lee, Leok,
    McClamroch 2010), body frame."""
    w = transpose_matvec(r, matvec(r_d, rates_d))
    return (rates[0] - w[0], rates[1] - w[1], rates[2] - w[2])


def limit_tilt(b3: Sequence[float], max_tilt: float) -> Vec:
    """The unit vector ``b3`` with its angle from world z clipped to ``max_tilt`` (rad).

    The clipped vector stays in the vertical plane of ``b3``; a ``b3`` with no horizontal part
    that points down (no direction to tilt towards) becomes world z.
    """
    horizontal = math.sqrt(b3[0] * b3[0] + b3[1] * b3[1])
    if math.atan2(horizontal, b3[2]) <= max_tilt:
        return (b3[0], b3[1], b3[2])
    if horizontal == 0.0:
        return (0.0, 0.0, 1.0)
    s = math.sin(max_tilt) / horizontal
    return (b3[0] * s, b3[1] * s, math.cos(max_tilt))


def desired_rotation(b3_d: Sequence[float], yaw: float) -> Mat:
    """``R_d = [b2_d x b3_d, b2_d, b3_d]`` with ``b2_d = b3_d x b1_c / |b3_d x b1_c|`` and
    ``b1_c = [cos yaw, sin yaw, 0]`` (Lee, Leok, McClamroch 2010, the desired attitude of
    their position tracking controller; SPEC 11).

    ``b3_d`` must be a unit vector that is not horizontal along ``b1_c`` (a tilt below
    90 degrees, which ``limit_tilt`` guarantees).
    """
    b1c = (math.cos(yaw), math.sin(yaw), 0.0)
    b2 = cross(b3_d, b1c)
    n = norm(b2)
    b2 = (b2[0] / n, b2[1] / n, b2[2] / n)
    b1 = cross(b2, b3_d)
    return (b1[0], b2[0], b3_d[0], b1[1], b2[1], b3_d[1], b1[2], b2[2], b3_d[2])


def roll_pitch_from_axis(b3: Sequence[float], yaw: float) -> tuple[float, float]:
    """Exact ZYX roll and pitch whose thrust axis ``R e3`` is the unit vector ``b3`` at ``yaw``.

    ``Rz(yaw)^T b3 = Ry(pitch) Rx(roll) e3 = [cos(roll) sin(pitch), -sin(roll),
    cos(roll) cos(pitch)]`` (third column of eq 1), so ``roll = asin(b3x sin yaw - b3y cos yaw)``
    and ``pitch = atan2(b3x cos yaw + b3y sin yaw, b3z)``.  For ``b3z > 0`` this is eq 25 of the
    paper (with its typo fixed) fed the unit vector's components.
    """
    s, c = math.sin(yaw), math.cos(yaw)
    roll = math.asin(max(-1.0, min(1.0, b3[0] * s - b3[1] * c)))
    pitch = math.atan2(b3[0] * c + b3[1] * s, b3[2])
    return roll, pitch
