"""The paper's laws: integral error-model MPC for position, FL + MPC for attitude (section 4).

Position (section 4.1): virtual reference vehicle (eq 15), altitude and x-y MPC moves on the
integral error models (eq 17-20), disturbance compensation from the observers (eq 23-24), and
the reference roll and pitch of eq 25 (typo fixed).  Attitude (section 4.2): one MPC per angle
on the double integrators of eq 29 (weights of Table 2 except R, SPEC section 7) gives Vhat,
``V = Vhat - E3`` (eq 32), inverted through eq 27 into U2..U4.  ``mpc_solver: osqp`` solves
the same QPs with box bounds (thrust, tilt, |V|), warm started.
"""
from __future__ import annotations

import math
from typing import Any, Mapping

from quad_common.finite import clamp
from quad_common.measurement import Measurement
from quad_common.parameters import check_horizons, float_spec, int_spec, list_spec, str_spec
from quad_common.rotations import wrap_angle
from quad_common.samples import (
    AttitudeCommand,
    AttitudeSetpoint,
    ControlInput,
    ReferenceSample,
    Vec3,
)

from ..equations import (
    double_integrator_model,
    integral_error_model,
    reference_angles,
    torques_from_virtual,
)
from ..mpc import ConstrainedMPC, LinearMPC

MPC_SOLVER = str_spec('mpc_solver', 'closed_form', "MPC solver: 'closed_form' (unconstrained) "
                      "or 'osqp' (constrained QP, warm started)", ('closed_form', 'osqp'))

# --- Table 2 of the paper: position ----------------------------------------------------------
POSITION_PARAMETERS = (
    MPC_SOLVER,
    int_spec('horizon_z', 10, 'altitude prediction horizon N2z (Table 2)', 'steps', 1, 200),
    int_spec('control_horizon_z', 10, 'altitude control horizon Nuz (Table 2)', 'steps', 1, 200),
    list_spec('q_z', (25.0, 1.0, 2.0), 'altitude state weight Qz per step (Table 2)', '', 0.0,
              1e9, 3, mutable=True),
    float_spec('r_z', 0.05, 'altitude input weight Rz (Table 2)', '', 1e-12, 1e9, mutable=True),
    int_spec('horizon_xy', 10, 'x-y prediction horizon N2xy (Table 2)', 'steps', 1, 200),
    int_spec('control_horizon_xy', 10, 'x-y control horizon Nuxy (Table 2)', 'steps', 1, 200),
    list_spec('q_xy', (70.0, 8.0, 5.0, 70.0, 5.0, 3.0), 'x-y state weight Qxy per step '
              '(Table 2)', '', 0.0, 1e9, 6, mutable=True),
    list_spec('r_xy', (20.0, 20.0), 'x-y input weight Rxy (Table 2)', '', 1e-12, 1e9, 2,
              mutable=True),
)

# --- Table 2 of the paper: attitude (R from SPEC section 7) -----------------------------------
ATTITUDE_PARAMETERS = (
    MPC_SOLVER,
    int_spec('horizon_attitude', 10, 'attitude prediction horizon N2 (Table 2)', 'steps', 1, 200),
    int_spec('control_horizon_attitude', 10, 'attitude control horizon Nu (Table 2)', 'steps',
             1, 200),
    list_spec('q_attitude', (10.0, 0.5, 10.0, 0.5, 50.0, 0.5), 'attitude state weight Q '
              '(Table 2)', '', 0.0, 1e9, 6, mutable=True),
    list_spec('r_attitude', (1e-3, 1e-3, 1e-3), 'attitude input weight R (SPEC section 7: 1e-3; '
              'Table 2 prints 0.01, which destabilises the cascade)', '', 1e-12, 1e9, 3,
              mutable=True),
    float_spec('max_angular_acceleration', 500.0, 'bound on |V| for the OSQP variant',
               'rad/s^2', 0.0, 1e6),
)


def check_position_horizons(values: Mapping[str, Any]) -> None:
    check_horizons(values, [('horizon_z', 'control_horizon_z'),
                            ('horizon_xy', 'control_horizon_xy')])


def check_attitude_horizons(values: Mapping[str, Any]) -> None:
    check_horizons(values, [('horizon_attitude', 'control_horizon_attitude')])


class EsoMpcPositionLaw:
    """Section 4.1: integral error-model MPC with observer compensation."""

    def __init__(self, p: Mapping[str, Any]) -> None:
        self._configure(p)
        self._integral = [0.0, 0.0, 0.0]

    def _configure(self, p: Mapping[str, Any]) -> None:
        """Settings and MPCs from the parameters (the MPCs hold no state)."""
        self.mass, self.gravity, self.dt = p['mass'], p['gravity'], p['time_step']
        self.max_tilt, self.min_thrust, self.max_thrust = (p['max_tilt'], p['min_thrust'],
                                                           p['max_thrust'])
        a, b0 = integral_error_model(self.dt)
        self.mpc_z = LinearMPC(a, b0, p['q_z'], [p['r_z']], p['horizon_z'],
                               p['control_horizon_z'])
        q_xy, r_xy, n2, nu = p['q_xy'], p['r_xy'], p['horizon_xy'], p['control_horizon_xy']
        self.mpc_x = LinearMPC(a, b0, q_xy[:3], [r_xy[0]], n2, nu)
        self.mpc_y = LinearMPC(a, b0, q_xy[3:], [r_xy[1]], n2, nu)
        self._qp = None
        if p['mpc_solver'] == 'osqp':
            self._qp = tuple(ConstrainedMPC(m) for m in (self.mpc_z, self.mpc_x, self.mpc_y))

    def update(self, params: Mapping[str, Any]) -> None:
        """New MPC weights from the next step (run time): the MPCs are rebuilt (they hold no
        state), the integral of the error is kept."""
        self._configure(params)

    def step(self, meas: Measurement, ref: ReferenceSample, disturbance: Vec3
             ) -> AttitudeSetpoint:
        m, g, dt = self.mass, self.gravity, self.dt
        pos, vel = meas.position, meas.velocity
        uz = meas.thrust_axis[2]
        e = (pos[0] - ref.x, pos[1] - ref.y, pos[2] - ref.z)
        integral = self._integral
        ex = (e[0], vel[0] - ref.vx, integral[0])
        ey = (e[1], vel[1] - ref.vy, integral[1])
        ez = (e[2], vel[2] - ref.vz, integral[2])
        b_z = uz / m
        u1_ref = m * (ref.az + g) / uz                       # eq 15
        comp_z = disturbance[2] / b_z
        if self._qp is None:
            u1_move = self.mpc_z.first_move(ez, b_z)
        else:  # bounds on the move so that min_thrust <= U1 <= max_thrust
            u1_move = self._qp[0].first_move(ez, b_z, self.min_thrust - u1_ref + comp_z,
                                             self.max_thrust - u1_ref + comp_z)
        thrust = u1_ref + u1_move - comp_z                   # eq 23
        thrust = clamp(thrust, self.min_thrust, self.max_thrust)
        if thrust <= 0.0:
            # No thrust (clipped to min_thrust = 0, e.g. by a noisy vertical velocity): the
            # x-y input gain b = U1/m is 0 and eq 15/24 divide by it.  With no thrust there
            # is no direction to steer, so ask for a level attitude (as the PID law does).
            ux = uy = 0.0
        else:
            b_xy = thrust / m
            uxr, uyr = m * ref.ax / thrust, m * ref.ay / thrust  # eq 15 with U1 from eq 23
            cx, cy = disturbance[0] / b_xy, disturbance[1] / b_xy
            if self._qp is None:
                mx = self.mpc_x.first_move(ex, b_xy)
                my = self.mpc_y.first_move(ey, b_xy)
            else:
                s_tilt = math.sin(self.max_tilt)
                mx = self._qp[1].first_move(ex, b_xy, -s_tilt - uxr + cx, s_tilt - uxr + cx)
                my = self._qp[2].first_move(ey, b_xy, -s_tilt - uyr + cy, s_tilt - uyr + cy)
            ux = uxr + mx - cx                               # eq 24
            uy = uyr + my - cy
        roll_r, pitch_r = reference_angles(ux, uy, meas.euler[2], self.max_tilt)
        integral[0] += dt * e[0]
        integral[1] += dt * e[1]
        integral[2] += dt * e[2]
        return AttitudeSetpoint(roll_r, pitch_r, ref.yaw, thrust)


class EsoMpcAttitudeLaw:
    """Section 4.2: MPC per angle on the feedback-linearised double integrators."""

    def __init__(self, p: Mapping[str, Any]) -> None:
        self._configure(p)

    def _configure(self, p: Mapping[str, Any]) -> None:
        """Settings and MPCs from the parameters (the MPCs hold no state)."""
        self.inertia = (p['inertia_xx'], p['inertia_yy'], p['inertia_zz'])
        a, b0 = double_integrator_model(p['time_step'])
        q, r = p['q_attitude'], p['r_attitude']
        self.mpc = tuple(LinearMPC(a, b0, q[2 * i:2 * i + 2], [r[i]], p['horizon_attitude'],
                                   p['control_horizon_attitude']) for i in range(3))
        self._qp = (tuple(ConstrainedMPC(m) for m in self.mpc) if p['mpc_solver'] == 'osqp'
                    else None)
        self.limit = p['max_angular_acceleration']

    def update(self, params: Mapping[str, Any]) -> None:
        """New MPC weights from the next step (run time): the MPCs are rebuilt (no state)."""
        self._configure(params)

    def step(self, meas: Measurement, setpoint: AttitudeSetpoint, disturbance: Vec3
             ) -> AttitudeCommand:
        angles, rates = meas.euler, meas.euler_rates
        e0 = wrap_angle(angles[0] - setpoint[0])
        e1 = wrap_angle(angles[1] - setpoint[1])
        e2 = wrap_angle(angles[2] - setpoint[2])
        r0, r1, r2 = rates
        if self._qp is None:
            m0, m1, m2 = self.mpc
            v_hat = (m0.first_move((e0, r0)), m1.first_move((e1, r1)), m2.first_move((e2, r2)))
        else:
            lim = self.limit
            q0, q1, q2 = self._qp
            v_hat = (q0.first_move((e0, r0), 1.0, -lim, lim),
                     q1.first_move((e1, r1), 1.0, -lim, lim),
                     q2.first_move((e2, r2), 1.0, -lim, lim))
        v = (v_hat[0] - disturbance[0], v_hat[1] - disturbance[1],     # eq 32
             v_hat[2] - disturbance[2])
        torque = torques_from_virtual(v, rates, *self.inertia)
        return AttitudeCommand(ControlInput(setpoint.thrust, *torque), v)
