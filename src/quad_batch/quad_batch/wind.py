"""The wind models of ``quad_wind`` for B cases at once.

``BatchDryden`` is ``quad_wind.dryden.DrydenWind`` over the batch (both forms): each case
keeps its own ``default_rng(seed)`` and reads its unit normals in the scalar order (u, v, w
or u, v1, v2, w1, w2 per active step); they are drawn per case in blocks of ``BLOCK`` active
steps, which gives the same numbers as the scalar generator's 1024-step blocks
(``standard_normal`` consumes the bit generator the same way whatever the block size;
the batch-vs-scalar tests cross a block, ``test_wind_kernel`` checks a case's first
draws).  The wind window is the batch's (``window_steps``), so every case is active at the
same steps.  With the compiled kernels on (``kernels``), an active step runs
``quad_kernels.wind.dryden_step`` (the same floats, bit for bit; ``test_wind_kernel``), else the
numpy code below.  ``StateFreeWind`` covers the models that do not read the state (the
gust, and the mean wind it reduces to): one scalar model per distinct parameter set,
broadcast to its cases.
"""
from __future__ import annotations

import functools
import math
from typing import Any, Mapping, Sequence

import numpy as np

from quad_kernels import layout
from quad_wind.dryden import _C, _H_MAX_FT, _H_MIN_FT, _SQRT3, FEET, DrydenConfig
from quad_wind.models import WIND_MODELS, dryden_mil, dryden_paper

from . import kernels
from .mirrors import mirrors
from .unique import Broadcast

Array = np.ndarray

#: Active steps of unit normals drawn per case at once.
BLOCK = 256
#: ``quad_wind.dryden``'s constants for ``quad_kernels.wind`` (FEET, altitude bounds, sqrt(3), _C)
_CONSTANTS = (FEET, _H_MIN_FT, _H_MAX_FT, _SQRT3, _C)


def window_steps(params: Mapping[str, Any], last_step: int) -> tuple[int, ...]:
    """The steps at which the scalar Dryden model is active (``DrydenWind.step``'s test)."""
    return _window(float(params['time_step']), float(params['wind_start']),
                   float(params['wind_end']), last_step)


@functools.lru_cache(maxsize=256)
def _window(dt: float, start: float, end: float, last_step: int) -> tuple[int, ...]:
    t_on, t_off = start - 1e-9, end - 1e-9
    return tuple(k for k in range(last_step + 1) if not (k * dt < t_on or k * dt >= t_off))


def _sinh_minus_x(x: Array) -> Array:
    """``quad_wind.dryden._sinh_minus_x`` element by element (each element's own series)."""
    x2 = x * x
    term = x * x2 / 6.0
    total = term.copy()
    running = (term > 1e-17 * total) & (x < 0.5)
    n = 3
    while running.any():
        term = np.where(running, term * (x2 / ((n + 1) * (n + 2))), term)
        total = np.where(running, total + term, total)
        n += 2
        running &= term > 1e-17 * total
    with np.errstate(over='ignore', invalid='ignore'):
        big = np.sinh(x) - x
    return np.where(x >= 0.5, big, total)


def _first_order(sigma: Array, time_constant: Array, dt: float) -> tuple[Array, Array]:
    a = dt / time_constant
    return np.exp(-a), sigma * np.sqrt(-np.expm1(-2.0 * a))


def _second_order(sigma: Array, tau: Array, dt: float) -> tuple[Array, ...]:
    th = dt / tau
    e1 = np.exp(-th)
    e2 = e1 * e1
    f11, f12, f21, f22 = e1 * (1.0 - th), e1 * th, -e1 * th, e1 * (1.0 + th)
    one_m_e2 = -np.expm1(-2.0 * th)
    q11 = one_m_e2 + e2 * th * (1.0 - _C * th)
    q12 = 0.5 * one_m_e2 + e2 * th * ((1.0 - _C) - _C * th)
    sm = _sinh_minus_x(th)
    det = _C * _C * e2 * sm * (sm + 2.0 * th)
    l11 = np.sqrt(q11)
    return (f11, f12, f21, f22, sigma * l11, sigma * q12 / l11, sigma * np.sqrt(det / q11))


class BatchDryden:
    """Dryden turbulence of one form for B cases; ``step(k, position, velocity)``."""

    def __init__(self, params: Sequence[Mapping[str, Any]], form: str,
                 active: Sequence[int]) -> None:
        configs = [DrydenConfig.from_params(p, form) for p in params]
        self.n = len(configs)
        self.mil = form == 'mil'
        self.per_step = 5 if self.mil else 3
        self.dt = configs[0].time_step
        self.w20 = np.array([c.w20 for c in configs], dtype=float)
        self.vmin = np.array([c.min_airspeed for c in configs], dtype=float)
        self.mean = np.array([c.mean_wind for c in configs], dtype=float).T.copy()
        cs = []
        for c in configs:
            mx, my, _ = c.mean_wind
            horizontal = math.hypot(mx, my)
            cs.append((mx / horizontal, my / horizontal) if horizontal > 1e-9 else (1.0, 0.0))
        self.c = np.array([a for a, _ in cs])
        self.s = np.array([b for _, b in cs])
        self.active = frozenset(active)
        self.rngs = [np.random.default_rng(c.seed) for c in configs]
        #: yu, yv, yw, xv, xw: rows of a padded array (``layout.rows``: not all in one cache set)
        self.y = layout.rows(5, self.n)
        self.y[...] = 0.0
        self.zero = True
        #: each case's next BLOCK active steps of normals, contiguous per case (its generator
        #: writes them in place; a (BLOCK, per_step, B) layout cost a strided write per case),
        #: the (B, BLOCK * per_step) view of a buffer whose rows are an odd number of cache
        #: lines apart (6 KB apart, a step's reads of the cases map to 32 L2 sets only; the
        #: padding measured a small gain, about 1-2 us per step at B = 1024)
        self.buffer = layout.rows(self.n, BLOCK * self.per_step)
        self.row = BLOCK
        self.mean_out = (self.mean[0], self.mean[1], self.mean[2])
        #: ``quad_kernels.wind`` when the compiled kernels are on (``kernels.kernel``), else None
        self._kernel = kernels.kernel('wind')
        #: the kernel's per-case constants and coefficient cache (``quad_kernels.wind.cache``),
        #: made at its first step
        self.kernel_cache: tuple[Array, Array, Array] | None = None

    def _next_base(self) -> int:
        """The buffer column of the next active step's first normal (refilled per BLOCK)."""
        if self.row >= BLOCK:
            buf = self.buffer
            for i, rng in enumerate(self.rngs):
                rng.standard_normal(out=buf[i])
            self.row = 0
        base = self.row * self.per_step
        self.row += 1
        return base

    def _normals(self) -> Array:
        """The (per_step, B) unit normals of the next active step of every case (a view)."""
        base = self._next_base()
        return self.buffer[:, base:base + self.per_step].T

    def _coefficients(self, h: Array, v: Array) -> tuple[Array, ...]:
        d = 0.177 + 0.000823 * h
        lu = h / d ** 1.2
        sw = 0.1 * self.w20
        lv, lw, suv = 0.5 * lu, 0.5 * h, sw / d ** 0.4
        lu, lv, lw = lu * FEET, lv * FEET, lw * FEET
        dt = self.dt
        pu, qu = _first_order(suv, lu / v, dt)
        if self.mil:
            return (pu, qu, *_second_order(suv, 2.0 * lv / v, dt),
                    *_second_order(sw, 2.0 * lw / v, dt))
        k = 2.0 / (_SQRT3 * v)
        return (pu, qu, *_first_order(suv, k * lv, dt), *_first_order(sw, k * lw, dt))

    def step(self, k: int, position: Sequence[Array], velocity: Sequence[Array]
             ) -> tuple[Array, ...]:
        """Wind of step ``k``: (vx, vy, vz, u, v, w) rows (``WindSample`` order)."""
        if k not in self.active:
            if not self.zero:
                self.y[:] = 0.0
                self.zero = True
            z0 = np.zeros(self.n)
            return (*self.mean_out, z0, z0, z0)
        self.zero = False
        if self._kernel is not None:
            out = self._kernel.step(self, self._next_base(), position, velocity, _CONSTANTS)
            return (out[0], out[1], out[2], out[3], out[4], out[5])
        h = position[2] / FEET
        h = np.where(h < _H_MIN_FT, _H_MIN_FT, np.where(h > _H_MAX_FT, _H_MAX_FT, h))
        mean = self.mean
        ax = velocity[0] - mean[0]
        ay = velocity[1] - mean[1]
        az = velocity[2] - mean[2]
        v = np.sqrt(ax * ax + ay * ay + az * az)
        v = np.where(v < self.vmin, self.vmin, v)
        coef = self._coefficients(h, v)
        r = self._normals()
        y = self.y
        yu, yv, yw = y[0].copy(), y[1].copy(), y[2].copy()
        if self.mil:
            pu, qu, a11, a12, a21, a22, b11, b21, b22, \
                c11, c12, c21, c22, d11, d21, d22 = coef
            xv, xw = y[3].copy(), y[4].copy()
            r1, r2, r3, r4 = r[1], r[2], r[3], r[4]
            y[0] = pu * yu + qu * r[0]
            y[1] = a11 * yv + a12 * xv + b11 * r1
            y[3] = a21 * yv + a22 * xv + b21 * r1 + b22 * r2
            y[2] = c11 * yw + c12 * xw + d11 * r3
            y[4] = c21 * yw + c22 * xw + d21 * r3 + d22 * r4
        else:
            pu, qu, pv, qv, pw, qw = coef
            y[0] = pu * yu + qu * r[0]
            y[1] = pv * yv + qv * r[1]
            y[2] = pw * yw + qw * r[2]
        c, s = self.c, self.s
        return (mean[0] + c * yu - s * yv, mean[1] + s * yu + c * yv, mean[2] + yw, yu, yv, yw)


class StateFreeWind:
    """A wind model that ignores the vehicle state (``gust``): one scalar model per distinct
    parameter set, its sample broadcast to the cases that share it."""

    def __init__(self, params: Sequence[Mapping[str, Any]], name: str) -> None:
        self.groups = Broadcast(params, lambda p: WIND_MODELS.create(name, p))
        self.dt = params[0]['time_step']

    def step(self, k: int, position: Sequence[Array], velocity: Sequence[Array]
             ) -> tuple[Array, ...]:
        t = k * self.dt
        return self.groups.rows(lambda m: m.step(t, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)))


#: The Dryden models ``BatchDryden`` restates, with their scalar factories (``mirrors``).
DRYDEN_FORMS = {'dryden_paper': dryden_paper, 'dryden_mil': dryden_mil}
#: Wind models known not to read the vehicle state.
STATE_FREE = ('gust',)


def batch_wind(params: Sequence[Mapping[str, Any]], last_step: int) -> Any:
    """The batched wind model of the cases (one ``wind_model`` for the whole batch)."""
    name = params[0]['wind_model']
    if name in DRYDEN_FORMS and mirrors(WIND_MODELS, name, DRYDEN_FORMS):
        return BatchDryden(params, name.split('_')[1], window_steps(params[0], last_step))
    if name in STATE_FREE:
        return StateFreeWind(params, name)
    return None      # no batched form: the engine runs the scalar model per case
