"""Batched ``quad_control.laws.se3``: geometric tracking on SE(3) (Lee, Leok, McClamroch
2010), position and attitude parts."""
from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from quad_common.measurement import Measurement
from quad_common.samples import AttitudeCommand, AttitudeSetpoint, ControlInput, ReferenceSample
from quad_control.laws.se3 import SE3_ATTITUDE_PARAMETERS, SE3_POSITION_PARAMETERS

from .common import (
    Inertia,
    Params,
    as_tuple,
    check_params,
    column,
    columns,
    law_parameters,
    virtual_from_torques,
)
from .so3 import (
    angular_velocity_error,
    as_matrix,
    attitude_error,
    desired_rotation_euler,
    limit_constants,
    limit_tilt,
    rotation_from_euler,
)

Vec3 = tuple[np.ndarray, np.ndarray, np.ndarray]


def _select(flag: np.ndarray, d: Vec3) -> np.ndarray | None:
    """The disturbance (3, B) for the cases whose flag is set, +0.0 for the others; None when
    no case uses it (subtracting +0.0 changes no float, so it is skipped)."""
    if not flag.any():
        return None
    out = np.array(d)
    if not flag.all():
        out[:, ~flag] = 0.0
    return out


class BatchedSE3PositionLaw:
    """``SE3PositionLaw`` over B cases."""

    def __init__(self, params: Params) -> None:
        params = check_params(params)
        own = law_parameters(params, SE3_POSITION_PARAMETERS)
        self.cases = len(params)
        self.mass = column(params, 'mass')
        self.gravity = column(params, 'gravity')
        self.dt = column(params, 'time_step')
        self.max_tilt = column(params, 'max_tilt')
        self._sin_max, self._cos_max = limit_constants(self.max_tilt)
        self.min_thrust = column(params, 'min_thrust')
        self.max_thrust = column(params, 'max_thrust')
        self._set_gains(own)
        self.integral_limit = np.array([float(o['se3_integral_limit']) for o in own])
        self.use_disturbance = np.array([bool(o['se3_use_disturbance']) for o in own])
        self._integral = np.zeros((3, self.cases))

    def _set_gains(self, own: list[Mapping[str, Any]]) -> None:
        self.neg_kx = -columns(own, 'se3_kx', 3)
        self.kv, self.ki = columns(own, 'se3_kv', 3), columns(own, 'se3_ki', 3)

    def update(self, params: Params) -> None:
        """New gains from the next step; the integral is kept."""
        self._set_gains(law_parameters(check_params(params), SE3_POSITION_PARAMETERS))

    def step(self, meas: Measurement, ref: ReferenceSample, disturbance: Vec3
             ) -> AttitudeSetpoint:
        """``SE3PositionLaw.step`` per case."""
        m = self.mass
        pos, vel = meas.position, meas.velocity
        e = np.array(pos)
        e[0] -= ref.x
        e[1] -= ref.y
        e[2] -= ref.z
        ev = np.array(vel)
        ev[0] -= ref.vx
        ev[1] -= ref.vy
        ev[2] -= ref.vz
        s = self._integral
        # -kx e_x - kv e_v - ki s + m (a_d - d), a_d = (ax, ay, az + g)
        f = np.multiply(self.neg_kx, e)
        f -= self.kv * ev
        f -= self.ki * s
        a = np.empty((3, self.cases))
        a[0], a[1] = ref.ax, ref.ay
        np.add(ref.az, self.gravity, out=a[2])
        d = _select(self.use_disturbance, disturbance)
        if d is not None:
            a -= d
        a *= m
        f += a
        lim = self.integral_limit                       # may be 0: conditionals
        e *= self.dt
        e += s
        neg = -lim
        s[...] = np.where(e < neg, neg, np.where(e > lim, lim, e))
        b3 = meas.thrust_axis
        thrust = f[0] * b3[0]
        thrust += f[1] * b3[1]
        thrust += f[2] * b3[2]
        lo, hi = self.min_thrust, self.max_thrust
        thrust = np.where(thrust < lo, lo, np.where(thrust > hi, hi, thrust))
        sq = f * f
        n = sq[0] + sq[1]
        n += sq[2]
        np.sqrt(n, out=n)
        with np.errstate(divide='ignore', invalid='ignore'):
            b3_d = f / n
        zero = n == 0.0
        if zero.any():
            b3_d[:2, zero] = 0.0
            b3_d[2, zero] = 1.0
        b3_d = limit_tilt(b3_d, self.max_tilt, self._sin_max, self._cos_max)
        roll, pitch, yaw = desired_rotation_euler(b3_d, ref.yaw)
        return AttitudeSetpoint(roll, pitch, yaw, thrust)


class BatchedSE3AttitudeLaw:
    """``SE3AttitudeLaw`` over B cases."""

    def __init__(self, params: Params) -> None:
        params = check_params(params)
        own = law_parameters(params, SE3_ATTITUDE_PARAMETERS)
        self.cases = len(params)
        self.inertia = Inertia(params)
        self._set_gains(own)
        self.use_disturbance = np.array([bool(o['se3_attitude_use_disturbance']) for o in own])

    def _set_gains(self, own: list[Mapping[str, Any]]) -> None:
        self.neg_kr, self.kw = -columns(own, 'se3_kr', 3), columns(own, 'se3_kw', 3)

    def update(self, params: Params) -> None:
        """New gains from the next step."""
        self._set_gains(law_parameters(check_params(params), SE3_ATTITUDE_PARAMETERS))

    def step(self, meas: Measurement, setpoint: AttitudeSetpoint, disturbance: Vec3
             ) -> AttitudeCommand:
        """``SE3AttitudeLaw.step`` per case."""
        r_d = rotation_from_euler(setpoint[0], setpoint[1], setpoint[2])
        r = as_matrix(meas.rotation)
        eta = np.array(meas.body_rates)
        e_r = attitude_error(r_d, r)
        e_w = angular_velocity_error(eta, r, r_d)
        inertia = self.inertia.diag
        ie = inertia * eta
        # gyro = eta x (I eta)
        gyro = np.empty((3, self.cases))
        np.subtract(eta[1] * ie[2], eta[2] * ie[1], out=gyro[0])
        np.subtract(eta[2] * ie[0], eta[0] * ie[2], out=gyro[1])
        np.subtract(eta[0] * ie[1], eta[1] * ie[0], out=gyro[2])
        tau = np.multiply(self.neg_kr, e_r)
        tau -= self.kw * e_w
        tau += gyro
        d = _select(self.use_disturbance, disturbance)
        if d is not None:
            d *= inertia
            tau -= d
        virtual = virtual_from_torques(tau, meas.euler_rates, self.inertia)
        return AttitudeCommand(ControlInput(setpoint.thrust, *as_tuple(tau)), as_tuple(virtual))
