"""Rotations, written once, with the quaternion order in every name.

Conventions (SPEC section 1): Euler angles ``(roll, pitch, yaw)`` in ZYX order,
``R = Rz(yaw) Ry(pitch) Rx(roll)``; quaternions are Hamilton, unit, body to world.  Two
orders meet in this project, so every function says which one it takes or returns:

* ``wxyz`` -- scalar first, the plant's state order;
* ``xyzw`` -- ROS order (``geometry_msgs/Quaternion``, ``nav_msgs/Odometry``), the analysis.

The ``*_wxyz`` functions, ``quaternion_product_xyzw`` and ``rotation_from_euler`` work on
Python floats (the hot paths, no numpy); the other ``*_xyzw`` ones and
``rotation_matrix_from_euler`` accept scalars or numpy arrays of any common shape,
element-wise.
``wrap_angle`` accepts either.  No ROS import.
"""
from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

_TAU = 2.0 * math.pi


def wrap_angle(a: Any) -> Any:
    """Angle(s) wrapped to ``[-pi, pi)``: a float for a float, an array for an array."""
    if isinstance(a, float):
        return (a + math.pi) % _TAU - math.pi
    return (np.asarray(a, dtype=float) + np.pi) % (2.0 * np.pi) - np.pi


# --- scalar, scalar-first (plant) -----------------------------------------------------------
def quaternion_wxyz_from_euler(roll: float, pitch: float, yaw: float
                               ) -> tuple[float, float, float, float]:
    """(w, x, y, z) of ``R = Rz(yaw) Ry(pitch) Rx(roll)``."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy)


def rotation_from_quaternion_wxyz(qw: float, qx: float, qy: float, qz: float
                                  ) -> tuple[float, ...]:
    """Row-major 3x3 rotation matrix of a (w, x, y, z) quaternion (not renormalised)."""
    xx, yy, zz = qx * qx, qy * qy, qz * qz
    xy, xz, yz = qx * qy, qx * qz, qy * qz
    wx, wy, wz = qw * qx, qw * qy, qw * qz
    return (1 - 2 * (yy + zz), 2 * (xy - wz), 2 * (xz + wy),
            2 * (xy + wz), 1 - 2 * (xx + zz), 2 * (yz - wx),
            2 * (xz - wy), 2 * (yz + wx), 1 - 2 * (xx + yy))


def quaternion_product_wxyz(aw: float, ax: float, ay: float, az: float,
                            bw: float, bx: float, by: float, bz: float
                            ) -> tuple[float, float, float, float]:
    """Hamilton product ``a (x) b`` as (w, x, y, z): rotation ``b`` first, then ``a``."""
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


def quaternion_product_xyzw(a: Sequence[float], b: Sequence[float]
                            ) -> tuple[float, float, float, float]:
    """Hamilton product ``a (x) b`` of (x, y, z, w) quaternions, as (x, y, z, w)."""
    w, x, y, z = quaternion_product_wxyz(a[3], a[0], a[1], a[2], b[3], b[0], b[1], b[2])
    return (x, y, z, w)


def rotation_from_euler(roll: float, pitch: float, yaw: float) -> tuple[float, ...]:
    """``R = Rz(yaw) Ry(pitch) Rx(roll)`` (SPEC eq 1), row-major 9 floats."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return (cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
            sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
            -sp, cp * sr, cp * cr)


# --- numpy, ROS order (analysis, tests) -----------------------------------------------------
def _normalised_xyzw(qx, qy, qz, qw):
    qx, qy, qz, qw = (np.asarray(v, dtype=float) for v in (qx, qy, qz, qw))
    n = np.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    return qx / n, qy / n, qz / n, qw / n


def euler_from_quaternion_xyzw(qx, qy, qz, qw):
    """Roll, pitch, yaw (rad) of an (x, y, z, w) quaternion, normalised first.

    Pitch in ``[-pi/2, pi/2]`` (the ``asin`` argument is clipped), roll and yaw in
    ``(-pi, pi]``.  Scalars in, numpy scalars out; arrays in, arrays out.
    """
    x, y, z, w = _normalised_xyzw(qx, qy, qz, qw)
    roll = np.arctan2(2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y))
    pitch = np.arcsin(np.clip(-2.0 * (x * z - w * y), -1.0, 1.0))
    yaw = np.arctan2(2.0 * (x * y + w * z), 1.0 - 2.0 * (y * y + z * z))
    return roll, pitch, yaw


def quaternion_xyzw_from_euler(roll, pitch, yaw):
    """Unit quaternion ``(qx, qy, qz, qw)`` of ``R = Rz(yaw) Ry(pitch) Rx(roll)``."""
    roll, pitch, yaw = (np.asarray(v, dtype=float) for v in (roll, pitch, yaw))
    cr, sr = np.cos(roll / 2.0), np.sin(roll / 2.0)
    cp, sp = np.cos(pitch / 2.0), np.sin(pitch / 2.0)
    cy, sy = np.cos(yaw / 2.0), np.sin(yaw / 2.0)
    qw = cy * cp * cr + sy * sp * sr
    qx = cy * cp * sr - sy * sp * cr
    qy = cy * sp * cr + sy * cp * sr
    qz = sy * cp * cr - cy * sp * sr
    return qx, qy, qz, qw


def rotation_matrix_from_quaternion_xyzw(qx, qy, qz, qw) -> np.ndarray:
    """Rotation matrices (body to world) of (x, y, z, w) quaternions: shape ``(..., 3, 3)``."""
    x, y, z, w = _normalised_xyzw(qx, qy, qz, qw)
    r = np.empty(np.broadcast(x, y, z, w).shape + (3, 3))
    r[..., 0, 0] = 1.0 - 2.0 * (y * y + z * z)
    r[..., 0, 1] = 2.0 * (x * y - w * z)
    r[..., 0, 2] = 2.0 * (x * z + w * y)
    r[..., 1, 0] = 2.0 * (x * y + w * z)
    r[..., 1, 1] = 1.0 - 2.0 * (x * x + z * z)
    r[..., 1, 2] = 2.0 * (y * z - w * x)
    r[..., 2, 0] = 2.0 * (x * z - w * y)
    r[..., 2, 1] = 2.0 * (y * z + w * x)
    r[..., 2, 2] = 1.0 - 2.0 * (x * x + y * y)
    return r


def rotation_matrix_from_euler(roll, pitch, yaw) -> np.ndarray:
    """``R = Rz(yaw) Ry(pitch) Rx(roll)`` (SPEC eq 1): shape ``(..., 3, 3)``."""
    roll, pitch, yaw = (np.asarray(v, dtype=float) for v in (roll, pitch, yaw))
    cf, sf = np.cos(roll), np.sin(roll)
    ct, st = np.cos(pitch), np.sin(pitch)
    cs, ss = np.cos(yaw), np.sin(yaw)
    r = np.empty(np.broadcast(roll, pitch, yaw).shape + (3, 3))
    r[..., 0, 0] = cs * ct
    r[..., 0, 1] = cs * sf * st - cf * ss
    r[..., 0, 2] = sf * ss + cf * cs * st
    r[..., 1, 0] = ct * ss
    r[..., 1, 1] = cf * cs + sf * ss * st
    r[..., 1, 2] = cf * ss * st - cs * sf
    r[..., 2, 0] = -st
    r[..., 2, 1] = ct * sf
    r[..., 2, 2] = cf * ct
    return r


def tilt_from_quaternion_xyzw(qx, qy, qz, qw):
    """Angle (rad) between the body z axis and world z: ``acos(R[2,2])``."""
    x, y, _, _ = _normalised_xyzw(qx, qy, qz, qw)
    return np.arccos(np.clip(1.0 - 2.0 * (x * x + y * y), -1.0, 1.0))
