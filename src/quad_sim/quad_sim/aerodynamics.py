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


def rotor_wind_effect_reference(rho_area2: float, k_drag: float, mu: float, arm: float,
                                air_body: Sequence[float], rates: Sequence[float],
                                thrusts: Sequence[float], w_sq: Sequence[float]
                                ) -> tuple[float, float, float, float]:
    """``rotor_wind_effect`` in its plain form, one loop over the rotors (the same floats:
    ``tests`` check it bit for bit); the hot path keeps the unrolled one (docs/hot_path.md)."""
    ax, ay, az = air_body
    p, q, r = rates
    lp, lq, lr = arm * p, arm * q, arm * r
    # a_i - air_body = -(eta x r_i) for rotors +x, -y, -x, +y (ROTOR_DIRECTIONS)
    offsets = ((0.0, -lr, lq), (-lr, 0.0, lp), (0.0, lr, -lq), (lr, 0.0, -lp))
    fw, mw = [], []
    for (ox, oy, oz), ft, s in zip(offsets, thrusts, w_sq):
        a_x, a_y = ax + ox, ay + oy
        vd = math.sqrt(ft / rho_area2) if ft > 0.0 else 0.0
        axial = az + oz + vd
        vhat_sq = axial * axial + a_x * a_x + a_y * a_y
        fw.append(rho_area2 * vd * (math.sqrt(vhat_sq) - vd))
        mw.append(k_drag * vhat_sq - mu * s)
    return (fw[0] + fw[1] + fw[2] + fw[3], arm * (fw[3] - fw[1]), arm * (fw[2] - fw[0]),
            -mw[0] + mw[1] - mw[2] + mw[3])


def rotor_drag(k_d: float, arm: float, air_body: Sequence[float], rates: Sequence[float],
               speeds: Sequence[float]) -> tuple[float, float, float]:
    """Rotor drag (H-force) of the four rotors: body force (x, y) and its yaw moment.

    SPEC.md section 11: for rotor i at r_i with speed w_i, ``F_i = -k_d w_i P a_i`` with
    ``P = diag(1, 1, 0)`` and ``a_i = R^T (v - v_wind) + eta x r_i`` the velocity of the rotor
    hub relative to the air in base_link (the form of RotorPy, Folk et al. 2023, and of the
    blade-drag model of Faessler, Franchi, Scaramuzza, RA-L 2018).  ``air_body`` is
    R^T (v_wind - v), the air relative to the vehicle (the sign used by
    ``rotor_wind_effect``), so ``a_i = -air_body + eta x r_i``.

    The force acts at the rotor, adding ``r_i x F_i``.  With every rotor in the body x-y
    plane (SPEC section 2) and F_i in that plane, ``r_i x F_i`` has only a z component,
    ``x_i F_iy - y_i F_ix``: the H-forces yaw the body (and damp a yaw rate:
    ``-k_d l^2 (w1 + w2 + w3 + w4) r`` in still air) but do not roll or pitch it.
    Returns ``(F_x, F_y, M_z)``, summed over the rotors (N, N, N m).
    """
    ax, ay = air_body[0], air_body[1]
    r = rates[2]
    lr = arm * r
    w1, w2, w3, w4 = speeds
    # in-plane part of eta x r_i for r_i = l (+x, -y, -x, +y):
    #   (0, l r), (l r, 0), (0, -l r), (-l r, 0)
    # rotor 1 (+x): a = (-ax, -ay + l r)    rotor 2 (-y): a = (-ax + l r, -ay)
    # rotor 3 (-x): a = (-ax, -ay - l r)    rotor 4 (+y): a = (-ax - l r, -ay)
    f1x, f1y = k_d * w1 * ax, -k_d * w1 * (lr - ay)
    f2x, f2y = -k_d * w2 * (lr - ax), k_d * w2 * ay
    f3x, f3y = k_d * w3 * ax, k_d * w3 * (lr + ay)
    f4x, f4y = k_d * w4 * (lr + ax), k_d * w4 * ay
    # M_z = sum_i x_i F_iy - y_i F_ix with (x_i, y_i) = (l, 0), (0, -l), (-l, 0), (0, l)
    mz = arm * (f1y + f2x - f3y - f4x)
    return f1x + f2x + f3x + f4x, f1y + f2y + f3y + f4y, mz


def parasitic_drag(coefficients: Sequence[float], air_body: Sequence[float]
                   ) -> tuple[float, float, float]:
    """Body parasitic drag at the centre of mass, base_link (N).

    SPEC.md section 11: ``F = -diag(c_dx, c_dy, c_dz) |a| a`` with ``a = R^T (v - v_wind)``,
    the quadratic drag of the frame (RotorPy's ``c_D`` terms, Folk et al. 2023).  With
    ``air_body = -a`` this is ``diag(c) |air| air``.
    """
    ax, ay, az = air_body
    speed = math.sqrt(ax * ax + ay * ay + az * az)
    cx, cy, cz = coefficients
    return cx * speed * ax, cy * speed * ay, cz * speed * az
