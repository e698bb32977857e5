"""Mixer of eq 7 (Lv, Yang, Chai 2019) and its inverse with rotor-speed clamping.

``[U1, U2, U3, U4] = M [w1^2, w2^2, w3^2, w4^2]`` with
``M = [[l, l, l, l], [0, -l L, 0, l L], [-l L, 0, l L, 0], [-mu, mu, -mu, mu]]``
(l = lambda, L = arm length).  Rotors 1..4 sit at +x, -y, -x, +y ("+" frame, SPEC section 2).
"""
from __future__ import annotations

from typing import Sequence

from quad_common.finite import clamp


def forward(lam: float, mu: float, arm: float,
            w_sq: Sequence[float]) -> tuple[float, float, float, float]:
    """U = M w^2."""
    s1, s2, s3, s4 = w_sq
    return (lam * (s1 + s2 + s3 + s4),
            lam * arm * (s4 - s2),
            lam * arm * (s3 - s1),
            mu * (-s1 + s2 - s3 + s4))


def inverse(lam: float, mu: float, arm: float, w_max_sq: float,
            u: Sequence[float]) -> tuple[tuple[float, float, float, float], bool]:
    """w^2 = M^-1 U, each clamped to [0, w_max^2]; returns (w^2, saturated)."""
    total = u[0] / lam          # s1 + s2 + s3 + s4
    roll = u[1] / (lam * arm)   # s4 - s2
    pitch = u[2] / (lam * arm)  # s3 - s1
    yaw = u[3] / mu             # -s1 + s2 - s3 + s4
    odd = 0.5 * (total - yaw)   # s1 + s3
    even = 0.5 * (total + yaw)  # s2 + s4
    raw = (0.5 * (odd - pitch), 0.5 * (even - roll), 0.5 * (odd + pitch), 0.5 * (even + roll))
    out = tuple(clamp(s, 0.0, w_max_sq) for s in raw)
    return out, out != raw  # type: ignore[return-value]
