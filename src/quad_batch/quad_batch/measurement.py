"""``quad_common.measurement.measure`` over the batch: a (13, B) odometry row -> a
``Measurement`` whose every float is a (B,) array, and per case whether the scalar function
would have refused the row (non-finite, non-unit quaternion, overflowing rates)."""
from __future__ import annotations

from typing import Any

import numpy as np

from quad_common.measurement import QUATERNION_NORM_TOLERANCE, Measurement

Array = np.ndarray


def measure(row: Array, rotation: Array | None = None) -> tuple[Measurement, Array]:
    """The batched measurement of ``row`` and the (B,) mask of rows the scalar ``measure``
    raises ``MessageError`` for.  ``rotation``: the (3, 3, B) rotation of the row's
    quaternion if already made (``plant.rotation_matrix``: the same expressions)."""
    x, y, z, qx, qy, qz, qw, vbx, vby, vbz, p, q, r = row
    bad = ~np.isfinite(row).all(axis=0)
    norm = np.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    bad |= np.abs(norm - 1.0) > QUATERNION_NORM_TOLERANCE
    if rotation is not None:
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = rotation.reshape(9, -1)
    else:
        xx, yy, zz = qx * qx, qy * qy, qz * qz
        xy, xz, yz = qx * qy, qx * qz, qy * qz
        wx, wy, wz = qw * qx, qw * qy, qw * qz
        r00, r01, r02 = 1 - 2 * (yy + zz), 2 * (xy - wz), 2 * (xz + wy)
        r10, r11, r12 = 2 * (xy + wz), 1 - 2 * (xx + zz), 2 * (yz - wx)
        r20, r21, r22 = 2 * (xz - wy), 2 * (yz + wx), 1 - 2 * (xx + yy)
    velocity = (r00 * vbx + r01 * vby + r02 * vbz,
                r10 * vbx + r11 * vby + r12 * vbz,
                r20 * vbx + r21 * vby + r22 * vbz)
    roll = np.arctan2(r21, r22)
    m20 = -r20
    sin_pitch = np.where(m20 < 1.0, m20, 1.0)
    pitch = np.arcsin(np.where(sin_pitch > -1.0, sin_pitch, -1.0))
    yaw = np.arctan2(r10, r00)
    sr, cr = np.sin(roll), np.cos(roll)
    cp = np.cos(pitch)
    tp = np.tan(pitch)
    roll_rate = p + sr * tp * q + cr * tp * r
    pitch_rate = cr * q - sr * r
    yaw_rate = (sr * q + cr * r) / cp
    for v in (*velocity, roll_rate, pitch_rate, yaw_rate):
        bad |= ~np.isfinite(v)
    fields: Any = ((x, y, z), velocity, (roll, pitch, yaw), (roll_rate, pitch_rate, yaw_rate),
              (p, q, r), (r02, r12, r22), (r00, r01, r02, r10, r11, r12, r20, r21, r22))
    return Measurement(*fields), bad
