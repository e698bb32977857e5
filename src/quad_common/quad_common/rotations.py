"""Small rotation helpers shared by the nodes and the offline analysis (numpy only, no ROS).

Conventions (SPEC.md section 1): Euler angles ``[phi, theta, psi]`` = roll, pitch, yaw in ZYX
order, ``R = Rz(psi) Ry(theta) Rx(phi)``; quaternions are ``(qx, qy, qz, qw)`` (ROS order,
Hamilton convention, ``R`` maps body to world).  Every function accepts scalars or numpy
arrays of any (common, broadcastable) shape and works element-wise.
"""
from __future__ import annotations

import numpy as np



def _normalised(qx, qy, qz, qw):
    qx, qy, qz, qw = (np.asarray(v, dtype=float) for v in (qx, qy, qz, qw))
    n = np.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    return qx / n, qy / n, qz / n, qw / n


def euler_from_quaternion(qx, qy, qz, qw):
    """Roll, pitch, yaw (rad) of the rotation ``R = Rz(yaw) Ry(pitch) Rx(roll)``.

    The quaternion is normalised first.  Pitch is in ``[-pi/2, pi/2]`` (the ``asin`` argument is
    clipped so rounding never gives NaN), roll and yaw in ``(-pi, pi]``.  Scalars in, numpy
    float scalars out; arrays in, arrays out.
    """
    x, y, z, w = _normalised(qx, qy, qz, qw)
    # R[2,1] = 2(yz + wx), R[2,2] = 1 - 2(x^2 + y^2), R[2,0] = 2(xz - wy),
    # R[1,0] = 2(xy + wz), R[0,0] = 1 - 2(y^2 + z^2).
    roll = np.arctan2(2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y))
    pitch = np.arcsin(np.clip(-2.0 * (x * z - w * y), -1.0, 1.0))
    yaw = np.arctan2(2.0 * (x * y + w * z), 1.0 - 2.0 * (y * y + z * z))
    return roll, pitch, yaw


def quaternion_from_euler(roll, pitch, yaw):
    """Unit quaternion ``(qx, qy, qz, qw)`` of ``R = Rz(yaw) Ry(pitch) Rx(roll)`` (qw >= 0 not
    enforced)."""
    roll, pitch, yaw = (np.asarray(v, dtype=float) for v in (roll, pitch, yaw))
    cr, sr = np.cos(roll / 2.0), np.sin(roll / 2.0)
    cp, sp = np.cos(pitch / 2.0), np.sin(pitch / 2.0)
    cy, sy = np.cos(yaw / 2.0), np.sin(yaw / 2.0)
    qw = cy * cp * cr + sy * sp * sr
    qx = cy * cp * sr - sy * sp * cr
    qy = cy * sp * cr + sy * cp * sr
    qz = sy * cp * cr - cy * sp * sr
    return qx, qy, qz, qw


def rotation_matrix_from_quaternion(qx, qy, qz, qw) -> np.ndarray:
    """Rotation matrices (body to world) of quaternions: shape ``(..., 3, 3)``."""
    x, y, z, w = _normalised(qx, qy, qz, qw)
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


def tilt_from_quaternion(qx, qy, qz, qw):
    """Angle (rad) between the body z axis and world z: ``acos(R[2,2])``."""
    x, y, _, _ = _normalised(qx, qy, qz, qw)
    return np.arccos(np.clip(1.0 - 2.0 * (x * x + y * y), -1.0, 1.0))


def wrap_angle(a):
    """Angles wrapped to ``[-pi, pi)``."""
    return (np.asarray(a, dtype=float) + np.pi) % (2.0 * np.pi) - np.pi
