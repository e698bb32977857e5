"""The paper's equations that several control laws share (Lv, Yang, Chai 2019, section 4)."""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from quad_common.finite import clamp


def integral_error_model(dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Integral error model of eq 17 with B = b B0: state [e, e', integral e]."""
    a = np.array([[1.0, dt, 0.0], [0.0, 1.0, 0.0], [dt, 0.0, 1.0]])
    return a, np.array([[0.0], [dt], [0.0]])


def double_integrator_model(dt: float) -> tuple[np.ndarray, np.ndarray]:
    """One angle of eq 29: state [angle, rate], input the virtual angular acceleration."""
    return np.array([[1.0, dt], [0.0, 1.0]]), np.array([[0.0], [dt]])


def clip_unit(v: float) -> float:
    """``v`` clamped to [-1, 1] (the argument of an ``asin``)."""
    return clamp(v, -1.0, 1.0)


def reference_angles(ux: float, uy: float, yaw: float, max_tilt: float) -> tuple[float, float]:
    """Eq 25 with its typo fixed; arguments clipped to [-1, 1], tilt to ``max_tilt``."""
    s, c = math.sin(yaw), math.cos(yaw)
    roll = math.asin(clip_unit(ux * s - uy * c))
    pitch = math.asin(clip_unit((ux * c + uy * s) / math.cos(roll)))
    return clamp(roll, -max_tilt, max_tilt), clamp(pitch, -max_tilt, max_tilt)


def torques_from_virtual(v: Sequence[float], rates: Sequence[float], ix: float, iy: float,
                         iz: float) -> tuple[float, float, float]:
    """Invert eq 27: U2..U4 that give the virtual inputs V2..V4 at the Euler rates."""
    dphi, dtheta, dpsi = rates
    return (ix * v[0] - (iy - iz) * dtheta * dpsi,
            iy * v[1] - (iz - ix) * dphi * dpsi,
            iz * v[2] - (ix - iy) * dphi * dtheta)


def virtual_from_torques(torques: Sequence[float], rates: Sequence[float], ix: float,
                         iy: float, iz: float) -> tuple[float, float, float]:
    """Eq 27: the virtual inputs V2..V4 that the torques U2..U4 give at the Euler rates.

    ``V2 = (Iy - Iz)/Ix theta' psi' + U2/Ix``, ``V3 = (Iz - Ix)/Iy phi' psi' + U3/Iy``,
    ``V4 = (Ix - Iy)/Iz phi' theta' + U4/Iz``; the inverse of ``torques_from_virtual``.  Laws
    that compute torques directly (SE(3), INDI) report their command in these coordinates,
    which is what the attitude observers are fed (SPEC section 7).
    """
    dphi, dtheta, dpsi = rates
    return (((iy - iz) * dtheta * dpsi + torques[0]) / ix,
            ((iz - ix) * dphi * dpsi + torques[1]) / iy,
            ((ix - iy) * dphi * dtheta + torques[2]) / iz)
