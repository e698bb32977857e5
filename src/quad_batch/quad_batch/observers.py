"""The observers and host cores of ``quad_control`` (``observers``, ``eso``, ``position``,
``attitude``) over the batch.

A bank of three LESOs is a (3, 3, B) array ``E[state, axis, case]`` (output, rate,
disturbance); its coefficients are the scalar ``LinearESO``'s (built once per distinct
bandwidth, time step and discretisation), one (B,) row each, so ``update`` evaluates
``a0 e1 + a1 e2 + a2 e3 + gu0 (b u - g) + gy0 y`` in the scalar order for the three axes at
once.

With the compiled kernels on (``kernels``), a core's observer update after the law (the
applied input, the yaw unwrapping, ``BatchESOBank.update`` and ``row``) is one call of
``quad_kernels.control.position_bank`` / ``attitude_bank``: the same floats.
"""
from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from quad_common.measurement import Measurement
from quad_control.eso import LinearESO
from quad_kernels import layout

from . import kernels

Array = np.ndarray
_TAU = 2.0 * math.pi


def wrap(a: Array) -> Array:
    """``quad_common.rotations.wrap_angle`` of floats, element by element (numpy's float
    remainder is Python's ``%``)."""
    return (a + math.pi) % _TAU - math.pi


class BatchESOBank:
    """Three LESOs per case; gravity per axis (position z) or none (attitude)."""

    def __init__(self, bandwidths: Sequence[float], dts: Sequence[float],
                 forms: Sequence[str], gravity: Array | None = None) -> None:
        cache: dict[tuple, LinearESO] = {}
        rows = []
        for w0, dt, form in zip(bandwidths, dts, forms):
            key = (float(w0), float(dt), str(form))
            if key not in cache:
                cache[key] = LinearESO(w0, dt, form)
            e = cache[key]
            rows.append((*e.ad, *e.gu, *e.gy))
        coef = np.array(rows, dtype=float).T.copy()        # (15, B)
        self.ad = coef[0:9]
        self.gu = coef[9:12]
        self.gy = coef[12:15]
        n = len(rows)
        self.n = n
        self.gravity = np.zeros((3, n)) if gravity is None else gravity
        self.E = np.zeros((3, 3, n))
        self.started = False
        #: ``quad_kernels.control`` when the compiled kernels are on (the cores' update path),
        #: with this bank's constants
        self.kernel = kernels.kernel('control')
        if self.kernel is not None:
            self.kernel_constants = self.kernel.pack_bank(self.ad, self.gu, self.gy,
                                                          self.gravity)

    def reset(self, outputs: Sequence[Any], rates: Sequence[Any]) -> None:
        E = self.E
        for i in range(3):
            E[0, i] = outputs[i]
            E[1, i] = rates[i]
        E[2] = 0.0
        self.started = True

    def update(self, y: Array, bu: Array) -> None:
        """Advance with the (3, B) outputs and applied inputs ``b u`` of the three axes."""
        e1, e2, e3 = self.E
        a, gu, gy = self.ad, self.gu, self.gy
        drive = bu - self.gravity
        n1 = a[0] * e1 + a[1] * e2 + a[2] * e3 + gu[0] * drive + gy[0] * y
        n2 = a[3] * e1 + a[4] * e2 + a[5] * e3 + gu[1] * drive + gy[1] * y
        n3 = a[6] * e1 + a[7] * e2 + a[8] * e3 + gu[2] * drive + gy[2] * y
        E = self.E
        E[0], E[1], E[2] = n1, n2, n3

    def row(self) -> Array:
        """The observer row (axis-major: x, vx, dx, y, vy, dy, ...), (9, B)."""
        return self.E.transpose(1, 0, 2).reshape(9, self.n)


def _bank(params: Sequence[Mapping[str, Any]], name: str, gravity: Array | None
          ) -> BatchESOBank:
    return BatchESOBank([p[name] for p in params], [p['time_step'] for p in params],
                        [p['eso_discretisation'] for p in params], gravity)


class _Compensated:
    """The observers' disturbance estimate a law gets: zeros where ``eso_enabled`` is false."""

    observer: BatchESOBank
    enabled: Array
    all_enabled: bool

    def _compensate(self, params: Sequence[Mapping[str, Any]]) -> None:
        self.enabled = np.array([bool(p['eso_enabled']) for p in params])
        self.all_enabled = bool(self.enabled.all())

    def disturbance(self) -> tuple[Array, Array, Array]:
        d = self.observer.E[2]
        if self.all_enabled:
            return d[0].copy(), d[1].copy(), d[2].copy()
        return (np.where(self.enabled, d[0], 0.0), np.where(self.enabled, d[1], 0.0),
                np.where(self.enabled, d[2], 0.0))


class BatchPositionCore(_Compensated):
    """``PositionCore``: observers, the (batched or adapted) position law, observers."""

    def __init__(self, params: Sequence[Mapping[str, Any]], law: Any) -> None:
        n = len(params)
        gravity = np.zeros((3, n))
        gravity[2] = [p['gravity'] for p in params]
        self.observer = _bank(params, 'position_eso_bandwidth', gravity)
        self.mass = np.array([p['mass'] for p in params], dtype=float)
        self._compensate(params)
        self.law = law

    def step(self, meas: Measurement, ref: Any) -> tuple[Any, Array]:
        obs = self.observer
        if not obs.started:
            obs.reset(meas.position, meas.velocity)
        setpoint = self.law.step(meas, ref, self.disturbance())
        k = obs.kernel
        if k is not None:
            n, r = obs.n, k.row
            pos, axis = meas.position, meas.thrust_axis
            out = layout.rows(9, n)
            k.position_bank(obs.E, obs.kernel_constants,
                            (self.mass, r(setpoint.thrust, n), r(axis[0], n), r(axis[1], n),
                             r(axis[2], n), r(pos[0], n), r(pos[1], n), r(pos[2], n)), out)
            return setpoint, out
        b_applied = setpoint.thrust / self.mass
        axis = meas.thrust_axis
        obs.update(np.array(meas.position),
                   np.array((b_applied * axis[0], b_applied * axis[1], b_applied * axis[2])))
        return setpoint, obs.row()


class BatchAttitudeCore(_Compensated):
    """``AttitudeCore``: observers, the (batched or adapted) attitude law, observers."""

    def __init__(self, params: Sequence[Mapping[str, Any]], law: Any) -> None:
        self.observer = _bank(params, 'attitude_eso_bandwidth', None)
        self._compensate(params)
        self.law = law

    def step(self, meas: Measurement, setpoint: Any) -> tuple[Any, Array]:
        obs = self.observer
        if not obs.started:
            obs.reset(meas.euler, meas.euler_rates)
        command = self.law.step(meas, setpoint, self.disturbance())
        k = obs.kernel
        if k is not None:
            n, r = obs.n, k.row
            angles, virtual = meas.euler, command.virtual
            out = layout.rows(9, n)
            k.attitude_bank(obs.E, obs.kernel_constants,
                            (r(angles[0], n), r(angles[1], n), r(angles[2], n),
                             r(virtual[0], n), r(virtual[1], n), r(virtual[2], n)), out)
            return command, out
        angles = meas.euler
        yaw_est = obs.E[0, 2]
        y = np.array((angles[0], angles[1], yaw_est + wrap(angles[2] - yaw_est)))
        obs.update(y, np.array(command.virtual))
        return command, obs.row()
