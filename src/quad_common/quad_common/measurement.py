"""What a controller or the wind model reads from one odometry row, computed one way only.

The nodes and the no-ROS loop both call ``measure(row)`` on the same 13 floats (the
Odometry fields, ``samples.OdometryRow``), so they see bit-identical inputs.
"""
from __future__ import annotations

import math
from typing import Any, Callable, NamedTuple, Sequence

from .finite import first_non_finite
from .layouts import MessageError
from .rotations import rotation_from_quaternion_wxyz
from .topics import ODOMETRY_TYPE

#: A published quaternion must have unit norm within this (double precision after RK4 and
#: renormalisation is ~1e-16; anything past 1e-6 is a broken publisher, not round-off).
QUATERNION_NORM_TOLERANCE = 1e-6


class Measurement(NamedTuple):
    """Vehicle state as the controllers use it (world position/velocity, ZYX Euler angles).

    A NamedTuple (immutable, made once per odometry message and step)."""

    position: tuple[float, float, float]
    velocity: tuple[float, float, float]        # world frame
    euler: tuple[float, float, float]           # roll, pitch, yaw (R = Rz Ry Rx)
    euler_rates: tuple[float, float, float]     # exact d(euler)/dt from the body rates
    body_rates: tuple[float, float, float]
    thrust_axis: tuple[float, float, float]     # third column of R: (ux, uy, uz) of eq 1
    #: body-to-world rotation R, row-major (r00, r01, r02, r10, ..., r22)
    rotation: tuple[float, ...] = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)


def measure(row: Sequence[float]) -> Measurement:
    """Convert an odometry row; raise MessageError for non-finite or non-unit input."""
    if len(row) != 13:
        raise MessageError(f'odometry row has {len(row)} values, expected 13')
    bad = first_non_finite(row)
    if bad is not None:
        raise MessageError(f'odometry has a non-finite value ({bad})')
    x, y, z, qx, qy, qz, qw, vbx, vby, vbz, p, q, r = row
    norm = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    if abs(norm - 1.0) > QUATERNION_NORM_TOLERANCE:
        raise MessageError(f'odometry quaternion is not unit (norm {norm:.9g})')
    rotation = rotation_from_quaternion_wxyz(qw, qx, qy, qz)
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rotation
    velocity = (r00 * vbx + r01 * vby + r02 * vbz,
                r10 * vbx + r11 * vby + r12 * vbz,
                r20 * vbx + r21 * vby + r22 * vbz)
    roll = math.atan2(r21, r22)
    pitch = math.asin(max(-1.0, min(1.0, -r20)))
    yaw = math.atan2(r10, r00)
    sr, cr = math.sin(roll), math.cos(roll)
    cp = math.cos(pitch)
    tp = math.tan(pitch)
    # ZYX kinematics: Theta' = W(roll, pitch) eta
    roll_rate = p + sr * tp * q + cr * tp * r
    pitch_rate = cr * q - sr * r
    yaw_rate = (sr * q + cr * r) / cp
    # finite inputs of absurd size (or rates at gimbal lock) can overflow what is derived
    bad = first_non_finite((*velocity, roll_rate, pitch_rate, yaw_rate))
    if bad is not None:
        raise MessageError(f'odometry velocity or rates too large: derived value {bad}')
    return Measurement((x, y, z), velocity, (roll, pitch, yaw), (roll_rate, pitch_rate, yaw_rate),
                       (p, q, r), (r02, r12, r22), rotation)


def input_view(msg_type: str) -> Callable[[Any], Any] | None:
    """How a lockstep core sees an input of ``msg_type``: odometry as a ``Measurement``
    (validated by ``measure``), everything else as its named step type (None: as is)."""
    return measure if msg_type == ODOMETRY_TYPE else None
