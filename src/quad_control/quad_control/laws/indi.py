"""Incremental nonlinear dynamic inversion (INDI) as a baseline: inner and outer loop.

Attitude law (inner loop; the INDI increment of Smeur, Chu, de Croon, JGCD 2016, written
with torque as the input, so that the control effectiveness is ``I^-1``; SPEC.md section 11)::

    alpha_cmd = K_att (Theta_r - Theta) - K_rate eta                 (per axis, yaw wrapped)
    tau       = tau_f + I (alpha_cmd - alpha_f)

``alpha_f`` is the filtered angular acceleration and ``tau_f`` the filtered applied torque,
both through the same second-order low-pass ``H(s) = wf^2 / (s^2 + 2 zeta wf s + wf^2)``
(``filters.SecondOrderLowPass``, Tustin), so that both carry the same delay, which is the
point of Smeur et al.'s synchronisation.  Sample alignment: at step k the rate filter is fed
the backward difference ``(eta_k - eta_{k-1}) / dt`` (the mean angular acceleration over
``[t_{k-1}, t_k]``; filtering then differencing, as Smeur et al. do, is the same LTI
operation) and the torque filter the torque applied over that same interval, the
``tau_{k-1}`` of the previous step.

*Applied control.*  In this graph the attitude node does not receive the plant's rotor
speeds, so the "applied" torque of step k-1 is this law's own command of step k-1, stored
here.  The rotor clamping of the plant is deterministic (eq 7 inverted, each ``w_i^2`` in
``[0, w_max^2]``, ``w_max`` the vehicle's ``max_rotor_speed``), so with
``indi_model_saturation`` the stored torque is the one the mixer can realise for the command
(``mixer_applied``), which keeps the increment from winding up in saturation; it equals the
command whenever no rotor saturates (always, in the paper scenario).  Off, the raw command
is stored.  The thrust is passed through from the set-point.

Position law (outer loop; the thrust-vector increment of Tal and Karaman, IEEE TCST 2021)::

    a_cmd = a_ref + K_p (p_ref - p) + K_d (v_ref - v)
    T_cmd = T_f + m (a_cmd - a_f)

``a_f`` is the filtered acceleration from velocity differences ``(v_k - v_{k-1}) / dt`` and
``T_f`` the filtered applied thrust vector ``U1_{k-1} (b3_{k-1} + b3_k) / 2`` (the law's own
U1 of the previous step along the mean measured thrust axis over the step), both through one
second-order low-pass of their own (``indi_accel_filter_*``).  With ``m a = T - m g e3 + F``
and the two filtered signals aligned as above, ``T_cmd = m (a_cmd + g e3) - H F``: INDI is
dynamic inversion plus the low-passed disturbance ``H F`` as its estimate.  So the position law
ignores the observers' ``disturbance`` input (using it would count the disturbance twice).
Conversion of ``T_cmd``: the direction
``b3_d = T_cmd / |T_cmd|`` (tilt clipped to ``max_tilt``) gives the exact ZYX roll and pitch
at the reference yaw (``so3.roll_pitch_from_axis``, which is eq 25 fed the unit vector); the
thrust is the projection ``U1 = T_cmd . R e3`` on the measured axis (as in Lee et al.'s SE(3)
law), clipped to ``[min_thrust, max_thrust]``.

Initialisation: at the first step both loops assume a settled hover (filtered accelerations
zero, ``tau_f = 0``, ``T_f = m g e3``) and start differencing from the first measurement.

Default gains and filters (hand-set on the paper scenario; with the inversion each axis is a
double integrator; the gains tuned under the ESO-MPC's force and moment effort budget, which
the study flies, are in the params preset ``quad_bringup/config/presets/controller_indi.yaml``,
written by scripts/tune_baselines.py, docs/baseline_tuning.md, which keeps the filters):
outer ``K_p = 4``, ``K_d = 4`` (double pole at 2 rad/s), inner ``K_att = 400``,
``K_rate = 40`` for roll and pitch (double pole at 20 rad/s) and 100, 20 for yaw (10 rad/s).
Inner filter ``w_f = 50 rad/s`` (about the 8 Hz cutoff of paparazzi's INDI), ``zeta = 0.55``;
outer filter 30 rad/s, ``zeta = 0.707``.  With these the law spends about the ESO-MPC's
translational effort on the paper scenario, with and without wind.
"""
from __future__ import annotations

from typing import Any, Mapping, Sequence

from quad_common.finite import clamp
from quad_common.measurement import Measurement
from quad_common.parameters import ParamSpec, bool_spec, float_spec, list_spec
from quad_common.rotations import wrap_angle
from quad_common.samples import (
    AttitudeCommand,
    AttitudeSetpoint,
    ControlInput,
    ReferenceSample,
    Vec3,
)

from ..equations import virtual_from_torques
from ..filters import SecondOrderLowPass
from ..so3 import limit_tilt, norm, roll_pitch_from_axis

INDI_POSITION_PARAMETERS: tuple[ParamSpec, ...] = (
    list_spec('indi_kp_pos', (4.0, 4.0, 4.0), "'indi' position gain K_p per world axis (a_cmd, Tal "
       'and Karaman 2021)', '1/s^2', 0.0, 1e6, 3, mutable=True),
    list_spec('indi_kd_pos', (4.0, 4.0, 4.0), "'indi' velocity gain K_d per world axis (a_cmd, "
       'Tal and Karaman 2021)', '1/s', 0.0, 1e6, 3, mutable=True),
    float_spec('indi_accel_filter_cutoff', 30.0, "'indi' outer-loop filter natural frequency w_f "
       '(on the acceleration and the applied thrust vector)', 'rad/s', 0.1, 1e4),
    float_spec('indi_accel_filter_damping', 0.707, "'indi' outer-loop filter damping ratio zeta",
       '', 0.05, 10.0),
)

INDI_ATTITUDE_PARAMETERS: tuple[ParamSpec, ...] = (
    list_spec('indi_k_att', (400.0, 400.0, 100.0), "'indi' attitude gain K_att per axis "
       '(alpha_cmd, Smeur et al. 2016)', '1/s^2', 0.0, 1e6, 3, mutable=True),
    list_spec('indi_k_rate', (40.0, 40.0, 20.0), "'indi' rate gain K_rate per axis (alpha_cmd, "
       'Smeur et al. 2016)', '1/s', 0.0, 1e6, 3, mutable=True),
    float_spec('indi_filter_cutoff', 50.0, "'indi' inner-loop filter natural frequency w_f (on the "
       'angular acceleration and the applied torque)', 'rad/s', 0.1, 1e4),
    float_spec('indi_filter_damping', 0.55, "'indi' inner-loop filter damping ratio zeta", '',
       0.05, 10.0),
    bool_spec('indi_model_saturation', True, "'indi' stores the torque the mixer can apply "
              'within max_rotor_speed as the applied control (false: the raw command)'),
)

#: Both tables, for a caller that wants every parameter of this module.
PARAMETERS = INDI_POSITION_PARAMETERS + INDI_ATTITUDE_PARAMETERS


def indi_torque(tau_f: Sequence[float], alpha_cmd: Sequence[float], alpha_f: Sequence[float],
                inertia: Sequence[float]) -> Vec3:
    """Smeur et al. (2016) increment: ``tau = tau_f + I (alpha_cmd - alpha_f)``."""
    return (tau_f[0] + inertia[0] * (alpha_cmd[0] - alpha_f[0]),
            tau_f[1] + inertia[1] * (alpha_cmd[1] - alpha_f[1]),
            tau_f[2] + inertia[2] * (alpha_cmd[2] - alpha_f[2]))


def indi_thrust(thrust_f: Sequence[float], a_cmd: Sequence[float], a_f: Sequence[float],
                mass: float) -> Vec3:
    """Tal and Karaman (2021) increment: ``T = T_f + m (a_cmd - a_f)`` (world, N)."""
    return (thrust_f[0] + mass * (a_cmd[0] - a_f[0]),
            thrust_f[1] + mass * (a_cmd[1] - a_f[1]),
            thrust_f[2] + mass * (a_cmd[2] - a_f[2]))


def mixer_applied(control: Sequence[float], lam: float, mu: float, arm: float,
                  w_max_sq: float) -> tuple[tuple[float, float, float, float], bool]:
    """What eq 7's mixer realises for ``control`` = [U1..U4] when each ``w_i^2`` of
    ``M^-1 U`` is clamped to ``[0, w_max^2]`` (SPEC section 2; rotors at +x, -y, -x, +y), and
    whether a rotor was clamped.  Unclamped, the control itself is returned (no round trip).
    """
    total = control[0] / lam
    roll = control[1] / (lam * arm)
    pitch = control[2] / (lam * arm)
    yaw = control[3] / mu
    odd, even = 0.5 * (total - yaw), 0.5 * (total + yaw)
    raw = (0.5 * (odd - pitch), 0.5 * (even - roll), 0.5 * (odd + pitch), 0.5 * (even + roll))
    s1, s2, s3, s4 = (clamp(s, 0.0, w_max_sq) for s in raw)
    if (s1, s2, s3, s4) == raw:
        return (control[0], control[1], control[2], control[3]), False
    return (lam * (s1 + s2 + s3 + s4), lam * arm * (s4 - s2), lam * arm * (s3 - s1),
            mu * (-s1 + s2 - s3 + s4)), True


class IndiPositionLaw:
    """Tal and Karaman (2021) outer loop: thrust-vector increment, exact b3 -> roll, pitch."""

    def __init__(self, params: Mapping[str, Any]) -> None:
        own = params
        self.mass = float(params['mass'])
        self.gravity = float(params['gravity'])
        self.dt = float(params['time_step'])
        self.max_tilt = float(params['max_tilt'])
        self.min_thrust = float(params['min_thrust'])
        self.max_thrust = float(params['max_thrust'])
        self.kp, self.kd = own['indi_kp_pos'], own['indi_kd_pos']
        cutoff, damping = own['indi_accel_filter_cutoff'], own['indi_accel_filter_damping']
        self.accel_filter = SecondOrderLowPass(cutoff, damping, self.dt)
        self.thrust_filter = SecondOrderLowPass(cutoff, damping, self.dt)
        self.reset()

    def reset(self) -> None:
        self._started = False
        self._velocity: Vec3 = (0.0, 0.0, 0.0)
        self._axis: Vec3 = (0.0, 0.0, 1.0)
        self._thrust = self.mass * self.gravity
        hover = (0.0, 0.0, self.mass * self.gravity)
        self.accel_filter.reset((0.0, 0.0, 0.0))
        self.thrust_filter.reset(hover)
        #: diagnostics of the latest step (world): a_f, T_f (the 3-channel filters' outputs),
        #: a_cmd, T_cmd
        self.filtered_acceleration: tuple[float, ...] = (0.0, 0.0, 0.0)
        self.filtered_thrust: tuple[float, ...] = hover
        self.acceleration_command: Vec3 = (0.0, 0.0, 0.0)
        self.thrust_command: Vec3 = hover

    def update(self, params: Mapping[str, Any]) -> None:
        """New gains from the next step (run time); the filters keep their state."""
        own = params
        self.kp, self.kd = own['indi_kp_pos'], own['indi_kd_pos']

    def step(self, meas: Measurement, ref: ReferenceSample, disturbance: Vec3
             ) -> AttitudeSetpoint:
        """``disturbance`` is ignored: the increment already contains it (module docstring)."""
        x, y, z, vx, vy, vz, ax, ay, az, yaw = ref[:10]
        pos, vel, b3 = meas.position, meas.velocity, meas.thrust_axis
        if not self._started:
            self._started = True
            a_f, t_f = self.accel_filter.output, self.thrust_filter.output
        else:
            inv_dt, v0, u1, b0 = 1.0 / self.dt, self._velocity, self._thrust, self._axis
            a_f = self.accel_filter.step(((vel[0] - v0[0]) * inv_dt, (vel[1] - v0[1]) * inv_dt,
                                          (vel[2] - v0[2]) * inv_dt))
            h = 0.5 * u1
            t_f = self.thrust_filter.step((h * (b0[0] + b3[0]), h * (b0[1] + b3[1]),
                                           h * (b0[2] + b3[2])))
        kp, kd = self.kp, self.kd
        a_cmd = (ax + kp[0] * (x - pos[0]) + kd[0] * (vx - vel[0]),
                 ay + kp[1] * (y - pos[1]) + kd[1] * (vy - vel[1]),
                 az + kp[2] * (z - pos[2]) + kd[2] * (vz - vel[2]))
        t_cmd = indi_thrust(t_f, a_cmd, a_f, self.mass)
        thrust = clamp(t_cmd[0] * b3[0] + t_cmd[1] * b3[1] + t_cmd[2] * b3[2],
                       self.min_thrust, self.max_thrust)
        n = norm(t_cmd)
        b3_d = (0.0, 0.0, 1.0) if n == 0.0 else (t_cmd[0] / n, t_cmd[1] / n, t_cmd[2] / n)
        roll, pitch = roll_pitch_from_axis(limit_tilt(b3_d, self.max_tilt), yaw)
        self._velocity, self._axis, self._thrust = vel, b3, thrust
        self.filtered_acceleration, self.filtered_thrust = a_f, t_f
        self.acceleration_command, self.thrust_command = a_cmd, t_cmd
        return AttitudeSetpoint(roll, pitch, yaw, thrust)


class IndiAttitudeLaw:
    """Smeur et al. (2016) inner loop: torque increment from filtered angular acceleration."""

    def __init__(self, params: Mapping[str, Any]) -> None:
        own = params
        self.inertia = (float(params['inertia_xx']), float(params['inertia_yy']),
                        float(params['inertia_zz']))
        self.dt = float(params['time_step'])
        self.k_att, self.k_rate = own['indi_k_att'], own['indi_k_rate']
        w_max = float(params['max_rotor_speed']) if own['indi_model_saturation'] else 0.0
        self._mixer = None if w_max == 0.0 else (
            float(params['thrust_coefficient']), float(params['torque_coefficient']),
            float(params['arm_length']), w_max * w_max)
        cutoff, damping = own['indi_filter_cutoff'], own['indi_filter_damping']
        self.rate_filter = SecondOrderLowPass(cutoff, damping, self.dt)
        self.torque_filter = SecondOrderLowPass(cutoff, damping, self.dt)
        self.reset()

    def reset(self) -> None:
        self._started = False
        self._rates: Vec3 = (0.0, 0.0, 0.0)
        self._applied: Vec3 = (0.0, 0.0, 0.0)
        self.rate_filter.reset((0.0, 0.0, 0.0))
        self.torque_filter.reset((0.0, 0.0, 0.0))
        #: diagnostics of the latest step (body frame): alpha_f, tau_f (the 3-channel filters'
        #: outputs), alpha_cmd, applied tau
        self.filtered_angular_acceleration: tuple[float, ...] = (0.0, 0.0, 0.0)
        self.filtered_torque: tuple[float, ...] = (0.0, 0.0, 0.0)
        self.angular_acceleration_command: Vec3 = (0.0, 0.0, 0.0)
        self.applied_torque: Vec3 = (0.0, 0.0, 0.0)

    def update(self, params: Mapping[str, Any]) -> None:
        """New gains from the next step (run time); the filters keep their state."""
        own = params
        self.k_att, self.k_rate = own['indi_k_att'], own['indi_k_rate']

    def step(self, meas: Measurement, setpoint: AttitudeSetpoint, disturbance: Vec3
             ) -> AttitudeCommand:
        """``disturbance`` is ignored: the increment already contains it (module docstring)."""
        eta = meas.body_rates
        if not self._started:
            self._started = True
            alpha_f, tau_f = self.rate_filter.output, self.torque_filter.output
        else:
            inv_dt, e0 = 1.0 / self.dt, self._rates
            alpha_f = self.rate_filter.step(((eta[0] - e0[0]) * inv_dt,
                                             (eta[1] - e0[1]) * inv_dt,
                                             (eta[2] - e0[2]) * inv_dt))
            tau_f = self.torque_filter.step(self._applied)
        angles, k_att, k_rate = meas.euler, self.k_att, self.k_rate
        alpha_cmd = (k_att[0] * wrap_angle(setpoint[0] - angles[0]) - k_rate[0] * eta[0],
                     k_att[1] * wrap_angle(setpoint[1] - angles[1]) - k_rate[1] * eta[1],
                     k_att[2] * wrap_angle(setpoint[2] - angles[2]) - k_rate[2] * eta[2])
        tau = indi_torque(tau_f, alpha_cmd, alpha_f, self.inertia)
        thrust = setpoint[3]
        applied = tau
        if self._mixer is not None:
            applied = mixer_applied((thrust, *tau), *self._mixer)[0][1:]
        self._rates, self._applied = eta, applied
        self.filtered_angular_acceleration, self.filtered_torque = alpha_f, tau_f
        self.angular_acceleration_command, self.applied_torque = alpha_cmd, applied
        virtual = virtual_from_torques(tau, meas.euler_rates, *self.inertia)
        return AttitudeCommand(ControlInput(thrust, *tau), virtual)
