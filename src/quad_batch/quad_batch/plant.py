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
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from quad_common.rotations import quaternion_wxyz_from_euler
from quad_sim.plant import PlantConfig, motor_response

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


class _RotorSet:
    """Per-rotor quantities that stay fixed over the RK4 stages that use one set of speeds:
    thrusts, U, the gyroscopic coefficient and the parts of the wind effect that depend on
    the speeds alone (``vd``, ``2 rho A vd``, ``mu w^2``, ``k_d w``)."""

    __slots__ = ('u', 'gyro', 'vd', 'rv', 'mus', 'kw')

    def __init__(self, plant: 'BatchPlant', w_sq: Sequence[Array], speeds: Sequence[Array],
                 u: Sequence[Array], gyro: Array) -> None:
        lam = plant.lam
        self.u = u
        self.gyro = gyro
        vd, rv, mus = [], [], []
        for s in w_sq:
            ft = lam * s
            d = np.sqrt(np.where(ft > 0.0, ft, 0.0) / plant.rho_area2)
            vd.append(d)
            rv.append(plant.rho_area2 * d)
            mus.append(plant.mu * s)
        self.vd, self.rv, self.mus = vd, rv, mus
        self.kw = [plant.k_rotor_drag * w for w in speeds] if plant.structure.rotor_drag else []


class BatchPlant:
    """B plants stepped together; ``step`` applies (B,) controls and winds over one dt."""

    def __init__(self, configs: Sequence[PlantConfig]) -> None:
        structures = {PlantStructure.of(c) for c in configs}
        if len(structures) != 1:
            raise ValueError('a batch needs one plant structure, got '
                             f'{sorted(map(str, structures))}')
        steps = {c.time_step for c in configs}
        if len(steps) != 1:
            raise ValueError('a batch needs one time step')
        self.structure = structures.pop()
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
        self.state = np.empty((13, self.n))
        self.rotor_speeds = np.empty((4, self.n))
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

    # --- outputs ------------------------------------------------------------------------
    def odometry(self, out: Array) -> Array:
        """The published state (``Plant.odometry_row``) into ``out`` (13, B)."""
        s = self.state
        qw, qx, qy, qz = s[6], s[7], s[8], s[9]
        R = rotation(qw, qx, qy, qz)
        vx, vy, vz = s[3], s[4], s[5]
        out[0:3] = s[0:3]
        out[3], out[4], out[5], out[6] = qx, qy, qz, qw
        out[7] = R[0] * vx + R[3] * vy + R[6] * vz
        out[8] = R[1] * vx + R[4] * vy + R[7] * vz
        out[9] = R[2] * vx + R[5] * vy + R[8] * vz
        out[10:13] = s[10:13]
        return out

    # --- inputs -------------------------------------------------------------------------
    def _forward(self, w_sq: Sequence[Array]) -> tuple[Array, Array, Array, Array]:
        s1, s2, s3, s4 = w_sq
        return (self.lam * (s1 + s2 + s3 + s4), self.lam_arm * (s4 - s2),
                self.lam_arm * (s3 - s1), self.mu * (-s1 + s2 - s3 + s4))

    def _inverse(self, u: Sequence[Array]) -> tuple[list[Array], Array]:
        """``mixer.inverse``: clamped w^2 and the saturation flags."""
        total = u[0] / self.lam
        roll = u[1] / self.lam_arm
        pitch = u[2] / self.lam_arm
        yaw = u[3] / self.mu
        odd = 0.5 * (total - yaw)
        even = 0.5 * (total + yaw)
        raw = (0.5 * (odd - pitch), 0.5 * (even - roll), 0.5 * (odd + pitch),
               0.5 * (even + roll))
        w_max_sq = self.w_max_sq
        out = []
        saturated = np.zeros(self.n, dtype=bool)
        for s in raw:
            low = 0.0 > s
            s = np.where(low, 0.0, s)
            high = w_max_sq < s
            out.append(np.where(high, w_max_sq, s))
            saturated |= low | high
        return out, saturated

    def _gyro(self, w1: Array, w2: Array, w3: Array, w4: Array) -> Array:
        return np.where(self.gyro_on, self.rotor_inertia * (-w1 + w2 - w3 + w4), 0.0)

    def _rotor_set(self, speeds: Sequence[Array]) -> _RotorSet:
        """``Plant._rotor_inputs`` of actual speeds (motor dynamics)."""
        w_sq = [w * w for w in speeds]
        return _RotorSet(self, w_sq, speeds, self._forward(w_sq), self._gyro(*speeds))

    # --- dynamics -----------------------------------------------------------------------
    def _rhs(self, s: Array, wind: Array, rs: _RotorSet, out: Array
             ) -> tuple[Array, Any, Any, Any, Any, Any, Any, Any]:
        """State derivative of ``s`` into ``out`` (13, B) and the aerodynamic terms
        ``(fw, twx, twy, twz, fdx, fdy, fdz)`` (``quad_sim.plant._dynamics``)."""
        st = self.structure
        vx, vy, vz = s[3], s[4], s[5]
        qw, qx, qy, qz = s[6], s[7], s[8], s[9]
        p, q, r = s[10], s[11], s[12]
        R = rotation(qw, qx, qy, qz)
        dvx, dvy, dvz = wind[0] - vx, wind[1] - vy, wind[2] - vz
        ax = R[0] * dvx + R[3] * dvy + R[6] * dvz
        ay = R[1] * dvx + R[4] * dvy + R[7] * dvz
        az = R[2] * dvx + R[5] * dvy + R[8] * dvz
        arm = self.arm
        if st.rotor_aero:
            lp, lq, lr = arm * p, arm * q, arm * r
            ax2, ay2 = ax * ax, ay * ay
            vd, rv, mus, kd = rs.vd, rs.rv, rs.mus, self.k_wind
            sqrt = np.sqrt
            # rotor 1 (+x): a = (ax, ay - l r, az + l q)
            ry = ay - lr
            axial = az + lq + vd[0]
            vhat_sq = axial * axial + ax2 + ry * ry
            fw0 = rv[0] * (sqrt(vhat_sq) - vd[0])
            mw0 = kd * vhat_sq - mus[0]
            # rotor 2 (-y): a = (ax - l r, ay, az + l p)
            rx = ax - lr
            axial = az + lp + vd[1]
            vhat_sq = axial * axial + rx * rx + ay2
            fw1 = rv[1] * (sqrt(vhat_sq) - vd[1])
            mw1 = kd * vhat_sq - mus[1]
            # rotor 3 (-x): a = (ax, ay + l r, az - l q)
            ry = ay + lr
            axial = az - lq + vd[2]
            vhat_sq = axial * axial + ax2 + ry * ry
            fw2 = rv[2] * (sqrt(vhat_sq) - vd[2])
            mw2 = kd * vhat_sq - mus[2]
            # rotor 4 (+y): a = (ax + l r, ay, az - l p)
            rx = ax + lr
            axial = az - lp + vd[3]
            vhat_sq = axial * axial + rx * rx + ay2
            fw3 = rv[3] * (sqrt(vhat_sq) - vd[3])
            mw3 = kd * vhat_sq - mus[3]
            fw: Any = fw0 + fw1 + fw2 + fw3
            twx: Any = arm * (fw3 - fw1)
            twy: Any = arm * (fw2 - fw0)
            twz: Any = -mw0 + mw1 - mw2 + mw3
        else:
            fw = twx = twy = twz = 0.0
        drag = self.drag
        fdx, fdy, fdz = drag[0] * ax, drag[1] * ay, drag[2] * az
        if st.horizontal:
            if st.rotor_drag:
                lr = arm * r
                k1, k2, k3, k4 = rs.kw
                f1x, f1y = k1 * ax, -k1 * (lr - ay)
                f2x, f2y = -k2 * (lr - ax), k2 * ay
                f3x, f3y = k3 * ax, k3 * (lr + ay)
                f4x, f4y = k4 * (lr + ax), k4 * ay
                fdx = fdx + (f1x + f2x + f3x + f4x)
                fdy = fdy + (f1y + f2y + f3y + f4y)
                twz = twz + arm * (f1y + f2x - f3y - f4x)
            speed = np.sqrt(ax * ax + ay * ay + az * az)
            c = self.parasitic
            fdx = fdx + c[0] * speed * ax
            fdy = fdy + c[1] * speed * ay
            fdz = fdz + c[2] * speed * az
        u = rs.u
        f_axial = u[0] + fw + fdz
        mass = self.mass
        out[0:3] = s[3:6]
        np.divide(R[0] * fdx + R[1] * fdy + R[2] * f_axial, mass, out=out[3])
        np.divide(R[3] * fdx + R[4] * fdy + R[5] * f_axial, mass, out=out[4])
        np.subtract((R[6] * fdx + R[7] * fdy + R[8] * f_axial) / mass, self.gravity, out=out[5])
        gyro = rs.gyro
        np.multiply(0.5, -qx * p - qy * q - qz * r, out=out[6])
        np.multiply(0.5, qw * p + qy * r - qz * q, out=out[7])
        np.multiply(0.5, qw * q + qz * p - qx * r, out=out[8])
        np.multiply(0.5, qw * r + qx * q - qy * p, out=out[9])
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

    def _motor_speeds(self, w_cmd: Sequence[Array]) -> tuple[list[Array], list[Array]]:
        """``Plant._motor_speeds``: exact speeds at t + h/2 and t + h, clamped."""
        w0 = self.rotor_speeds
        if self.structure.slew_limit:   # per element through the scalar function (rare)
            h = self.h
            half, full = [], []
            for j in range(4):
                a, b = w0[j].tolist(), w_cmd[j].tolist()
                half.append(np.array([motor_response(x, y, 0.5 * h, c.motor_time_constant,
                                                     c.motor_slew_limit)
                                      for x, y, c in zip(a, b, self.configs)]))
                full.append(np.array([motor_response(x, y, h, c.motor_time_constant,
                                                     c.motor_slew_limit)
                                      for x, y, c in zip(a, b, self.configs)]))
        else:
            half = [b + (w0[j] - b) * self.decay_half for j, b in enumerate(w_cmd)]
            full = [b + (w0[j] - b) * self.decay_full for j, b in enumerate(w_cmd)]
        w_max = self.w_max
        return ([np.minimum(np.maximum(w, 0.0), w_max) for w in half],
                [np.minimum(np.maximum(w, 0.0), w_max) for w in full])

    def step(self, control: Sequence[Array], wind: Array, wrench: Array, rotors: Array,
             integrate: bool = True) -> None:
        """Apply ``control`` (U1..U4) and ``wind`` (3, B) over one step (RK4), writing the
        step's wind wrench (6, B) and rotor row (5, B: speeds, saturated); with
        ``integrate`` False only report (the last step, ``Plant.apply``)."""
        w_sq, saturated = self._inverse(control)
        rotors[4] = saturated
        s0 = self.state
        k1 = np.empty_like(s0)
        if self.structure.motor_dynamics:
            speeds = [np.sqrt(x) for x in w_sq]   # the command
            w0 = [self.rotor_speeds[j].copy() for j in range(4)]
            rs0 = self._rotor_set(w0)
            aero = self._rhs(s0, wind, rs0, k1)
            rotors[0:4] = w0
            self._report(aero, wrench)
            if not integrate:
                return
            w_half, w_full = self._motor_speeds(speeds)
            rsh, rs1 = self._rotor_set(w_half), self._rotor_set(w_full)
            self.rotor_speeds[:] = w_full
        else:
            speeds = [np.sqrt(x) for x in w_sq]
            u = self._forward(w_sq)
            rs0 = _RotorSet(self, w_sq, speeds, u, self._gyro(*speeds))
            aero = self._rhs(s0, wind, rs0, k1)
            rotors[0:4] = speeds
            self._report(aero, wrench)
            if not integrate:
                return
            self.rotor_speeds[:] = speeds
            rsh = rs1 = rs0
        h = self.h
        half = 0.5 * h
        k2 = self._rhs(s0 + half * k1, wind, rsh, np.empty_like(s0))[0]
        k3 = self._rhs(s0 + half * k2, wind, rsh, np.empty_like(s0))[0]
        k4 = self._rhs(s0 + h * k3, wind, rs1, np.empty_like(s0))[0]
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
        s = self.state
        finite = np.isfinite(s).all(axis=0)
        ground = finite & (s[2] < 0.0)
        failed = ~finite
        reasons: list[str | None] = [None] * self.n
        if ground.any():
            speed = np.sqrt(s[3] ** 2 + s[4] ** 2 + s[5] ** 2)
            crash = ground & (speed > self.crash_speed)
            for i in np.flatnonzero(crash):
                reasons[i] = (f'ground contact at {float(speed[i]):.2f} m/s (crash speed '
                              f'{self.configs[i].crash_speed:g} m/s)')
            failed |= crash
            s[2:6, ground] = 0.0
        qx, qy = s[7], s[8]
        cos_tilt = 1.0 - 2.0 * (qx * qx + qy * qy)
        cos_tilt = np.where(cos_tilt < 1.0, cos_tilt, 1.0)
        tilt = np.arccos(np.where(cos_tilt > -1.0, cos_tilt, -1.0))
        tilted = finite & ~failed & (tilt > self.max_tilt)
        for i in np.flatnonzero(tilted):
            reasons[i] = (f'tilt {math.acos(max(-1.0, min(1.0, float(cos_tilt[i])))):.2f} rad '
                          f'beyond max_tilt_crash = {self.configs[i].max_tilt_crash:g} rad')
        for i in np.flatnonzero(~finite):
            reasons[i] = 'non-finite state'
        return failed | tilted, reasons


def plant_configs(params: Sequence[Mapping[str, Any]]) -> list[PlantConfig]:
    """The scalar plant configs of the cases (``PlantConfig.from_params``)."""
    return [PlantConfig.from_params(p) for p in params]
