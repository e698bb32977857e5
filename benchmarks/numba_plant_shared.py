"""The same kernel as ``numba_plant.step``, but built from the scalar plant's own functions.

``numba.njit`` compiles these scalar functions of the project unchanged (the source in
/work/main/src is not touched; each is wrapped here): ``quad_sim.aerodynamics``
``rotor_wind_effect`` / ``rotor_drag`` / ``parasitic_drag``, ``quad_sim.mixer.forward``,
``quad_sim.plant.motor_response`` / ``rk4_stage``, ``quad_common.rotations
.rotation_from_quaternion_wxyz``.  Restated here: the body of ``quad_sim.plant._dynamics``'s
``rhs`` (a closure over one config's constants; here the constants are arguments) and
``mixer.inverse`` (its ``tuple(generator)`` and tuple comparison do not compile), and
``rk4_sum`` (it returns a list).  The point: an integration could keep ONE source of the
plant arithmetic (the scalar one), run by CPython in the scalar loop and compiled by numba in
the batch, instead of a numpy restatement beside it.
"""
from __future__ import annotations

import math

from numba import njit

from quad_common import rotations
from quad_kernels.plant import (
    ARM,
    CX,
    CY,
    CZ,
    DECAY_FULL,
    DECAY_HALF,
    DX,
    DY,
    DZ,
    GRAVITY,
    GYRO_ON,
    HORIZONTAL_ON,
    IX,
    IX_IY,
    IY,
    IY_IZ,
    IZ,
    IZ_IX,
    K_RD,
    K_WIND,
    LAM,
    LAM_ARM,
    MASS,
    MU,
    RHO_AREA2,
    ROTOR_DRAG_ON,
    ROTOR_INERTIA,
    SLEW,
    TAU,
    W_MAX,
    W_MAX_SQ,
    _sum,
)
from quad_sim import aerodynamics, mixer, plant

_opts = dict(error_model='numpy')
rotation = njit(**_opts)(rotations.rotation_from_quaternion_wxyz)
rotor_wind_effect = njit(**_opts)(aerodynamics.rotor_wind_effect)
rotor_drag = njit(**_opts)(aerodynamics.rotor_drag)
parasitic_drag = njit(**_opts)(aerodynamics.parasitic_drag)
forward = njit(**_opts)(mixer.forward)
motor_response = njit(**_opts)(plant.motor_response)
rk4_stage = njit(**_opts)(plant.rk4_stage)


@njit(inline='always', **_opts)
def _inputs_of(c, w_sq, speeds):
    """(thrusts, U, gyro) of squared speeds and speeds (``Plant._inputs`` /
    ``_rotor_inputs``)."""
    lam = c[LAM]
    thrusts = (lam * w_sq[0], lam * w_sq[1], lam * w_sq[2], lam * w_sq[3])
    u = forward(lam, c[MU], c[ARM], w_sq)
    w1, w2, w3, w4 = speeds
    gyro = c[ROTOR_INERTIA] * (-w1 + w2 - w3 + w4) if c[GYRO_ON] != 0.0 else 0.0
    return thrusts, u, gyro


@njit(inline='always', **_opts)
def _rhs(state, wind, thrusts, w_sq, u, gyro, speeds, c, rotor_aero):
    """The body of ``quad_sim.plant._dynamics``' ``rhs``, its constants from ``c``."""
    vx, vy, vz = state[3], state[4], state[5]
    qw, qx, qy, qz = state[6], state[7], state[8], state[9]
    p, q, r = state[10], state[11], state[12]
    R = rotation(qw, qx, qy, qz)
    dvx, dvy, dvz = wind[0] - vx, wind[1] - vy, wind[2] - vz
    air = (R[0] * dvx + R[3] * dvy + R[6] * dvz,
           R[1] * dvx + R[4] * dvy + R[7] * dvz,
           R[2] * dvx + R[5] * dvy + R[8] * dvz)
    if rotor_aero:
        fw, twx, twy, twz = rotor_wind_effect(c[RHO_AREA2], c[K_WIND], c[MU], c[ARM], air,
                                              (p, q, r), thrusts, w_sq)
    else:
        fw = twx = twy = twz = 0.0
    fdx, fdy, fdz = c[DX] * air[0], c[DY] * air[1], c[DZ] * air[2]
    if c[HORIZONTAL_ON] != 0.0:
        if c[ROTOR_DRAG_ON] != 0.0:
            hx, hy, hz_moment = rotor_drag(c[K_RD], c[ARM], air, (p, q, r), speeds)
            fdx += hx
            fdy += hy
            twz += hz_moment
        px, py, pz = parasitic_drag((c[CX], c[CY], c[CZ]), air)
        fdx += px
        fdy += py
        fdz += pz
    mass = c[MASS]
    f_axial = u[0] + fw + fdz
    ax = (R[0] * fdx + R[1] * fdy + R[2] * f_axial) / mass
    ay = (R[3] * fdx + R[4] * fdy + R[5] * f_axial) / mass
    az = (R[6] * fdx + R[7] * fdy + R[8] * f_axial) / mass - c[GRAVITY]
    dp = (c[IY_IZ] * q * r + gyro * q + u[1] + twx) / c[IX]
    dq = (c[IZ_IX] * p * r - gyro * p + u[2] + twy) / c[IY]
    dr = (c[IX_IY] * p * q + u[3] + twz) / c[IZ]
    dqw = 0.5 * (-qx * p - qy * q - qz * r)
    dqx = 0.5 * (qw * p + qy * r - qz * q)
    dqy = 0.5 * (qw * q + qz * p - qx * r)
    dqz = 0.5 * (qw * r + qx * q - qy * p)
    return ((vx, vy, vz, ax, ay, az, dqw, dqx, dqy, dqz, dp, dq, dr),
            (fw, twx, twy, twz, fdx, fdy, fdz))


@njit(inline='always', **_opts)
def _clamp(v, lo, hi):
    """``quad_common.finite.clamp``."""
    return lo if v < lo else (hi if v > hi else v)


@njit(cache=True, **_opts)
def step(S, W, U1, U2, U3, U4, wind, wrench, rotors, C, h, motor_dynamics, rotor_aero,
         slew_limit, integrate):
    """``numba_plant.step`` (same arguments) from the scalar plant's functions."""
    n = S.shape[1]
    half = 0.5 * h
    sixth = h / 6.0
    for i in range(n):
        c = C[i]
        # mixer.inverse
        total = U1[i] / c[LAM]
        roll = U2[i] / c[LAM_ARM]
        pitch = U3[i] / c[LAM_ARM]
        yaw = U4[i] / c[MU]
        odd = 0.5 * (total - yaw)
        even = 0.5 * (total + yaw)
        r1, r2 = 0.5 * (odd - pitch), 0.5 * (even - roll)
        r3, r4 = 0.5 * (odd + pitch), 0.5 * (even + roll)
        hi = c[W_MAX_SQ]
        o1, o2, o3, o4 = _clamp(r1, 0.0, hi), _clamp(r2, 0.0, hi), _clamp(r3, 0.0, hi), \
            _clamp(r4, 0.0, hi)
        # out != raw of the scalar: a value clamp returned unchanged is the same object
        # (equal even when NaN), so saturated means one was clamped
        sat = (r1 < 0.0 or r1 > hi or r2 < 0.0 or r2 > hi or r3 < 0.0 or r3 > hi
               or r4 < 0.0 or r4 > hi)
        rotors[4, i] = 1.0 if sat else 0.0
        w_sq = (o1, o2, o3, o4)
        cmd = (math.sqrt(o1), math.sqrt(o2), math.sqrt(o3), math.sqrt(o4))
        s0 = (S[0, i], S[1, i], S[2, i], S[3, i], S[4, i], S[5, i], S[6, i], S[7, i],
              S[8, i], S[9, i], S[10, i], S[11, i], S[12, i])
        wv = (wind[0, i], wind[1, i], wind[2, i])
        if motor_dynamics:
            w0 = (W[0, i], W[1, i], W[2, i], W[3, i])
            sq0 = (w0[0] * w0[0], w0[1] * w0[1], w0[2] * w0[2], w0[3] * w0[3])
            th0, u0, g0 = _inputs_of(c, sq0, w0)
            k1, aero = _rhs(s0, wv, th0, sq0, u0, g0, w0, c, rotor_aero)
            rotors[0, i], rotors[1, i], rotors[2, i], rotors[3, i] = w0
        else:
            th0, u0, g0 = _inputs_of(c, w_sq, cmd)
            k1, aero = _rhs(s0, wv, th0, w_sq, u0, g0, cmd, c, rotor_aero)
            rotors[0, i], rotors[1, i], rotors[2, i], rotors[3, i] = cmd
        fw, twx, twy, twz, fdx, fdy, fdz = aero
        wrench[0, i], wrench[1, i], wrench[2, i] = fdx, fdy, fw + fdz
        wrench[3, i], wrench[4, i], wrench[5, i] = twx, twy, twz
        if not integrate:
            continue
        if motor_dynamics:
            w_max = c[W_MAX]
            if slew_limit:
                tau, slew = c[TAU], c[SLEW]
                hv = (motor_response(w0[0], cmd[0], 0.5 * h, tau, slew),
                      motor_response(w0[1], cmd[1], 0.5 * h, tau, slew),
                      motor_response(w0[2], cmd[2], 0.5 * h, tau, slew),
                      motor_response(w0[3], cmd[3], 0.5 * h, tau, slew))
                fv = (motor_response(w0[0], cmd[0], h, tau, slew),
                      motor_response(w0[1], cmd[1], h, tau, slew),
                      motor_response(w0[2], cmd[2], h, tau, slew),
                      motor_response(w0[3], cmd[3], h, tau, slew))
            else:
                dh, df = c[DECAY_HALF], c[DECAY_FULL]
                hv = (cmd[0] + (w0[0] - cmd[0]) * dh, cmd[1] + (w0[1] - cmd[1]) * dh,
                      cmd[2] + (w0[2] - cmd[2]) * dh, cmd[3] + (w0[3] - cmd[3]) * dh)
                fv = (cmd[0] + (w0[0] - cmd[0]) * df, cmd[1] + (w0[1] - cmd[1]) * df,
                      cmd[2] + (w0[2] - cmd[2]) * df, cmd[3] + (w0[3] - cmd[3]) * df)
            # min(max(w, 0.0), w_max) as Python evaluates it
            wh = (min(max(hv[0], 0.0), w_max), min(max(hv[1], 0.0), w_max),
                  min(max(hv[2], 0.0), w_max), min(max(hv[3], 0.0), w_max))
            wf = (min(max(fv[0], 0.0), w_max), min(max(fv[1], 0.0), w_max),
                  min(max(fv[2], 0.0), w_max), min(max(fv[3], 0.0), w_max))
            sqh = (wh[0] * wh[0], wh[1] * wh[1], wh[2] * wh[2], wh[3] * wh[3])
            sq1 = (wf[0] * wf[0], wf[1] * wf[1], wf[2] * wf[2], wf[3] * wf[3])
            thh, uh, gh = _inputs_of(c, sqh, wh)
            th1, u1, g1 = _inputs_of(c, sq1, wf)
            k2 = _rhs(rk4_stage(s0, k1, half), wv, thh, sqh, uh, gh, wh, c, rotor_aero)[0]
            k3 = _rhs(rk4_stage(s0, k2, half), wv, thh, sqh, uh, gh, wh, c, rotor_aero)[0]
            k4 = _rhs(rk4_stage(s0, k3, h), wv, th1, sq1, u1, g1, wf, c, rotor_aero)[0]
            W[0, i], W[1, i], W[2, i], W[3, i] = wf
        else:
            k2 = _rhs(rk4_stage(s0, k1, half), wv, th0, w_sq, u0, g0, cmd, c, rotor_aero)[0]
            k3 = _rhs(rk4_stage(s0, k2, half), wv, th0, w_sq, u0, g0, cmd, c, rotor_aero)[0]
            k4 = _rhs(rk4_stage(s0, k3, h), wv, th0, w_sq, u0, g0, cmd, c, rotor_aero)[0]
            W[0, i], W[1, i], W[2, i], W[3, i] = cmd
        s = _sum(s0, k1, k2, k3, k4, sixth)
        norm = math.sqrt(s[6] * s[6] + s[7] * s[7] + s[8] * s[8] + s[9] * s[9])
        n6, n7, n8, n9 = s[6], s[7], s[8], s[9]
        if norm > 0.0:
            n6, n7, n8, n9 = n6 / norm, n7 / norm, n8 / norm, n9 / norm
        S[0, i], S[1, i], S[2, i], S[3, i], S[4, i], S[5, i] = s[0], s[1], s[2], s[3], s[4], s[5]
        S[6, i], S[7, i], S[8, i], S[9, i] = n6, n7, n8, n9
        S[10, i], S[11, i], S[12, i] = s[10], s[11], s[12]
