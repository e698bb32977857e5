"""The metrics of ``quad_analysis.metrics`` (and the sweep's extras) from a batch, without
keeping the runs' records.

Per step, the per-row quantities the metrics reduce (position errors, attitude errors,
observer errors, effort terms) are computed over the batch with the same element-wise
operations as ``quad_analysis`` applies to a record's rows, and kept as (steps, B) series:
19 floats per case and step instead of the record's 82.  At the end each case's series
(the rows it flew) are reduced exactly as ``quad_analysis`` reduces the record's columns,
many cases per numpy call: each case's series are one C-contiguous row of a (cases, steps)
array, which numpy reduces as the row alone (``test_metrics_reductions.py`` pins that), so
the values are the same bit for bit (``tests/test_batch_engine.py`` checks every key).
With the kernels on, ``quad_kernels.metrics`` does the per-step arithmetic and the copy
(``test_metrics_kernel.py``: the same floats as the numpy path).  Running maxima and counts are
exact in any order.  This module sits below quad_analysis, so the formulas are restated
here; the test is what ties them to the registry.
"""
from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from quad_kernels import layout

from . import kernels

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
#: Most doubles of series that ``finish`` copies and reduces at once (a few cases' series,
#: 8 MB: fewer, longer passes of the gather, temporaries still small).
FINISH_ELEMENTS = 1 << 20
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
        self.series = layout.rows(last_step + 1, N_SERIES, n, zeros=True)
        self.max_tilt = np.full(n, -np.inf)
        self.max_w = np.full(n, -np.inf)
        self.min_w = np.full(n, np.inf)
        self.saturated = np.zeros(n, dtype=np.int64)
        #: the inputs of up to BLOCK steps not yet in the series, and whether each case
        #: was flying at each of them
        self.block = max(1, min(BLOCK, BLOCK_ELEMENTS // max(n, 1)))
        self.inputs = layout.rows(self.block, _N_IN, n)
        self.active = np.empty((self.block, n), dtype=bool)
        self.block_start = 0
        self.filled = 0
        #: ``quad_kernels.metrics`` when the compiled kernels are on, else None (the numpy path)
        self._kernel = kernels.kernel('metrics')
        #: the kernel's flush: the arguments of the angle functions (6), the angles (4)
        self.scratch = (layout.rows(10, self.block, n) if self._kernel is not None
                        else None)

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
        """The series and running extremes of the kept steps (``_kernel_flush`` when
        the kernels are on: the same floats)."""
        n = self.filled
        if n == 0:
            return
        k0 = self.block_start
        s = self.series[k0:k0 + n]
        if self._kernel is not None:
            self._kernel_flush(n, s)
            self.block_start = k0 + n
            self.filled = 0
            return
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

    def _kernel_flush(self, n: int, s: Array) -> None:
        """``_flush`` with ``quad_kernels.metrics``: its arithmetic in two compiled passes, between
        them numpy's arctan2 / arcsin / arccos on the same arguments (numpy's are faster
        than libm's called one by one)."""
        kern, scratch = self._kernel, self.scratch
        assert kern is not None and scratch is not None
        args, angles = scratch[:6, :n], scratch[6:, :n]
        kern.flush_rows(self.inputs, self.active, n, s, self.mass, self.inertia, args,
                        self.max_w, self.min_w, self.saturated)
        np.arctan2(args[0], args[1], out=angles[0])
        np.arcsin(args[2], out=angles[1])
        np.arctan2(args[3], args[4], out=angles[2])
        np.arccos(args[5], out=angles[3])
        kern.flush_angles(self.inputs, self.active, n, s, angles, self.max_tilt)

    def finish(self, rows: Array, wall_time: float) -> list[dict[str, Any]]:
        """Per case, the flattened metrics of its first ``rows[i]`` steps (``{}`` if 0).

        The cases that share their row count and wind window rows are reduced together, a
        few (``FINISH_ELEMENTS``) at a time: their series are copied into (cases, series,
        steps) C-contiguous arrays and each reduction runs once along the last axis.  numpy
        reduces each row of a C-contiguous array exactly as the row alone (pairwise sums per
        row), and sums a row of 3 or 4 from left to right, so every value is the float the
        per-case reduction of ``quad_analysis.metrics`` gives
        (``test_metrics_reductions.py`` pins both facts)."""
        self._flush()
        out: list[dict[str, Any]] = [{} for _ in range(self.n)]
        rows = np.asarray(rows, dtype=np.int64)
        keys = self.keys
        # the rows in the wind window of each case: keys rise, so ``keys >= w0`` and
        # ``keys < w1`` select a run of rows [a, b)
        a = np.searchsorted(keys, self.w0, 'left')
        b = np.searchsorted(keys, self.w1, 'left')
        a = np.minimum(a, rows)
        b = np.maximum(np.minimum(b, rows), a)
        groups: dict[tuple[int, int, int], list[int]] = {}
        for i, g in enumerate(zip(rows.tolist(), a.tolist(), b.tolist())):
            if g[0] > 0:
                groups.setdefault(g, []).append(i)
        for (n, a_n, b_n), members in groups.items():
            idx = np.array(members, dtype=np.intp)
            step = min(len(idx), max(1, FINISH_ELEMENTS // (N_SERIES * n)))
            ser = np.empty((step, N_SERIES, n))
            lead = np.empty((step, n - 1, N_SERIES - _U))
            for c0 in range(0, len(idx), step):
                part = idx[c0:c0 + step]
                c = len(part)
                self._gather(part, n, ser[:c], lead[:c])
                self._finish_group(part, n, a_n, b_n, ser[:c], lead[:c], wall_time, out)
        return out

    def _gather(self, idx: Array, n: int, ser: Array, lead: Array) -> None:
        """``ser[r, j, k]``: series j of case ``idx[r]`` at step k < n; ``lead[r, k, j]``: its
        series ``_U + j`` (U1..U4, the thrust axis) at step k < n - 1."""
        if self._kernel is not None:
            self._kernel.gather(self.series, n, idx, ser, _U, lead)
            return
        first, last = int(idx[0]), int(idx[-1])
        cases: slice | Array = slice(first, last + 1) if last - first + 1 == len(idx) else idx
        ser[...] = self.series[:n, :, cases].transpose(2, 1, 0)
        lead[...] = self.series[:n - 1, _U:, cases].transpose(2, 0, 1)

    def _finish_group(self, idx: Array, n: int, a: int, b: int, ser: Array, lead: Array,
                      wall_time: float, out: list[dict[str, Any]]) -> None:
        """The metrics of cases ``idx`` (all with ``n`` rows, wind window rows [a, b)) from
        their series (``_gather``)."""
        c = len(idx)
        keys = self.keys[:n]
        sq = ser[:, :_U] * ser[:, :_U]          # e, Euler errors, observer errors, squared
        sq_e = sq[:, _E:_E + 3]
        # np.sum(e * e, axis=1) of an (n, 3) array: left to right
        s3 = np.ascontiguousarray((sq_e[:, 0] + sq_e[:, 1]) + sq_e[:, 2])     # (c, n)
        norms = np.sqrt(s3)

        def rms_rows(x: Array) -> list[float | None]:
            """sqrt(mean) of each row of (c, m) ``x`` (None if m is 0)."""
            if x.shape[-1] == 0:
                return [None] * c
            return np.sqrt(np.mean(np.ascontiguousarray(x), axis=-1)).tolist()

        rmse_3d = rms_rows(s3)
        i5 = int(np.searchsorted(keys, round(5.0 * _US), 'left'))
        after5 = rms_rows(s3[:, i5:])
        wind = rms_rows(s3[:, a:b])
        calm = rms_rows(np.concatenate((s3[:, :a], s3[:, b:]), axis=1))
        max_wind = (np.max(norms[:, a:b], axis=-1).tolist() if b > a else [None] * c)
        whole = np.sqrt(np.mean(sq.reshape(c * _U, n), axis=-1)).reshape(c, _U).tolist()
        if b > a:
            inside = np.ascontiguousarray(sq[:, _OBS:_OBS + 6, a:b]).reshape(c * 6, b - a)
            obs_wind: list[list[float | None]] = np.sqrt(
                np.mean(inside, axis=-1)).reshape(c, 6).tolist()
        else:
            obs_wind = [[None] * 6 for _ in range(c)]
        max_error = np.max(norms, axis=-1).tolist()
        final_error = norms[:, n - 1].tolist()
        il = int(np.searchsorted(keys, keys[-1] - round(5.0 * _US), 'left'))
        last5 = rms_rows(s3[:, il:])
        # control effort over [first, last stamp): steps 0 .. n - 2, zero-order hold; the
        # budget efforts over the same steps
        if n > 1:
            u = ser[:, _U:_U + 4, :n - 1]
            du0 = u[:, 0] - self.mg_effort[idx][:, None]
            du = [du0 * du0] + [(u[:, j] - 0.0) * (u[:, j] - 0.0) for j in (1, 2, 3)]
            s4 = ((du[0] + du[1]) + du[2]) + du[3]
            edges = keys.astype(float) / _US
            effort = np.sum(s4 * np.diff(edges), axis=-1).tolist()
            # step by step, (c, n - 1, 3): summed flat, as np.sum sums an (n - 1, 3) array
            force = lead[:, :, 0:1] * lead[:, :, _AX - _U:]
            force[:, :, 2] -= self.mg[idx][:, None]
            ff = np.ascontiguousarray((force * force).reshape(c, 3 * (n - 1)))
            moments = np.ascontiguousarray(np.abs(lead[:, :, 1:4]).reshape(c, 3 * (n - 1)))
            force_sum = np.sum(ff, axis=-1)
            moment_sum = np.sum(moments, axis=-1)
        else:
            effort = [0.0] * c
            force_sum = moment_sum = np.zeros(c)
        sim_time = float(self.stamps[n - 1] - self.stamps[0])
        rtf = sim_time / wall_time if wall_time else None
        max_tilt = self.max_tilt[idx].tolist()
        saturated = self.saturated[idx].tolist()
        max_w, min_w = self.max_w[idx].tolist(), self.min_w[idx].tolist()
        for r, i in enumerate(idx.tolist()):
            w, ow = whole[r], obs_wind[r]
            dt = float(self.params[i]['time_step'])
            out[i] = {
                'rmse_3d': rmse_3d[r], 'rmse_3d_after_5s': after5[r],
                'rmse_3d_wind': wind[r], 'rmse_3d_calm': calm[r],
                'max_error_wind': max_wind[r],
                'rmse_axis.x': w[0], 'rmse_axis.y': w[1], 'rmse_axis.z': w[2],
                'attitude_rmse.phi': w[3], 'attitude_rmse.theta': w[4],
                'attitude_rmse.psi': w[5],
                'max_tilt': max_tilt[r], 'control_effort': effort[r],
                'saturation_steps': saturated[r],
                'observer_rmse.z': w[6], 'observer_rmse.x': w[7], 'observer_rmse.y': w[8],
                'observer_rmse.phi': w[9], 'observer_rmse.theta': w[10],
                'observer_rmse.psi': w[11],
                'steps': n - 1, 'sim_time': sim_time, 'wall_time': wall_time,
                'real_time_factor': rtf, 'max_error': max_error[r],
                'final_error': final_error[r],
                'observer_rmse_wind.z': ow[0], 'observer_rmse_wind.x': ow[1],
                'observer_rmse_wind.y': ow[2], 'observer_rmse_wind.phi': ow[3],
                'observer_rmse_wind.theta': ow[4], 'observer_rmse_wind.psi': ow[5],
                'max_rotor_speed': max_w[r], 'min_rotor_speed': min_w[r], 'matched_steps': n,
                'recorder_wall_time': None, 'recorder_real_time_factor': None,
                'defaulted_parameters': [], 'absent_topics': [],
                'rmse_3d_last_5s': last5[r],
                'force_effort': float(force_sum[r] * dt),
                'moment_effort': float(moment_sum[r] * dt)}


def finite_or_none(v: Any) -> Any:
    """A metric value as the sweep table stores it (non-finite floats as None)."""
    return None if isinstance(v, float) and not math.isfinite(v) else v
