"""The plant's lead outputs of a step (``engine._Lead``) as numba kernels: the same floats as
the numpy path, bit for bit.

Imported only through ``quad_batch.kernels`` (it imports numba at the top).  Each kernel is one
loop over the cases on plain float64 scalars, in the numpy path's order of operations
(``a + b + c`` is ``(a + b) + c``, nothing re-associated), without fastmath or parallel
(``quad_kernels.jit``):

* ``measure``: ``quad_batch.measurement.measure`` of a (13, B) odometry row into the rows of
  one (``M_ROWS``, B) array (``M_VELOCITY`` .. ``M_ROTATION``: velocity, Euler angles, Euler
  rates, the nine rotation entries) and the (B,) bad mask.  The position and body rates are
  the row's own rows and the thrust axis the rotation's third column, as in the numpy path
  (``measurement`` builds the ``Measurement`` of them).
* ``truth_velocity``: ``BatchPlant.odometry`` of the plant's (13, B) state, fused with the
  part of ``measure`` of that row the engine reads when the sensor is not the identity: the
  world velocity and the bad mask (the same verdict: the Euler rates' finiteness is settled
  without the angles while the body rates are below ``RATE_BOUND``).  The rotation is made
  once (the numpy path passes the odometry's rotation to ``measure``: the same nine
  expressions of the same quaternion).
* ``noisy``: ``sensors.BatchNoisy.corrupt`` with the step's 12 normals read from the per-case
  (B, BLOCK, 12) draw buffer (each case's block contiguous, as ``standard_normal`` fills it).
* ``translation_from``: ``sensors._translation_from``.

Helpers restated here (numba keys the cache on this file's contents only, so a kernel calls
nothing from another file): ``_rotation`` is ``plant.rotation`` / ``rotation_matrix`` /
the rotation inside ``measurement.measure`` (the same expressions).  The quaternion norm
tolerance is an argument (``QUATERNION_NORM_TOLERANCE`` of ``quad_common.measurement``), not
a constant frozen into the cache.

The numpy ``np.where`` s are restated with the same comparisons, so NaN and -0.0 go the same
way: ``sin_pitch = m20 if m20 < 1.0 else 1.0`` (a NaN gives 1.0) then ``... if sin_pitch >
-1.0 else -1.0``; ``corrupt`` turns the attitude only if ``angle > 0.0`` (a NaN angle keeps
the quaternion).  ``error_model='numpy'``: a division by zero gives inf / NaN as numpy does.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from quad_common.measurement import QUATERNION_NORM_TOLERANCE, Measurement

from . import layout
from .jit import jit as _jit

#: rows of ``measure`` 's output: world velocity (3), roll, pitch, yaw, their rates, the
#: rotation row-major (9)
M_VELOCITY, M_EULER, M_EULER_RATES, M_ROTATION = 0, 3, 6, 9
M_ROWS = 18

#: Body rates below this in magnitude give finite Euler rates on a row that passed its own
#: checks (finite, quaternion norm within 1e-6 of 1): then every rotation entry is at most
#: about 3, the clamped pitch at most the double nearest pi/2, so |tan(pitch)| and
#: 1 / cos(pitch) at most about 1.7e16, and each rate at most about 1e297.
RATE_BOUND = 1e280


@_jit(inline='always')
def _rotation(qw, qx, qy, qz):
    """``rotation_from_quaternion_wxyz``: the nine entries, row-major."""
    xx, yy, zz = qx * qx, qy * qy, qz * qz
    xy, xz, yz = qx * qy, qx * qz, qy * qz
    wx, wy, wz = qw * qx, qw * qy, qw * qz
    return (1.0 - 2.0 * (yy + zz), 2.0 * (xy - wz), 2.0 * (xz + wy),
            2.0 * (xy + wz), 1.0 - 2.0 * (xx + zz), 2.0 * (yz - wx),
            2.0 * (xz - wy), 2.0 * (yz + wx), 1.0 - 2.0 * (xx + yy))


@_jit(inline='always')
def _odometry_case(state, row, i):
    """``BatchPlant.odometry`` of case ``i`` of ``state`` into ``row``; its rotation."""
    qw, qx, qy, qz = state[6, i], state[7, i], state[8, i], state[9, i]
    rot = _rotation(qw, qx, qy, qz)
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rot
    vx, vy, vz = state[3, i], state[4, i], state[5, i]
    row[0, i], row[1, i], row[2, i] = state[0, i], state[1, i], state[2, i]
    row[3, i], row[4, i], row[5, i], row[6, i] = qx, qy, qz, qw
    row[7, i] = r00 * vx + r10 * vy + r20 * vz
    row[8, i] = r01 * vx + r11 * vy + r21 * vz
    row[9, i] = r02 * vx + r12 * vy + r22 * vz
    row[10, i], row[11, i], row[12, i] = state[10, i], state[11, i], state[12, i]
    return rot


@_jit(inline='always')
def _checked(row, i, rot, tol):
    """The row's own checks (every field finite, unit quaternion) and its world velocity:
    (bad so far, vx, vy, vz)."""
    b = False
    for j in range(13):
        if not math.isfinite(row[j, i]):
            b = True
    qx, qy, qz, qw = row[3, i], row[4, i], row[5, i], row[6, i]
    norm = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    if abs(norm - 1.0) > tol:
        b = True
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rot
    vbx, vby, vbz = row[7, i], row[8, i], row[9, i]
    v0 = r00 * vbx + r01 * vby + r02 * vbz
    v1 = r10 * vbx + r11 * vby + r12 * vbz
    v2 = r20 * vbx + r21 * vby + r22 * vbz
    if not (math.isfinite(v0) and math.isfinite(v1) and math.isfinite(v2)):
        b = True
    return b, v0, v1, v2


@_jit(inline='always')
def _angles_rates(rot, p, q, r):
    """Roll, pitch, yaw and their rates from the rotation and the body rates."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rot
    roll = math.atan2(r21, r22)
    m20 = -r20
    sin_pitch = m20 if m20 < 1.0 else 1.0
    pitch = math.asin(sin_pitch if sin_pitch > -1.0 else -1.0)
    yaw = math.atan2(r10, r00)
    sr, cr = math.sin(roll), math.cos(roll)
    cp = math.cos(pitch)
    tp = math.tan(pitch)
    roll_rate = p + sr * tp * q + cr * tp * r
    pitch_rate = cr * q - sr * r
    yaw_rate = (sr * q + cr * r) / cp
    return roll, pitch, yaw, roll_rate, pitch_rate, yaw_rate


@_jit(inline='always')
def _measure_case(row, i, rot, out, bad, tol):
    """``measurement.measure`` of case ``i`` of ``row`` with its rotation ``rot``."""
    b, v0, v1, v2 = _checked(row, i, rot, tol)
    roll, pitch, yaw, roll_rate, pitch_rate, yaw_rate = _angles_rates(
        rot, row[10, i], row[11, i], row[12, i])
    if not (math.isfinite(roll_rate) and math.isfinite(pitch_rate)
            and math.isfinite(yaw_rate)):
        b = True
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rot
    out[0, i], out[1, i], out[2, i] = v0, v1, v2
    out[3, i], out[4, i], out[5, i] = roll, pitch, yaw
    out[6, i], out[7, i], out[8, i] = roll_rate, pitch_rate, yaw_rate
    out[9, i], out[10, i], out[11, i] = r00, r01, r02
    out[12, i], out[13, i], out[14, i] = r10, r11, r12
    out[15, i], out[16, i], out[17, i] = r20, r21, r22
    bad[i] = b


@_jit()
def measure(row, out, bad, tol):
    """``measurement.measure(row)``: ``out`` (M_ROWS, B) and ``bad`` (B,) written."""
    for i in range(row.shape[1]):
        rot = _rotation(row[6, i], row[3, i], row[4, i], row[5, i])
        _measure_case(row, i, rot, out, bad, tol)


@_jit()
def truth_velocity(state, row, velocity, bad, tol, rate_bound):
    """``BatchPlant.odometry`` of ``state`` into ``row`` (13, B), and the world velocity
    (3, B) and bad mask of ``measure`` of that row, without the Euler angles and rates: their
    finiteness (part of the bad verdict) is settled without them when the row is bad already
    or its body rates are below ``rate_bound`` in magnitude (``RATE_BOUND``: then they are
    finite), else they are computed as ``measure`` computes them."""
    for i in range(state.shape[1]):
        rot = _odometry_case(state, row, i)
        b, v0, v1, v2 = _checked(row, i, rot, tol)
        p, q, r = row[10, i], row[11, i], row[12, i]
        if not b and not (abs(p) < rate_bound and abs(q) < rate_bound
                          and abs(r) < rate_bound):
            _, _, _, roll_rate, pitch_rate, yaw_rate = _angles_rates(rot, p, q, r)
            if not (math.isfinite(roll_rate) and math.isfinite(pitch_rate)
                    and math.isfinite(yaw_rate)):
                b = True
        velocity[0, i], velocity[1, i], velocity[2, i] = v0, v1, v2
        bad[i] = b


@_jit()
def noisy(truth_row, draws, step, sigmas, biases, out):
    """``BatchNoisy.corrupt(truth_row, n)`` into ``out`` (13, B), the normals ``n[j]`` of case
    ``i`` being ``draws[i, step, j]``."""
    for i in range(truth_row.shape[1]):
        n = draws[i, step]
        sp, sv, sa, sr = sigmas[0, i], sigmas[1, i], sigmas[2, i], sigmas[3, i]
        qx, qy, qz, qw = truth_row[3, i], truth_row[4, i], truth_row[5, i], truth_row[6, i]
        tx = biases[6, i] + sa * n[6]
        ty = biases[7, i] + sa * n[7]
        tz = biases[8, i] + sa * n[8]
        angle = math.sqrt(tx * tx + ty * ty + tz * tz)
        if angle > 0.0:
            half = 0.5 * angle
            s = math.sin(half) / angle
            dw, dx, dy, dz = math.cos(half), s * tx, s * ty, s * tz
            mw = qw * dw - qx * dx - qy * dy - qz * dz
            mx = qw * dx + qx * dw + qy * dz - qz * dy
            my = qw * dy - qx * dz + qy * dw + qz * dx
            mz = qw * dz + qx * dy - qy * dx + qz * dw
            norm = math.sqrt(mw * mw + mx * mx + my * my + mz * mz)
            out[6, i] = mw / norm
            out[3, i] = mx / norm
            out[4, i] = my / norm
            out[5, i] = mz / norm
        else:
            out[6, i], out[3, i], out[4, i], out[5, i] = qw, qx, qy, qz
        out[0, i] = truth_row[0, i] + biases[0, i] + sp * n[0]
        out[1, i] = truth_row[1, i] + biases[1, i] + sp * n[1]
        out[2, i] = truth_row[2, i] + biases[2, i] + sp * n[2]
        out[7, i] = truth_row[7, i] + biases[3, i] + sv * n[3]
        out[8, i] = truth_row[8, i] + biases[4, i] + sv * n[4]
        out[9, i] = truth_row[9, i] + biases[5, i] + sv * n[5]
        out[10, i] = truth_row[10, i] + biases[9, i] + sr * n[9]
        out[11, i] = truth_row[11, i] + biases[10, i] + sr * n[10]
        out[12, i] = truth_row[12, i] + biases[11, i] + sr * n[11]


@_jit()
def translation_from(late, now, out):
    """``sensors._translation_from(late, now)`` into ``out`` (13, B)."""
    for i in range(now.shape[1]):
        a00, a01, a02, a10, a11, a12, a20, a21, a22 = _rotation(
            late[6, i], late[3, i], late[4, i], late[5, i])
        c00, c01, c02, c10, c11, c12, c20, c21, c22 = _rotation(
            now[6, i], now[3, i], now[4, i], now[5, i])
        bx, by, bz = late[7, i], late[8, i], late[9, i]
        wx = a00 * bx + a01 * by + a02 * bz
        wy = a10 * bx + a11 * by + a12 * bz
        wz = a20 * bx + a21 * by + a22 * bz
        out[0, i], out[1, i], out[2, i] = late[0, i], late[1, i], late[2, i]
        for j in range(3, 7):
            out[j, i] = now[j, i]
        out[7, i] = c00 * wx + c10 * wy + c20 * wz
        out[8, i] = c01 * wx + c11 * wy + c21 * wz
        out[9, i] = c02 * wx + c12 * wy + c22 * wz
        for j in range(10, 13):
            out[j, i] = now[j, i]


class Motion(NamedTuple):
    """The position and world velocity of a ``Measurement`` (its first two fields): what the
    engine reads of the truth's measurement when the sensor is not the identity (the wind's
    inputs)."""

    position: tuple[np.ndarray, np.ndarray, np.ndarray]
    velocity: tuple[np.ndarray, np.ndarray, np.ndarray]


def measurement(row: np.ndarray, out: np.ndarray) -> Measurement:
    """The ``Measurement`` of ``row`` (13, B) from ``measure`` 's output ``out`` (M_ROWS, B):
    (B,) views, the position and body rates the row's rows, the thrust axis the rotation's
    third column (as ``measurement.measure`` builds it)."""
    rot = tuple(out[M_ROTATION:M_ROTATION + 9])
    return Measurement((row[0], row[1], row[2]), (out[0], out[1], out[2]),
                       (out[3], out[4], out[5]), (out[6], out[7], out[8]),
                       (row[10], row[11], row[12]), (rot[2], rot[5], rot[8]), rot)


def measure_row(row: np.ndarray) -> tuple[Measurement, np.ndarray]:
    """``measurement.measure(row)`` by the kernel (fresh output arrays)."""
    n = row.shape[1]
    out, bad = layout.rows(M_ROWS, n), np.empty(n, dtype=np.bool_)
    measure(row, out, bad, QUATERNION_NORM_TOLERANCE)
    return measurement(row, out), bad


def truth_motion(state: np.ndarray, row: np.ndarray) -> tuple[Motion, np.ndarray]:
    """``BatchPlant.odometry(row)`` of ``state`` by the kernel, the position and world
    velocity of ``measurement.measure`` of it and its bad mask (the same verdict), without
    the Euler angles and rates (``truth_velocity``)."""
    n = row.shape[1]
    velocity, bad = layout.rows(3, n), np.empty(n, dtype=np.bool_)
    truth_velocity(state, row, velocity, bad, QUATERNION_NORM_TOLERANCE, RATE_BOUND)
    return Motion((row[0], row[1], row[2]), (velocity[0], velocity[1], velocity[2])), bad

