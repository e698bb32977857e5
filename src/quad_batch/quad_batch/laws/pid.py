"""Batched ``quad_control.laws.pid``: the cascaded PID baseline, position and attitude."""
from __future__ import annotations

import numpy as np

from quad_common.measurement import Measurement
from quad_common.samples import AttitudeCommand, AttitudeSetpoint, ControlInput, ReferenceSample
from quad_kernels import layout

from .. import kernels
from .common import (
    Inertia,
    Params,
    as_tuple,
    attitude_kernel_inputs,
    check_params,
    column,
    columns,
    position_kernel_inputs,
    reference_angles,
    torques_from_virtual,
    wrap_angle,
)

Vec3 = tuple[np.ndarray, np.ndarray, np.ndarray]


def _position_gains(params: Params) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """kp, kd, ki per world axis (x and y from pid_gains_xy, z from pid_gains_z), (3, B)."""
    xy, z = columns(params, 'pid_gains_xy', 3), columns(params, 'pid_gains_z', 3)
    return tuple(np.stack((xy[j], xy[j], z[j])) for j in range(3))  # type: ignore[return-value]


class BatchedPidPositionLaw:
    """``PidPositionLaw`` over B cases."""

    def __init__(self, params: Params) -> None:
        params = check_params(params)
        self.cases = len(params)
        self.mass = column(params, 'mass')
        self.gravity = column(params, 'gravity')
        self.dt = column(params, 'time_step')
        self.max_tilt = column(params, 'max_tilt')
        if not (self.max_tilt > 0.0).all():
            raise ValueError('max_tilt must be positive')
        self._neg_max_tilt = -self.max_tilt
        self.min_thrust = column(params, 'min_thrust')
        self.max_thrust = column(params, 'max_thrust')
        self.kp, self.kd, self.ki = _position_gains(params)
        self._integral = np.zeros((3, self.cases))
        self._e = np.empty((3, self.cases))
        self._de = np.empty((3, self.cases))
        self._tmp = np.empty((3, self.cases))
        #: ``quad_kernels.control`` when the compiled kernels are on, with this law's constants
        self._kernel = kernels.kernel('control')
        self._pack()

    def _pack(self) -> None:
        if self._kernel is not None:
            self._packed = self._kernel.pack_pid_position(self)

    def update(self, params: Params) -> None:
        """New gains from the next step; the integral is kept."""
        self.kp, self.kd, self.ki = _position_gains(check_params(params))
        self._pack()

    def step(self, meas: Measurement, ref: ReferenceSample, disturbance: Vec3
             ) -> AttitudeSetpoint:
        """``PidPositionLaw.step`` per case."""
        if self._kernel is not None:
            return self._step_kernel(meas, ref, disturbance)
        m = self.mass
        pos, vel = meas.position, meas.velocity
        e, de, tmp, integral = self._e, self._de, self._tmp, self._integral
        np.subtract(pos[0], ref.x, out=e[0])
        np.subtract(pos[1], ref.y, out=e[1])
        np.subtract(pos[2], ref.z, out=e[2])
        np.subtract(vel[0], ref.vx, out=de[0])
        np.subtract(vel[1], ref.vy, out=de[1])
        np.subtract(vel[2], ref.vz, out=de[2])
        # a_ref - kp e - kd e' - ki int(e) - d, left to right
        acc = np.empty((3, self.cases))
        acc[0], acc[1], acc[2] = ref.ax, ref.ay, ref.az
        acc -= np.multiply(self.kp, e, out=tmp)
        acc -= np.multiply(self.kd, de, out=tmp)
        acc -= np.multiply(self.ki, integral, out=tmp)
        tmp[0], tmp[1], tmp[2] = disturbance
        acc -= tmp
        with np.errstate(divide='ignore', invalid='ignore', over='ignore'):
            thrust = np.add(acc[2], self.gravity)
            thrust *= m
            thrust /= meas.thrust_axis[2]
            lo, hi = self.min_thrust, self.max_thrust   # min(max(x, lo), hi); may be 0
            thrust = np.where(lo > thrust, lo, thrust)
            thrust = np.where(hi < thrust, hi, thrust)
            u = np.multiply(m, acc[:2])
            u /= thrust
            np.copyto(u, 0.0, where=thrust <= 0.0)      # no thrust: level attitude
            angles = reference_angles(u[0], u[1], meas.euler[2], self.max_tilt,
                                      self._neg_max_tilt)
        integral += np.multiply(self.dt, e, out=tmp)
        return AttitudeSetpoint(angles[0], angles[1], ref.yaw, thrust)

    def _step_kernel(self, meas: Measurement, ref: ReferenceSample, disturbance: Vec3
                     ) -> AttitudeSetpoint:
        """``step`` in one call of ``quad_kernels.control.pid_position`` (the same floats)."""
        k, n = self._kernel, self.cases
        assert k is not None
        out = layout.rows(3, n)
        k.pid_position(position_kernel_inputs(k, meas, ref, disturbance, n),
                       self._integral, self._packed, out)
        return AttitudeSetpoint(out[0], out[1], ref.yaw, out[2])


class BatchedPidAttitudeLaw:
    """``PidAttitudeLaw`` over B cases (one gain triple per case for the three angles)."""

    def __init__(self, params: Params) -> None:
        params = check_params(params)
        self.cases = len(params)
        self.inertia = Inertia(params)
        self.dt = column(params, 'time_step')
        self._set_gains(params)
        self._integral = np.zeros((3, self.cases))
        self._tmp = np.empty((3, self.cases))
        self._d = np.empty((3, self.cases))
        #: ``quad_kernels.control`` when the compiled kernels are on, with this law's constants
        self._kernel = kernels.kernel('control')
        self._pack()

    def _set_gains(self, params: Params) -> None:
        kp, kd, ki = columns(params, 'pid_gains_attitude', 3)
        self.neg_kp, self.kd, self.ki = -kp, kd, ki

    def _pack(self) -> None:
        if self._kernel is not None:
            self._packed = self._kernel.pack_pid_attitude(self)

    def update(self, params: Params) -> None:
        """New gains from the next step; the integral is kept."""
        self._set_gains(check_params(params))
        self._pack()

    def step(self, meas: Measurement, setpoint: AttitudeSetpoint, disturbance: Vec3
             ) -> AttitudeCommand:
        """``PidAttitudeLaw.step`` per case."""
        if self._kernel is not None:
            return self._step_kernel(meas, setpoint, disturbance)
        angles, rates = meas.euler, meas.euler_rates
        tmp, integral, d = self._tmp, self._integral, self._d
        np.subtract(angles[0], setpoint[0], out=tmp[0])
        np.subtract(angles[1], setpoint[1], out=tmp[1])
        np.subtract(angles[2], setpoint[2], out=tmp[2])
        err = wrap_angle(tmp)
        d[0], d[1], d[2] = rates
        # -kp err - kd rate - ki int(err): (-kp) err, as Python parses -kp * err
        v = np.multiply(self.neg_kp, err)
        v -= np.multiply(self.kd, d, out=tmp)
        v -= np.multiply(self.ki, integral, out=tmp)
        integral += np.multiply(self.dt, err, out=tmp)
        d[0], d[1], d[2] = disturbance
        v -= d
        torque = torques_from_virtual(v, rates, self.inertia)
        return AttitudeCommand(ControlInput(setpoint.thrust, *as_tuple(torque)), as_tuple(v))

    def _step_kernel(self, meas: Measurement, setpoint: AttitudeSetpoint, disturbance: Vec3
                     ) -> AttitudeCommand:
        """``step`` in one call of ``quad_kernels.control.pid_attitude`` (the same floats)."""
        k, n = self._kernel, self.cases
        assert k is not None
        out = layout.rows(6, n)
        k.pid_attitude(attitude_kernel_inputs(k, meas, setpoint, disturbance, n),
                       self._integral, self._packed, out)
        v, torque = out[:3], out[3:]
        return AttitudeCommand(ControlInput(setpoint.thrust, *as_tuple(torque)), as_tuple(v))
