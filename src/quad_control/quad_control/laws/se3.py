"""Geometric tracking control on SE(3) (Lee, Leok, McClamroch, CDC 2010) as a baseline.

Position law (the position tracking controller of Lee et al. 2010, written for this project's
ENU world with gravity ``-g e3``, as SPEC.md section 11 pins it; the paper's NED form has
``-m g e3``)::

    e_x = x - x_d,  e_v = v - v_d
    F_d = -k_x e_x - k_v e_v - k_i int(e_x) + m g e3 + m a_d   [- m d  (optional)]
    U1  = F_d . (R e3)
    b3_d = F_d / |F_d|   (tilt clipped to max_tilt),  b1_c = [cos psi_d, sin psi_d, 0]
    b2_d = b3_d x b1_c / |b3_d x b1_c|,  R_d = [b2_d x b3_d, b2_d, b3_d]

Gains are per axis (``k_x = diag(se3_kx)`` etc.).  The integral term is not in the CDC 2010
paper (SPEC 11 allows it; set ``se3_ki`` to zero for Lee et al.'s law); its state is clipped
per axis to ``se3_integral_limit`` (anti-windup).  It is on by default because the plant's
rotor-level aerodynamics (SPEC section 3) lose thrust in a climb (about 0.87 N per m/s at
hover, i.e. a damping of 1.2 /s), which a PD leaves as a tracking error of several cm on the
helix.  ``d`` is the position observers' disturbance estimate (m/s^2, world) that the host
passes in; it is subtracted only with ``se3_use_disturbance`` (default off).

Default gains (hand-set on the paper scenario, m = 0.74 kg; the gains tuned under the
ESO-MPC's force and moment effort budget, which the study flies, are in the params preset
``quad_bringup/config/presets/controller_se3.yaml``, written by scripts/tune_baselines.py,
docs/baseline_tuning.md; the defaults are kept so that the unit tests' pole locations hold):
per axis the closed loop of the double integrator is ``s^3 + (k_v/m) s^2 + (k_x/m) s + k_i/m``
with real poles, a triple pole at 2 rad/s for x and y (``k_x = 12 m``, ``k_v = 6 m``,
``k_i = 8 m``) and poles at 10, 1, 1 rad/s for z (``21 m``, ``12 m``, ``10 m``: a fast velocity
loop around a slower position loop); the attitude loop
``I s^2 + k_W s + k_R`` at a double pole of 20 rad/s (``k_R = 400 I``, ``k_W = 40 I``), well
separated from the position loop.
The set-point sent to the attitude node is ``R_d`` as its ZYX roll, pitch, yaw (SPEC section
1; the yaw of ``R_d`` is close to, but in general not exactly, ``psi_d``, because Lee's
``b1_d`` is the projection of ``b1_c`` on the plane normal to ``b3_d``) plus U1 clipped to
``[min_thrust, max_thrust]``.

Attitude law (the attitude tracking controller of Lee et al. 2010 with ``Omega_d = 0``, which
SPEC 11 allows, so its feed-forward terms in ``Omega_d`` vanish)::

    R_d = Rz(yaw) Ry(pitch) Rx(roll)        (rebuilt from the set-point, exact)
    e_R = vee(R_d^T R - R^T R_d) / 2,  e_W = eta - R^T R_d eta_d,  eta_d = 0
    tau = -k_R e_R - k_W e_W + eta x (I eta)      [- I d (optional)]

``d`` here is the attitude observers' estimate (rad/s^2 per Euler angle, eq 28); with
``se3_attitude_use_disturbance`` the law subtracts ``I d`` (exact at small angles, where Euler
and body accelerations coincide).  The thrust is passed through from the set-point, and the
command is also reported as the eq 27 virtual input (``virtual_from_torques``) for the
attitude observers.
"""
from __future__ import annotations

from typing import Any, Mapping

from quad_common.finite import clamp
from quad_common.measurement import Measurement
from quad_common.parameters import ParamSpec, bool_spec, float_spec, list_spec
from quad_common.rotations import rotation_from_euler
from quad_common.samples import (
    AttitudeCommand,
    AttitudeSetpoint,
    ControlInput,
    ReferenceSample,
    Vec3,
)

from ..equations import virtual_from_torques
from ..so3 import (
    angular_velocity_error,
    attitude_error,
    cross,
    desired_rotation,
    euler_from_rotation,
    limit_tilt,
    norm,
)

SE3_POSITION_PARAMETERS: tuple[ParamSpec, ...] = (
    list_spec('se3_kx', (8.88, 8.88, 15.54), "'se3' position gain k_x per world axis (Lee et al. "
       '2010)', 'N/m', 0.0, 1e6, 3, mutable=True),
    list_spec('se3_kv', (4.44, 4.44, 8.88), "'se3' velocity gain k_v per world axis (Lee et al. "
       '2010)', 'N s/m', 0.0, 1e6, 3, mutable=True),
    list_spec('se3_ki', (5.92, 5.92, 7.4), "'se3' integral gain k_i per world axis (0 = Lee et al. "
       "2010's law; SPEC section 11)", 'N/(m s)', 0.0, 1e6, 3, mutable=True),
    float_spec('se3_integral_limit', 0.1, "'se3' bound on each component of the position-error "
       'integral (anti-windup)', 'm s', 0.0, 1e6),
    bool_spec('se3_use_disturbance', False, "'se3' subtracts m times the position observers' "
       'disturbance estimate from F_d'),
)

SE3_ATTITUDE_PARAMETERS: tuple[ParamSpec, ...] = (
    list_spec('se3_kr', (1.6, 1.6, 3.36), "'se3' attitude gain k_R per body axis (Lee et al. "
       '2010)', 'N m/rad', 0.0, 1e6, 3, mutable=True),
    list_spec('se3_kw', (0.16, 0.16, 0.336), "'se3' angular-velocity gain k_W per body axis "
       '(Lee et al. 2010)', 'N m s/rad', 0.0, 1e6, 3, mutable=True),
    bool_spec('se3_attitude_use_disturbance', False, "'se3' subtracts I times the attitude "
       "observers' disturbance estimate from the torque"),
)

#: Both tables, for a caller that wants every parameter of this module.
PARAMETERS = SE3_POSITION_PARAMETERS + SE3_ATTITUDE_PARAMETERS


class SE3PositionLaw:
    """Lee et al. (2010) position loop: F_d, U1 = F_d . R e3 and R_d as ZYX angles."""

    def __init__(self, params: Mapping[str, Any]) -> None:
        own = params
        self.mass = float(params['mass'])
        self.gravity = float(params['gravity'])
        self.dt = float(params['time_step'])
        self.max_tilt = float(params['max_tilt'])
        self.min_thrust = float(params['min_thrust'])
        self.max_thrust = float(params['max_thrust'])
        self.kx, self.kv, self.ki = own['se3_kx'], own['se3_kv'], own['se3_ki']
        self.integral_limit = own['se3_integral_limit']
        self.use_disturbance = own['se3_use_disturbance']
        self.reset()

    def reset(self) -> None:
        self._integral = [0.0, 0.0, 0.0]
        #: diagnostics of the latest step: desired force (world, N) and R_d (row-major)
        self.desired_force: Vec3 = (0.0, 0.0, self.mass * self.gravity)
        self.desired_rotation: tuple[float, ...] = rotation_from_euler(0.0, 0.0, 0.0)

    def update(self, params: Mapping[str, Any]) -> None:
        """New gains from the next step (run time); the integral is kept."""
        own = params
        self.kx, self.kv, self.ki = own['se3_kx'], own['se3_kv'], own['se3_ki']

    def step(self, meas: Measurement, ref: ReferenceSample, disturbance: Vec3
             ) -> AttitudeSetpoint:
        m, g = self.mass, self.gravity
        x, y, z, vx, vy, vz, ax, ay, az, yaw_d = ref[:10]
        pos, vel = meas.position, meas.velocity
        e_x = (pos[0] - x, pos[1] - y, pos[2] - z)
        e_v = (vel[0] - vx, vel[1] - vy, vel[2] - vz)
        kx, kv, ki, s = self.kx, self.kv, self.ki, self._integral
        d = disturbance if self.use_disturbance else (0.0, 0.0, 0.0)
        a_d = (ax, ay, az + g)
        f_d = tuple(-kx[i] * e_x[i] - kv[i] * e_v[i] - ki[i] * s[i] + m * (a_d[i] - d[i])
                    for i in range(3))
        lim = self.integral_limit
        for i in range(3):
            s[i] = clamp(s[i] + self.dt * e_x[i], -lim, lim)
        b3 = meas.thrust_axis
        thrust = clamp(f_d[0] * b3[0] + f_d[1] * b3[1] + f_d[2] * b3[2],
                       self.min_thrust, self.max_thrust)
        n = norm(f_d)
        b3_d = (0.0, 0.0, 1.0) if n == 0.0 else (f_d[0] / n, f_d[1] / n, f_d[2] / n)
        r_d = desired_rotation(limit_tilt(b3_d, self.max_tilt), yaw_d)
        self.desired_force, self.desired_rotation = f_d, r_d
        roll, pitch, yaw = euler_from_rotation(r_d)
        return AttitudeSetpoint(roll, pitch, yaw, thrust)


class SE3AttitudeLaw:
    """Lee et al. (2010) attitude loop on SO(3), R_d rebuilt from the ZYX set-point."""

    def __init__(self, params: Mapping[str, Any]) -> None:
        own = params
        self.inertia = (float(params['inertia_xx']), float(params['inertia_yy']),
                        float(params['inertia_zz']))
        self.kr, self.kw = own['se3_kr'], own['se3_kw']
        self.use_disturbance = own['se3_attitude_use_disturbance']
        #: diagnostics of the latest step (body frame)
        self.attitude_error: Vec3 = (0.0, 0.0, 0.0)
        self.rate_error: Vec3 = (0.0, 0.0, 0.0)

    def reset(self) -> None:
        self.attitude_error = self.rate_error = (0.0, 0.0, 0.0)

    def update(self, params: Mapping[str, Any]) -> None:
        """New gains from the next step (run time)."""
        own = params
        self.kr, self.kw = own['se3_kr'], own['se3_kw']

    def step(self, meas: Measurement, setpoint: AttitudeSetpoint, disturbance: Vec3
             ) -> AttitudeCommand:
        roll, pitch, yaw, thrust = setpoint
        r_d = rotation_from_euler(roll, pitch, yaw)
        r = meas.rotation
        eta = meas.body_rates
        e_r = attitude_error(r_d, r)
        e_w = angular_velocity_error(eta, r, r_d)
        inertia = self.inertia
        gyro = cross(eta, (inertia[0] * eta[0], inertia[1] * eta[1], inertia[2] * eta[2]))
        d = disturbance if self.use_disturbance else (0.0, 0.0, 0.0)
        kr, kw = self.kr, self.kw
        tau = tuple(-kr[i] * e_r[i] - kw[i] * e_w[i] + gyro[i] - inertia[i] * d[i]
                    for i in range(3))
        self.attitude_error, self.rate_error = e_r, e_w
        virtual = virtual_from_torques(tau, meas.euler_rates, *inertia)
        return AttitudeCommand(ControlInput(thrust, *tau), virtual)
