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
    # The four rotors are written out (no loop, no temporaries): the same operations in the
    # same order as one loop over i of
    #   vd = sqrt(fT_i / (2 rho A)) (0 if fT_i <= 0), axial = a_z + vd,
    #   Vhat^2 = axial^2 + a_x^2 + a_y^2, fw_i = 2 rho A vd (Vhat - vd), Mw_i = k Vhat^2 - mu w_i^2
    # fr - fT = 2 rho A Vd (Vhat - Vd) since fT = 2 rho A Vd^2: exactly 0.0 in still air
    # (sqrt(vd * vd) == vd in IEEE arithmetic) and no cancellation against fT.
    sqrt = math.sqrt
    ft0, ft1, ft2, ft3 = thrusts
    s0, s1, s2, s3 = w_sq
    ax2, ay2 = ax * ax, ay * ay
    # rotor 1 (+x): a = (ax, ay - l r, az + l q)
    ry = ay - lr
    vd = sqrt(ft0 / rho_area2) if ft0 > 0.0 else 0.0
    axial = az + lq + vd
    vhat_sq = axial * axial + ax2 + ry * ry
    fw0 = rho_area2 * vd * (sqrt(vhat_sq) - vd)
    mw0 = k_drag * vhat_sq - mu * s0
    # rotor 2 (-y): a = (ax - l r, ay, az + l p)
    rx = ax - lr
    vd = sqrt(ft1 / rho_area2) if ft1 > 0.0 else 0.0
    axial = az + lp + vd
    vhat_sq = axial * axial + rx * rx + ay2
    fw1 = rho_area2 * vd * (sqrt(vhat_sq) - vd)
    mw1 = k_drag * vhat_sq - mu * s1
    # rotor 3 (-x): a = (ax, ay + l r, az - l q)
    ry = ay + lr
    vd = sqrt(ft2 / rho_area2) if ft2 > 0.0 else 0.0
    axial = az - lq + vd
    vhat_sq = axial * axial + ax2 + ry * ry
    fw2 = rho_area2 * vd * (sqrt(vhat_sq) - vd)
    mw2 = k_drag * vhat_sq - mu * s2
    # rotor 4 (+y): a = (ax + l r, ay, az - l p)
    rx = ax + lr
    vd = sqrt(ft3 / rho_area2) if ft3 > 0.0 else 0.0
    axial = az - lp + vd
    vhat_sq = axial * axial + rx * rx + ay2
    fw3 = rho_area2 * vd * (sqrt(vhat_sq) - vd)
    mw3 = k_drag * vhat_sq - mu * s3
    return (fw0 + fw1 + fw2 + fw3,
            arm * (fw3 - fw1),
            arm * (fw2 - fw0),
            -mw0 + mw1 - mw2 + mw3)
