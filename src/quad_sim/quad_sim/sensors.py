"""Sensor models: ground-truth odometry -> what the vehicle's state estimate reports.

SPEC.md section 11 ("Sensor model"), one class per registry entry of ``SENSORS``
(role ``quad_common.interfaces.SensorModel``):

``identity``
    The truth, unchanged (the same object), zero covariance: the paper's perfect state.
``noisy``
    For the truth of step j (``OdometryRow``: position in world, quaternion x, y, z, w,
    body velocity, body rates)::

        p_m     = p + b_p + s_p n_p                       (world, m)
        v_m     = v_b + b_v + s_v n_v                     (base_link, m/s)
        q_m     = q (x) exp([0, b_th + s_th n_th] / 2)    (a small body-frame rotation,
                                                           renormalised)
        eta_m   = eta + b_eta + s_eta n_eta               (base_link, rad/s)

    every n a 3-vector of independent standard normals, every s a scalar sigma (the same
    for the three components of a channel), every b a constant bias 3-vector.  With a
    latency of d steps, ``measure(k, truth_k)`` returns the measurement of step
    ``max(k - d, 0)``.

    ``sensor_latency_scope`` says what the latency delays.  ``all`` (the default): the whole
    row, as above.  ``translation``: only the position and the velocity, while attitude and
    body rates are those of step k, the way a vehicle flies with a late VIO or GNSS position
    and an onboard IMU/AHRS for attitude and rates (no flight controller closes its attitude
    loop on a 50 ms old gyro).  The delayed velocity is the world-frame velocity of step
    ``k - d`` (``R(q_m,k-d) v_m,k-d``) expressed in the measured body frame of step k
    (``R(q_m,k)^T``), so a rotation since then does not turn it.

Noise stream.  The draws come from their own ``numpy.random.Generator``,
``default_rng([seed, SENSOR_STREAM])``, so they never touch the wind's generator (seeded
with ``seed`` alone) and switching the noise on leaves the wind sequence unchanged.  Each
step consumes exactly 12 standard normals, in the fixed order n_p (x, y, z), n_v (x, y, z),
n_th (x, y, z), n_eta (x, y, z): the draws of step j are elements 12 j .. 12 j + 11 of the
stream.  They are drawn whatever the sigmas (a zero sigma multiplies its draws by 0), so
changing one channel's sigma never changes another channel's noise, and a run with the same
seed and parameters gives the same measurements bit for bit.  (The draws are taken in
blocks of ``BLOCK`` steps for speed; numpy fills a block from the same stream in the same
order as step-by-step calls, which the tests check.)

Latency and the first steps.  A latency of d steps means the estimate published at step k
describes step k - d.  For k < d there is no such step in the run; before t = 0 the vehicle
sat at rest at its initial state, so the truth "at step k - d < 0" is the initial truth,
and the model publishes the measurement of step 0 (the initial truth with step 0's noise
and the bias) for every k <= d.  Using the measurement, not the noise-free truth, keeps a
bias continuous from the first step instead of jumping in at step d.

Covariance.  ``covariance`` holds the noise variances (the sigmas squared) on the
diagonals of the 6x6 pose (x, y, z, rotation x, y, z) and twist (vx, vy, vz, wx, wy, wz)
covariances, row-major 36-tuples, as nav_msgs/Odometry carries them.  The attitude noise is
a body-frame rotation and isotropic, so its covariance is the same in the body and the world
frame (R s^2 I R^T = s^2 I).  The biases are not in the covariance (they are not noise).

Plain floats in the per-step path; no ROS import.
"""
from __future__ import annotations

import math
from collections import deque
from typing import Any, Mapping

import numpy as np

from quad_common.interfaces import SensorModel
from quad_common.parameters import SEED, ParamSpec
from quad_common.registry import Registry
from quad_common.rotations import quaternion_product_wxyz, rotation_from_quaternion_wxyz
from quad_common.samples import OdometryRow

#: Second word of the noise generator's seed, ``default_rng([seed, SENSOR_STREAM])``: a
#: stream of its own, distinct from the wind's ``default_rng(seed)``.
SENSOR_STREAM = 0x5E45

#: Standard normals per step (n_p, n_v, n_th, n_eta, three each).
DRAWS_PER_STEP = 12

#: Steps of noise drawn at once.
BLOCK = 1024

_ZERO36 = (0.0,) * 36

#: Values of ``sensor_latency_scope``.
LATENCY_SCOPES = ('all', 'translation')


def _diagonal6(a: float, b: float) -> tuple[float, ...]:
    """Row-major 6x6 with a, a, a, b, b, b on the diagonal."""
    out = [0.0] * 36
    for i, v in enumerate((a, a, a, b, b, b)):
        out[7 * i] = v
    return tuple(out)


def _f(name, default, description, unit, low, high):
    return ParamSpec(name, float(default), description, unit, 'float', low, high)


def _l3(name, description, unit, low, high):
    return ParamSpec(name, (0.0, 0.0, 0.0), description, unit, 'float_list', low, high, length=3)


#: Parameters of the ``noisy`` model (the host node declares them; ``seed`` is the run's
#: seed, the very spec the wind node declares).
NOISY_PARAMETERS: tuple[ParamSpec, ...] = (
    _f('sensor_position_noise', 0.0, 'standard deviation of the position noise, each world '
       'axis (SPEC section 11 sensor model)', 'm', 0.0, 100.0),
    _f('sensor_velocity_noise', 0.0, 'standard deviation of the body-frame velocity noise, '
       'each axis', 'm/s', 0.0, 100.0),
    _f('sensor_attitude_noise', 0.0, 'standard deviation of each component of the small '
       'body-frame rotation applied to the attitude', 'rad', 0.0, 1.0),
    _f('sensor_rate_noise', 0.0, 'standard deviation of the body-rate noise, each axis',
       'rad/s', 0.0, 100.0),
    _l3('sensor_position_bias', 'constant position bias, world', 'm', -100.0, 100.0),
    _l3('sensor_velocity_bias', 'constant velocity bias, base_link', 'm/s', -100.0, 100.0),
    _l3('sensor_attitude_bias', 'constant attitude bias, a body-frame rotation vector', 'rad',
        -1.0, 1.0),
    _l3('sensor_rate_bias', 'constant body-rate bias, base_link', 'rad/s', -100.0, 100.0),
    ParamSpec('sensor_latency_steps', 0, 'latency d: step k publishes the measurement of step '
              'k - d (of step 0 while k < d)', 'steps', 'int', 0, 10000),
    ParamSpec('sensor_latency_scope', 'all', "what the latency delays: 'all' channels, or "
              "'translation' (position and velocity; attitude and rates current, from an IMU)",
              '', 'str', choices=LATENCY_SCOPES),
    SEED,
)


class IdentitySensor:
    """The truth, unchanged: ``measure`` returns the very row it is given."""

    covariance: tuple[tuple[float, ...], tuple[float, ...]] = (_ZERO36, _ZERO36)

    def __init__(self, params: Mapping[str, Any] | None = None) -> None:
        pass

    def measure(self, k: int, truth: OdometryRow) -> OdometryRow:
        return truth

    def reset(self) -> None:
        pass


class NoisySensor:
    """Gaussian noise, constant bias and a whole-step latency (see the module docstring)."""

    def __init__(self, params: Mapping[str, Any]) -> None:
        # validated by the host (NOISY_PARAMETERS): floats, 3-tuples, the allowed scope
        self.sigmas = tuple(params[name] for name in (
            'sensor_position_noise', 'sensor_velocity_noise', 'sensor_attitude_noise',
            'sensor_rate_noise'))
        self.biases = tuple(tuple(params[name]) for name in (
            'sensor_position_bias', 'sensor_velocity_bias', 'sensor_attitude_bias',
            'sensor_rate_bias'))
        self.latency = params['sensor_latency_steps']
        self.scope = params['sensor_latency_scope']
        self.seed = params['seed']
        sp, sv, sa, sr = self.sigmas
        self.covariance = (_diagonal6(sp * sp, sa * sa), _diagonal6(sv * sv, sr * sr))
        self.reset()

    def reset(self) -> None:
        """Back to step 0: a fresh noise stream from the seed and an empty latency buffer."""
        self._rng = np.random.default_rng([self.seed, SENSOR_STREAM])
        self._block: list[list[float]] = []
        self._row = BLOCK
        self._next_k = 0
        self._first: OdometryRow | None = None
        self._pending: deque[OdometryRow] = deque()

    def draws(self) -> list[float]:
        """The 12 standard normals of the next step."""
        if self._row >= BLOCK:
            self._block = self._rng.standard_normal((BLOCK, DRAWS_PER_STEP)).tolist()
            self._row = 0
        row = self._block[self._row]
        self._row += 1
        return row

    def corrupt(self, truth: OdometryRow, n: list[float]) -> OdometryRow:
        """The measurement of ``truth`` with the standard normals ``n`` (12, in stream order)."""
        sp, sv, sa, sr = self.sigmas
        (bpx, bpy, bpz), (bvx, bvy, bvz), (bax, bay, baz), (brx, bry, brz) = self.biases
        x, y, z, qx, qy, qz, qw, vx, vy, vz, wx, wy, wz = truth
        # small body-frame rotation vector and its unit quaternion exp([0, th] / 2)
        tx, ty, tz = bax + sa * n[6], bay + sa * n[7], baz + sa * n[8]
        angle = math.sqrt(tx * tx + ty * ty + tz * tz)
        if angle > 0.0:
            half = 0.5 * angle
            s = math.sin(half) / angle
            dw, dx, dy, dz = math.cos(half), s * tx, s * ty, s * tz
            mw, mx, my, mz = quaternion_product_wxyz(qw, qx, qy, qz, dw, dx, dy, dz)  # q (x) dq
            norm = math.sqrt(mw * mw + mx * mx + my * my + mz * mz)
            qw, qx, qy, qz = mw / norm, mx / norm, my / norm, mz / norm
        return OdometryRow(x + bpx + sp * n[0], y + bpy + sp * n[1], z + bpz + sp * n[2],
                           qx, qy, qz, qw,
                           vx + bvx + sv * n[3], vy + bvy + sv * n[4], vz + bvz + sv * n[5],
                           wx + brx + sr * n[9], wy + bry + sr * n[10], wz + brz + sr * n[11])

    def measure(self, k: int, truth: OdometryRow) -> OdometryRow:
        """The estimate published at step ``k`` (called once per step, k = 0, 1, 2, ...)."""
        if k != self._next_k:
            raise ValueError(f'sensor model called for step {k}, expected step {self._next_k} '
                             '(once per step, in order; reset() to start again)')
        self._next_k += 1
        meas = self.corrupt(truth, self.draws())
        if self.latency == 0:
            return meas
        if self._first is None:
            self._first = meas
        self._pending.append(meas)
        late = self._pending.popleft() if len(self._pending) > self.latency else self._first
        if self.scope == 'all':
            return late
        return _translation_from(late, meas)


def _translation_from(late: OdometryRow, now: OdometryRow) -> OdometryRow:
    """Position and velocity of ``late``, attitude and rates of ``now``; the velocity is
    turned from ``late``'s measured body frame into ``now``'s (through the world frame)."""
    r0 = rotation_from_quaternion_wxyz(late.qw, late.qx, late.qy, late.qz)
    r1 = rotation_from_quaternion_wxyz(now.qw, now.qx, now.qy, now.qz)
    bx, by, bz = late.vx, late.vy, late.vz
    wx = r0[0] * bx + r0[1] * by + r0[2] * bz
    wy = r0[3] * bx + r0[4] * by + r0[5] * bz
    wz = r0[6] * bx + r0[7] * by + r0[8] * bz
    return OdometryRow(late.x, late.y, late.z, now.qx, now.qy, now.qz, now.qw,
                       r1[0] * wx + r1[3] * wy + r1[6] * wz,
                       r1[1] * wx + r1[4] * wy + r1[7] * wz,
                       r1[2] * wx + r1[5] * wy + r1[8] * wz,
                       now.wx, now.wy, now.wz)


#: The sensor models, selected on the plant by ``sensor_model``.
SENSORS: Registry[SensorModel] = Registry('sensor model', SensorModel)
SENSORS.register('identity', IdentitySensor, (), 'the truth unchanged, zero covariance (paper)')
SENSORS.register('noisy', NoisySensor, NOISY_PARAMETERS,
                 'Gaussian noise, constant bias and whole-step latency (SPEC section 11)')


SENSOR_MODEL = SENSORS.selector('sensor_model', 'identity', "sensor model ('identity': the "
                                "truth, the paper's; 'noisy': SPEC section 11)")
