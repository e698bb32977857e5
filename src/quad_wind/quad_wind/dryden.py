"""Dryden turbulence: the pure core of the wind node (no ROS import).

Model (SPEC.md section 4; Lv, Yang, Chai, CCC 2019, eq 8-12; MIL-HDBK-1797 low-altitude
Dryden model, which eq 8-9 follow):

* Altitude ``h``: the vehicle's z in feet, clamped to [10 ft, 1000 ft].
* Scale lengths (eq 9, feet): ``Lu = 2 Lv = h / (0.177 + 0.000823 h)^1.2``, ``Lw = h / 2``.
* Intensities (eq 9): ``sigma_w = 0.1 W20``,
  ``sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4``.
* Airspeed ``V = max(|v - mean_wind|, V_min)``.
* Turbulence ``(u, v, w)`` is generated in the mean-wind axes and rotated to the world frame:
  u along the horizontal direction of the mean wind (world x if the mean wind has no horizontal
  part), v horizontal and 90 degrees to the left of u, w vertical up (so (u, v, w) is
  right-handed).  ``wind_world = mean_wind + R (u, v, w)``.

Two forms of shaping filter (``DrydenConfig.form``):

``'paper'`` -- first-order Gauss-Markov filters of eq 11, ``G = K / (T s + 1)`` with
``Tu = Lu / V``, ``Tv = 2 Lv / (sqrt(3) V)``, ``Tw = 2 Lw / (sqrt(3) V)``, discretised exactly as
eq 12: ``y(k+1) = P y(k) + Q r(k+1)``, ``P = exp(-dt / T)``, ``Q = sigma sqrt(1 - P^2)``, r unit
white Gaussian; the stationary standard deviation is exactly sigma.

``'mil'`` -- the MIL-HDBK-1797 spectra (eq 8, with MIL-HDBK-1797's ``2 L / (pi V)`` factor for
all three components so that each variance is sigma^2):
``Phi_u(w) = sigma_u^2 (2 Lu / (pi V)) / (1 + (Lu w / V)^2)`` and
``Phi_v,w(w) = sigma^2 (2 L / (pi V)) (1 + 12 (L w / V)^2) / (1 + 4 (L w / V)^2)^2``
(one-sided in w >= 0 rad/s).  u is the first-order filter above (MIL-HDBK-1797
``Hu = sigma_u sqrt(2 Lu / (pi V)) / (1 + Lu s / V)``, the same as the paper's Gu).
v and w use ``Hv = sigma sqrt(2 L / (pi V)) (1 + 2 sqrt(3) L s / V) / (1 + 2 L s / V)^2``
(MIL-HDBK-1797), i.e. with ``tau = 2 L / V``, ``lam = 1 / tau`` a double pole at ``-lam`` and
``H(s) = g (sqrt(3) s + lam) / (s + lam)^2``.  Realisation (chosen here)::

    d [y ]  = lam [[-2, 1], [-1, 0]] [y ] dt + g [sqrt(3), 1]^T dW,     g = sigma sqrt(lam)
         [x2]                           [x2]

  with unit Wiener increments dW.  The output y is the first state, and both states are
  velocities (m/s) whose stationary covariance ``sigma^2 P0``,
  ``P0 = [[1, 1/2], [1/2, 2 - sqrt(3)]]``, does not depend on tau.  Re-parameterisation keeps
  the state vector as it is: the output is continuous by construction, a change of V or L
  (tau) keeps the state a sample of the new stationary law, and only a change of sigma
  (altitude) leaves it to relax over about tau.
  Exact discretisation in closed form (the system matrix is ``lam (-I + N)``, ``N^2 = 0``):
  ``Phi = exp(-th) [[1 - th, th], [-th, 1 + th]]`` with ``th = dt / tau``, and the discrete process
  noise ``Qd = sigma^2 (P0 - Phi P0 Phi^T)`` (the exact Van Loan integral, because P0 is the
  stationary covariance), factored as ``Qd = L L^T`` with ``det(Qd) = sigma^4 c^2 exp(-2 th)
  (sinh(th)^2 - th^2)``, ``c = 2 - sqrt(3)``, written so that no cancellation occurs for small th.
  The discrete process therefore has stationary variance exactly sigma^2 and samples the
  continuous process exactly (its spectrum is eq 8 aliased at the step rate).

Stepping (both forms): ``step()`` is called once per simulation step k, in order, with
``t = k dt``.  Turbulence is active iff ``wind_start <= t < wind_end`` (times within 1 ns below a
bound count as at the bound, so ``k * dt`` round-off cannot move a bound by a step).  At the first
active step the filter states are zero, so the output is exactly the mean wind; each active step
outputs the current state and then advances it with the coefficients of this step's h and V
(eq 12).  Outside the window the output is exactly the mean wind with ``u = v = w = 0`` and the
states are held at zero.  Unit normals come from ``numpy.random.default_rng(seed)`` in blocks of
1024 steps; each active step consumes, in this order, u, v, w (``'paper'``) or u, v1, v2, w1, w2
(``'mil'``); inactive steps consume none.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

#: metres per foot (MIL-HDBK-1797 altitude and scale lengths are in feet).
FEET = 0.3048

_H_MIN_FT = 10.0
_H_MAX_FT = 1000.0
_SQRT3 = math.sqrt(3.0)
_C = 2.0 - _SQRT3             # P0[1][1], stationary variance of x2 / sigma^2 ('mil' v, w)
_TIME_EPS = 1e-9              # s: a time this close below a window bound counts as the bound
_BLOCK_STEPS = 1024           # steps of unit normals drawn at once
_ZERO3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class DrydenConfig:
    """Parameters of the Dryden generator (names of the ROS parameters in brackets), as the
    wind node validated them (``quad_wind.models``: the specs and the window's cross-check).

    form: 'paper' or 'mil' (the wind model 'dryden_paper' or 'dryden_mil'); w20: wind speed at
    20 ft, m/s, sets the intensities [w20]; mean_wind: world ENU m/s [mean_wind]; wind_start,
    wind_end: turbulence window, s [wind_start, wind_end]; min_airspeed: V_min, m/s
    [min_airspeed]; seed [seed]; time_step: dt, s [time_step].
    """

    form: str
    w20: float
    mean_wind: tuple[float, float, float]
    wind_start: float
    wind_end: float
    min_airspeed: float
    seed: int
    time_step: float

    @classmethod
    def from_params(cls, values: Mapping[str, Any], form: str) -> 'DrydenConfig':
        """Build from the wind node's parameter values by name (``quad_wind.models``) and the
        form; other keys are ignored, a missing one raises KeyError."""
        return cls(form=form, w20=values['w20'],
                   mean_wind=tuple(values['mean_wind']), wind_start=values['wind_start'],
                   wind_end=values['wind_end'], min_airspeed=values['min_airspeed'],
                   seed=values['seed'], time_step=values['time_step'])


def _altitude_ft(altitude_m: float) -> float:
    """Altitude in feet clamped to the low-altitude model's [10, 1000] ft (SPEC section 4)."""
    h = altitude_m / FEET
    if h < _H_MIN_FT:
        return _H_MIN_FT
    if h > _H_MAX_FT:
        return _H_MAX_FT
    return h


def _lengths_intensities_ft(h: float, w20: float) -> tuple[float, float, float, float, float]:
    """(Lu, Lv, Lw in feet, sigma_uv, sigma_w in the units of w20) at h feet (eq 9 /
    MIL-HDBK-1797 low altitude)."""
    d = 0.177 + 0.000823 * h
    lu = h / d ** 1.2                 # Lu = 2 Lv = h / (0.177 + 0.000823 h)^1.2
    sw = 0.1 * w20                    # sigma_w = 0.1 W20
    return lu, 0.5 * lu, 0.5 * h, sw / d ** 0.4, sw   # Lw = h / 2; sigma_u = sigma_v


def scale_lengths(altitude_m: float) -> tuple[float, float, float]:
    """(Lu, Lv, Lw) in metres at ``altitude_m`` (clamped to [10, 1000] ft), eq 9."""
    lu, lv, lw, _, _ = _lengths_intensities_ft(_altitude_ft(altitude_m), 0.0)
    return lu * FEET, lv * FEET, lw * FEET


def intensities(altitude_m: float, w20: float) -> tuple[float, float, float]:
    """(sigma_u, sigma_v, sigma_w) in m/s at ``altitude_m`` (clamped) for W20 in m/s, eq 9."""
    _, _, _, suv, sw = _lengths_intensities_ft(_altitude_ft(altitude_m), w20)
    return suv, suv, sw


def _first_order(sigma: float, time_constant: float, dt: float) -> tuple[float, float]:
    """(P, Q) of eq 12 for ``K / (T s + 1)`` with stationary std sigma: exact discretisation."""
    a = dt / time_constant
    return math.exp(-a), sigma * math.sqrt(-math.expm1(-2.0 * a))


def _sinh_minus_x(x: float) -> float:
    """sinh(x) - x without cancellation (Taylor series below 0.5)."""
    if x >= 0.5:
        return math.sinh(x) - x
    x2 = x * x
    term = x * x2 / 6.0
    total = term
    n = 3
    while term > 1e-17 * total:
        term *= x2 / ((n + 1) * (n + 2))
        total += term
        n += 2
    return total


def _second_order(sigma: float, tau: float, dt: float) -> tuple[float, ...]:
    """(f11, f12, f21, f22, l11, l21, l22) of the exact discretisation of the 'mil' v/w filter
    ``sigma sqrt(2 L/(pi V)) (1 + sqrt(3) tau s) / (1 + tau s)^2``, tau = 2 L / V (MIL-HDBK-1797),
    in the realisation of the module docstring: x(k+1) = F x(k) + Lchol r(k+1)."""
    th = dt / tau
    e1 = math.exp(-th)
    e2 = e1 * e1
    f11, f12, f21, f22 = e1 * (1.0 - th), e1 * th, -e1 * th, e1 * (1.0 + th)
    one_m_e2 = -math.expm1(-2.0 * th)
    # Qd / sigma^2 = P0 - Phi P0 Phi^T, entries expanded by hand (no cancellation for small th):
    q11 = one_m_e2 + e2 * th * (1.0 - _C * th)
    q12 = 0.5 * one_m_e2 + e2 * th * ((1.0 - _C) - _C * th)
    sm = _sinh_minus_x(th)
    det = _C * _C * e2 * sm * (sm + 2.0 * th)    # sinh^2 - th^2 = (sinh - th)(sinh + th)
    l11 = math.sqrt(q11)
    return (f11, f12, f21, f22, sigma * l11, sigma * q12 / l11, sigma * math.sqrt(det / q11))


class DrydenWind:
    """Seeded Dryden turbulence generator; see the module docstring for the model.

    ``step()`` must be called exactly once per simulation step, in order; ``reset()`` restarts
    from the initial state (same seed, same sequence, bit for bit).
    """

    def __init__(self, config: DrydenConfig) -> None:
        self.config = config
        self._dt = config.time_step
        self._mil = config.form == 'mil'
        self._w20 = config.w20
        self._vmin = config.min_airspeed
        mx, my, mz = config.mean_wind
        self._mx, self._my, self._mz = mx, my, mz
        self._mean = (mx, my, mz)
        horizontal = math.hypot(mx, my)
        if horizontal > 1e-9:     # u along the horizontal mean wind (exact cos, sin)
            self._c, self._s = mx / horizontal, my / horizontal
        else:                     # no horizontal mean wind: u along world x
            self._c, self._s = 1.0, 0.0
        self._t_on = config.wind_start - _TIME_EPS
        self._t_off = config.wind_end - _TIME_EPS
        self._per_step = 5 if self._mil else 3
        self.reset()

    def reset(self) -> None:
        """Back to the initial state: zero filters, generator re-seeded, caches cleared."""
        self._rng = np.random.default_rng(self.config.seed)
        self._noise: list[float] = []
        self._i = 0
        self._clear_state()
        self._h = math.nan          # cached altitude (ft) and airspeed of the coefficients
        self._v = math.nan
        self._lu = self._lv = self._lw = self._suv = self._sw = math.nan
        self._coef: tuple[float, ...] = ()

    def _clear_state(self) -> None:
        self._yu = self._yv = self._yw = 0.0
        self._xv = self._xw = 0.0          # second states of the 'mil' v and w filters
        self._zero = True

    def _refill(self) -> list[float]:
        self._noise = self._rng.standard_normal(self._per_step * _BLOCK_STEPS).tolist()
        self._i = 0
        return self._noise

    def _reparameterise(self, h: float, v: float) -> None:
        if h != self._h:
            lu, lv, lw, self._suv, self._sw = _lengths_intensities_ft(h, self._w20)
            self._lu, self._lv, self._lw = lu * FEET, lv * FEET, lw * FEET
            self._h = h
        self._v = v
        dt = self._dt
        pu, qu = _first_order(self._suv, self._lu / v, dt)        # Tu = Lu / V (eq 11)
        if self._mil:
            self._coef = (pu, qu, *_second_order(self._suv, 2.0 * self._lv / v, dt),
                          *_second_order(self._sw, 2.0 * self._lw / v, dt))
        else:
            k = 2.0 / (_SQRT3 * v)                                 # Tv, Tw = 2 L / (sqrt(3) V)
            self._coef = (pu, qu, *_first_order(self._suv, k * self._lv, dt),
                          *_first_order(self._sw, k * self._lw, dt))

    def step(self, t: float, position: Sequence[float], velocity: Sequence[float]
             ) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """Wind for the step at time t given the vehicle's world position (m) and world
        velocity (m/s) at that step.

        Returns ``(wind_world_xyz, (u, v, w))``: u, v, w are the raw turbulence components in
        the mean-wind axes (u along the mean wind's horizontal direction, or world x if it has
        none; v to its left; w vertical up) and ``wind_world = mean_wind + R (u, v, w)``.
        Active iff ``wind_start <= t < wind_end``: the first active step outputs exactly the mean
        wind (zero state); each active step outputs the current state, then advances it with
        this step's h and V (eq 12).  Outside the window: exactly the mean wind, u = v = w = 0.
        """
        if t < self._t_on or t >= self._t_off:
            if not self._zero:
                self._clear_state()
            return self._mean, _ZERO3
        self._zero = False
        h = position[2] / FEET
        if h < _H_MIN_FT:
            h = _H_MIN_FT
        elif h > _H_MAX_FT:
            h = _H_MAX_FT
        ax = velocity[0] - self._mx
        ay = velocity[1] - self._my
        az = velocity[2] - self._mz
        v = math.sqrt(ax * ax + ay * ay + az * az)
        if v < self._vmin:
            v = self._vmin
        if h != self._h or v != self._v:
            self._reparameterise(h, v)
        i = self._i
        r = self._noise
        if i == len(r):
            r = self._refill()
            i = 0
        yu, yv, yw = self._yu, self._yv, self._yw
        if self._mil:
            pu, qu, a11, a12, a21, a22, b11, b21, b22, \
                c11, c12, c21, c22, d11, d21, d22 = self._coef
            xv, xw = self._xv, self._xw
            r1, r2, r3, r4 = r[i + 1], r[i + 2], r[i + 3], r[i + 4]
            self._yu = pu * yu + qu * r[i]
            self._yv = a11 * yv + a12 * xv + b11 * r1
            self._xv = a21 * yv + a22 * xv + b21 * r1 + b22 * r2
            self._yw = c11 * yw + c12 * xw + d11 * r3
            self._xw = c21 * yw + c22 * xw + d21 * r3 + d22 * r4
            self._i = i + 5
        else:
            pu, qu, pv, qv, pw, qw = self._coef
            self._yu = pu * yu + qu * r[i]
            self._yv = pv * yv + qv * r[i + 1]
            self._yw = pw * yw + qw * r[i + 2]
            self._i = i + 3
        c, s = self._c, self._s
        return ((self._mx + c * yu - s * yv, self._my + s * yu + c * yv, self._mz + yw),
                (yu, yv, yw))
