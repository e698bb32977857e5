"""The metrics of ``quad_analysis.metrics`` (and the sweep's extras) from a batch, without
keeping the runs' records.

Per step, the per-row quantities the metrics reduce (position errors, attitude errors,
observer errors, effort terms) are computed over the batch with the same element-wise
operations as ``quad_analysis`` applies to a record's rows, and kept as (steps, B) series:
19 floats per case and step instead of the record's 82.  At the end each case's series
(contiguous, the rows it flew) are reduced exactly as ``quad_analysis`` reduces the record's
columns (the same numpy calls on arrays of the same shape), so the values are the same bit
for bit (``tests/test_batch_engine.py`` checks every key).  Running maxima and counts are
exact in any order.  This module sits below quad_analysis, so the formulas are restated
here; the test is what ties them to the registry.
"""
from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

Array = np.ndarray
_US = 1e6

#: Series kept per step: e (3), wrapped Euler errors (3), observer errors z, x, y, phi,
#: theta, psi (6), U1..U4 (4), the true thrust axis R e3 (3).
_E, _DE, _OBS, _U, _AX = 0, 3, 6, 12, 16
N_SERIES = 19
#: Most steps whose series are made at once; fewer for large B, so that a (steps, B)
#: temporary stays under ``BLOCK_ELEMENTS`` doubles (64 KB: below malloc's mmap threshold,
#: no page faults per temporary).
BLOCK = 64
BLOCK_ELEMENTS = 8192
#: Rows of a step's kept inputs: ground truth position and quaternion (7), reference
#: position (3), attitude set-point angles (3), wind wrench (6), the observers' disturbance
#: estimates (3 + 3), U1..U4 (4), rotor speeds and the saturation flag (5).
_IN_TRUTH, _IN_REF, _IN_SP, _IN_F, _IN_PO, _IN_AO, _IN_U, _IN_ROT = 0, 7, 10, 13, 19, 22, 25, 29
_N_IN = 34
#: The metrics of quad_analysis's registry (``METRICS`` names) that ``finish`` computes; the
#: run facts scenario, seed and parameter_hash are the caller's.  A metric registered beyond
#: these is made from the case's record by the layer above (``quad_bringup.batched``).
METRIC_NAMES = frozenset((
    'rmse_3d', 'rmse_3d_after_5s', 'rmse_3d_wind', 'rmse_3d_calm', 'max_error_wind',
    'rmse_axis', 'attitude_rmse', 'max_tilt', 'control_effort', 'saturation_steps',
    'observer_rmse', 'steps', 'sim_time', 'wall_time', 'real_time_factor', 'max_error',
    'final_error', 'observer_rmse_wind', 'max_rotor_speed', 'min_rotor_speed', 'matched_steps',
    'recorder_wall_time', 'recorder_real_time_factor', 'defaulted_parameters', 'absent_topics',
    'rmse_3d_last_5s', 'force_effort', 'moment_effort'))
RUN_FACTS = frozenset(('scenario', 'seed', 'parameter_hash'))


def _normalised(qx: Array, qy: Array, qz: Array, qw: Array) -> tuple[Array, ...]:
    n = np.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    return qx / n, qy / n, qz / n, qw / n


def _wrap(a: Array) -> Array:
    return (a + np.pi) % (2.0 * np.pi) - np.pi


def _rms(x: Array) -> float | None:
    return float(np.sqrt(np.mean(x * x))) if x.size else None


def _rms_norm(e: Array) -> float | None:
    return float(np.sqrt(np.mean(np.sum(e * e, axis=1)))) if len(e) else None


def _max_norm(e: Array) -> float | None:
    return float(np.max(np.sqrt(np.sum(e * e, axis=1)))) if len(e) else None


class StreamingMetrics:
    """Collects the series of a batch step by step; ``finish`` gives each case's metrics.

    ``params``: per case, the plant and wind parameters (mass, gravity, inertia, wind
    window, time step)."""

    def __init__(self, params: Sequence[Mapping[str, Any]], last_step: int, dt: float) -> None:
        n = len(params)
        self.n = n
        self.params = params
        self.mass = np.array([p['mass'] for p in params], dtype=float)
        self.mg = np.array([float(p['mass']) * float(p['gravity']) for p in params])
        self.mg_effort = np.array([p['mass'] * p['gravity'] for p in params], dtype=float)
        self.inertia = np.array([[p['inertia_xx'] for p in params],
                                 [p['inertia_yy'] for p in params],
                                 [p['inertia_zz'] for p in params]], dtype=float)
        self.w0 = np.array([round(p['wind_start'] * _US) for p in params], dtype=np.int64)
        self.w1 = np.array([round(p['wind_end'] * _US) for p in params], dtype=np.int64)
        self.stamps = np.arange(last_step + 1, dtype=float) * float(dt)
        self.keys = np.round(self.stamps * _US).astype(np.int64)
        self.series = np.zeros((last_step + 1, N_SERIES, n))
        self.max_tilt = np.full(n, -np.inf)
        self.max_w = np.full(n, -np.inf)
        self.min_w = np.full(n, np.inf)
        self.saturated = np.zeros(n, dtype=np.int64)
        #: the inputs of up to BLOCK steps not yet in the series, and whether each case
        #: was flying at each of them
        self.block = max(1, min(BLOCK, BLOCK_ELEMENTS // max(n, 1)))
        self.inputs = np.empty((self.block, _N_IN, n))
        self.active = np.empty((self.block, n), dtype=bool)
        self.block_start = 0
        self.filled = 0

    def step(self, k: int, v: Mapping[str, Any], active: Array) -> None:
        """Add step ``k`` from the step topics' rows (``engine`` names, (fields, B)): its
        inputs are kept and turned into the series ``self.block`` steps at a time (``_flush``:
        the same element-wise operations on (steps, B) arrays, so fewer numpy calls)."""
        j = k - self.block_start
        if j == self.block:
            self._flush()
            j = 0
        buf = self.inputs[j]
        buf[_IN_TRUTH:_IN_TRUTH + 7] = v['ground_truth'][0:7]
        buf[_IN_REF:_IN_REF + 3] = v['reference'][0:3]
        buf[_IN_SP:_IN_SP + 3] = v['attitude_setpoint'][0:3]
        buf[_IN_F:_IN_F + 6] = v['wind_wrench']
        buf[_IN_PO:_IN_PO + 3] = v['position_observer'][2::3]
        buf[_IN_AO:_IN_AO + 3] = v['attitude_observer'][2::3]
        buf[_IN_U:_IN_U + 4] = v['control'][2:6]
        buf[_IN_ROT:_IN_ROT + 5] = v['rotor_speeds']
        self.active[j] = active
        self.filled = j + 1

    def _flush(self) -> None:
        """The series and running extremes of the kept steps."""
        n = self.filled
        if n == 0:
            return
        k0 = self.block_start
        s = self.series[k0:k0 + n]
        inp = self.inputs[:n]
        active = self.active[:n]
        truth, ref = inp[:, _IN_TRUTH:_IN_TRUTH + 7], inp[:, _IN_REF:_IN_REF + 3]
        s[:, _E:_E + 3] = truth[:, 0:3] - ref
        x, y, z, w = _normalised(truth[:, 3], truth[:, 4], truth[:, 5], truth[:, 6])
        sp = inp[:, _IN_SP:_IN_SP + 3]
        roll = np.arctan2(2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y))
        pitch = np.arcsin(np.clip(-2.0 * (x * z - w * y), -1.0, 1.0))
        yaw = np.arctan2(2.0 * (x * y + w * z), 1.0 - 2.0 * (y * y + z * z))
        s[:, _DE] = _wrap(roll - sp[:, 0])
        s[:, _DE + 1] = _wrap(pitch - sp[:, 1])
        s[:, _DE + 2] = _wrap(yaw - sp[:, 2])
        xx_yy = x * x + y * y
        tilt = np.arccos(np.clip(1.0 - 2.0 * xx_yy, -1.0, 1.0))
        self.max_tilt = np.maximum(self.max_tilt,
                                   np.where(active, tilt, -np.inf).max(axis=0))
        # rotation (body to world) of the normalised quaternion, as the metrics build it
        r00, r01, r02 = 1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)
        r10, r11, r12 = 2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)
        r20, r21, r22 = 2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * xx_yy
        f = inp[:, _IN_F:_IN_F + 6].transpose(1, 0, 2)
        m = self.mass
        # the order in which numpy's einsum('nij,nj->ni') sums the three products (numpy
        # 2.4 on x86-64: first + last, then the middle one); the test against
        # quad_analysis checks it
        ax = (r00 * f[0] + r02 * f[2] + r01 * f[1]) / m
        ay = (r10 * f[0] + r12 * f[2] + r11 * f[1]) / m
        az = (r20 * f[0] + r22 * f[2] + r21 * f[1]) / m
        po, ao = inp[:, _IN_PO:_IN_PO + 3], inp[:, _IN_AO:_IN_AO + 3]
        inertia = self.inertia
        s[:, _OBS] = po[:, 2] - az
        s[:, _OBS + 1] = po[:, 0] - ax
        s[:, _OBS + 2] = po[:, 1] - ay
        s[:, _OBS + 3:_OBS + 6] = ao - f[3:6].transpose(1, 0, 2) / inertia
        s[:, _U:_U + 4] = inp[:, _IN_U:_IN_U + 4]
        s[:, _AX], s[:, _AX + 1], s[:, _AX + 2] = r02, r12, r22
        rot = inp[:, _IN_ROT:_IN_ROT + 5]
        self.saturated += ((rot[:, 4] > 0) & active).sum(axis=0)
        w4 = rot[:, 0:4]
        on = active[:, None, :]
        self.max_w = np.maximum(self.max_w, np.where(on, w4, -np.inf).max(axis=(0, 1)))
        self.min_w = np.minimum(self.min_w, np.where(on, w4, np.inf).min(axis=(0, 1)))
        self.block_start = k0 + n
        self.filled = 0

    def finish(self, rows: Array, wall_time: float) -> list[dict[str, Any]]:
        """Per case, the flattened metrics of its first ``rows[i]`` steps (``{}`` if 0)."""
        self._flush()
        out: list[dict[str, Any]] = []
        keys_all = self.keys
        after5 = round(5.0 * _US)
        for i in range(self.n):
            n = int(rows[i])
            if n == 0:
                out.append({})
                continue
            ser = np.ascontiguousarray(self.series[:n, :, i])
            keys = keys_all[:n]
            e = ser[:, _E:_E + 3]
            in_wind = (keys >= self.w0[i]) & (keys < self.w1[i])
            norms = np.sqrt(np.sum(e * e, axis=1))
            de = ser[:, _DE:_DE + 3]
            sim_time = float(self.stamps[n - 1] - self.stamps[0])
            d: dict[str, Any] = {
                'rmse_3d': _rms_norm(e), 'rmse_3d_after_5s': _rms_norm(e[keys >= after5]),
                'rmse_3d_wind': _rms_norm(e[in_wind]), 'rmse_3d_calm': _rms_norm(e[~in_wind]),
                'max_error_wind': _max_norm(e[in_wind])}
            for j, a in enumerate('xyz'):
                d[f'rmse_axis.{a}'] = _rms(np.ascontiguousarray(e[:, j]))
            for j, a in enumerate(('phi', 'theta', 'psi')):
                d[f'attitude_rmse.{a}'] = _rms(np.ascontiguousarray(de[:, j]))
            d['max_tilt'] = float(self.max_tilt[i])
            # control effort over [first, last stamp): steps 0 .. n - 2, zero-order hold
            u = ser[:n - 1, _U:_U + 4]
            if n > 1:
                du = u - np.array([self.mg_effort[i], 0.0, 0.0, 0.0])
                edges = keys.astype(float) / _US
                d['control_effort'] = float(np.sum(np.sum(du * du, axis=1) * np.diff(edges)))
            else:
                d['control_effort'] = 0.0
            d['saturation_steps'] = int(self.saturated[i])
            obs = ser[:, _OBS:_OBS + 6]
            whole = {a: _rms(np.ascontiguousarray(obs[:, j]))
                     for j, a in enumerate(('z', 'x', 'y', 'phi', 'theta', 'psi'))}
            wind = {a: _rms(np.ascontiguousarray(obs[:, j])[in_wind])
                    for j, a in enumerate(('z', 'x', 'y', 'phi', 'theta', 'psi'))}
            d.update({f'observer_rmse.{a}': v for a, v in whole.items()})
            d.update(steps=n - 1, sim_time=sim_time, wall_time=wall_time,
                     real_time_factor=sim_time / wall_time if wall_time else None,
                     max_error=float(np.max(norms)), final_error=float(norms[-1]))
            d.update({f'observer_rmse_wind.{a}': v for a, v in wind.items()})
            d.update(max_rotor_speed=float(self.max_w[i]), min_rotor_speed=float(self.min_w[i]),
                     matched_steps=n, recorder_wall_time=None, recorder_real_time_factor=None,
                     defaulted_parameters=[], absent_topics=[])
            # the sweep's extras: RMSE over the last 5 s, the budget efforts (steps 0 .. n-2)
            sel = keys >= keys[-1] - round(5.0 * _US)
            d['rmse_3d_last_5s'] = float(np.sqrt(np.mean(np.sum(e[sel] ** 2, axis=1))))
            force = u[:, :1] * ser[:n - 1, _AX:_AX + 3]
            force[:, 2] -= self.mg[i]
            dt = float(self.params[i]['time_step'])
            d['force_effort'] = float(np.sum(force * force) * dt)
            d['moment_effort'] = float(np.sum(np.abs(u[:, 1:])) * dt)
            out.append(d)
        return out


def finite_or_none(v: Any) -> Any:
    """A metric value as the sweep table stores it (non-finite floats as None)."""
    return None if isinstance(v, float) and not math.isfinite(v) else v
