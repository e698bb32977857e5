"""Mixer of eq 7 (Lv, Yang, Chai 2019) and its inverse with rotor-speed clamping.

``[U1, U2, U3, U4] = M [w1^2, w2^2, w3^2, w4^2]`` with
``M = [[l, l, l, l], [0, -l L, 0, l L], [-l L, 0, l L, 0], [-mu, mu, -mu, mu]]``
(l = lambda, L = arm length).  Rotors 1..4 sit at +x, -y, -x, +y ("+" frame, SPEC section 2).
"""
from __future__ import annotations

from typing import Sequence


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
    # min(max(s, 0), w_max^2) as conditionals (the same result, NaN and -0.0 included,
    # without two builtin calls each): max(s, 0) is 0 if 0 > s else s, min(t, m) m if m < t
    s1, s2, s3, s4 = raw
    s1 = 0.0 if 0.0 > s1 else s1
    s2 = 0.0 if 0.0 > s2 else s2
    s3 = 0.0 if 0.0 > s3 else s3
    s4 = 0.0 if 0.0 > s4 else s4
    out = (w_max_sq if w_max_sq < s1 else s1, w_max_sq if w_max_sq < s2 else s2,
           w_max_sq if w_max_sq < s3 else s3, w_max_sq if w_max_sq < s4 else s4)
    return out, out != raw
