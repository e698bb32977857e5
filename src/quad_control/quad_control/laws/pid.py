"""Cascaded PID baseline for both loops (gains tuned by ``scripts/tune_baselines.py run --law
pid`` under the ESO-MPC's effort budget, see docs/baseline_tuning.md).

Position: desired acceleration ``a = a_ref - kp e - kd e' - ki int(e) - d`` per axis (``d`` the
observers' disturbance estimate, zero with ``eso_enabled: false``), converted to thrust and
reference angles as the paper does (eq 15, eq 25).  Attitude: ``V = -kp e - kd rate - ki int(e)
- d`` per Euler angle, inverted through eq 27.
"""
from __future__ import annotations

from typing import Any, Mapping

from quad_common.finite import clamp
from quad_common.measurement import Measurement
from quad_common.parameters import list_spec
from quad_common.rotations import wrap_angle
from quad_common.samples import (
    AttitudeCommand,
    AttitudeSetpoint,
    ControlInput,
    ReferenceSample,
    Vec3,
)

from ..equations import reference_angles, torques_from_virtual

# pid_gains_*: tuned by scripts/tune_baselines.py run --law pid (pole placement + grid +
# Nelder-Mead under the ESO-MPC's actuation budget, baseline = pid with eso_enabled false);
# see docs/baseline_tuning.md
POSITION_PARAMETERS = (
    list_spec('pid_gains_z', (7.54958, 15.2757, 0.947908), "baseline 'pid' altitude gains kp, "
              'kd, ki', '', 0.0, 1e6, 3, mutable=True),
    list_spec('pid_gains_xy', (0.974559, 1.70992, 0.18514), "baseline 'pid' x-y gains kp, kd, "
              'ki', '', 0.0, 1e6, 3, mutable=True),
)
ATTITUDE_PARAMETERS = (
    list_spec('pid_gains_attitude', (861.959, 58.732, 0.0), "baseline 'pid' attitude gains kp, "
              'kd, ki', '', 0.0, 1e6, 3, mutable=True),
)


class PidPositionLaw:
    """PID on the position errors, the paper's conversion to thrust and angles."""

    def __init__(self, p: Mapping[str, Any]) -> None:
        self.mass, self.gravity, self.dt = p['mass'], p['gravity'], p['time_step']
        self.max_tilt, self.min_thrust, self.max_thrust = (p['max_tilt'], p['min_thrust'],
                                                           p['max_thrust'])
        self.gains = (p['pid_gains_xy'], p['pid_gains_xy'], p['pid_gains_z'])
        self._integral = [0.0, 0.0, 0.0]

    def update(self, params: Mapping[str, Any]) -> None:
        """New gains from the next step (run time); the integral is kept."""
        self.gains = (params['pid_gains_xy'], params['pid_gains_xy'], params['pid_gains_z'])

    def step(self, meas: Measurement, ref: ReferenceSample, disturbance: Vec3
             ) -> AttitudeSetpoint:
        m, g, dt = self.mass, self.gravity, self.dt
        pos, vel = meas.position, meas.velocity
        e = (pos[0] - ref.x, pos[1] - ref.y, pos[2] - ref.z)
        de = (vel[0] - ref.vx, vel[1] - ref.vy, vel[2] - ref.vz)
        a_ref = (ref.ax, ref.ay, ref.az)
        integral = self._integral
        acc = []
        for i, (kp, kd, ki) in enumerate(self.gains):
            acc.append(a_ref[i] - kp * e[i] - kd * de[i] - ki * integral[i] - disturbance[i])
        uz = meas.thrust_axis[2]
        thrust = clamp(m * (acc[2] + g) / uz, self.min_thrust, self.max_thrust)
        if thrust <= 0.0:  # no thrust, no direction to steer: ask for level attitude
            ux = uy = 0.0
        else:
            ux, uy = m * acc[0] / thrust, m * acc[1] / thrust
        roll_r, pitch_r = reference_angles(ux, uy, meas.euler[2], self.max_tilt)
        for i in range(3):
            integral[i] += dt * e[i]
        return AttitudeSetpoint(roll_r, pitch_r, ref.yaw, thrust)


class PidAttitudeLaw:
    """PID per Euler angle on the feedback-linearised model."""

    def __init__(self, p: Mapping[str, Any]) -> None:
        self.inertia = (p['inertia_xx'], p['inertia_yy'], p['inertia_zz'])
        self.gains = p['pid_gains_attitude']
        self.dt = p['time_step']
        self._integral = [0.0, 0.0, 0.0]

    def update(self, params: Mapping[str, Any]) -> None:
        """New gains from the next step (run time); the integral is kept."""
        self.gains = params['pid_gains_attitude']

    def step(self, meas: Measurement, setpoint: AttitudeSetpoint, disturbance: Vec3
             ) -> AttitudeCommand:
        angles, rates = meas.euler, meas.euler_rates
        kp, kd, ki = self.gains
        integral = self._integral
        v = [0.0, 0.0, 0.0]
        for i in range(3):
            err = wrap_angle(angles[i] - setpoint[i])
            v_hat = -kp * err - kd * rates[i] - ki * integral[i]
            integral[i] += self.dt * err
            v[i] = v_hat - disturbance[i]
        torque = torques_from_virtual(v, rates, *self.inertia)
        return AttitudeCommand(ControlInput(setpoint.thrust, *torque), (v[0], v[1], v[2]))
