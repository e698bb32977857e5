"""Sensor models of SPEC.md section 11 (quad_sim.sensors): identity and noisy.

Statistics use N = 40 000 steps per channel component. For Gaussian noise of std s the
sample std has a standard error of s / sqrt(2 N) = 0.35 % of s, and the sample mean one of
s / sqrt(N) = 0.5 % of s; the tests allow 1.5 % on the std (more than 4 standard errors)
and 3 standard errors on the mean. The seed is fixed, so the outcome is deterministic.
"""
import math

import numpy as np
import pytest

from quad_common.interfaces import SensorModel
from quad_common.parameters import ParameterError, resolve
from quad_common.rotations import rotation_from_quaternion_wxyz
from quad_common.samples import OdometryRow
from quad_sim.sensors import (
    BLOCK,
    DRAWS_PER_STEP,
    NOISY_PARAMETERS,
    SENSOR_MODEL,
    SENSOR_STREAM,
    SENSORS,
    NoisySensor,
)

SIGMAS = {'sensor_position_noise': 0.01, 'sensor_velocity_noise': 0.05,
          'sensor_attitude_noise': 0.02, 'sensor_rate_noise': 0.003}
N = 40_000


def params(**values):
    """Validated parameters of the noisy model (defaults where not given), seed 1."""
    return resolve(NOISY_PARAMETERS, {'seed': 1, **values}, strict=True)


def quat_mul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array([aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw])


def rotation_vector(q_from, q_to):
    """theta with q_to = q_from (x) exp([0, theta] / 2) (quaternions as w, x, y, z)."""
    conj = np.array([q_from[0], -q_from[1], -q_from[2], -q_from[3]])
    d = quat_mul(conj, q_to)
    d = d if d[0] >= 0 else -d
    vn = np.linalg.norm(d[1:])
    return np.zeros(3) if vn == 0 else 2.0 * math.atan2(vn, d[0]) * d[1:] / vn


def truths(n, seed=0):
    """A moving truth: position, attitude, velocity and rates all changing every step."""
    rng = np.random.default_rng(seed)
    rows = []
    for k in range(n):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        rows.append(OdometryRow(*rng.uniform(-5, 5, 3), q[1], q[2], q[3], q[0],
                                *rng.uniform(-3, 3, 3), *rng.uniform(-2, 2, 3)))
    return rows


def run(model, rows):
    return [model.measure(k, row) for k, row in enumerate(rows)]


@pytest.fixture(scope='module')
def long_run():
    rows = truths(N)
    return rows, run(NoisySensor(params(**SIGMAS)), rows)


def test_registry_and_identity():
    assert SENSORS.names() == ('identity', 'noisy')
    ident = SENSORS.create('identity', {})
    noisy = SENSORS.create('noisy', params())
    assert isinstance(ident, SensorModel) and isinstance(noisy, SensorModel)
    row = truths(1)[0]
    assert ident.measure(0, row) is row
    assert ident.covariance == ((0.0,) * 36, (0.0,) * 36)
    # the noisy model declares the run's seed, the very spec the wind node declares
    specs = {p.name: p for p in SENSORS.parameter_specs()}
    assert 'seed' in specs and 'sensor_latency_steps' in specs
    assert tuple(SENSOR_MODEL.choices) == ("identity", "noisy")
    # all noise off: the measurement equals the truth (as floats; a new row)
    rows = truths(50)
    for k, (row, meas) in enumerate(zip(rows, run(NoisySensor(params()), rows))):
        assert tuple(meas) == tuple(row)


def test_noise_statistics(long_run):
    rows, meas = long_run
    t, m = np.array(rows), np.array(meas)
    channels = {'position': (m[:, 0:3] - t[:, 0:3], SIGMAS['sensor_position_noise']),
                'velocity': (m[:, 7:10] - t[:, 7:10], SIGMAS['sensor_velocity_noise']),
                'rates': (m[:, 10:13] - t[:, 10:13], SIGMAS['sensor_rate_noise'])}
    att = np.array([rotation_vector((r[6], r[3], r[4], r[5]), (o[6], o[3], o[4], o[5]))
                    for r, o in zip(rows, meas)])
    channels['attitude'] = (att, SIGMAS['sensor_attitude_noise'])
    for name, (err, sigma) in channels.items():
        std, mean = err.std(axis=0, ddof=1), err.mean(axis=0)
        print(f'{name}: std/sigma {std / sigma}, mean/SE {mean / (sigma / math.sqrt(N))}')
        np.testing.assert_allclose(std, sigma, rtol=0.015)
        assert np.all(np.abs(mean) < 3.0 * sigma / math.sqrt(N))
    # components independent: sample correlations within 4 / sqrt(N) = 0.02 of zero
    all_err = np.hstack([channels[c][0] / channels[c][1]
                         for c in ('position', 'velocity', 'attitude', 'rates')])
    corr = np.corrcoef(all_err.T)
    assert np.max(np.abs(corr - np.eye(12))) < 4.0 / math.sqrt(N)
    # and white in time: lag-1 autocorrelation within 4 / sqrt(N)
    for j in range(12):
        e = all_err[:, j]
        assert abs(np.corrcoef(e[:-1], e[1:])[0, 1]) < 4.0 / math.sqrt(N)


def test_quaternion_stays_unit(long_run):
    # after the small rotation and renormalisation |q| = 1 to a few ulp
    _, meas = long_run
    norms = np.array([math.sqrt(o.qx ** 2 + o.qy ** 2 + o.qz ** 2 + o.qw ** 2) for o in meas])
    assert np.max(np.abs(norms - 1.0)) < 4e-16


def test_latency_shifts_by_exactly_d_steps():
    rows = truths(300)
    base = run(NoisySensor(params(**SIGMAS)), rows)
    for d in (1, 7, 299):
        late = run(NoisySensor(params(**SIGMAS, sensor_latency_steps=d)), rows)
        for k in range(len(rows)):
            assert late[k] == base[max(k - d, 0)]   # for k <= d the measurement of step 0


def _world_velocity(row):
    r = np.array(rotation_from_quaternion_wxyz(row.qw, row.qx, row.qy, row.qz)).reshape(3, 3)
    return r @ np.array([row.vx, row.vy, row.vz])


def test_translation_scope_delays_position_and_velocity_only():
    """scope 'translation': position and world velocity of step k - d, attitude and rates of
    step k (the same noisy draws as scope 'all'); the velocity re-expressed in step k's
    measured body frame, so its world vector is exactly the delayed one (to round-off:
    two 3x3 products of unit-norm rotations, < 1e-14 m/s at |v| <= 5 m/s)."""
    rows = truths(300)
    base = run(NoisySensor(params(**SIGMAS)), rows)
    d = 7
    late = run(NoisySensor(params(**SIGMAS, sensor_latency_steps=d,
                                  sensor_latency_scope='translation')), rows)
    for k in range(len(rows)):
        old, now = base[max(k - d, 0)], base[k]
        assert late[k][:3] == old[:3]
        assert late[k][3:7] == now[3:7] and late[k][10:] == now[10:]
        assert np.max(np.abs(_world_velocity(late[k]) - _world_velocity(old))) < 1e-14
    # with no latency the scope changes nothing
    none = run(NoisySensor(params(**SIGMAS, sensor_latency_scope='translation')), rows)
    assert none == base


@pytest.mark.parametrize('name, value', [('sensor_latency_scope', 'pose'),
                                         ('sensor_latency_steps', -1),
                                         ('sensor_position_bias', (1.0, 2.0))])
def test_invalid_noise_parameters_are_refused_by_their_specs(name, value):
    """The host validates the model's parameters (``NOISY_PARAMETERS``), once."""
    with pytest.raises(ParameterError, match=name):
        params(**SIGMAS, **{name: value})


def test_same_seed_same_noise_and_channels_independent_of_other_sigmas():
    rows = truths(500)
    a = run(NoisySensor(params(**SIGMAS)), rows)
    b = run(NoisySensor(params(**SIGMAS)), rows)
    assert a == b
    c = run(NoisySensor(params(**{**SIGMAS, 'seed': 2})), rows)
    assert all(x[0] != y[0] for x, y in zip(a, c))
    # a different position sigma leaves every other channel's noise bit-identical
    d = run(NoisySensor(params(**{**SIGMAS, 'sensor_position_noise': 0.5})), rows)
    for x, y in zip(a, d):
        assert x[3:] == y[3:] and x[0:3] != y[0:3]
    # switching the attitude noise off leaves position, velocity and rates unchanged
    e = run(NoisySensor(params(**{**SIGMAS, 'sensor_attitude_noise': 0.0})), rows)
    for x, y, row in zip(a, e, rows):
        assert x[0:3] == y[0:3] and x[7:] == y[7:] and y[3:7] == row[3:7]


def test_reset_restarts_and_calls_must_be_in_order():
    rows = truths(20)
    model = NoisySensor(params(**SIGMAS, sensor_latency_steps=3))
    first = run(model, rows)
    with pytest.raises(ValueError, match='expected step 20'):
        model.measure(0, rows[0])
    model.reset()
    assert run(model, rows) == first


def test_stream_is_its_own_and_drawn_in_a_fixed_order():
    # step j uses elements 12 j .. 12 j + 11 of default_rng([seed, 0x5E45]), whatever the
    # block size: compare with a generator drawn 12 at a time (past one block boundary)
    model = NoisySensor(params(**SIGMAS))
    ref = np.random.default_rng([1, SENSOR_STREAM])
    for _ in range(BLOCK + 300):
        assert model.draws() == ref.standard_normal(DRAWS_PER_STEP).tolist()
    # unit sigmas and zero truth: the measured position is exactly the first three draws
    zero = OdometryRow(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    model = NoisySensor(params(sensor_position_noise=1.0, sensor_velocity_noise=1.0,
                               sensor_rate_noise=1.0))
    n = np.random.default_rng([1, SENSOR_STREAM]).standard_normal(12)
    out = model.measure(0, zero)
    assert (out.x, out.y, out.z, out.vx, out.vy, out.vz) == tuple(n[[0, 1, 2, 3, 4, 5]])
    assert (out.wx, out.wy, out.wz) == tuple(n[[9, 10, 11]])


def test_bias_applied():
    # sigmas 0: position, velocity and rates are the truth plus the bias exactly (up to the
    # one addition); the attitude is the truth rotated by the bias vector in the body frame:
    # R_meas = R_truth Exp(b), checked with the rotation-vector map to 1e-15 rad.
    bias = {'sensor_position_bias': (0.1, -0.2, 0.3), 'sensor_velocity_bias': (0.01, 0.02, -0.03),
            'sensor_attitude_bias': (0.02, -0.01, 0.005), 'sensor_rate_bias': (1e-3, -2e-3, 3e-3)}
    rows = truths(200)
    out = run(NoisySensor(params(**bias)), rows)
    for row, meas in zip(rows, out):
        assert meas[0:3] == tuple(a + b for a, b in zip(row[0:3], bias['sensor_position_bias']))
        assert meas[7:10] == tuple(a + b for a, b in zip(row[7:10], bias['sensor_velocity_bias']))
        assert meas[10:13] == tuple(a + b for a, b in zip(row[10:13], bias['sensor_rate_bias']))
        theta = rotation_vector((row.qw, row.qx, row.qy, row.qz),
                                (meas.qw, meas.qx, meas.qy, meas.qz))
        np.testing.assert_allclose(theta, bias['sensor_attitude_bias'], rtol=0, atol=1e-15)
    # bias plus noise: the mean error is the bias (3 standard errors, N / 4 steps)
    rows = truths(N // 4)
    meas = run(NoisySensor(params(**SIGMAS, **bias)), rows)
    err = np.array(meas)[:, 0:3] - np.array(rows)[:, 0:3]
    se = SIGMAS['sensor_position_noise'] / math.sqrt(N // 4)
    assert np.all(np.abs(err.mean(axis=0) - bias['sensor_position_bias']) < 3 * se)


def test_covariance_is_sigma_squared():
    model = NoisySensor(params(**SIGMAS))
    pose, twist = model.covariance
    assert len(pose) == len(twist) == 36
    p = np.array(pose).reshape(6, 6)
    t = np.array(twist).reshape(6, 6)
    sp, sv, sa, sr = (SIGMAS[k] for k in ('sensor_position_noise', 'sensor_velocity_noise',
                                          'sensor_attitude_noise', 'sensor_rate_noise'))
    np.testing.assert_array_equal(p, np.diag([sp ** 2] * 3 + [sa ** 2] * 3))
    np.testing.assert_array_equal(t, np.diag([sv ** 2] * 3 + [sr ** 2] * 3))
