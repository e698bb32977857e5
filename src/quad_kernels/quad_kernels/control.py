"""The controllers' numba kernels: the ESO banks of the position and attitude cores and the
batched eso_mpc and pid laws, the same floats as their numpy paths, bit for bit.

Imported only through ``quad_batch.kernels`` (it imports numba at the top).  The parts ask
``kernels.kernel('control')`` when they are made and keep their numpy path
(``QUAD_BATCH_KERNELS=0``) as the reference:

* ``position_bank`` / ``attitude_bank``: what ``BatchPositionCore.step`` /
  ``BatchAttitudeCore.step`` do after the law (``observers``): the applied input
  (``thrust / m`` along the thrust axis; the virtual input), the yaw unwrapped around its
  estimate (``observers.wrap``), ``BatchESOBank.update`` and ``BatchESOBank.row``, in one
  call per bank.
* ``eso_mpc_position`` / ``eso_mpc_attitude``: ``BatchedEsoMpcPositionLaw.step`` /
  ``BatchedEsoMpcAttitudeLaw.step`` (``laws.eso_mpc``) with ``BatchedFirstMove``
  (``laws.mpc``), ``reference_angles``, ``wrap_angle`` and ``torques_from_virtual``
  (``laws.common``), one call per law and step.
* ``pid_position`` / ``pid_attitude``: ``BatchedPidPositionLaw.step`` /
  ``BatchedPidAttitudeLaw.step`` (``laws.pid``), one call per law and step.

Each kernel is a loop over the cases on plain float64 scalars with the numpy path's
operations in its order (``a + b + c`` is ``(a + b) + c``, nothing re-associated), on the
very constants the numpy path uses (packed per case by ``pack_*`` from the part's own
arrays).  The MPC sums run over every padded term, as the numpy path's (see ``laws.mpc``:
a padded term of a shorter horizon adds ``(+-0) / 1``).  ``np.where`` and
``np.maximum``/``np.minimum`` clamps are restated with the same comparisons, so NaN and
-0.0 go the same way.  No fastmath, no parallel (``jit``).  ``math.sin`` / ``cos`` /
``asin`` are the C library's, as the math module's (what ``laws.transcendental`` gives the
numpy path).  numba's float ``%`` is Python's (``fmod``, then the divisor's sign; a zero
with the divisor's sign), which is numpy's ``np.remainder`` (``_remainder``; checked by
``test_control_kernel``), and ``_wrap_angle`` is ``laws.common.wrap_angle`` (which is
``observers.wrap`` for every float).  The helpers (the LESO update, the MPC first moves,
the clamps, the wrap, eq 25 and 27) are restated here because numba keys its cache on this
file's contents only: a kernel calling into another file could be left stale.

Every kernel works through blocks of ``BLOCK`` cases (``_gather`` / ``_scatter_2d``), which
changes no float: each case's operations are the same whatever the block.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from .jit import jit as _jit

PI = math.pi
TAU = 2.0 * math.pi
_F64 = np.dtype(np.float64)

# columns of the eso_mpc position law's per-case constants (B, NP)
MASS, GRAVITY, DT, MAX_TILT, NEG_MAX_TILT, MIN_THRUST, MAX_THRUST = 0, 1, 2, 3, 4, 5, 6
NP = 7
# columns of the eso_mpc attitude law's per-case constants (B, NA)
IX, IY, IZ, IY_IZ, IZ_IX, IX_IY = 0, 1, 2, 3, 4, 5
NA = 6
# the pid laws' per-case gains after those columns: position kp, kd, ki per axis (x, y, z)
# (B, NP + 9); attitude -kp, kd, ki and the time step (B, NA + 4)
KP, KD, KI = NP, NP + 3, NP + 6
NEG_KP_ATT, KD_ATT, KI_ATT, DT_ATT = NA, NA + 1, NA + 2, NA + 3
#: cases per block: a kernel copies a block of every (B,) input row into a small local
#: array, one row after the other, works case by case there and copies the results out row
#: by row.  Reading 20-odd rows at the same case index straight from the caller's arrays
#: is several times slower at B = 1024: rows 8 KiB apart share their L1 cache sets, more
#: rows than the cache has ways, so nearly every access missed (the position bank read
#: straight: 0.14 us per case at B = 1024, 0.04 at B = 1000; in blocks: 0.04 at both).
BLOCK = 32


# --- packing (Python) ------------------------------------------------------------------------
def row(x: Any, n: int) -> np.ndarray:
    """``x`` as a contiguous float64 (n,) array (itself when it already is one: a view of a
    block of columns, as ``MixedLaw`` passes, is one)."""
    if type(x) is np.ndarray and x.dtype is _F64 and x.strides == (8,) and x.shape[0] == n:
        return x
    return np.ascontiguousarray(np.broadcast_to(np.asarray(x, dtype=np.float64), (n,)))


def pack_first_move(mpc: Any, unit: bool = False) -> np.ndarray:
    """The (B, G, L, n + 1) gains of ``mpc``: per case, model and term ``(lam, c_0, ..)``, or
    with ``unit`` the b = 1 divisor ``mpc.unit_div`` (its float) in place of ``lam``."""
    head = mpc.unit_div if unit else mpc.lam
    gains = np.concatenate((head[None], mpc.coef), axis=0)      # (n + 1, L, G, B)
    return np.ascontiguousarray(gains.transpose(3, 2, 1, 0))


def pack_position(law: Any) -> tuple[np.ndarray, np.ndarray,
                                                               np.ndarray]:
    """The (B, NP) constants and the z (B, 1, L, 4) and x-y (B, 2, L, 4) MPC gains of a
    ``BatchedEsoMpcPositionLaw``, its own arrays' floats."""
    c = np.zeros((law.cases, NP))
    c[:, MASS], c[:, GRAVITY], c[:, DT] = law.mass, law.gravity, law.dt
    c[:, MAX_TILT], c[:, NEG_MAX_TILT] = law.max_tilt, law._neg_max_tilt
    c[:, MIN_THRUST], c[:, MAX_THRUST] = law.min_thrust, law.max_thrust
    return c, pack_first_move(law.mpc_z), pack_first_move(law.mpc_xy)


def pack_pid_position(law: Any) -> np.ndarray:
    """The (B, NP + 9) constants and gains of a ``BatchedPidPositionLaw`` (made again when
    its gains change)."""
    c = np.zeros((law.cases, NP + 9))
    c[:, MASS], c[:, GRAVITY], c[:, DT] = law.mass, law.gravity, law.dt
    c[:, MAX_TILT], c[:, NEG_MAX_TILT] = law.max_tilt, law._neg_max_tilt
    c[:, MIN_THRUST], c[:, MAX_THRUST] = law.min_thrust, law.max_thrust
    c[:, KP:KP + 3], c[:, KD:KD + 3], c[:, KI:KI + 3] = law.kp.T, law.kd.T, law.ki.T
    return c


def pack_pid_attitude(law: Any) -> np.ndarray:
    """The (B, NA + 4) inertia terms, gains and time step of a ``BatchedPidAttitudeLaw``."""
    c = np.zeros((law.cases, NA + 4))
    c[:, IX], c[:, IY], c[:, IZ] = law.inertia.diag
    c[:, IY_IZ], c[:, IZ_IX], c[:, IX_IY] = law.inertia.diff
    c[:, NEG_KP_ATT], c[:, KD_ATT], c[:, KI_ATT] = law.neg_kp, law.kd, law.ki
    c[:, DT_ATT] = law.dt
    return c


def pack_attitude(law: Any) -> tuple[np.ndarray, np.ndarray]:
    """The (B, NA) inertia terms and the (B, 3, L, 3) b = 1 MPC gains of a
    ``BatchedEsoMpcAttitudeLaw``."""
    c = np.zeros((law.cases, NA))
    c[:, IX], c[:, IY], c[:, IZ] = law.inertia.diag
    c[:, IY_IZ], c[:, IZ_IX], c[:, IX_IY] = law.inertia.diff
    return c, pack_first_move(law.mpc, unit=True)


# --- helpers (restated from observers / laws.common / laws.mpc) -------------------------------
@_jit(inline='always')
def _remainder(x, d):
    """``np.remainder(x, d)`` (Python's float ``%``, which numba's ``%`` on floats restates:
    ``fmod``, plus ``d`` where the signs differ, a zero with the sign of ``d``); NaN for NaN
    or an infinite x.  ``test_control_kernel`` checks it against ``np.remainder``."""
    return x % d


@_jit(inline='always')
def _wrap_angle(a):
    """``laws.common.wrap_angle`` (``(a + pi) % tau - pi``) of one float: ``x`` or
    ``x + tau`` by the sign of ``x = a + pi``, ``_remainder`` where ``|x| >= tau``."""
    x = a + PI
    if x >= 0.0:
        out = x
    else:
        out = x + TAU
    if abs(x) >= TAU:
        out = _remainder(x, TAU)
    return out - PI


@_jit(inline='always')
def _clamp_nonzero(x, lo, hi):
    """``np.minimum(np.maximum(x, lo), hi)`` for nonzero, non-NaN bounds (NaN kept)."""
    if x < lo:
        x = lo
    if x > hi:
        x = hi
    return x


@_jit(inline='always')
def _gather(rows, buf, k0, start, m):
    """``buf[k0 + s, j] = rows[s][start + j]`` for the ``m`` cases of a block: one row at a
    time (see ``BLOCK``)."""
    for s in range(len(rows)):
        a = rows[s]
        for j in range(m):
            buf[k0 + s, j] = a[start + j]


@_jit(inline='always')
def _gather_2d(a, buf, k0, start, m):
    """``buf[k0 + r, j] = a[r, start + j]`` for every row r of the (R, B) array ``a``."""
    for r in range(a.shape[0]):
        for j in range(m):
            buf[k0 + r, j] = a[r, start + j]


@_jit(inline='always')
def _scatter_2d(buf, k0, a, start, m):
    """``a[r, start + j] = buf[k0 + r, j]`` for every row r of ``a``."""
    for r in range(a.shape[0]):
        for j in range(m):
            a[r, start + j] = buf[k0 + r, j]


@_jit(inline='always')
def _leso(c, e1, e2, e3, drive, y):
    """One LESO of ``BatchESOBank.update`` with the case's ``c = (ad[0:9], gu[0:3],
    gy[0:3], ...)``: ``a0 e1 + a1 e2 + a2 e3 + gu0 drive + gy0 y`` per state, left to
    right, ``drive = bu - g``."""
    return (c[0] * e1 + c[1] * e2 + c[2] * e3 + c[9] * drive + c[12] * y,
            c[3] * e1 + c[4] * e2 + c[5] * e3 + c[10] * drive + c[13] * y,
            c[6] * e1 + c[7] * e2 + c[8] * e3 + c[11] * drive + c[14] * y)


@_jit(inline='always')
def _first_move(gains, x0, x1, x2, b):
    """``BatchedFirstMove.first_move`` of one model and case (3 states): ``gains`` (L, 4) of
    ``(lam, c0, c1, c2)``; ``-b * sum(((c0 x0 + c1 x1) + c2 x2) / (b b lam + 1))`` summed
    from +0.0 in term order."""
    bb = b * b
    total = 0.0
    for j in range(gains.shape[0]):
        num = gains[j, 1] * x0 + gains[j, 2] * x1 + gains[j, 3] * x2
        total += num / (bb * gains[j, 0] + 1.0)
    return -b * total


@_jit(inline='always')
def _first_move_pair(gx, gy, x0, x1, x2, y0, y1, y2, b):
    """``_first_move`` of two models of one case with the same ``b`` and term count (x and
    y), in one loop: two independent sums, each in its own term order."""
    bb = b * b
    tx = 0.0
    ty = 0.0
    for j in range(gx.shape[0]):
        tx += (gx[j, 1] * x0 + gx[j, 2] * x1 + gx[j, 3] * x2) / (bb * gx[j, 0] + 1.0)
        ty += (gy[j, 1] * y0 + gy[j, 2] * y1 + gy[j, 3] * y2) / (bb * gy[j, 0] + 1.0)
    return -b * tx, -b * ty


@_jit(inline='always')
def _first_move_unit3(g, x0, r0, x1, r1, x2, r2):
    """``BatchedFirstMove.first_move_unit`` of the three models of one case: ``g`` (3, L, 3)
    of ``(unit_div, c0, c1)``; per model ``-sum((c0 x + c1 r) / unit_div)`` from +0.0 in term
    order (three independent sums in one loop)."""
    t0 = 0.0
    t1 = 0.0
    t2 = 0.0
    g0, g1, g2 = g[0], g[1], g[2]
    for j in range(g0.shape[0]):
        t0 += (g0[j, 1] * x0 + g0[j, 2] * r0) / g0[j, 0]
        t1 += (g1[j, 1] * x1 + g1[j, 2] * r1) / g1[j, 0]
        t2 += (g2[j, 1] * x2 + g2[j, 2] * r2) / g2[j, 0]
    return -t0, -t1, -t2


# --- the ESO banks ---------------------------------------------------------------------------
# The bank's (B, NE) constants: ad[0:9], gu[0:3], gy[0:3] and the gravity per axis.
GRAV = 15
NE = 18


def pack_bank(ad: np.ndarray, gu: np.ndarray, gy: np.ndarray, gravity: np.ndarray
              ) -> np.ndarray:
    """The (B, NE) constants of a ``BatchESOBank`` (its own arrays' floats)."""
    return np.ascontiguousarray(np.concatenate((ad, gu, gy, gravity)).T)


@_jit()
def position_bank(E, K, ins, out):
    """``BatchPositionCore.step`` after the law: ``b = thrust / m``, the x, y, z LESOs fed
    ``drive = b * axis_k - g_k`` and the position; ``E`` (3, 3, B) in place, the observer
    row (``BatchESOBank.row``) into ``out`` (9, B).  K (B, NE) from ``pack_bank``;
    ``ins`` = (mass, thrust, axis x, y, z, position x, y, z), (B,) each."""
    n = E.shape[2]
    buf = np.empty((8 + 9 + 9, BLOCK))
    E9 = E.reshape((9, n))
    for start in range(0, n, BLOCK):
        m = min(BLOCK, n - start)
        _gather(ins, buf, 0, start, m)
        _gather_2d(E9, buf, 8, start, m)
        for j in range(m):
            c = K[start + j]
            b = buf[1, j] / buf[0, j]
            for axis in range(3):
                drive = b * buf[2 + axis, j] - c[GRAV + axis]
                n1, n2, n3 = _leso(c, buf[8 + axis, j], buf[11 + axis, j],
                                   buf[14 + axis, j], drive, buf[5 + axis, j])
                buf[8 + axis, j] = n1              # E[state, axis] is row 3 state + axis
                buf[11 + axis, j] = n2
                buf[14 + axis, j] = n3
                buf[17 + 3 * axis, j] = n1         # the row: axis-major
                buf[18 + 3 * axis, j] = n2
                buf[19 + 3 * axis, j] = n3
        _scatter_2d(buf, 8, E9, start, m)
        _scatter_2d(buf, 17, out, start, m)


@_jit()
def attitude_bank(E, K, ins, out):
    """``BatchAttitudeCore.step`` after the law: the roll, pitch, yaw LESOs fed the virtual
    input (``drive = v_k - g_k``) and the angles, yaw as ``yaw_est + wrap(yaw - yaw_est)``;
    ``E`` in place, the row into ``out``.  ``ins`` = (roll, pitch, yaw, v x, y, z)."""
    n = E.shape[2]
    buf = np.empty((6 + 9 + 9, BLOCK))
    E9 = E.reshape((9, n))
    for start in range(0, n, BLOCK):
        m = min(BLOCK, n - start)
        _gather(ins, buf, 0, start, m)
        _gather_2d(E9, buf, 6, start, m)
        for j in range(m):
            c = K[start + j]
            yaw_est = buf[6 + 2, j]
            buf[2, j] = yaw_est + _wrap_angle(buf[2, j] - yaw_est)
            for axis in range(3):
                drive = buf[3 + axis, j] - c[GRAV + axis]
                n1, n2, n3 = _leso(c, buf[6 + axis, j], buf[9 + axis, j],
                                   buf[12 + axis, j], drive, buf[axis, j])
                buf[6 + axis, j] = n1
                buf[9 + axis, j] = n2
                buf[12 + axis, j] = n3
                buf[15 + 3 * axis, j] = n1
                buf[16 + 3 * axis, j] = n2
                buf[17 + 3 * axis, j] = n3
        _scatter_2d(buf, 6, E9, start, m)
        _scatter_2d(buf, 15, out, start, m)


# --- eso_mpc ---------------------------------------------------------------------------------
@_jit(inline='always')
def _reference_angles(ux, uy, yaw, neg_max_tilt, max_tilt):
    """``laws.common.reference_angles`` (eq 25) of one case: (roll, pitch)."""
    s, co = math.sin(yaw), math.cos(yaw)
    roll = math.asin(_clamp_nonzero(ux * s - uy * co, -1.0, 1.0))
    arg = (ux * co + uy * s) / math.cos(roll)
    pitch = math.asin(_clamp_nonzero(arg, -1.0, 1.0))
    return (_clamp_nonzero(roll, neg_max_tilt, max_tilt),
            _clamp_nonzero(pitch, neg_max_tilt, max_tilt))


@_jit()
def eso_mpc_position(ins, integral, C, Z, XY, out):
    """``BatchedEsoMpcPositionLaw.step``: roll, pitch and thrust into ``out`` (3, B); the
    integral of the error (3, B) advanced in place.  C (B, NP), Z (B, 1, L, 4) and
    XY (B, 2, L, 4) from ``pack_position``; ``ins`` the (B,) rows of the position x, y, z,
    velocity x, y, z, thrust axis z, yaw, reference x, y, z, vx, vy, vz, ax, ay, az and the
    disturbance x, y, z."""
    n = out.shape[1]
    buf = np.empty((20 + 3 + 3, BLOCK))
    for start in range(0, n, BLOCK):
        m = min(BLOCK, n - start)
        _gather(ins, buf, 0, start, m)
        _gather_2d(integral, buf, 20, start, m)
        for j in range(m):
            i = start + j
            c = C[i]
            mass = c[MASS]
            e0, e1, e2 = buf[0, j] - buf[8, j], buf[1, j] - buf[9, j], buf[2, j] - buf[10, j]
            de0, de1, de2 = (buf[3, j] - buf[11, j], buf[4, j] - buf[12, j],
                             buf[5, j] - buf[13, j])
            uz = buf[6, j]
            b_z = uz / mass
            thrust = (buf[16, j] + c[GRAVITY]) * mass
            thrust = thrust / uz                             # u1_ref, eq 15
            comp_z = buf[19, j] / b_z
            thrust = thrust + _first_move(Z[i, 0], e2, de2, buf[22, j], b_z)
            thrust = thrust - comp_z                         # eq 23
            lo, hi = c[MIN_THRUST], c[MAX_THRUST]
            if lo > thrust:
                thrust = lo
            if hi < thrust:
                thrust = hi
            if thrust <= 0.0:
                ux = 0.0
                uy = 0.0
            else:
                b_xy = thrust / mass
                acc0 = buf[14, j] * mass / thrust            # eq 15 with U1 from eq 23
                acc1 = buf[15, j] * mass / thrust
                comp0 = buf[17, j] / b_xy
                comp1 = buf[18, j] / b_xy
                mx, my = _first_move_pair(XY[i, 0], XY[i, 1], e0, de0, buf[20, j], e1, de1,
                                          buf[21, j], b_xy)
                ux = mx + acc0 - comp0                       # eq 24
                uy = my + acc1 - comp1
            roll, pitch = _reference_angles(ux, uy, buf[7, j], c[NEG_MAX_TILT], c[MAX_TILT])
            buf[23, j], buf[24, j], buf[25, j] = roll, pitch, thrust
            dt = c[DT]
            buf[20, j] = buf[20, j] + dt * e0
            buf[21, j] = buf[21, j] + dt * e1
            buf[22, j] = buf[22, j] + dt * e2
        _scatter_2d(buf, 20, integral, start, m)
        _scatter_2d(buf, 23, out, start, m)


@_jit()
def eso_mpc_attitude(ins, C, M, out):
    """``BatchedEsoMpcAttitudeLaw.step``: the virtual input V and the torques U2..U4 into
    ``out`` (6, B).  C (B, NA) and M (B, 3, L, 3) from ``pack_attitude``; ``ins`` the (B,)
    rows of the angles, the set-point angles, the Euler rates and the disturbance."""
    n = out.shape[1]
    buf = np.empty((12 + 6, BLOCK))
    for start in range(0, n, BLOCK):
        m = min(BLOCK, n - start)
        _gather(ins, buf, 0, start, m)
        for j in range(m):
            i = start + j
            c = C[i]
            q0, q1, q2 = buf[6, j], buf[7, j], buf[8, j]
            m0, m1, m2 = _first_move_unit3(
                M[i], _wrap_angle(buf[0, j] - buf[3, j]), q0,
                _wrap_angle(buf[1, j] - buf[4, j]), q1, _wrap_angle(buf[2, j] - buf[5, j]), q2)
            w0, w1, w2 = m0 - buf[9, j], m1 - buf[10, j], m2 - buf[11, j]
            buf[12, j], buf[13, j], buf[14, j] = w0, w1, w2                    # eq 32
            # torques_from_virtual: I_i V_i - ((I_j - I_k) r_a) r_b
            buf[15, j] = c[IX] * w0 - c[IY_IZ] * q1 * q2
            buf[16, j] = c[IY] * w1 - c[IZ_IX] * q0 * q2
            buf[17, j] = c[IZ] * w2 - c[IX_IY] * q0 * q1
        _scatter_2d(buf, 12, out, start, m)


# --- pid -------------------------------------------------------------------------------------
@_jit()
def pid_position(ins, integral, C, out):
    """``BatchedPidPositionLaw.step``: roll, pitch and thrust into ``out`` (3, B); the
    integral (3, B) advanced in place.  C (B, NP + 9) from ``pack_pid_position``; ``ins``
    as ``eso_mpc_position``'s."""
    n = out.shape[1]
    buf = np.empty((20 + 3 + 3, BLOCK))
    for start in range(0, n, BLOCK):
        m = min(BLOCK, n - start)
        _gather(ins, buf, 0, start, m)
        _gather_2d(integral, buf, 20, start, m)
        for j in range(m):
            c = C[start + j]
            mass = c[MASS]
            e0, e1, e2 = buf[0, j] - buf[8, j], buf[1, j] - buf[9, j], buf[2, j] - buf[10, j]
            de0, de1, de2 = (buf[3, j] - buf[11, j], buf[4, j] - buf[12, j],
                             buf[5, j] - buf[13, j])
            # a_ref - kp e - kd e' - ki int(e) - d, left to right
            acc0 = (buf[14, j] - c[KP] * e0 - c[KD] * de0 - c[KI] * buf[20, j]
                    - buf[17, j])
            acc1 = (buf[15, j] - c[KP + 1] * e1 - c[KD + 1] * de1 - c[KI + 1] * buf[21, j]
                    - buf[18, j])
            acc2 = (buf[16, j] - c[KP + 2] * e2 - c[KD + 2] * de2 - c[KI + 2] * buf[22, j]
                    - buf[19, j])
            thrust = (acc2 + c[GRAVITY]) * mass
            thrust = thrust / buf[6, j]
            lo, hi = c[MIN_THRUST], c[MAX_THRUST]
            if lo > thrust:
                thrust = lo
            if hi < thrust:
                thrust = hi
            if thrust <= 0.0:                     # no thrust: level attitude
                ux = 0.0
                uy = 0.0
            else:
                ux = mass * acc0 / thrust
                uy = mass * acc1 / thrust
            roll, pitch = _reference_angles(ux, uy, buf[7, j], c[NEG_MAX_TILT], c[MAX_TILT])
            buf[23, j], buf[24, j], buf[25, j] = roll, pitch, thrust
            dt = c[DT]
            buf[20, j] = buf[20, j] + dt * e0
            buf[21, j] = buf[21, j] + dt * e1
            buf[22, j] = buf[22, j] + dt * e2
        _scatter_2d(buf, 20, integral, start, m)
        _scatter_2d(buf, 23, out, start, m)


@_jit()
def pid_attitude(ins, integral, C, out):
    """``BatchedPidAttitudeLaw.step``: V and the torques U2..U4 into ``out`` (6, B); the
    integral of the angle errors (3, B) advanced in place.  C (B, NA + 4) from
    ``pack_pid_attitude``; ``ins`` as ``eso_mpc_attitude``'s."""
    n = out.shape[1]
    buf = np.empty((12 + 3 + 6, BLOCK))
    for start in range(0, n, BLOCK):
        m = min(BLOCK, n - start)
        _gather(ins, buf, 0, start, m)
        _gather_2d(integral, buf, 12, start, m)
        for j in range(m):
            c = C[start + j]
            neg_kp, kd, ki, dt = c[NEG_KP_ATT], c[KD_ATT], c[KI_ATT], c[DT_ATT]
            for k in range(3):
                err = _wrap_angle(buf[k, j] - buf[3 + k, j])
                # -kp err - kd rate - ki int(err): (-kp) err, as Python parses -kp * err
                v = neg_kp * err - kd * buf[6 + k, j] - ki * buf[12 + k, j]
                buf[12 + k, j] = buf[12 + k, j] + dt * err
                buf[15 + k, j] = v - buf[9 + k, j]
            q0, q1, q2 = buf[6, j], buf[7, j], buf[8, j]
            buf[18, j] = c[IX] * buf[15, j] - c[IY_IZ] * q1 * q2
            buf[19, j] = c[IY] * buf[16, j] - c[IZ_IX] * q0 * q2
            buf[20, j] = c[IZ] * buf[17, j] - c[IX_IY] * q0 * q1
        _scatter_2d(buf, 12, integral, start, m)
        _scatter_2d(buf, 15, out, start, m)
