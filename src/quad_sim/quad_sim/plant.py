"""6-DOF quadrotor plant of SPEC.md section 2 (eq 4-7 of Lv, Yang, Chai 2019), RK4 at dt.

State: position and velocity in ``world`` (ENU), attitude as a unit quaternion
(w, x, y, z) from ``base_link`` (FLU) to ``world``, body rates [p, q, r] (``Plant.state``),
plus the four rotor speeds (``Plant.rotor_speeds``).  Exact quaternion kinematics
``q' = q (x) [0, eta] / 2`` (the controllers keep the paper's small-angle view).
Inputs (rotor-speed commands from the inverted mixer, wind velocity) are held over a step;
the wind effect is re-evaluated at every RK4 stage.  Plain floats, no numpy in the hot path.

Beyond the paper (SPEC.md section 11; every coefficient 0 by default, and then the
arithmetic is exactly the paper model's, bit for bit, because each extra term sits behind an
``if`` instead of being added as +0.0):

* rotor drag (H-force) ``F_i = -k_d w_i P a_i`` at each rotor, with its moment r_i x F_i,
  and body parasitic drag ``-diag(c_d) |a| a`` at the centre of mass
  (``aerodynamics.rotor_drag`` / ``parasitic_drag``), evaluated at every RK4 stage;
* first-order motors ``dw/dt = (w_cmd - w) / tau_m`` with an optional slew limit
  ``|dw/dt| <= S``, solved exactly (``motor_response``).  Within a step the command is held,
  so the rotor speed is a known function of time, and every RK4 stage uses the exact speed
  at its own time (t, t + h/2, t + h) rather than the start-of-step value: holding w(t_k)
  would delay the thrust by about half a step and make the scheme first order in the
  motor coupling, while the exact speeds keep RK4's order for the rigid body at the cost of
  two more mixer evaluations per step.  The speed at the end of the step becomes the next
  step's start.  With ``tau_m = 0`` and no slew limit the rotors follow the command
  instantly (the paper), on the unchanged code path.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Mapping, NamedTuple, Sequence

from quad_common.finite import first_non_finite
from quad_common.rotations import quaternion_wxyz_from_euler, rotation_from_quaternion_wxyz
from quad_common.samples import OdometryRow, RotorSpeeds, WrenchRow

from . import mixer
from .aerodynamics import parasitic_drag, rotor_drag, rotor_wind_effect
from .vehicle import VehicleConfig

State = tuple  # (x, y, z, vx, vy, vz, qw, qx, qy, qz, p, q, r)


def _vec3(values: Iterable[Any]) -> tuple[float, float, float]:
    """Three floats from a (validated, 3-element) list parameter."""
    x, y, z = (float(c) for c in values)
    return x, y, z


@dataclass(frozen=True)
class PlantConfig:
    """Vehicle constants plus the simulator's own settings."""

    vehicle: VehicleConfig
    time_step: float
    max_rotor_speed: float
    gyroscopic_enabled: bool = True
    rotor_aero_enabled: bool = True
    drag_coefficients: tuple[float, float, float] = (0.0, 0.0, 0.0)
    initial_position: tuple[float, float, float] = (0.5, 0.0, 0.5)
    initial_euler: tuple[float, float, float] = (0.0, 0.0, 0.0)
    max_tilt_crash: float = 1.4
    crash_speed: float = 2.0
    #: k_d of the rotor drag F_i = -k_d w_i P a_i, N s/m per rad/s (= kg/rad); 0 = off
    rotor_drag_coefficient: float = 0.0
    #: c_dx, c_dy, c_dz of the parasitic drag F = -diag(c) |a| a, N s^2/m^2 (= kg/m); 0 = off
    parasitic_drag_coefficients: tuple[float, float, float] = (0.0, 0.0, 0.0)
    #: tau_m of the first-order motors, s; 0 = the rotors follow the command instantly
    motor_time_constant: float = 0.0
    #: bound on |dw_i/dt|, rad/s^2; 0 = none
    motor_slew_limit: float = 0.0

    @property
    def horizontal_aero(self) -> bool:
        """Whether rotor drag or parasitic drag is on (any coefficient non-zero)."""
        return (self.rotor_drag_coefficient != 0.0
                or any(c != 0.0 for c in self.parasitic_drag_coefficients))

    @property
    def motor_dynamics(self) -> bool:
        """Whether the rotor speeds lag their commands (time constant or slew limit set)."""
        return self.motor_time_constant > 0.0 or self.motor_slew_limit > 0.0

    @classmethod
    def from_params(cls, values: Mapping[str, Any]) -> 'PlantConfig':
        """Build from the validated ``plant`` node parameters."""
        return cls(vehicle=VehicleConfig.from_params(values),
                   time_step=float(values['time_step']),
                   max_rotor_speed=float(values['max_rotor_speed']),
                   gyroscopic_enabled=bool(values['gyroscopic_enabled']),
                   rotor_aero_enabled=bool(values['rotor_aero_enabled']),
                   drag_coefficients=tuple(values['drag_coefficients']),
                   initial_position=tuple(values['initial_position']),
                   initial_euler=tuple(values['initial_euler']),
                   max_tilt_crash=float(values['max_tilt_crash']),
                   crash_speed=float(values['crash_speed']),
                   # section 11 terms; absent from a params mapping = off (the paper model)
                   rotor_drag_coefficient=float(values.get('rotor_drag_coefficient', 0.0)),
                   parasitic_drag_coefficients=_vec3(
                       values.get('parasitic_drag_coefficients', (0.0, 0.0, 0.0))),
                   motor_time_constant=float(values.get('motor_time_constant', 0.0)),
                   motor_slew_limit=float(values.get('motor_slew_limit', 0.0)))


class StepReport(NamedTuple):
    """What the plant applied over one step (stamped with the step's start time).

    ``rotor_speeds`` are the actual speeds at the step's start (with motor dynamics they lag
    the command; without, they are the command); ``saturated`` says whether the mixer
    clamped this step's command.  The force and torque are the aerodynamic disturbance at
    the step's start: the rotor-level wind effect plus every drag term (force) and the wind
    torque plus the rotor-drag moment (torque).  A NamedTuple: the plant makes one per step.
    """

    rotor_speeds: tuple[float, float, float, float]
    saturated: bool
    wind_force_body: tuple[float, float, float]   # wind + drag force in base_link, N
    wind_torque: tuple[float, float, float]       # wind + rotor-drag torque in base_link, N m

    def wrench_row(self) -> WrenchRow:
        """The published wind wrench: force then torque, base_link."""
        return WrenchRow._make((*self.wind_force_body, *self.wind_torque))

    def rotor_row(self) -> RotorSpeeds:
        """The published rotor speeds and the saturation flag (1.0 when saturated)."""
        return RotorSpeeds._make((*self.rotor_speeds, 1.0 if self.saturated else 0.0))


def motor_response(w0: float, w_cmd: float, dt: float, tau: float, slew: float) -> float:
    """Exact rotor speed after ``dt`` of ``dw/dt = sat((w_cmd - w) / tau, slew)`` from ``w0``.

    ``w_cmd`` is held.  ``slew = 0`` means no rate limit, ``tau = 0`` an instantaneous motor
    (with a slew limit: a pure ramp at ``slew`` until ``w_cmd`` is reached).  Without a
    slew limit this is SPEC section 11's ``w_cmd + (w0 - w_cmd) exp(-dt / tau)``.  With one,
    the rate limit binds while ``|w_cmd - w| > slew tau`` (a ramp at ``slew``), then the
    exponential takes over from the boundary for the rest of ``dt``.
    """
    e = w_cmd - w0
    if slew > 0.0:
        boundary = slew * tau
        gap = abs(e)
        if gap > boundary:
            t_ramp = (gap - boundary) / slew
            if t_ramp >= dt:
                return w0 + math.copysign(slew * dt, e)
            if tau <= 0.0:
                return w_cmd
            e = math.copysign(boundary, e)
            dt -= t_ramp
        elif tau <= 0.0:
            return w_cmd
    if tau <= 0.0:
        return w_cmd
    return w_cmd - e * math.exp(-dt / tau)


def rk4_stage(s: Sequence[float], k: Sequence[float], c: float) -> State:
    """``s + c k`` of two 13-float states (an RK4 stage's state), element by element: written
    out, three times faster than a comprehension over ``zip`` (the same floats)."""
    s0, s1, s2, s3, s4, s5, s6, s7, s8, s9, s10, s11, s12 = s
    k0, k1, k2, k3, k4, k5, k6, k7, k8, k9, k10, k11, k12 = k
    return (s0 + c * k0, s1 + c * k1, s2 + c * k2, s3 + c * k3, s4 + c * k4, s5 + c * k5,
            s6 + c * k6, s7 + c * k7, s8 + c * k8, s9 + c * k9, s10 + c * k10, s11 + c * k11,
            s12 + c * k12)


def rk4_sum(s: Sequence[float], k1: Sequence[float], k2: Sequence[float],
             k3: Sequence[float], k4: Sequence[float], sixth: float) -> list[float]:
    """``s + h/6 (k1 + 2 k2 + 2 k3 + k4)`` element by element, written out as ``rk4_stage``."""
    s0, s1, s2, s3, s4, s5, s6, s7, s8, s9, s10, s11, s12 = s
    a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11, a12 = k1
    b0, b1, b2, b3, b4, b5, b6, b7, b8, b9, b10, b11, b12 = k2
    c0, c1, c2, c3, c4, c5, c6, c7, c8, c9, c10, c11, c12 = k3
    d0, d1, d2, d3, d4, d5, d6, d7, d8, d9, d10, d11, d12 = k4
    return [s0 + sixth * (a0 + 2.0 * b0 + 2.0 * c0 + d0),
            s1 + sixth * (a1 + 2.0 * b1 + 2.0 * c1 + d1),
            s2 + sixth * (a2 + 2.0 * b2 + 2.0 * c2 + d2),
            s3 + sixth * (a3 + 2.0 * b3 + 2.0 * c3 + d3),
            s4 + sixth * (a4 + 2.0 * b4 + 2.0 * c4 + d4),
            s5 + sixth * (a5 + 2.0 * b5 + 2.0 * c5 + d5),
            s6 + sixth * (a6 + 2.0 * b6 + 2.0 * c6 + d6),
            s7 + sixth * (a7 + 2.0 * b7 + 2.0 * c7 + d7),
            s8 + sixth * (a8 + 2.0 * b8 + 2.0 * c8 + d8),
            s9 + sixth * (a9 + 2.0 * b9 + 2.0 * c9 + d9),
            s10 + sixth * (a10 + 2.0 * b10 + 2.0 * c10 + d10),
            s11 + sixth * (a11 + 2.0 * b11 + 2.0 * c11 + d11),
            s12 + sixth * (a12 + 2.0 * b12 + 2.0 * c12 + d12)]


def rk4_stage_reference(s: Sequence[float], k: Sequence[float], c: float) -> State:
    """``rk4_stage`` in its plain form (the same floats; docs/hot_path.md)."""
    return tuple(a + c * b for a, b in zip(s, k))


def rk4_sum_reference(s: Sequence[float], k1: Sequence[float], k2: Sequence[float],
                      k3: Sequence[float], k4: Sequence[float], sixth: float) -> list[float]:
    """``rk4_sum`` in its plain form (the same floats; docs/hot_path.md)."""
    return [x + sixth * (a + 2.0 * b + 2.0 * c + d) for x, a, b, c, d in zip(s, k1, k2, k3, k4)]


def _dynamics(config: PlantConfig) -> Callable[..., tuple[State, tuple]]:
    """The right-hand side of SPEC section 2 (and 11) for ``config``, as a function.

    ``rhs(state, wind, thrusts, w_sq, u, gyro, speeds=None)`` returns ``(derivative, aero)``:
    the state derivative and what the air does at ``state``, ``aero = (wind thrust sum, wind
    torques, drag force)`` in base_link (the step's report uses it at the step's start).
    ``speeds`` (sqrt(w_sq) if not given) is needed by the rotor drag.  It runs at each of the
    four RK4 stages, so every constant is bound here once instead of being looked up on the
    config per call, and the aerodynamics are computed inline, in one call per stage.
    """
    v = config.vehicle
    rho_area2 = 2.0 * v.air_density * v.rotor_area
    k_wind, mu, arm = v.wind_torque_coefficient, v.torque_coefficient, v.arm_length
    rotor_aero = config.rotor_aero_enabled
    dx, dy, dz = config.drag_coefficients
    horizontal = config.horizontal_aero    # SPEC section 11; skipped entirely when all are 0
    k_rotor_drag = config.rotor_drag_coefficient
    parasitic = config.parasitic_drag_coefficients
    mass, gravity = v.mass, v.gravity
    ix, iy, iz = v.inertia_xx, v.inertia_yy, v.inertia_zz
    # the inertia differences of the Euler equations, as evaluated first in (iy - iz) * q * r
    iy_iz, iz_ix, ix_iy = iy - iz, iz - ix, ix - iy

    def rhs(state: Sequence[float], wind: Sequence[float], thrusts, w_sq, u, gyro,
            speeds=None) -> tuple[State, tuple]:
        _, _, _, vx, vy, vz, qw, qx, qy, qz, p, q, r = state
        R = rotation_from_quaternion_wxyz(qw, qx, qy, qz)
        # the air velocity relative to the vehicle in base_link: R^T (v_wind - v)
        dvx, dvy, dvz = wind[0] - vx, wind[1] - vy, wind[2] - vz
        air = (R[0] * dvx + R[3] * dvy + R[6] * dvz,
               R[1] * dvx + R[4] * dvy + R[7] * dvz,
               R[2] * dvx + R[5] * dvy + R[8] * dvz)
        if rotor_aero:
            fw, twx, twy, twz = rotor_wind_effect(rho_area2, k_wind, mu, arm, air, (p, q, r),
                                                  thrusts, w_sq)
        else:
            fw = twx = twy = twz = 0.0
        # F_drag = -R D R^T (v - v_wind) = R D air  (SPEC section 2, optional)
        fdx, fdy, fdz = dx * air[0], dy * air[1], dz * air[2]
        if horizontal:
            if k_rotor_drag != 0.0:
                if speeds is None:
                    speeds = tuple(math.sqrt(s) for s in w_sq)
                hx, hy, hz_moment = rotor_drag(k_rotor_drag, arm, air, (p, q, r), speeds)
                fdx += hx
                fdy += hy
                twz += hz_moment
            px, py, pz = parasitic_drag(parasitic, air)
            fdx += px
            fdy += py
            fdz += pz
        f_axial = u[0] + fw + fdz
        ax = (R[0] * fdx + R[1] * fdy + R[2] * f_axial) / mass
        ay = (R[3] * fdx + R[4] * fdy + R[5] * f_axial) / mass
        az = (R[6] * fdx + R[7] * fdy + R[8] * f_axial) / mass - gravity
        # I eta' = -eta x (I eta) + Ip (eta x [0, 0, wT]) + tau + tau_w  (SPEC section 2)
        dp = (iy_iz * q * r + gyro * q + u[1] + twx) / ix
        dq = (iz_ix * p * r - gyro * p + u[2] + twy) / iy
        dr = (ix_iy * p * q + u[3] + twz) / iz
        # q' = 1/2 q (x) [0, p, q, r]
        dqw = 0.5 * (-qx * p - qy * q - qz * r)
        dqx = 0.5 * (qw * p + qy * r - qz * q)
        dqy = 0.5 * (qw * q + qz * p - qx * r)
        dqz = 0.5 * (qw * r + qx * q - qy * p)
        return ((vx, vy, vz, ax, ay, az, dqw, dqx, dqy, dqz, dp, dq, dr),
                (fw, (twx, twy, twz), (fdx, fdy, fdz)))

    return rhs


class PlantError(RuntimeError):
    """The vehicle crashed or the state diverged; the message says when and why."""


class Plant:
    """The simulated vehicle. ``step`` applies one control and wind, integrates one dt."""

    def __init__(self, config: PlantConfig) -> None:
        self.config = config
        v = config.vehicle
        self._w_max_sq = config.max_rotor_speed ** 2
        self._motor_dynamics = config.motor_dynamics
        tau, h = config.motor_time_constant, config.time_step
        # exp(-dt / tau) over a whole and a half step (the no-slew-limit fast path)
        self._decay = (math.exp(-h / tau), math.exp(-(0.5 * h) / tau)) if tau > 0.0 else (0.0, 0.0)
        self._rhs = _dynamics(config)
        self._mixer_constants = (v.thrust_coefficient, v.torque_coefficient, v.arm_length)
        self._rotor_inertia, self._gyroscopic = v.rotor_inertia, config.gyroscopic_enabled
        self.reset()

    def reset(self) -> None:
        """Back to the initial condition, at rest.

        The rotors start at the hover speed sqrt(m g / (4 lambda)) (clamped to w_max): the
        vehicle is at rest in the air, so this is the equilibrium it was in before t = 0.
        It matters only with motor dynamics; without, each step's command sets the speeds.
        """
        c = self.config
        q = quaternion_wxyz_from_euler(*c.initial_euler)
        self.state: State = (*c.initial_position, 0.0, 0.0, 0.0, *q, 0.0, 0.0, 0.0)
        w0 = min(c.vehicle.hover_rotor_speed, c.max_rotor_speed)
        #: actual rotor speeds (rad/s) now, i.e. at the end of the last step
        self.rotor_speeds: tuple[float, float, float, float] = (w0, w0, w0, w0)
        self.failure: str | None = None

    # --- outputs -----------------------------------------------------------------------------
    def odometry_row(self) -> OdometryRow:
        """The published state: position, quaternion (x, y, z, w), twist in base_link."""
        x, y, z, vx, vy, vz, qw, qx, qy, qz, p, q, r = self.state
        R = rotation_from_quaternion_wxyz(qw, qx, qy, qz)
        # body-frame linear velocity R^T v (REP 105: twist in the child frame)
        vbx = R[0] * vx + R[3] * vy + R[6] * vz
        vby = R[1] * vx + R[4] * vy + R[7] * vz
        vbz = R[2] * vx + R[5] * vy + R[8] * vz
        return OdometryRow(x, y, z, qx, qy, qz, qw, vbx, vby, vbz, p, q, r)

    # --- dynamics ----------------------------------------------------------------------------
    def _inputs(self, control: Sequence[float]) -> tuple:
        """The command: (w^2, saturated, thrusts, U, speeds, gyro) from the inverted mixer."""
        lam, mu, arm = self._mixer_constants
        w_sq, saturated = mixer.inverse(lam, mu, arm, self._w_max_sq, control)
        thrusts = tuple(lam * s for s in w_sq)
        u = mixer.forward(lam, mu, arm, w_sq)
        speeds = tuple(math.sqrt(s) for s in w_sq)
        w_total = -speeds[0] + speeds[1] - speeds[2] + speeds[3]
        gyro = self._rotor_inertia * w_total if self._gyroscopic else 0.0
        return w_sq, saturated, thrusts, u, speeds, gyro

    def _rotor_inputs(self, speeds: Sequence[float]) -> tuple:
        """(w^2, thrusts, U, gyro) of actual rotor speeds (motor dynamics)."""
        c, v = self.config, self.config.vehicle
        lam = v.thrust_coefficient
        w1, w2, w3, w4 = speeds
        w_sq = tuple(w * w for w in speeds)
        thrusts = tuple(lam * s for s in w_sq)
        u = mixer.forward(lam, v.torque_coefficient, v.arm_length, w_sq)
        gyro = v.rotor_inertia * (-w1 + w2 - w3 + w4) if c.gyroscopic_enabled else 0.0
        return w_sq, thrusts, u, gyro

    def _motor_speeds(self, w0: Sequence[float], w_cmd: Sequence[float]) -> tuple:
        """Exact rotor speeds at t + h/2 and t + h for commands held from speeds ``w0``."""
        c = self.config
        w_max = c.max_rotor_speed
        if c.motor_slew_limit > 0.0:
            h, tau, slew = c.time_step, c.motor_time_constant, c.motor_slew_limit
            half = tuple(motor_response(a, b, 0.5 * h, tau, slew) for a, b in zip(w0, w_cmd))
            full = tuple(motor_response(a, b, h, tau, slew) for a, b in zip(w0, w_cmd))
        else:
            d_full, d_half = self._decay
            half = tuple(b + (a - b) * d_half for a, b in zip(w0, w_cmd))
            full = tuple(b + (a - b) * d_full for a, b in zip(w0, w_cmd))
        # the exact solution stays between w0 and w_cmd, both in [0, w_max]; the clamp
        # (SPEC section 11) only guards against round-off
        return (tuple(min(max(w, 0.0), w_max) for w in half),
                tuple(min(max(w, 0.0), w_max) for w in full))

    def derivative(self, control: Sequence[float], wind: Sequence[float]) -> State:
        """The state derivative at the current state under ``control`` (through the mixer,
        rotor speeds at their commands) and world ``wind``, without integrating."""
        w_sq, _, thrusts, u, speeds, gyro = self._inputs(control)
        return self._rhs(self.state, wind, thrusts, w_sq, u, gyro, speeds)[0]

    def apply(self, control: Sequence[float], wind: Sequence[float]) -> StepReport:
        """What ``control`` and ``wind`` would apply at the current state (no integration)."""
        inputs = self._inputs(control)
        if self._motor_dynamics:
            speeds = self.rotor_speeds
            w_sq, thrusts, u, gyro = self._rotor_inputs(speeds)
            _, aero = self._rhs(self.state, wind, thrusts, w_sq, u, gyro, speeds)
            return self._report(speeds, inputs[1], aero)
        w_sq, saturated, thrusts, u, speeds, gyro = inputs
        _, aero = self._rhs(self.state, wind, thrusts, w_sq, u, gyro, speeds)
        return self._report(speeds, saturated, aero)

    @staticmethod
    def _report(speeds, saturated: bool, aero: tuple) -> StepReport:
        fw, torque, drag = aero
        return StepReport(speeds, saturated, (drag[0], drag[1], fw + drag[2]), torque)

    def step(self, control: Sequence[float], wind: Sequence[float]) -> StepReport:
        """Apply ``control`` = [U1, U2, U3, U4] and world ``wind`` over one step (RK4)."""
        if self.failure is not None:
            raise PlantError(self.failure)
        inputs = self._inputs(control)
        if self._motor_dynamics:
            return self._step_motors(inputs, wind)
        w_sq, saturated, thrusts, u, speeds, gyro = inputs
        h = self.config.time_step
        s0 = self.state
        rhs = self._rhs
        # the first stage's air effect is also the step's report
        k1, aero0 = rhs(s0, wind, thrusts, w_sq, u, gyro, speeds)
        half = 0.5 * h     # as evaluated in a + 0.5 * h * b (and h / 6.0 in _advance)
        k2 = rhs(rk4_stage(s0, k1, half), wind, thrusts, w_sq, u, gyro,
                 speeds)[0]
        k3 = rhs(rk4_stage(s0, k2, half), wind, thrusts, w_sq, u, gyro,
                 speeds)[0]
        k4 = rhs(rk4_stage(s0, k3, h), wind, thrusts, w_sq, u, gyro, speeds)[0]
        self.rotor_speeds = speeds
        self._advance(s0, k1, k2, k3, k4)
        return self._report(speeds, saturated, aero0)

    def _step_motors(self, inputs, wind) -> StepReport:
        """One RK4 step with first-order motors: each stage at its exact rotor speeds."""
        _, saturated, _, _, w_cmd, _ = inputs
        h = self.config.time_step
        s0 = self.state
        w0 = self.rotor_speeds
        w_half, w_full = self._motor_speeds(w0, w_cmd)
        sq0, th0, u0, g0 = self._rotor_inputs(w0)
        sqh, thh, uh, gh = self._rotor_inputs(w_half)
        sq1, th1, u1, g1 = self._rotor_inputs(w_full)
        rhs = self._rhs
        k1, aero0 = rhs(s0, wind, th0, sq0, u0, g0, w0)
        half = 0.5 * h
        k2 = rhs(rk4_stage(s0, k1, half), wind, thh, sqh, uh, gh, w_half)[0]
        k3 = rhs(rk4_stage(s0, k2, half), wind, thh, sqh, uh, gh, w_half)[0]
        k4 = rhs(rk4_stage(s0, k3, h), wind, th1, sq1, u1, g1, w_full)[0]
        self.rotor_speeds = w_full
        self._advance(s0, k1, k2, k3, k4)
        return self._report(w0, saturated, aero0)

    def _advance(self, s0, k1, k2, k3, k4) -> None:
        """The RK4 update, quaternion renormalisation and the failure checks."""
        s = rk4_sum(s0, k1, k2, k3, k4, self.config.time_step / 6.0)
        norm = math.sqrt(s[6] * s[6] + s[7] * s[7] + s[8] * s[8] + s[9] * s[9])
        if norm > 0.0:
            s[6:10] = s[6] / norm, s[7] / norm, s[8] / norm, s[9] / norm
        self.state = tuple(s)
        self._check(s)

    def _check(self, s: list[float]) -> None:
        """Ground contact, tilt limit, non-finite state of ``s`` (the new state as a list);
        sets ``failure`` (and stops)."""
        c = self.config
        if first_non_finite(s) is not None:
            self.failure = 'non-finite state'
            return
        if s[2] < 0.0:
            speed = math.sqrt(s[3] ** 2 + s[4] ** 2 + s[5] ** 2)
            if speed > c.crash_speed:
                self.failure = (f'ground contact at {speed:.2f} m/s (crash speed '
                                f'{c.crash_speed:g} m/s)')
            s[2] = 0.0  # resting on the ground: it cannot sink below z = 0
            s[3] = s[4] = s[5] = 0.0
            self.state = tuple(s)
        qw, qx, qy, qz = s[6:10]
        cos_tilt = 1.0 - 2.0 * (qx * qx + qy * qy)
        tilt = math.acos(max(-1.0, min(1.0, cos_tilt)))
        if self.failure is None and tilt > c.max_tilt_crash:
            self.failure = f'tilt {tilt:.2f} rad beyond max_tilt_crash = {c.max_tilt_crash:g} rad'
