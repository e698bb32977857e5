"""Rotor-level wind effect, eq 2-3 of Lv, Yang, Chai (2019) as restated in SPEC.md section 3.

For each rotor the air velocity relative to its hub (body frame) is split into the axial part
along +z_b (positive when air flows up through the disk) and the in-plane part; with the
rotor's own induced velocity ``Vd = sqrt(fT / (2 rho A))`` (momentum theory) the total induced
speed is ``Vhat = sqrt((Vax + Vd)^2 + Vlat^2)`` (eq 3), the rotor force ``fr = 2 rho A Vhat Vd``
(eq 2) and the wind part ``fw = fr - fT``.  The wind torque per rotor is
``Mw = k_drag Vhat^2 - mu w^2``.  Plain floats: this runs four times per RK4 step.
"""
from __future__ import annotations

import math
from typing import Sequence

#: Rotor hub positions in base_link divided by the arm length: +x, -y, -x, +y (SPEC section 2).
ROTOR_DIRECTIONS = ((1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (-1.0, 0.0, 0.0), (0.0, 1.0, 0.0))


def rotor_wind_effect(rho_area2: float, k_drag: float, mu: float, arm: float,
                      air_body: Sequence[float], rates: Sequence[float],
                      thrusts: Sequence[float], w_sq: Sequence[float]
                      ) -> tuple[float, float, float, float]:
    """Wind thrust sum and wind torques of the four rotors.

    ``rho_area2`` is 2 rho A; ``air_body`` = R^T (v_wind - v) in base_link; ``rates`` the body
    rates [p, q, r]; ``thrusts`` fT_i = lambda w_i^2; ``w_sq`` the squared rotor speeds.
    Returns ``(sum fw_i, tau_wx, tau_wy, tau_wz)`` with SPEC section 3 step 7's torques.
    """
    ax, ay, az = air_body
    p, q, r = rates
    lp, lq, lr = arm * p, arm * q, arm * r
    # a_i = air_body - eta x r_i, with eta x r_i for r_i = +x, -y, -x, +y (times arm length):
    #   +x: (0, l r, -l q)   -y: (l r, 0, -l p)   -x: (0, -l r, l q)   +y: (-l r, 0, l p)
    rel = ((ax, ay - lr, az + lq),
           (ax - lr, ay, az + lp),
           (ax, ay + lr, az - lq),
           (ax + lr, ay, az - lp))
    fw = [0.0, 0.0, 0.0, 0.0]
    mw = [0.0, 0.0, 0.0, 0.0]
    for i in range(4):
        rx, ry, rz = rel[i]
        ft = thrusts[i]
        vd = math.sqrt(ft / rho_area2) if ft > 0.0 else 0.0
        axial = rz + vd
        vhat_sq = axial * axial + rx * rx + ry * ry
        # fr - fT = 2 rho A Vd (Vhat - Vd) since fT = 2 rho A Vd^2: exactly 0.0 in still air
        # (sqrt(vd * vd) == vd in IEEE arithmetic) and no cancellation against fT.
        fw[i] = rho_area2 * vd * (math.sqrt(vhat_sq) - vd)
        mw[i] = k_drag * vhat_sq - mu * w_sq[i]
    return (fw[0] + fw[1] + fw[2] + fw[3],
            arm * (fw[3] - fw[1]),
            arm * (fw[2] - fw[0]),
            -mw[0] + mw[1] - mw[2] + mw[3])
