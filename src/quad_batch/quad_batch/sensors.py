"""The sensor models of ``quad_sim.sensors`` for B cases at once, on (13, B) odometry rows.

``identity`` hands the truth on unchanged.  ``noisy`` is ``NoisySensor`` over the batch: each
case draws its 12 standard normals per step from its own ``default_rng([seed,
SENSOR_STREAM])``, in blocks of ``BLOCK`` steps per case (the same stream as the scalar
model's 1024-step blocks; ``test_streams`` checks it), biases and sigmas per case, the
latency and its scope the batch's.  With the compiled kernels on, ``BatchNoisy`` corrupts
and applies the latency scope in ``quad_kernels.lead`` (the same floats, the same streams).
"""
from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

from quad_kernels import layout
from quad_sim.sensors import DRAWS_PER_STEP, SENSOR_STREAM, SENSORS, IdentitySensor, NoisySensor

from . import kernels
from .mirrors import mirrors
from .plant import rotation

Array = np.ndarray

#: Steps of noise drawn per case at once.
BLOCK = 256


class BatchIdentity:
    """The truth, unchanged (the very array)."""

    def __init__(self, params: Sequence[Mapping[str, Any]]) -> None:
        pass

    def measure(self, k: int, truth: Array) -> Array:
        return truth


class BatchNoisy:
    """Gaussian noise, constant bias and whole-step latency (``NoisySensor``)."""

    def __init__(self, params: Sequence[Mapping[str, Any]]) -> None:
        sensors = [NoisySensor(p) for p in params]
        latencies = {s.latency for s in sensors}
        scopes = {s.scope for s in sensors}
        if len(latencies) != 1 or len(scopes) != 1:
            raise ValueError('a batch needs one sensor latency and latency scope')
        self.latency = latencies.pop()
        self.scope = scopes.pop()
        self.n = n = len(sensors)
        self.sigmas = np.array([s.sigmas for s in sensors], dtype=float).T.copy()   # (4, B)
        self.biases = np.array([[b for bias in s.biases for b in bias] for s in sensors],
                               dtype=float).T.copy()                              # (12, B)
        self.rngs = [np.random.default_rng([s.seed, SENSOR_STREAM]) for s in sensors]
        #: ``quad_kernels.lead`` when the compiled kernels are on, else None (the numpy path)
        self._kernel = kernels.kernel('lead')
        #: the block of draws: (BLOCK, 12, B) for the numpy path (a step's (12, B) rows
        #: contiguous), (B, BLOCK, 12) for the kernel (each case's block contiguous, filled
        #: by ``standard_normal(out=)`` as the shape call fills it; the kernel gathers)
        self.buffer = (np.empty((n, BLOCK, DRAWS_PER_STEP)) if self._kernel is not None
                       else np.empty((BLOCK, DRAWS_PER_STEP, n)))
        self.row = BLOCK
        self.next_k = 0
        self.history = layout.rows(self.latency + 1, 13, n)

    def _refill(self) -> None:
        """The next block of each case's stream (kernel layout), when the last is used up."""
        if self.row >= BLOCK:
            buf = self.buffer
            for i, rng in enumerate(self.rngs):
                rng.standard_normal(out=buf[i])
            self.row = 0

    def _draws(self) -> Array:
        if self.row >= BLOCK:
            buf = self.buffer
            for i, rng in enumerate(self.rngs):
                buf[:, :, i] = rng.standard_normal((BLOCK, DRAWS_PER_STEP))
            self.row = 0
        r = self.buffer[self.row]
        self.row += 1
        return r

    def corrupt(self, truth: Array, n: Array) -> Array:
        """``NoisySensor.corrupt`` over the batch: a new (13, B) row."""
        sp, sv, sa, sr = self.sigmas
        b = self.biases
        x, y, z, qx, qy, qz, qw, vx, vy, vz, wx, wy, wz = truth
        tx, ty, tz = b[6] + sa * n[6], b[7] + sa * n[7], b[8] + sa * n[8]
        angle = np.sqrt(tx * tx + ty * ty + tz * tz)
        turn = angle > 0.0
        out = np.empty_like(truth)
        with np.errstate(invalid='ignore', divide='ignore'):
            half = 0.5 * angle
            s = np.sin(half) / angle
            dw, dx, dy, dz = np.cos(half), s * tx, s * ty, s * tz
            mw = qw * dw - qx * dx - qy * dy - qz * dz
            mx = qw * dx + qx * dw + qy * dz - qz * dy
            my = qw * dy - qx * dz + qy * dw + qz * dx
            mz = qw * dz + qx * dy - qy * dx + qz * dw
            norm = np.sqrt(mw * mw + mx * mx + my * my + mz * mz)
            out[6] = np.where(turn, mw / norm, qw)
            out[3] = np.where(turn, mx / norm, qx)
            out[4] = np.where(turn, my / norm, qy)
            out[5] = np.where(turn, mz / norm, qz)
        out[0] = x + b[0] + sp * n[0]
        out[1] = y + b[1] + sp * n[1]
        out[2] = z + b[2] + sp * n[2]
        out[7] = vx + b[3] + sv * n[3]
        out[8] = vy + b[4] + sv * n[4]
        out[9] = vz + b[5] + sv * n[5]
        out[10] = wx + b[9] + sr * n[9]
        out[11] = wy + b[10] + sr * n[10]
        out[12] = wz + b[11] + sr * n[11]
        return out

    def measure(self, k: int, truth: Array) -> Array:
        """The estimate published at step ``k`` (once per step, in order)."""
        if k != self.next_k:
            raise ValueError(f'sensor model called for step {k}, expected {self.next_k}')
        self.next_k += 1
        kern = self._kernel
        if kern is not None:
            return self._measure_kernel(kern, k, truth)
        meas = self.corrupt(truth, self._draws())
        d = self.latency
        if d == 0:
            return meas
        hist = self.history
        hist[k % (d + 1)] = meas
        late = hist[max(k - d, 0) % (d + 1)]
        if self.scope == 'all':
            return late.copy()
        return _translation_from(late, meas)

    def _measure_kernel(self, kern: Any, k: int, truth: Array) -> Array:
        """``measure`` by ``quad_kernels.lead``: the corrupted row written straight into its slot of
        the history (the same floats as the numpy path's copy into it)."""
        self._refill()
        d = self.latency
        meas = layout.rows(*truth.shape) if d == 0 else self.history[k % (d + 1)]
        kern.noisy(truth, self.buffer, self.row, self.sigmas, self.biases, meas)
        self.row += 1
        if d == 0:
            return meas
        late = self.history[max(k - d, 0) % (d + 1)]
        if self.scope == 'all':
            return late.copy()
        out = layout.rows(*truth.shape)
        kern.translation_from(late, meas, out)
        return out


def _translation_from(late: Array, now: Array) -> Array:
    """``quad_sim.sensors._translation_from`` over the batch."""
    r0 = rotation(late[6], late[3], late[4], late[5])
    r1 = rotation(now[6], now[3], now[4], now[5])
    bx, by, bz = late[7], late[8], late[9]
    wx = r0[0] * bx + r0[1] * by + r0[2] * bz
    wy = r0[3] * bx + r0[4] * by + r0[5] * bz
    wz = r0[6] * bx + r0[7] * by + r0[8] * bz
    out = now.copy()
    out[0:3] = late[0:3]
    out[7] = r1[0] * wx + r1[3] * wy + r1[6] * wz
    out[8] = r1[1] * wx + r1[4] * wy + r1[7] * wz
    out[9] = r1[2] * wx + r1[5] * wy + r1[8] * wz
    return out


class BatchMixed:
    """Cases of different sensor models (or noisy latencies) in one batch: each model on
    its own columns (gathered, its output scattered into a copy of the truth), so a case's
    estimate and its random stream are those of a batch of its model alone."""

    def __init__(self, params: Sequence[Mapping[str, Any]]) -> None:
        by: dict[tuple, list[int]] = {}
        for i, p in enumerate(params):
            by.setdefault(_sensor_key(p), []).append(i)
        self.blocks = [(np.array(idx, dtype=np.intp),
                        BatchNoisy([params[i] for i in idx]))
                       for key, idx in by.items() if key[0] == 'noisy']

    def measure(self, k: int, truth: Array) -> Array:
        out = truth.copy()
        for idx, sensor in self.blocks:
            out[:, idx] = sensor.measure(k, truth[:, idx])
        return out


def _sensor_key(params: Mapping[str, Any]) -> tuple:
    """What one batched sensor model needs equal: the model, a noisy one's latency."""
    name = params['sensor_model']
    if name == 'noisy':
        return (name, int(params['sensor_latency_steps']), params['sensor_latency_scope'])
    return (name,)


#: The sensor models with a batched class (they mix in one batch, ``BatchMixed``) and the
#: scalar class each restates (``mirrors``).
MIRRORED_SENSORS: dict[str, type] = {'identity': IdentitySensor, 'noisy': NoisySensor}


def batched_sensor(name: str) -> bool:
    """Whether sensor model ``name`` flies batched (registered with the class restated)."""
    return name in MIRRORED_SENSORS and mirrors(SENSORS, name, MIRRORED_SENSORS)


def batch_sensor(params: Sequence[Mapping[str, Any]]) -> Any:
    """The batched sensor model of the cases (None: a model without a batched class)."""
    keys = {_sensor_key(p) for p in params}
    if not all(batched_sensor(k[0]) for k in keys):
        return None
    if len(keys) > 1:
        return BatchMixed(params)
    name = keys.pop()[0]
    if name == 'identity':
        return BatchIdentity(params)
    return BatchNoisy(params)
