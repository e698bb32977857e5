"""Position controller of section 4.1 (Lv, Yang, Chai 2019): integral error-model MPC + LESO.

Per step: virtual reference vehicle (eq 15), altitude and x-y MPC moves on the integral
error models (eq 17-20), disturbance compensation from one LESO per axis (eq 21-24), and the
reference roll and pitch of eq 25 (with the paper's typo fixed: the pitch argument is
``(ux cos psi + uy sin psi) / cos phi_r``).  The observers are fed the inputs that act on
the vehicle: the applied U1 with ``b = uz/m`` for z, and the measured thrust direction
``R[0,2], R[1,2]`` with ``b = U1/m`` for x and y (SPEC section 6).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from quad_common.measurement import Measurement

from .eso import LinearESO
from .mpc import ConstrainedMPC, LinearMPC

#: Integral error model of eq 17 with B = b B0: state [e, e', integral e].
def integral_error_model(dt: float) -> tuple[np.ndarray, np.ndarray]:
    a = np.array([[1.0, dt, 0.0], [0.0, 1.0, 0.0], [dt, 0.0, 1.0]])
    return a, np.array([[0.0], [dt], [0.0]])


def clip_unit(v: float) -> float:
    return -1.0 if v < -1.0 else (1.0 if v > 1.0 else v)


def reference_angles(ux: float, uy: float, yaw: float, max_tilt: float) -> tuple[float, float]:
    """Eq 25 with its typo fixed; arguments clipped to [-1, 1], tilt to ``max_tilt``."""
    s, c = math.sin(yaw), math.cos(yaw)
    roll = math.asin(clip_unit(ux * s - uy * c))
    pitch = math.asin(clip_unit((ux * c + uy * s) / math.cos(roll)))
    return (min(max(roll, -max_tilt), max_tilt), min(max(pitch, -max_tilt), max_tilt))


@dataclass(frozen=True)
class PositionConfig:
    mass: float
    gravity: float
    time_step: float
    position_controller: str
    eso_enabled: bool
    position_eso_bandwidth: float
    eso_discretisation: str
    mpc_solver: str
    horizon_z: int
    control_horizon_z: int
    q_z: tuple[float, float, float]
    r_z: float
    horizon_xy: int
    control_horizon_xy: int
    q_xy: tuple[float, ...]
    r_xy: tuple[float, float]
    max_tilt: float
    min_thrust: float
    max_thrust: float
    pid_gains_z: tuple[float, float, float]
    pid_gains_xy: tuple[float, float, float]

    @classmethod
    def from_params(cls, values: Mapping[str, Any]) -> 'PositionConfig':
        return cls(**{k: values[k] for k in cls.__dataclass_fields__})


class PositionController:
    """One instance per vehicle; ``step`` once per control period, in order."""

    def __init__(self, config: PositionConfig) -> None:
        self.config = c = config
        a, b0 = integral_error_model(c.time_step)
        self.mpc_z = LinearMPC(a, b0, c.q_z, [c.r_z], c.horizon_z, c.control_horizon_z)
        self.mpc_x = LinearMPC(a, b0, c.q_xy[:3], [c.r_xy[0]], c.horizon_xy, c.control_horizon_xy)
        self.mpc_y = LinearMPC(a, b0, c.q_xy[3:], [c.r_xy[1]], c.horizon_xy, c.control_horizon_xy)
        self._qp = None
        if c.mpc_solver == 'osqp':
            self._qp = tuple(ConstrainedMPC(m) for m in (self.mpc_z, self.mpc_x, self.mpc_y))
        mk = lambda g: LinearESO(c.position_eso_bandwidth, c.time_step,  # noqa: E731
                                 c.eso_discretisation, g)
        self.eso = (mk(0.0), mk(0.0), mk(c.gravity))   # x, y, z
        self.reset()

    def reset(self) -> None:
        self._started = False
        self._integral = [0.0, 0.0, 0.0]

    def step(self, meas: Measurement, ref: tuple) -> tuple[tuple[float, float, float, float],
                                                           tuple[float, ...]]:
        """Attitude set-point (roll, pitch, yaw, U1) and the observer row for this step."""
        c = self.config
        m, g, dt = c.mass, c.gravity, c.time_step
        pos, vel = meas.position, meas.velocity
        if not self._started:
            for i in range(3):
                self.eso[i].reset(pos[i], vel[i])
            self._started = True
        uz = meas.thrust_axis[2]
        e = [pos[i] - ref[i] for i in range(3)]
        err = [(e[i], vel[i] - ref[3 + i], self._integral[i]) for i in range(3)]
        comp = [self.eso[i].disturbance if c.eso_enabled else 0.0 for i in range(3)]
        if c.position_controller == 'pid':
            thrust, ux, uy = self._pid(err, ref, uz, comp)
        else:
            b_z = uz / m
            u1_ref = m * (ref[8] + g) / uz                      # eq 15
            comp_z = comp[2] / b_z
            s_tilt = math.sin(c.max_tilt)
            if self._qp is None:
                u1_move = self.mpc_z.first_move(err[2], b_z)
            else:  # bounds on the move so that min_thrust <= U1 <= max_thrust
                u1_move = self._qp[0].first_move(err[2], b_z, c.min_thrust - u1_ref + comp_z,
                                                 c.max_thrust - u1_ref + comp_z)
            thrust = u1_ref + u1_move - comp_z                  # eq 23
            thrust = min(max(thrust, c.min_thrust), c.max_thrust)
            b_xy = thrust / m
            uxr, uyr = m * ref[6] / thrust, m * ref[7] / thrust  # eq 15 with U1 from eq 23
            cx, cy = comp[0] / b_xy, comp[1] / b_xy
            if self._qp is None:
                mx = self.mpc_x.first_move(err[0], b_xy)
                my = self.mpc_y.first_move(err[1], b_xy)
            else:
                mx = self._qp[1].first_move(err[0], b_xy, -s_tilt - uxr + cx, s_tilt - uxr + cx)
                my = self._qp[2].first_move(err[1], b_xy, -s_tilt - uyr + cy, s_tilt - uyr + cy)
            ux = uxr + mx - cx                                   # eq 24
            uy = uyr + my - cy
        roll_r, pitch_r = reference_angles(ux, uy, meas.euler[2], c.max_tilt)
        # observers: applied thrust along the measured thrust axis (SPEC section 6)
        b_applied = thrust / m
        axis = meas.thrust_axis
        for i in range(3):
            self.eso[i].update(pos[i], b_applied * axis[i])
            self._integral[i] += dt * e[i]
        obs = (*self.eso[0].state, *self.eso[1].state, *self.eso[2].state)
        return (roll_r, pitch_r, ref[9], thrust), obs

    def _pid(self, err, ref, uz, comp) -> tuple[float, float, float]:
        """Cascaded-PID baseline: desired acceleration from PID on the errors."""
        c = self.config
        m, g = c.mass, c.gravity
        acc = []
        for i, gains in enumerate((c.pid_gains_xy, c.pid_gains_xy, c.pid_gains_z)):
            kp, kd, ki = gains
            e, de, ie = err[i]
            acc.append(ref[6 + i] - kp * e - kd * de - ki * ie - comp[i])
        thrust = min(max(m * (acc[2] + g) / uz, c.min_thrust), c.max_thrust)
        if thrust <= 0.0:  # no thrust, no direction to steer: ask for level attitude
            return thrust, 0.0, 0.0
        return thrust, m * acc[0] / thrust, m * acc[1] / thrust
