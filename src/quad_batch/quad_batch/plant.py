"""The plant of ``quad_sim.plant`` for B cases at once: one numpy row per state component.

State ``S`` is a ``(13, B)`` float64 array (x, y, z, vx, vy, vz, qw, qx, qy, qz, p, q, r, the
scalar ``Plant.state`` order), the rotor speeds ``W`` a ``(4, B)`` array.  Every expression
below is the scalar one of ``quad_sim.plant`` / ``aerodynamics`` / ``mixer`` with each float
replaced by a ``(B,)`` array and evaluated in the same order (Python evaluates ``a + b + c``
as ``(a + b) + c``; so does this code), so the state is the same floats as the scalar plant's
where numpy and ``math`` agree (+ - * / sqrt always; see docs/performance.md for the others).

The scalar plant's ``if`` on a term that is off (rotor aerodynamics, horizontal drag, rotor
drag, motor dynamics, slew limit) is a property of the whole batch here
(``PlantStructure``): the engine groups cases by it, so every case computes exactly the terms
its scalar plant computes, never an added ``+ 0.0``.  Numbers (vehicle constants, drag
coefficients, time constants, limits) may differ between the cases of a batch.

With numba importable, ``BatchPlant.step`` runs the fused kernel of ``quad_kernels.plant`` instead
(the same floats, bit for bit; ``kernels.kernels_enabled`` is the switch,
``QUAD_BATCH_KERNELS=0`` keeps the numpy code below).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from quad_common.rotations import quaternion_wxyz_from_euler
from quad_kernels import layout
from quad_sim.plant import PlantConfig, motor_response

from . import kernels

Array = np.ndarray


@dataclass(frozen=True)
class PlantStructure:
    """Which optional terms the scalar plant evaluates (the same for every case of a batch)."""

    rotor_aero: bool
    horizontal: bool
    rotor_drag: bool
    motor_dynamics: bool
    slew_limit: bool

    @classmethod
    def of(cls, config: PlantConfig) -> 'PlantStructure':
        """The structure of one case's plant."""
        return cls(config.rotor_aero_enabled, config.horizontal_aero,
                   config.rotor_drag_coefficient != 0.0, config.motor_dynamics,
                   config.motor_slew_limit > 0.0)

    def batch_key(self) -> tuple[bool, bool, bool]:
        """What must be equal across a batch: the drag terms (horizontal, rotor drag) may
        differ per case (``BatchPlant`` evaluates them for the batch and keeps them per case
        with ``np.where``, so a case without them gets exactly the scalar's skipped-term
        floats)."""
        return (self.rotor_aero, self.motor_dynamics, self.slew_limit)


def _col(values: Sequence[float]) -> Array:
    return np.array([float(v) for v in values], dtype=float)


def rotation(qw: Array, qx: Array, qy: Array, qz: Array) -> tuple[Array, ...]:
    """``rotation_from_quaternion_wxyz`` over the batch: the nine entries, row-major."""
    xx, yy, zz = qx * qx, qy * qy, qz * qz
    xy, xz, yz = qx * qy, qx * qz, qy * qz
    wx, wy, wz = qw * qx, qw * qy, qw * qz
    return (1 - 2 * (yy + zz), 2 * (xy - wz), 2 * (xz + wy),
            2 * (xy + wz), 1 - 2 * (xx + zz), 2 * (yz - wx),
            2 * (xz - wy), 2 * (yz + wx), 1 - 2 * (xx + yy))


def rotation_matrix(qw: Array, qv: Array, out: Array | None = None) -> Array:
    """``rotation`` as one (3, 3, B) array ``M[i, j]`` = R_ij, from ``qw`` (B,) and ``qv`` =
    (qx, qy, qz) (3, B): the same nine expressions, three rows of the batch per numpy call
    (each entry's operations and order unchanged)."""
    n = qw.shape[0]
    m = np.empty((3, 3, n)) if out is None else out
    flat = m.reshape(9, n)
    sq = qv * qv                                        # xx, yy, zz
    cross = np.empty_like(qv)
    np.multiply(qv[0], qv[1:3], out=cross[0:2])         # xy, xz
    np.multiply(qv[1], qv[2], out=cross[2])             # yz
    w = qw * qv                                         # wx, wy, wz
    diag = sq[_DIAG_A] + sq[_DIAG_B]                    # yy + zz, xx + zz, xx + yy
    diag *= 2
    np.subtract(1, diag, out=flat[0::4])                # r00, r11, r22
    flat[_PLUS] = 2 * (cross + w[::-1])                 # r10, r02, r21: xy + wz, ...
    flat[_MINUS] = 2 * (cross - w[::-1])                # r01, r20, r12: xy - wz, ...
    return m


_DIAG_A = np.array([1, 0, 0])
_DIAG_B = np.array([2, 2, 1])
_PLUS = np.array([3, 2, 7])
_MINUS = np.array([1, 6, 5])
#: rows (qx, qy, qz, qx, qy) and (p, q, r, p, q) of the state: cyclic shifts as views
_QE = np.array([7, 8, 9, 7, 8])
_WE = np.array([10, 11, 12, 10, 11])


def _transpose_times(m: Array, v: Array) -> Array:
    """R^T v over the batch: ``R[0] * vx + R[3] * vy + R[6] * vz``, ... as a (3, B) array."""
    out = m[0] * v[0]
    out += m[1] * v[1]
    out += m[2] * v[2]
    return out


def _times(m: Array, v0: Array, v1: Array, v2: Array) -> Array:
    """R v over the batch: ``R[0] * v0 + R[1] * v1 + R[2] * v2``, ... as a (3, B) array."""
    out = m[:, 0] * v0
    out += m[:, 1] * v1
    out += m[:, 2] * v2
    return out


class _RotorSet:
    """Per-rotor quantities that stay fixed over the RK4 stages that use one set of speeds,
    each a (4, B) array: U, the gyroscopic coefficient and the parts of the wind effect that
    depend on the speeds alone (``vd``, ``2 rho A vd``, ``mu w^2``; the rotor drag's
    ``+-k_d w`` per force component)."""

    __slots__ = ('u', 'gyro', 'vd', 'rv', 'mus', 'kxy')

    def __init__(self, plant: 'BatchPlant', w_sq: Array, speeds: Array,
                 u: Sequence[Array], gyro: Array) -> None:
        self.u = u
        self.gyro = gyro
        self.kxy: Array | None = None
        ft = plant.lam * w_sq
        self.vd = np.sqrt(np.where(ft > 0.0, ft, 0.0) / plant.rho_area2)
        self.rv = plant.rho_area2 * self.vd
        self.mus = plant.mu * w_sq
        if plant.structure.rotor_drag:
            kw = plant.k_rotor_drag * speeds
            kxy = np.empty((2,) + kw.shape)
            kxy[0] = kw
            kxy[1] = kw
            # f2x = -k2 (l r - ax), f1y = -k1 (l r - ay): the negated products
            np.negative(kw[1], out=kxy[0, 1])
            np.negative(kw[0], out=kxy[1, 0])
            self.kxy = kxy


class BatchPlant:
    """B plants stepped together; ``step`` applies (B,) controls and winds over one dt."""

    def __init__(self, configs: Sequence[PlantConfig]) -> None:
        each = [PlantStructure.of(c) for c in configs]
        structures = {x.batch_key() for x in each}
        if len(structures) != 1:
            raise ValueError('a batch needs one plant structure (rotor aerodynamics, motor '
                             f'dynamics, slew limit), got {sorted(map(str, structures))}')
        steps = {c.time_step for c in configs}
        if len(steps) != 1:
            raise ValueError('a batch needs one time step')
        #: per case: the drag terms the scalar plant evaluates (rotor drag only with them)
        self.horizontal_on = np.array([x.horizontal for x in each])
        self.rotor_drag_on = np.array([x.horizontal and x.rotor_drag for x in each])
        first = each[0]
        #: the batch's structure: a drag term is on if any case has it
        self.structure = PlantStructure(first.rotor_aero, bool(self.horizontal_on.any()),
                                        bool(self.rotor_drag_on.any()), first.motor_dynamics,
                                        first.slew_limit)
        self.horizontal_all = bool(self.horizontal_on.all())
        self.rotor_drag_all = bool(self.rotor_drag_on.all())
        self.configs = list(configs)
        self.n = len(configs)
        self.h = steps.pop()
        v = [c.vehicle for c in configs]
        self.lam = _col([x.thrust_coefficient for x in v])
        self.mu = _col([x.torque_coefficient for x in v])
        self.arm = _col([x.arm_length for x in v])
        self.lam_arm = self.lam * self.arm
        self.rho_area2 = 2.0 * _col([x.air_density for x in v]) * _col([x.rotor_area for x in v])
        self.k_wind = _col([x.wind_torque_coefficient for x in v])
        self.mass = _col([x.mass for x in v])
        self.gravity = _col([x.gravity for x in v])
        ix, iy, iz = (_col([x.inertia_xx for x in v]), _col([x.inertia_yy for x in v]),
                      _col([x.inertia_zz for x in v]))
        self.ix, self.iy, self.iz = ix, iy, iz
        self.iy_iz, self.iz_ix, self.ix_iy = iy - iz, iz - ix, ix - iy
        self.rotor_inertia = _col([x.rotor_inertia for x in v])
        self.gyro_on = np.array([c.gyroscopic_enabled for c in configs])
        self.drag = np.array([c.drag_coefficients for c in configs], dtype=float).T.copy()
        self.k_rotor_drag = _col([c.rotor_drag_coefficient for c in configs])
        self.parasitic = np.array([c.parasitic_drag_coefficients for c in configs],
                                  dtype=float).T.copy()
        self.w_max = _col([c.max_rotor_speed for c in configs])
        self.w_max_sq = self.w_max ** 2
        self.max_tilt = _col([c.max_tilt_crash for c in configs])
        self.crash_speed = _col([c.crash_speed for c in configs])
        tau = _col([c.motor_time_constant for c in configs])
        h = self.h
        with np.errstate(divide='ignore'):
            self.decay_full = np.where(tau > 0.0, np.exp(-h / tau), 0.0)
            self.decay_half = np.where(tau > 0.0, np.exp(-(0.5 * h) / tau), 0.0)
        #: ``quad_kernels.plant`` when the compiled kernels are on (``kernels.kernels_enabled``),
        #: else None (the numpy path); its (B, NC) per-case constants, packed from the arrays
        #: above (the same floats)
        self._kernel = kernels.plant_kernel()
        self.kernel_constants = self._kernel.pack(self) if self._kernel is not None else None
        #: ``quad_kernels.check`` for ``check`` when the kernels are on, else None; its work arrays
        #: (with levels made from ``max_tilt`` here: the limits are fixed for the batch)
        self._check_kernel = kernels.kernel('check')
        self._check_work: tuple[Array, ...] = (
            self._check_kernel.work(self) if self._check_kernel is not None else ())
        self.state = layout.rows(13, self.n)
        self.rotor_speeds = layout.rows(4, self.n)
        #: the rotation of ``state`` made by ``odometry`` (reused by the step's first stage)
        self._rotation: Array | None = None
        #: the RK4 stage derivatives and stage state, reused every step (a fresh 4 x 13 x B
        #: array per step is above malloc's mmap threshold from B = 300: page faults)
        self._k = np.empty((4, 13, self.n))
        self._stage = np.empty((13, self.n))
        self.reset()

    def reset(self) -> None:
        """Every case back to its initial condition, at rest (``Plant.reset``)."""
        for i, c in enumerate(self.configs):
            self.reset_case(i, c)

    def reset_case(self, i: int, c: PlantConfig | None = None) -> None:
        """Case ``i`` back to its initial condition (also used to park a failed case)."""
        c = self.configs[i] if c is None else c
        q = quaternion_wxyz_from_euler(*c.initial_euler)
        self.state[:, i] = (*c.initial_position, 0.0, 0.0, 0.0, *q, 0.0, 0.0, 0.0)
        self.rotor_speeds[:, i] = min(c.vehicle.hover_rotor_speed, c.max_rotor_speed)
        self._rotation = None

    # --- outputs ------------------------------------------------------------------------
    def odometry(self, out: Array) -> Array:
        """The published state (``Plant.odometry_row``) into ``out`` (13, B)."""
        s = self.state
        m = rotation_matrix(s[6], s[7:10])
        self._rotation = m
        out[0:3] = s[0:3]
        out[3:6] = s[7:10]
        out[6] = s[6]
        out[7:10] = _transpose_times(m, s[3:6])
        out[10:13] = s[10:13]
        return out

    def rotation_of_state(self) -> Array | None:
        """The (3, 3, B) rotation of the state's quaternion ``odometry`` made (None before
        it, or once the state changed); read only."""
        return self._rotation

    # --- inputs -------------------------------------------------------------------------
    def _forward(self, w_sq: Array) -> tuple[Array, Array, Array, Array]:
        s1, s2, s3, s4 = w_sq
        return (self.lam * (s1 + s2 + s3 + s4), self.lam_arm * (s4 - s2),
                self.lam_arm * (s3 - s1), self.mu * (-s1 + s2 - s3 + s4))

    def _inverse(self, u: Sequence[Array]) -> tuple[Array, Array]:
        """``mixer.inverse``: clamped w^2 (4, B) and the saturation flags."""
        total = u[0] / self.lam
        roll = u[1] / self.lam_arm
        pitch = u[2] / self.lam_arm
        yaw = u[3] / self.mu
        odd = 0.5 * (total - yaw)
        even = 0.5 * (total + yaw)
        raw = np.empty((4, self.n))
        np.subtract(odd, pitch, out=raw[0])
        np.subtract(even, roll, out=raw[1])
        np.add(odd, pitch, out=raw[2])
        np.add(even, roll, out=raw[3])
        raw *= 0.5
        low = 0.0 > raw
        s = np.where(low, 0.0, raw)
        high = self.w_max_sq < s
        low |= high
        return np.where(high, self.w_max_sq, s), np.asarray(low.any(axis=0))

    def _gyro(self, w: Array) -> Array:
        w1, w2, w3, w4 = w
        return np.where(self.gyro_on, self.rotor_inertia * (-w1 + w2 - w3 + w4), 0.0)

    def _rotor_set(self, speeds: Array) -> _RotorSet:
        """``Plant._rotor_inputs`` of actual speeds (motor dynamics)."""
        w_sq = speeds * speeds
        return _RotorSet(self, w_sq, speeds, self._forward(w_sq), self._gyro(speeds))

    # --- dynamics -----------------------------------------------------------------------
    def _rhs(self, s: Array, wind: Array, rs: _RotorSet, out: Array,
             m: Array | None = None) -> tuple[Array, Any, Any, Any, Any, Any, Any, Any]:
        """State derivative of ``s`` into ``out`` (13, B) and the aerodynamic terms
        ``(fw, twx, twy, twz, fdx, fdy, fdz)`` (``quad_sim.plant._dynamics``); ``m``: the
        rotation of ``s`` if already made.  Vector quantities are (3, B) / (4, B) arrays, one
        numpy call per expression for the three axes or four rotors, each element's
        operations those of the scalar code in its order."""
        st = self.structure
        qw = s[6]
        if m is None:
            m = rotation_matrix(qw, s[7:10])
        air = _transpose_times(m, wind - s[3:6])        # R^T (v_wind - v)
        arm = self.arm
        ax, ay, az = air
        a2 = air * air                                  # ax^2, ay^2, az^2
        if st.rotor_aero:
            lw = arm * s[10:13]                         # l p, l q, l r
            lr = lw[2]
            lqp = lw[1::-1]                             # l q, l p
            axy = air[1::-1]                            # ay, ax
            n = self.n
            # lateral components: rotor 1 ay - l r, 2 ax - l r, 3 ay + l r, 4 ax + l r
            lat = np.empty((4, n))
            np.subtract(axy, lr, out=lat[0:2])
            np.add(axy, lr, out=lat[2:4])
            lat *= lat
            # axial: az + l q + vd, az + l p + vd, az - l q + vd, az - l p + vd
            axial = np.empty((4, n))
            np.add(az, lqp, out=axial[0:2])
            np.subtract(az, lqp, out=axial[2:4])
            axial += rs.vd
            # Vhat^2: rotors 1, 3: axial^2 + ax^2 + ry^2; rotors 2, 4: axial^2 + rx^2 + ay^2
            vhat_sq = axial * axial
            vhat_sq[0::2] += a2[0]
            vhat_sq[1::2] += lat[1::2]
            vhat_sq[0::2] += lat[0::2]
            vhat_sq[1::2] += a2[1]
            fwr = np.sqrt(vhat_sq)
            fwr -= rs.vd
            fwr *= rs.rv
            mw = self.k_wind * vhat_sq
            mw -= rs.mus
            fw: Any = fwr[0] + fwr[1] + fwr[2] + fwr[3]
            twxy = fwr[3:1:-1] - fwr[1::-1]             # fw4 - fw2, fw3 - fw1
            twxy *= arm
            twx: Any = twxy[0]
            twy: Any = twxy[1]
            twz: Any = -mw[0] + mw[1] - mw[2] + mw[3]
        else:
            fw = twx = twy = twz = 0.0
        fd = self.drag * air                            # fdx, fdy, fdz
        if st.horizontal:
            plain = fd
            if not self.rotor_drag_all or not self.horizontal_all:
                fd = fd.copy()
            if st.rotor_drag:
                lr = arm * s[12]
                xy = np.empty((2, 4, self.n))
                x, y = xy
                x[0::2] = ax
                np.subtract(lr, ax, out=x[1])
                np.add(lr, ax, out=x[3])
                y[1::2] = ay
                np.subtract(lr, ay, out=y[0])
                np.add(lr, ay, out=y[2])
                assert rs.kxy is not None
                f = rs.kxy * xy                         # (f1x..f4x), (f1y..f4y)
                h = f[:, 0] + f[:, 1]
                h += f[:, 2]
                h += f[:, 3]
                fd[0:2] += h
                with_drag = twz + arm * (f[1, 0] + f[0, 1] - f[1, 2] - f[0, 3])
                if self.rotor_drag_all:
                    twz = with_drag
                else:     # a case without rotor drag keeps the floats that skip it
                    twz = np.where(self.rotor_drag_on, with_drag, twz)
                    fd = np.where(self.rotor_drag_on, fd, plain)
            speed = np.sqrt(a2[0] + a2[1] + a2[2])
            fd += self.parasitic * speed * air
            if not self.horizontal_all:
                fd = np.where(self.horizontal_on, fd, plain)
        fdx, fdy, fdz = fd
        u = rs.u
        f_axial = u[0] + fw + fdz
        np.divide(_times(m, fdx, fdy, f_axial), self.mass, out=out[3:6])
        out[5] -= self.gravity
        out[0:3] = s[3:6]
        # q' = 1/2 q (x) [0, p, q, r]
        qv, w = s[7:10], s[10:13]
        prod = qv * w                                   # qx p, qy q, qz r
        np.negative(prod[0], out=out[6])
        out[6] -= prod[1]
        out[6] -= prod[2]
        out[6] *= 0.5
        qe, we = s[_QE], s[_WE]
        dq = qw * w
        dq += qe[1:4] * we[2:5]                         # qy r, qz p, qx q
        dq -= qe[2:5] * we[1:4]                         # qz q, qx r, qy p
        np.multiply(0.5, dq, out=out[7:10])
        p, q, r = w
        gyro = rs.gyro
        np.divide(self.iy_iz * q * r + gyro * q + u[1] + twx, self.ix, out=out[10])
        np.divide(self.iz_ix * p * r - gyro * p + u[2] + twy, self.iy, out=out[11])
        np.divide(self.ix_iy * p * q + u[3] + twz, self.iz, out=out[12])
        return out, fw, twx, twy, twz, fdx, fdy, fdz

    def _report(self, aero: tuple, wrench: Array) -> None:
        """The wind wrench of the step (``StepReport.wrench_row``) into ``wrench`` (6, B)."""
        _, fw, twx, twy, twz, fdx, fdy, fdz = aero
        wrench[0], wrench[1] = fdx, fdy
        wrench[2] = fw + fdz
        wrench[3], wrench[4], wrench[5] = twx, twy, twz

    def _motor_speeds(self, w_cmd: Array) -> tuple[Array, Array]:
        """``Plant._motor_speeds``: exact speeds (4, B) at t + h/2 and t + h, clamped."""
        w0 = self.rotor_speeds
        if self.structure.slew_limit:   # per element through the scalar function (rare)
            h = self.h
            half, full = np.empty_like(w0), np.empty_like(w0)
            for j in range(4):
                a, b = w0[j].tolist(), w_cmd[j].tolist()
                half[j] = [motor_response(x, y, 0.5 * h, c.motor_time_constant,
                                          c.motor_slew_limit)
                           for x, y, c in zip(a, b, self.configs)]
                full[j] = [motor_response(x, y, h, c.motor_time_constant, c.motor_slew_limit)
                           for x, y, c in zip(a, b, self.configs)]
        else:
            half = w_cmd + (w0 - w_cmd) * self.decay_half
            full = w_cmd + (w0 - w_cmd) * self.decay_full
        w_max = self.w_max
        return (np.minimum(np.maximum(half, 0.0), w_max),
                np.minimum(np.maximum(full, 0.0), w_max))

    def step(self, control: Sequence[Array], wind: Array, wrench: Array, rotors: Array,
             integrate: bool = True) -> None:
        """Apply ``control`` (U1..U4) and ``wind`` (3, B) over one step (RK4), writing the
        step's wind wrench (6, B) and rotor row (5, B: speeds, saturated); with
        ``integrate`` False only report (the last step, ``Plant.apply``).  With the kernel
        (``kernels.kernels_enabled``) ``state`` and ``rotor_speeds`` are updated in place;
        the numpy path makes a new ``state`` array."""
        if self._kernel is not None:
            self._rotation = None
            self._kernel.step(self, control, wind, wrench, rotors, integrate)
            return
        w_sq, saturated = self._inverse(control)
        rotors[4] = saturated
        s0 = self.state
        m0, self._rotation = self._rotation, None
        k = self._k
        k1 = k[0]
        speeds = np.sqrt(w_sq)
        if self.structure.motor_dynamics:
            w0 = self.rotor_speeds.copy()
            rs0 = self._rotor_set(w0)
            aero = self._rhs(s0, wind, rs0, k1, m0)
            rotors[0:4] = w0
            self._report(aero, wrench)
            if not integrate:
                return
            w_half, w_full = self._motor_speeds(speeds)
            rsh, rs1 = self._rotor_set(w_half), self._rotor_set(w_full)
            self.rotor_speeds[:] = w_full
        else:
            u = self._forward(w_sq)
            rs0 = _RotorSet(self, w_sq, speeds, u, self._gyro(speeds))
            aero = self._rhs(s0, wind, rs0, k1, m0)
            rotors[0:4] = speeds
            self._report(aero, wrench)
            if not integrate:
                return
            self.rotor_speeds[:] = speeds
            rsh = rs1 = rs0
        h = self.h
        half = 0.5 * h
        stage = np.multiply(half, k1, out=self._stage)
        stage += s0
        k2 = self._rhs(stage, wind, rsh, k[1])[0]
        np.multiply(half, k2, out=stage)
        stage += s0
        k3 = self._rhs(stage, wind, rsh, k[2])[0]
        np.multiply(h, k3, out=stage)
        stage += s0
        k4 = self._rhs(stage, wind, rs1, k[3])[0]
        k2 *= 2.0
        k3 *= 2.0
        k1 += k2
        k1 += k3
        k1 += k4
        k1 *= h / 6.0
        s = s0 + k1
        norm = np.sqrt(s[6] * s[6] + s[7] * s[7] + s[8] * s[8] + s[9] * s[9])
        ok = norm > 0.0
        s[6:10] = np.where(ok, s[6:10] / np.where(ok, norm, 1.0), s[6:10])
        self.state = s

    def check(self) -> tuple[Array, list[str | None]]:
        """``Plant._check`` over the batch on the new state: ground contact clamps the state;
        returns the failed mask and, per case, the failure text (None = fine)."""
        if self._check_kernel is not None:
            return self._checked_by_kernel(self._check_kernel)
        s = self.state
        finite = np.isfinite(s).all(axis=0)
        ground = finite & (s[2] < 0.0)
        failed = ~finite
        reasons: list[str | None] = [None] * self.n
        if ground.any():
            speed = np.sqrt(s[3] ** 2 + s[4] ** 2 + s[5] ** 2)
            crash = ground & (speed > self.crash_speed)
            for i in np.flatnonzero(crash):
                reasons[i] = _crash_text(self.configs[i], float(speed[i]))
            failed |= crash
            s[2:6, ground] = 0.0
        qx, qy = s[7], s[8]
        cos_tilt = 1.0 - 2.0 * (qx * qx + qy * qy)
        cos_tilt = np.where(cos_tilt < 1.0, cos_tilt, 1.0)
        tilt = np.arccos(np.where(cos_tilt > -1.0, cos_tilt, -1.0))
        tilted = finite & ~failed & (tilt > self.max_tilt)
        for i in np.flatnonzero(tilted):
            reasons[i] = _tilt_text(self.configs[i], float(cos_tilt[i]))
        for i in np.flatnonzero(~finite):
            reasons[i] = 'non-finite state'
        return failed | tilted, reasons

    def _checked_by_kernel(self, kernel: Any) -> tuple[Array, list[str | None]]:
        """``check`` through ``quad_kernels.check``: the same clamped state, mask and texts."""
        code, speed, cos_tilt = self._check_work[:3]
        failures = kernel.check(self, *self._check_work)
        reasons: list[str | None] = [None] * self.n
        failed = code != kernel.FINE
        if failures:
            for i in np.flatnonzero(failed).tolist():
                if code[i] == kernel.NON_FINITE:
                    reasons[i] = 'non-finite state'
                elif code[i] == kernel.CRASH:
                    reasons[i] = _crash_text(self.configs[i], float(speed[i]))
                else:
                    reasons[i] = _tilt_text(self.configs[i], float(cos_tilt[i]))
        return failed, reasons


def _crash_text(config: PlantConfig, speed: float) -> str:
    """``Plant._check``'s text for a ground contact above the crash speed."""
    return (f'ground contact at {speed:.2f} m/s (crash speed '
            f'{config.crash_speed:g} m/s)')


def _tilt_text(config: PlantConfig, cos_tilt: float) -> str:
    """``Plant._check``'s text for a tilt beyond the limit (``cos_tilt``: its cosine)."""
    return (f'tilt {math.acos(max(-1.0, min(1.0, cos_tilt))):.2f} rad '
            f'beyond max_tilt_crash = {config.max_tilt_crash:g} rad')


def plant_configs(params: Sequence[Mapping[str, Any]]) -> list[PlantConfig]:
    """The scalar plant configs of the cases (``PlantConfig.from_params``)."""
    return [PlantConfig.from_params(p) for p in params]
