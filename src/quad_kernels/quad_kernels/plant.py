"""``BatchPlant.step`` as one fused numba kernel: the same floats, bit for bit.

Imported only through ``quad_batch.kernels`` (it imports numba at the top): ``BatchPlant``
calls ``step`` here when ``kernels.kernels_enabled()``, and its numpy path otherwise.

``plant_step`` is one loop over the cases.  Inside it, the scalar plant's arithmetic
(``quad_sim.plant._dynamics``, ``aerodynamics.rotor_wind_effect`` / ``rotor_drag`` /
``parasitic_drag``, ``mixer``, ``Plant._motor_speeds`` / ``motor_response``, ``rk4_stage`` /
``rk4_sum``, the quaternion renormalisation) is written out on plain float64 scalars in the
same order of operations (``a + b + c`` is ``(a + b) + c``, nothing re-associated).  It was
the probe of docs/numba_probe.md (``benchmarks/numba_plant.py``), moved here unchanged.

* **No** ``fastmath`` and **no** ``parallel``: LLVM gets no ``contract`` / ``reassoc`` flags,
  so no FMA and no re-ordering (the probe found 0 FMA instructions in the machine code).
  ``src/quad_kernels/test/test_jit_options.py`` checks the options.
* ``_rhs`` is inlined at numba's IR level (``inline='always'``): as a called function its
  13- and 21-float tuples went through memory (0.50 instead of 0.33 us per case-step).
* ``error_model='numpy'``: a float division by zero gives inf / NaN as in numpy instead of a
  ``ZeroDivisionError``; the divisors are positive constants and the guarded quaternion
  norm, so no float changes.
* Per-case numbers come from the ``BatchPlant`` (``pack``), so every derived constant
  (``lam * arm``, ``2 rho A``, the inertia differences, ``w_max ** 2``, the motor decays
  ``np.exp(-h / tau)``) is the very float the numpy path uses.
* ``cache=True``: numba writes the compiled code next to this file (``__pycache__``), or,
  if that is not writable, to the user's cache directory (``~/.cache/numba``;
  ``NUMBA_CACHE_DIR`` overrides both).  With no writable place at all, the kernels are
  compiled without a cache (5-7 s per process).  numba keys the cache on this file's
  contents only: the kernels call nothing defined in another file (``motor_response`` is
  restated here for that reason), so a change elsewhere cannot leave a stale kernel.

Any change to the plant's arithmetic is made three times (``quad_sim.plant``, the numpy
``BatchPlant``, here), each held to the scalar plant bit for bit by its tests.
"""
from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from .jit import jit as _jit

# columns of the per-case constants (B, NC), one row per case (contiguous for the kernel)
LAM, MU, ARM, LAM_ARM, RHO_AREA2, K_WIND, MASS, GRAVITY = 0, 1, 2, 3, 4, 5, 6, 7
IX, IY, IZ, IY_IZ, IZ_IX, IX_IY, ROTOR_INERTIA, GYRO_ON = 8, 9, 10, 11, 12, 13, 14, 15
DX, DY, DZ, K_RD, CX, CY, CZ = 16, 17, 18, 19, 20, 21, 22
W_MAX, W_MAX_SQ, DECAY_HALF, DECAY_FULL = 23, 24, 25, 26
HORIZONTAL_ON, ROTOR_DRAG_ON, TAU, SLEW = 27, 28, 29, 30
NC = 31


def pack(plant: Any) -> np.ndarray:
    """The (B, NC) constants of a ``quad_batch.plant.BatchPlant``, its own arrays' floats."""
    c = np.zeros((plant.n, NC))
    c[:, LAM], c[:, MU], c[:, ARM], c[:, LAM_ARM] = plant.lam, plant.mu, plant.arm, plant.lam_arm
    c[:, RHO_AREA2], c[:, K_WIND] = plant.rho_area2, plant.k_wind
    c[:, MASS], c[:, GRAVITY] = plant.mass, plant.gravity
    c[:, IX], c[:, IY], c[:, IZ] = plant.ix, plant.iy, plant.iz
    c[:, IY_IZ], c[:, IZ_IX], c[:, IX_IY] = plant.iy_iz, plant.iz_ix, plant.ix_iy
    c[:, ROTOR_INERTIA], c[:, GYRO_ON] = plant.rotor_inertia, plant.gyro_on
    c[:, DX], c[:, DY], c[:, DZ] = plant.drag
    c[:, K_RD] = plant.k_rotor_drag
    c[:, CX], c[:, CY], c[:, CZ] = plant.parasitic
    c[:, W_MAX], c[:, W_MAX_SQ] = plant.w_max, plant.w_max_sq
    c[:, DECAY_HALF], c[:, DECAY_FULL] = plant.decay_half, plant.decay_full
    c[:, HORIZONTAL_ON], c[:, ROTOR_DRAG_ON] = plant.horizontal_on, plant.rotor_drag_on
    c[:, TAU] = [x.motor_time_constant for x in plant.configs]
    c[:, SLEW] = [x.motor_slew_limit for x in plant.configs]
    return c


@_jit()
def motor_response(w0, w_cmd, dt, tau, slew):
    """``quad_sim.plant.motor_response``, line for line."""
    e = w_cmd - w0
    if slew > 0.0:
        boundary = slew * tau
        gap = abs(e)
        if gap > boundary:
            t_ramp = (gap - boundary) / slew
            if t_ramp >= dt:
                return w0 + math.copysign(slew * dt, e)
            if tau <= 0.0:
                return w_cmd
            e = math.copysign(boundary, e)
            dt -= t_ramp
        elif tau <= 0.0:
            return w_cmd
    if tau <= 0.0:
        return w_cmd
    return w_cmd - e * math.exp(-dt / tau)


@_jit()
def _clamp_speed(w, w_max):
    """``min(max(w, 0.0), w_max)`` as Python evaluates it (NaN kept, -0.0 kept)."""
    if 0.0 > w:
        w = 0.0
    if w_max < w:
        w = w_max
    return w


@_jit()
def _rotor_set(c, s1, s2, s3, s4, w1, w2, w3, w4):
    """``Plant._rotor_inputs`` / ``BatchPlant._RotorSet``: from the squared speeds s and the
    speeds w, the tuple (u0..u3, gyro, vd1..4, rv1..4, mus1..4, kw1..4)."""
    lam, mu, lam_arm, rho_area2 = c[LAM], c[MU], c[LAM_ARM], c[RHO_AREA2]
    u0 = lam * (s1 + s2 + s3 + s4)
    u1 = lam_arm * (s4 - s2)
    u2 = lam_arm * (s3 - s1)
    u3 = mu * (-s1 + s2 - s3 + s4)
    gyro = c[ROTOR_INERTIA] * (-w1 + w2 - w3 + w4) if c[GYRO_ON] != 0.0 else 0.0
    ft = lam * s1
    vd1 = math.sqrt(ft / rho_area2) if ft > 0.0 else 0.0
    ft = lam * s2
    vd2 = math.sqrt(ft / rho_area2) if ft > 0.0 else 0.0
    ft = lam * s3
    vd3 = math.sqrt(ft / rho_area2) if ft > 0.0 else 0.0
    ft = lam * s4
    vd4 = math.sqrt(ft / rho_area2) if ft > 0.0 else 0.0
    k = c[K_RD]
    return (u0, u1, u2, u3, gyro,
            vd1, vd2, vd3, vd4,
            rho_area2 * vd1, rho_area2 * vd2, rho_area2 * vd3, rho_area2 * vd4,
            mu * s1, mu * s2, mu * s3, mu * s4,
            k * w1, k * w2, k * w3, k * w4)


@_jit(inline='always')
def _rhs(s, wx, wy, wz, rs, c, rotor_aero):
    """``quad_sim.plant._dynamics``' rhs: (derivative 13-tuple, (fw, twx, twy, twz, fdx, fdy,
    fdz))."""
    vx, vy, vz = s[3], s[4], s[5]
    qw, qx, qy, qz = s[6], s[7], s[8], s[9]
    p, q, r = s[10], s[11], s[12]
    # rotation_from_quaternion_wxyz
    xx, yy, zz = qx * qx, qy * qy, qz * qz
    xy, xz, yz = qx * qy, qx * qz, qy * qz
    wxq, wyq, wzq = qw * qx, qw * qy, qw * qz
    R0, R1, R2 = 1.0 - 2.0 * (yy + zz), 2.0 * (xy - wzq), 2.0 * (xz + wyq)
    R3, R4, R5 = 2.0 * (xy + wzq), 1.0 - 2.0 * (xx + zz), 2.0 * (yz - wxq)
    R6, R7, R8 = 2.0 * (xz - wyq), 2.0 * (yz + wxq), 1.0 - 2.0 * (xx + yy)
    dvx, dvy, dvz = wx - vx, wy - vy, wz - vz
    ax = R0 * dvx + R3 * dvy + R6 * dvz
    ay = R1 * dvx + R4 * dvy + R7 * dvz
    az = R2 * dvx + R5 * dvy + R8 * dvz
    arm = c[ARM]
    u0, u1, u2, u3, gyro = rs[0], rs[1], rs[2], rs[3], rs[4]
    if rotor_aero:
        # aerodynamics.rotor_wind_effect
        k_drag = c[K_WIND]
        lp, lq, lr = arm * p, arm * q, arm * r
        ax2, ay2 = ax * ax, ay * ay
        ry = ay - lr
        vd = rs[5]
        axial = az + lq + vd
        vhat_sq = axial * axial + ax2 + ry * ry
        fw0 = rs[9] * (math.sqrt(vhat_sq) - vd)
        mw0 = k_drag * vhat_sq - rs[13]
        rx = ax - lr
        vd = rs[6]
        axial = az + lp + vd
        vhat_sq = axial * axial + rx * rx + ay2
        fw1 = rs[10] * (math.sqrt(vhat_sq) - vd)
        mw1 = k_drag * vhat_sq - rs[14]
        ry = ay + lr
        vd = rs[7]
        axial = az - lq + vd
        vhat_sq = axial * axial + ax2 + ry * ry
        fw2 = rs[11] * (math.sqrt(vhat_sq) - vd)
        mw2 = k_drag * vhat_sq - rs[15]
        rx = ax + lr
        vd = rs[8]
        axial = az - lp + vd
        vhat_sq = axial * axial + rx * rx + ay2
        fw3 = rs[12] * (math.sqrt(vhat_sq) - vd)
        mw3 = k_drag * vhat_sq - rs[16]
        fw = fw0 + fw1 + fw2 + fw3
        twx = arm * (fw3 - fw1)
        twy = arm * (fw2 - fw0)
        twz = -mw0 + mw1 - mw2 + mw3
    else:
        fw = 0.0
        twx = 0.0
        twy = 0.0
        twz = 0.0
    fdx, fdy, fdz = c[DX] * ax, c[DY] * ay, c[DZ] * az
    if c[HORIZONTAL_ON] != 0.0:
        if c[ROTOR_DRAG_ON] != 0.0:
            # aerodynamics.rotor_drag, k_d w_i precomputed (rs[17:21]) as the scalar's k_d * w_i
            lr = arm * r
            kw1, kw2, kw3, kw4 = rs[17], rs[18], rs[19], rs[20]
            f1x, f1y = kw1 * ax, -kw1 * (lr - ay)
            f2x, f2y = -kw2 * (lr - ax), kw2 * ay
            f3x, f3y = kw3 * ax, kw3 * (lr + ay)
            f4x, f4y = kw4 * (lr + ax), kw4 * ay
            mz = arm * (f1y + f2x - f3y - f4x)
            fdx += f1x + f2x + f3x + f4x
            fdy += f1y + f2y + f3y + f4y
            twz += mz
        # aerodynamics.parasitic_drag
        speed = math.sqrt(ax * ax + ay * ay + az * az)
        fdx += c[CX] * speed * ax
        fdy += c[CY] * speed * ay
        fdz += c[CZ] * speed * az
    f_axial = u0 + fw + fdz
    mass = c[MASS]
    dax = (R0 * fdx + R1 * fdy + R2 * f_axial) / mass
    day = (R3 * fdx + R4 * fdy + R5 * f_axial) / mass
    daz = (R6 * fdx + R7 * fdy + R8 * f_axial) / mass - c[GRAVITY]
    dp = (c[IY_IZ] * q * r + gyro * q + u1 + twx) / c[IX]
    dq = (c[IZ_IX] * p * r - gyro * p + u2 + twy) / c[IY]
    dr = (c[IX_IY] * p * q + u3 + twz) / c[IZ]
    dqw = 0.5 * (-qx * p - qy * q - qz * r)
    dqx = 0.5 * (qw * p + qy * r - qz * q)
    dqy = 0.5 * (qw * q + qz * p - qx * r)
    dqz = 0.5 * (qw * r + qx * q - qy * p)
    return ((vx, vy, vz, dax, day, daz, dqw, dqx, dqy, dqz, dp, dq, dr),
            (fw, twx, twy, twz, fdx, fdy, fdz))


@_jit()
def _stage(s, k, h):
    """``rk4_stage``: s + h k."""
    return (s[0] + h * k[0], s[1] + h * k[1], s[2] + h * k[2], s[3] + h * k[3],
            s[4] + h * k[4], s[5] + h * k[5], s[6] + h * k[6], s[7] + h * k[7],
            s[8] + h * k[8], s[9] + h * k[9], s[10] + h * k[10], s[11] + h * k[11],
            s[12] + h * k[12])


@_jit()
def _sum(s, a, b, c, d, sixth):
    """``rk4_sum``: s + sixth (a + 2 b + 2 c + d), element by element."""
    return (s[0] + sixth * (a[0] + 2.0 * b[0] + 2.0 * c[0] + d[0]),
            s[1] + sixth * (a[1] + 2.0 * b[1] + 2.0 * c[1] + d[1]),
            s[2] + sixth * (a[2] + 2.0 * b[2] + 2.0 * c[2] + d[2]),
            s[3] + sixth * (a[3] + 2.0 * b[3] + 2.0 * c[3] + d[3]),
            s[4] + sixth * (a[4] + 2.0 * b[4] + 2.0 * c[4] + d[4]),
            s[5] + sixth * (a[5] + 2.0 * b[5] + 2.0 * c[5] + d[5]),
            s[6] + sixth * (a[6] + 2.0 * b[6] + 2.0 * c[6] + d[6]),
            s[7] + sixth * (a[7] + 2.0 * b[7] + 2.0 * c[7] + d[7]),
            s[8] + sixth * (a[8] + 2.0 * b[8] + 2.0 * c[8] + d[8]),
            s[9] + sixth * (a[9] + 2.0 * b[9] + 2.0 * c[9] + d[9]),
            s[10] + sixth * (a[10] + 2.0 * b[10] + 2.0 * c[10] + d[10]),
            s[11] + sixth * (a[11] + 2.0 * b[11] + 2.0 * c[11] + d[11]),
            s[12] + sixth * (a[12] + 2.0 * b[12] + 2.0 * c[12] + d[12]))


@_jit()
def plant_step(S, W, U1, U2, U3, U4, wind, wrench, rotors, C, h, motor_dynamics, rotor_aero,
               slew_limit, integrate):
    """``BatchPlant.step`` for every case: S (13, B) and W (4, B) updated in place (when
    ``integrate``), wrench (6, B) and rotors (5, B) written; U1..U4 the (B,) controls (the
    rows of ``ControlInput``), wind (3, B); C the (B, NC) constants of ``pack``."""
    n = S.shape[1]
    half = 0.5 * h
    sixth = h / 6.0
    for i in range(n):
        c = C[i]
        # mixer.inverse, clamped as quad_common.finite.clamp / BatchPlant._inverse
        lam, lam_arm, mu, w_max_sq = c[LAM], c[LAM_ARM], c[MU], c[W_MAX_SQ]
        total = U1[i] / lam
        roll = U2[i] / lam_arm
        pitch = U3[i] / lam_arm
        yaw = U4[i] / mu
        odd = 0.5 * (total - yaw)
        even = 0.5 * (total + yaw)
        r1 = 0.5 * (odd - pitch)
        r2 = 0.5 * (even - roll)
        r3 = 0.5 * (odd + pitch)
        r4 = 0.5 * (even + roll)
        sat = False
        if 0.0 > r1:
            r1 = 0.0
            sat = True
        elif w_max_sq < r1:
            r1 = w_max_sq
            sat = True
        if 0.0 > r2:
            r2 = 0.0
            sat = True
        elif w_max_sq < r2:
            r2 = w_max_sq
            sat = True
        if 0.0 > r3:
            r3 = 0.0
            sat = True
        elif w_max_sq < r3:
            r3 = w_max_sq
            sat = True
        if 0.0 > r4:
            r4 = 0.0
            sat = True
        elif w_max_sq < r4:
            r4 = w_max_sq
            sat = True
        rotors[4, i] = 1.0 if sat else 0.0
        c1, c2, c3, c4 = math.sqrt(r1), math.sqrt(r2), math.sqrt(r3), math.sqrt(r4)
        s0 = (S[0, i], S[1, i], S[2, i], S[3, i], S[4, i], S[5, i], S[6, i], S[7, i],
              S[8, i], S[9, i], S[10, i], S[11, i], S[12, i])
        wx, wy, wz = wind[0, i], wind[1, i], wind[2, i]
        if motor_dynamics:
            a1, a2, a3, a4 = W[0, i], W[1, i], W[2, i], W[3, i]
            rs0 = _rotor_set(c, a1 * a1, a2 * a2, a3 * a3, a4 * a4, a1, a2, a3, a4)
            rotors[0, i], rotors[1, i], rotors[2, i], rotors[3, i] = a1, a2, a3, a4
        else:
            rs0 = _rotor_set(c, r1, r2, r3, r4, c1, c2, c3, c4)
            rotors[0, i], rotors[1, i], rotors[2, i], rotors[3, i] = c1, c2, c3, c4
        k1, aero = _rhs(s0, wx, wy, wz, rs0, c, rotor_aero)
        fw, twx, twy, twz, fdx, fdy, fdz = aero
        wrench[0, i] = fdx
        wrench[1, i] = fdy
        wrench[2, i] = fw + fdz
        wrench[3, i] = twx
        wrench[4, i] = twy
        wrench[5, i] = twz
        if not integrate:
            continue
        if motor_dynamics:
            w_max = c[W_MAX]
            if slew_limit:
                tau, slew = c[TAU], c[SLEW]
                h1 = motor_response(a1, c1, 0.5 * h, tau, slew)
                h2 = motor_response(a2, c2, 0.5 * h, tau, slew)
                h3 = motor_response(a3, c3, 0.5 * h, tau, slew)
                h4 = motor_response(a4, c4, 0.5 * h, tau, slew)
                f1 = motor_response(a1, c1, h, tau, slew)
                f2 = motor_response(a2, c2, h, tau, slew)
                f3 = motor_response(a3, c3, h, tau, slew)
                f4 = motor_response(a4, c4, h, tau, slew)
            else:
                dh, df = c[DECAY_HALF], c[DECAY_FULL]
                h1 = c1 + (a1 - c1) * dh
                h2 = c2 + (a2 - c2) * dh
                h3 = c3 + (a3 - c3) * dh
                h4 = c4 + (a4 - c4) * dh
                f1 = c1 + (a1 - c1) * df
                f2 = c2 + (a2 - c2) * df
                f3 = c3 + (a3 - c3) * df
                f4 = c4 + (a4 - c4) * df
            h1, h2 = _clamp_speed(h1, w_max), _clamp_speed(h2, w_max)
            h3, h4 = _clamp_speed(h3, w_max), _clamp_speed(h4, w_max)
            f1, f2 = _clamp_speed(f1, w_max), _clamp_speed(f2, w_max)
            f3, f4 = _clamp_speed(f3, w_max), _clamp_speed(f4, w_max)
            rsh = _rotor_set(c, h1 * h1, h2 * h2, h3 * h3, h4 * h4, h1, h2, h3, h4)
            rs1 = _rotor_set(c, f1 * f1, f2 * f2, f3 * f3, f4 * f4, f1, f2, f3, f4)
            W[0, i], W[1, i], W[2, i], W[3, i] = f1, f2, f3, f4
        else:
            rsh = rs0
            rs1 = rs0
            W[0, i], W[1, i], W[2, i], W[3, i] = c1, c2, c3, c4
        k2 = _rhs(_stage(s0, k1, half), wx, wy, wz, rsh, c, rotor_aero)[0]
        k3 = _rhs(_stage(s0, k2, half), wx, wy, wz, rsh, c, rotor_aero)[0]
        k4 = _rhs(_stage(s0, k3, h), wx, wy, wz, rs1, c, rotor_aero)[0]
        s = _sum(s0, k1, k2, k3, k4, sixth)
        S[0, i], S[1, i], S[2, i], S[3, i], S[4, i], S[5, i] = s[0], s[1], s[2], s[3], s[4], s[5]
        S[10, i], S[11, i], S[12, i] = s[10], s[11], s[12]
        n6, n7, n8, n9 = s[6], s[7], s[8], s[9]
        norm = math.sqrt(n6 * n6 + n7 * n7 + n8 * n8 + n9 * n9)
        if norm > 0.0:
            n6, n7, n8, n9 = n6 / norm, n7 / norm, n8 / norm, n9 / norm
        S[6, i], S[7, i], S[8, i], S[9, i] = n6, n7, n8, n9


def _row(x: Any, n: int) -> np.ndarray:
    """``x`` as a contiguous float64 (n,) array (a view when it already is one)."""
    a = np.asarray(x, dtype=np.float64)
    if a.shape != (n,) or not a.flags.c_contiguous:
        a = np.ascontiguousarray(np.broadcast_to(a, (n,)))
    return a


def step(plant: Any, control: Sequence[Any], wind: Any, wrench: np.ndarray,
         rotors: np.ndarray, integrate: bool) -> None:
    """``BatchPlant.step`` through ``plant_step``: ``plant.state`` and ``plant.rotor_speeds``
    in place, ``wrench`` (6, B) and ``rotors`` (5, B) written."""
    n = plant.n
    st = plant.structure
    u1, u2, u3, u4 = (_row(u, n) for u in control)
    w = np.asarray(wind, dtype=np.float64)
    if w.shape != (3, n) or not w.flags.c_contiguous:
        w = np.ascontiguousarray(np.broadcast_to(w, (3, n)))
    plant_step(plant.state, plant.rotor_speeds, u1, u2, u3, u4, w, wrench, rotors,
               plant.kernel_constants, float(plant.h), bool(st.motor_dynamics),
               bool(st.rotor_aero), bool(st.slew_limit), bool(integrate))
