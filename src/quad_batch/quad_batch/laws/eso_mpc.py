"""Batched ``quad_control.laws.eso_mpc``: the paper's position MPC and attitude FL + MPC.

The MPC-only baseline (``mpc_no_eso``) is the same law fed a zero disturbance by the engine
(``eso_enabled: false``), exactly as the scalar position and attitude cores do.  Only the
closed-form solver is batched; ``mpc_solver: osqp`` is refused (it stays scalar).
"""
from __future__ import annotations

from typing import Any

import numpy as np

from quad_common.measurement import Measurement
from quad_common.samples import AttitudeCommand, AttitudeSetpoint, ControlInput, ReferenceSample
from quad_control.equations import double_integrator_model, integral_error_model
from quad_control.mpc import LinearMPC
from quad_kernels import layout

from .. import kernels
from .common import (
    Inertia,
    Params,
    as_tuple,
    attitude_kernel_inputs,
    check_params,
    column,
    position_kernel_inputs,
    reference_angles,
    torques_from_virtual,
    wrap_angle,
)
from .mpc import BatchedFirstMove

Vec3 = tuple[np.ndarray, np.ndarray, np.ndarray]


def _closed_form_only(params: Params) -> None:
    bad = [i for i, p in enumerate(params) if p['mpc_solver'] != 'closed_form']
    if bad:
        raise ValueError(f"batched eso_mpc: mpc_solver 'osqp' stays scalar (cases {bad})")


class BatchedEsoMpcPositionLaw:
    """``EsoMpcPositionLaw`` over B cases (section 4.1, eq 15, 17-20, 23-25)."""

    def __init__(self, params: Params) -> None:
        params = check_params(params)
        _closed_form_only(params)
        self.cases = len(params)
        self.mass = column(params, 'mass')
        self.gravity = column(params, 'gravity')
        self.dt = column(params, 'time_step')
        self.max_tilt = column(params, 'max_tilt')
        self.min_thrust = column(params, 'min_thrust')
        self.max_thrust = column(params, 'max_thrust')
        z: list[Any] = []
        xy: list[list[Any]] = [[], []]
        for p in params:
            a, b0 = integral_error_model(p['time_step'])
            z.append(LinearMPC(a, b0, p['q_z'], [p['r_z']], p['horizon_z'],
                               p['control_horizon_z']))
            q_xy, r_xy, n2, nu = p['q_xy'], p['r_xy'], p['horizon_xy'], p['control_horizon_xy']
            xy[0].append(LinearMPC(a, b0, q_xy[:3], [r_xy[0]], n2, nu))
            xy[1].append(LinearMPC(a, b0, q_xy[3:], [r_xy[1]], n2, nu))
        self.mpc_z = BatchedFirstMove([z])
        self.mpc_xy = BatchedFirstMove(xy)
        self._integral = np.zeros((3, self.cases))
        if not (self.max_tilt > 0.0).all():
            raise ValueError('max_tilt must be positive')
        self._neg_max_tilt = -self.max_tilt
        self._e = np.empty((3, self.cases))
        self._de = np.empty((3, self.cases))
        self._acc = np.empty((2, self.cases))
        self._comp = np.empty((2, self.cases))
        #: ``quad_kernels.control`` when the compiled kernels are on, with this law's constants
        self._kernel = kernels.kernel('control')
        if self._kernel is not None:
            self._packed = self._kernel.pack_position(self)

    def update(self, params: Params) -> None:
        """New MPC weights from the next step; the integral of the error is kept."""
        integral = self._integral
        self.__init__(params)  # type: ignore[misc]
        self._integral = integral

    def step(self, meas: Measurement, ref: ReferenceSample, disturbance: Vec3
             ) -> AttitudeSetpoint:
        """``EsoMpcPositionLaw.step`` per case ((B,) arrays in, new (B,) arrays out)."""
        if self._kernel is not None:
            return self._step_kernel(meas, ref, disturbance)
        m = self.mass
        pos, vel = meas.position, meas.velocity
        uz = meas.thrust_axis[2]
        e, de, integral, acc, comp = self._e, self._de, self._integral, self._acc, self._comp
        np.subtract(pos[0], ref.x, out=e[0])
        np.subtract(pos[1], ref.y, out=e[1])
        np.subtract(pos[2], ref.z, out=e[2])
        np.subtract(vel[0], ref.vx, out=de[0])
        np.subtract(vel[1], ref.vy, out=de[1])
        np.subtract(vel[2], ref.vz, out=de[2])
        with np.errstate(divide='ignore', invalid='ignore', over='ignore'):
            b_z = uz / m
            thrust = np.add(ref.az, self.gravity)
            thrust *= m
            thrust /= uz                                     # u1_ref, eq 15
            comp_z = disturbance[2] / b_z
            thrust += self.mpc_z.first_move((e[2], de[2], integral[2]), b_z)[0]
            thrust -= comp_z                                 # eq 23
            lo, hi = self.min_thrust, self.max_thrust        # may be 0: conditionals
            thrust = np.where(lo > thrust, lo, thrust)
            thrust = np.where(hi < thrust, hi, thrust)
            b_xy = thrust / m
            acc[0] = ref.ax
            acc[1] = ref.ay
            acc *= m
            acc /= thrust                                    # eq 15 with U1 from eq 23
            comp[0] = disturbance[0]
            comp[1] = disturbance[1]
            comp /= b_xy
            u = self.mpc_xy.first_move((e[:2], de[:2], integral[:2]), b_xy)
            u += acc                                         # uxr + mx (commutative)
            u -= comp                                        # eq 24
            # no thrust: level attitude (the scalar's thrust <= 0.0 branch; NaN is not <= 0)
            np.copyto(u, 0.0, where=thrust <= 0.0)
            angles = reference_angles(u[0], u[1], meas.euler[2], self.max_tilt,
                                      self._neg_max_tilt)
        np.multiply(self.dt, e, out=de)
        integral += de
        return AttitudeSetpoint(angles[0], angles[1], ref.yaw, thrust)

    def _step_kernel(self, meas: Measurement, ref: ReferenceSample, disturbance: Vec3
                     ) -> AttitudeSetpoint:
        """``step`` in one call of ``quad_kernels.control.eso_mpc_position`` (the same floats)."""
        k, n = self._kernel, self.cases
        assert k is not None
        out = layout.rows(3, n)
        k.eso_mpc_position(position_kernel_inputs(k, meas, ref, disturbance, n),
                           self._integral, *self._packed, out)
        return AttitudeSetpoint(out[0], out[1], ref.yaw, out[2])


class BatchedEsoMpcAttitudeLaw:
    """``EsoMpcAttitudeLaw`` over B cases (section 4.2, eq 27-32)."""

    def __init__(self, params: Params) -> None:
        params = check_params(params)
        _closed_form_only(params)
        self.cases = len(params)
        self.inertia = Inertia(params)
        models: list[list[LinearMPC]] = [[], [], []]
        for p in params:
            a, b0 = double_integrator_model(p['time_step'])
            q, r = p['q_attitude'], p['r_attitude']
            for i in range(3):
                models[i].append(LinearMPC(a, b0, q[2 * i:2 * i + 2], [r[i]],
                                           p['horizon_attitude'],
                                           p['control_horizon_attitude']))
        self.mpc = BatchedFirstMove(models)
        self._e = np.empty((3, self.cases))
        self._rates = np.empty((3, self.cases))
        self._d = np.empty((3, self.cases))
        #: ``quad_kernels.control`` when the compiled kernels are on, with this law's constants
        self._kernel = kernels.kernel('control')
        if self._kernel is not None:
            self._packed = self._kernel.pack_attitude(self)

    def update(self, params: Params) -> None:
        """New MPC weights from the next step (no state)."""
        self.__init__(params)  # type: ignore[misc]

    def step(self, meas: Measurement, setpoint: AttitudeSetpoint, disturbance: Vec3
             ) -> AttitudeCommand:
        """``EsoMpcAttitudeLaw.step`` per case."""
        if self._kernel is not None:
            return self._step_kernel(meas, setpoint, disturbance)
        angles, rates = meas.euler, meas.euler_rates
        e, r = self._e, self._rates
        np.subtract(angles[0], setpoint[0], out=e[0])
        np.subtract(angles[1], setpoint[1], out=e[1])
        np.subtract(angles[2], setpoint[2], out=e[2])
        e = wrap_angle(e)
        r[0], r[1], r[2] = rates
        v = self.mpc.first_move_unit((e, r))
        d = self._d
        d[0], d[1], d[2] = disturbance
        v -= d                                               # eq 32
        torque = torques_from_virtual(v, rates, self.inertia)
        return AttitudeCommand(ControlInput(setpoint.thrust, *as_tuple(torque)), as_tuple(v))

    def _step_kernel(self, meas: Measurement, setpoint: AttitudeSetpoint, disturbance: Vec3
                     ) -> AttitudeCommand:
        """``step`` in one call of ``quad_kernels.control.eso_mpc_attitude`` (the same floats)."""
        k, n = self._kernel, self.cases
        assert k is not None
        out = layout.rows(6, n)
        k.eso_mpc_attitude(attitude_kernel_inputs(k, meas, setpoint, disturbance, n),
                           *self._packed, out)
        v, torque = out[:3], out[3:]
        return AttitudeCommand(ControlInput(setpoint.thrust, *as_tuple(torque)), as_tuple(v))
