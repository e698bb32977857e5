"""Batched ``quad_control.laws.indi``: incremental nonlinear dynamic inversion, the inner
(Smeur, Chu, de Croon 2016) and outer (Tal and Karaman 2021) loops, their filters and the
mixer-saturation model.  A batch starts together: the first ``step`` of every case is the
scalar law's first step (settled filters, no differencing)."""
from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from quad_common.measurement import Measurement
from quad_common.samples import AttitudeCommand, AttitudeSetpoint, ControlInput, ReferenceSample
from quad_control.laws.indi import INDI_ATTITUDE_PARAMETERS, INDI_POSITION_PARAMETERS

from .common import (
    Inertia,
    Params,
    as_tuple,
    check_params,
    column,
    columns,
    law_parameters,
    virtual_from_torques,
    wrap_angle,
)
from .filters import BatchedLowPass
from .so3 import limit_constants, limit_tilt, roll_pitch_from_axis

Vec3 = tuple[np.ndarray, np.ndarray, np.ndarray]


class BatchedIndiPositionLaw:
    """``IndiPositionLaw`` over B cases (ignores the disturbance, as the scalar does)."""

    def __init__(self, params: Params) -> None:
        params = check_params(params)
        own = law_parameters(params, INDI_POSITION_PARAMETERS)
        self.cases = len(params)
        self.mass = column(params, 'mass')
        self.gravity = column(params, 'gravity')
        self.dt = column(params, 'time_step')
        self.max_tilt = column(params, 'max_tilt')
        self._sin_max, self._cos_max = limit_constants(self.max_tilt)
        self.min_thrust = column(params, 'min_thrust')
        self.max_thrust = column(params, 'max_thrust')
        self._set_gains(own)
        cutoff = column(own, 'indi_accel_filter_cutoff')
        damping = column(own, 'indi_accel_filter_damping')
        self.accel_filter = BatchedLowPass(cutoff, damping, self.dt)
        self.thrust_filter = BatchedLowPass(cutoff, damping, self.dt)
        self.reset()

    def _set_gains(self, own: list[Mapping[str, Any]]) -> None:
        self.kp, self.kd = columns(own, 'indi_kp_pos', 3), columns(own, 'indi_kd_pos', 3)

    def reset(self) -> None:
        """The scalar ``reset``: settled hover, differencing from the next measurement."""
        self._started = False
        self._velocity = np.zeros((3, self.cases))
        self._axis = np.zeros((3, self.cases))
        self._axis[2] = 1.0
        self._thrust = self.mass * self.gravity
        hover = np.zeros((3, self.cases))
        hover[2] = self.mass * self.gravity
        self.accel_filter.reset(np.zeros((3, self.cases)))
        self.thrust_filter.reset(hover)

    def update(self, params: Params) -> None:
        """New gains from the next step; the filters keep their state."""
        self._set_gains(law_parameters(check_params(params), INDI_POSITION_PARAMETERS))

    def step(self, meas: Measurement, ref: ReferenceSample, disturbance: Vec3
             ) -> AttitudeSetpoint:
        """``IndiPositionLaw.step`` per case."""
        vel = np.array(meas.velocity)
        b3 = np.array(meas.thrust_axis)
        if not self._started:
            self._started = True
            a_f, t_f = self.accel_filter.output, self.thrust_filter.output
        else:
            inv_dt = 1.0 / self.dt
            diff = vel - self._velocity
            diff *= inv_dt
            a_f = self.accel_filter.step(diff)
            h = 0.5 * self._thrust
            mean_axis = self._axis + b3
            mean_axis *= h
            t_f = self.thrust_filter.step(mean_axis)
        pos = np.array(meas.position)
        # a_cmd = a_ref + kp (p_ref - p) + kd (v_ref - v), left to right
        p_ref = np.array((ref.x, ref.y, ref.z))
        p_ref -= pos
        p_ref *= self.kp
        a_cmd = np.array((ref.ax, ref.ay, ref.az))
        a_cmd += p_ref
        v_ref = np.array((ref.vx, ref.vy, ref.vz))
        v_ref -= vel
        v_ref *= self.kd
        a_cmd += v_ref
        # T_cmd = T_f + m (a_cmd - a_f)
        t_cmd = a_cmd - a_f
        t_cmd *= self.mass
        t_cmd += t_f
        with np.errstate(invalid='ignore', divide='ignore'):
            thrust = t_cmd[0] * b3[0]
            thrust += t_cmd[1] * b3[1]
            thrust += t_cmd[2] * b3[2]
            lo, hi = self.min_thrust, self.max_thrust
            thrust = np.where(thrust < lo, lo, np.where(thrust > hi, hi, thrust))
            sq = t_cmd * t_cmd
            n = sq[0] + sq[1]
            n += sq[2]
            np.sqrt(n, out=n)
            b3_d = t_cmd / n
            zero = n == 0.0
            if zero.any():
                b3_d[:2, zero] = 0.0
                b3_d[2, zero] = 1.0
            b3_d = limit_tilt(b3_d, self.max_tilt, self._sin_max, self._cos_max)
            roll, pitch = roll_pitch_from_axis(b3_d, ref.yaw)
        # the returned thrust belongs to the caller: keep a copy as the state
        self._velocity, self._axis, self._thrust = vel, b3, thrust.copy()
        return AttitudeSetpoint(roll, pitch, ref.yaw, thrust)


class BatchedIndiAttitudeLaw:
    """``IndiAttitudeLaw`` over B cases (ignores the disturbance, as the scalar does)."""

    def __init__(self, params: Params) -> None:
        params = check_params(params)
        own = law_parameters(params, INDI_ATTITUDE_PARAMETERS)
        self.cases = len(params)
        self.inertia = Inertia(params)
        self.dt = column(params, 'time_step')
        self._set_gains(own)
        w_max = np.array([float(p['max_rotor_speed']) if o['indi_model_saturation'] else 0.0
                          for p, o in zip(params, own)])
        self._mixer = w_max != 0.0
        lam = column(params, 'thrust_coefficient')
        self._lam, self._mu = lam, column(params, 'torque_coefficient')
        self._lam_arm = lam * column(params, 'arm_length')
        self._w_max_sq = w_max * w_max
        cutoff = column(own, 'indi_filter_cutoff')
        damping = column(own, 'indi_filter_damping')
        self.rate_filter = BatchedLowPass(cutoff, damping, self.dt)
        self.torque_filter = BatchedLowPass(cutoff, damping, self.dt)
        self.reset()

    def _set_gains(self, own: list[Mapping[str, Any]]) -> None:
        self.k_att, self.k_rate = columns(own, 'indi_k_att', 3), columns(own, 'indi_k_rate', 3)

    def reset(self) -> None:
        """The scalar ``reset``: settled filters, differencing from the next measurement."""
        self._started = False
        self._rates = np.zeros((3, self.cases))
        self._applied = np.zeros((3, self.cases))
        self.rate_filter.reset(np.zeros((3, self.cases)))
        self.torque_filter.reset(np.zeros((3, self.cases)))

    def update(self, params: Params) -> None:
        """New gains from the next step; the filters keep their state."""
        self._set_gains(law_parameters(check_params(params), INDI_ATTITUDE_PARAMETERS))

    def _applied_torque(self, thrust: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """``mixer_applied((thrust, *tau), ...)[0][1:]`` where the saturation is modelled,
        else ``tau``.  The scalar returns the command itself unless a rotor's ``w^2`` was
        clipped (its tuple comparison is by identity first, so a NaN is not a clip)."""
        if not self._mixer.any():
            return tau
        lam_arm, mu, hi = self._lam_arm, self._mu, self._w_max_sq
        total = thrust / self._lam
        roll = tau[0] / lam_arm
        pitch = tau[1] / lam_arm
        yaw = tau[2] / mu
        odd = total - yaw
        odd *= 0.5
        even = total + yaw
        even *= 0.5
        raw = np.empty((4, self.cases))
        np.subtract(odd, pitch, out=raw[0])
        np.subtract(even, roll, out=raw[1])
        np.add(odd, pitch, out=raw[2])
        np.add(even, roll, out=raw[3])
        raw *= 0.5
        low, high = raw < 0.0, raw > hi
        clipped = (low | high).any(axis=0) & self._mixer
        if not clipped.any():
            return tau
        s = np.where(low, 0.0, np.where(high, hi, raw))
        s1, s2, s3, s4 = s
        out = tau.copy()
        sat = np.empty((3, self.cases))
        np.multiply(lam_arm, s4 - s2, out=sat[0])
        np.multiply(lam_arm, s3 - s1, out=sat[1])
        mix = s2 - s1                                    # -s1 + s2 (commutative)
        mix -= s3
        mix += s4
        np.multiply(mu, mix, out=sat[2])
        np.copyto(out, sat, where=clipped)
        return out

    def step(self, meas: Measurement, setpoint: AttitudeSetpoint, disturbance: Vec3
             ) -> AttitudeCommand:
        """``IndiAttitudeLaw.step`` per case."""
        eta = np.array(meas.body_rates)
        if not self._started:
            self._started = True
            alpha_f, tau_f = self.rate_filter.output, self.torque_filter.output
        else:
            inv_dt = 1.0 / self.dt
            diff = eta - self._rates
            diff *= inv_dt
            alpha_f = self.rate_filter.step(diff)
            tau_f = self.torque_filter.step(self._applied)
        err = np.array((setpoint[0], setpoint[1], setpoint[2]))
        err -= np.array(meas.euler)
        err = wrap_angle(err)
        # alpha_cmd = k_att wrap(sp - angle) - k_rate eta;  tau = tau_f + I (alpha_cmd - alpha_f)
        err *= self.k_att
        err -= self.k_rate * eta
        err -= alpha_f
        err *= self.inertia.diag
        tau = np.add(tau_f, err)
        thrust = setpoint[3]
        with np.errstate(invalid='ignore', divide='ignore'):
            applied = self._applied_torque(thrust, tau)
        # the returned torque belongs to the caller: keep a copy as the state
        self._rates, self._applied = eta, (tau.copy() if applied is tau else applied)
        virtual = virtual_from_torques(tau, meas.euler_rates, self.inertia)
        return AttitudeCommand(ControlInput(thrust, *as_tuple(tau)), as_tuple(virtual))
