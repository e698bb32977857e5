"""Metrics of synthetic records whose errors are known analytically (no ROS).

Tolerance: ``TOL = 1e-12`` absolute on quantities of order 0.01-1.  The only differences from
the analytic values come from float rounding: ``(r + 0.1) - r`` differs from 0.1 by about one
ulp of ``r`` (|r| <= 5 here, so <= 1e-15), a quaternion round trip costs a few ulps of an angle,
and a mean over 4001 values adds ~1e-16 relative error.  1e-12 is three orders of magnitude
above that, and far below any real mistake (one step in the wrong window changes an RMSE by more
than 1e-5, a missing sqrt or a frame error by more than 1e-3).  Integrals over 40 s (control
effort) use a relative 1e-12.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from quad_analysis.metrics import (
    SPEC_KEYS,
    align,
    compute_metrics,
    unit_of,
    write_comparison,
    write_metrics,
)
from quad_common.hashing import parameter_hash
from quad_common.records import RECORD_FIELDS, RecordBuilder
from quad_common.rotations import (
    euler_from_quaternion_xyzw,
    quaternion_xyzw_from_euler,
    rotation_matrix_from_euler,
    rotation_matrix_from_quaternion_xyzw,
    tilt_from_quaternion_xyzw,
    wrap_angle,
)

TOL = 1e-12
DT = 0.01
N = 4001  # stamps 0 .. 40 s
PARAMS = {'mass': 0.74, 'gravity': 9.81, 'inertia_xx': 0.004, 'inertia_yy': 0.004,
          'inertia_zz': 0.0084, 'wind_start': 10.0, 'wind_end': 25.0, 'time_step': DT}


def ref_at(t: float) -> tuple[float, float, float]:
    w = math.pi / 20.0
    return 0.5 * math.cos(w * t), 0.5 * math.sin(w * t), 3.0 - 2.0 * math.cos(w * t)


def make_record(offset=lambda t: (0.0, 0.0, 0.0), euler=lambda t: (0.0, 0.0, 0.0),
                setpoint=lambda t: (0.0, 0.0, 0.0), control=lambda t: (0.74 * 9.81, 0, 0, 0),
                wind_force=lambda t: (0.0, 0.0, 0.0), wind_torque=lambda t: (0.0, 0.0, 0.0),
                pos_obs_err=(0.0, 0.0, 0.0), att_obs_err=(0.0, 0.0, 0.0),
                saturated=lambda k: 0.0, stamps=None, meta=None, skip_ref=()):
    """A full record; ``stamps`` defaults to k * DT (k = 0..N-1)."""
    b = RecordBuilder()
    ts = [k * DT for k in range(N)] if stamps is None else stamps
    for k, t in enumerate(ts):
        r = ref_at(t)
        o = offset(t)
        roll, pitch, yaw = euler(t)
        q = tuple(float(v) for v in quaternion_xyzw_from_euler(roll, pitch, yaw))
        b.add('odometry', t, (r[0] + o[0], r[1] + o[1], r[2] + o[2], *q, 0, 0, 0, 0, 0, 0))
        if k not in skip_ref:
            b.add('reference', t, (*r, 0, 0, 0, 0, 0, 0, 0.0, 0.0))
        b.add('attitude_setpoint', t, (*setpoint(t), 7.0))
        f, tq = wind_force(t), wind_torque(t)
        b.add('wind_wrench', t, (*f, *tq))
        rot = rotation_matrix_from_quaternion_xyzw(*q)
        acc = rot @ np.asarray(f, dtype=float) / PARAMS['mass']
        ang = np.asarray(tq, dtype=float) / np.array([0.004, 0.004, 0.0084])
        e = pos_obs_err
        b.add('position_observer', t, (0, 0, acc[0] + e[0], 0, 0, acc[1] + e[1],
                                       0, 0, acc[2] + e[2]))
        a = att_obs_err
        b.add('attitude_observer', t, (0, 0, ang[0] + a[0], 0, 0, ang[1] + a[1],
                                       0, 0, ang[2] + a[2]))
        b.add('control', t, (0.0, 0.0, *control(t)[:1], *control(t)[1:]))
        b.add('rotor_speeds', t, (238.0, 240.0 + t, 236.0 - t, 238.0, saturated(k)))
        b.add('wind_velocity', t, (0, 0, 0, 0, 0, 0))
    return b.build(meta)


def test_spec_keys_present():
    m = compute_metrics(make_record(), PARAMS)
    for key in SPEC_KEYS:
        assert key in m, key
    assert set(m['rmse_axis']) == {'x', 'y', 'z'}
    assert set(m['attitude_rmse']) == {'phi', 'theta', 'psi'}
    assert set(m['observer_rmse']) == {'z', 'x', 'y', 'phi', 'theta', 'psi'}
    assert m['steps'] == N - 1 and m['sim_time'] == pytest.approx(40.0, abs=TOL)
    assert m['rmse_3d'] == 0.0 and m['saturation_steps'] == 0
    assert m['wall_time'] is None and m['scenario'] is None and m['parameter_hash'] is None


def test_constant_x_offset():
    m = compute_metrics(make_record(offset=lambda t: (0.1, 0.0, 0.0)), PARAMS)
    assert m['rmse_axis']['x'] == pytest.approx(0.1, abs=TOL)
    assert m['rmse_axis']['y'] == 0.0 and m['rmse_axis']['z'] == 0.0
    for key in ('rmse_3d', 'rmse_3d_after_5s', 'rmse_3d_wind', 'rmse_3d_calm',
                'max_error_wind', 'max_error'):
        assert m[key] == pytest.approx(0.1, abs=TOL), key


def test_rmse_3d_from_known_offsets():
    m = compute_metrics(make_record(offset=lambda t: (0.1, 0.2, -0.2)), PARAMS)
    assert m['rmse_3d'] == pytest.approx(0.3, abs=TOL)
    assert m['rmse_axis']['y'] == pytest.approx(0.2, abs=TOL)
    assert m['rmse_axis']['z'] == pytest.approx(0.2, abs=TOL)


def test_sinusoidal_error_rms():
    # e_x = 0.2 sin(2 pi t / 4) over exactly 10 periods: RMS of the samples is 0.2 / sqrt(2)
    # (sum of sin^2 over equally spaced samples of whole periods is exactly n/2 analytically).
    m = compute_metrics(make_record(offset=lambda t: (0.2 * math.sin(math.pi * t / 2), 0, 0),
                                    stamps=[k * DT for k in range(N - 1)]), PARAMS)
    assert m['rmse_axis']['x'] == pytest.approx(0.2 / math.sqrt(2), abs=TOL)


def _window_offset(t: float) -> tuple[float, float, float]:
    return (0.3, 0.0, 0.0) if 10.0 <= t < 25.0 else (0.1, 0.0, 0.0)


@pytest.mark.parametrize('accumulated', [False, True])
def test_wind_window_split(accumulated):
    """Steps 1000..2499 are inside [10, 25); with accumulated stamps (t += dt, so 10 s is
    9.99999999999998) the split must be the same: matching is by rounded microseconds."""
    if accumulated:
        stamps, t = [], 0.0
        for _ in range(N):
            stamps.append(t)
            t += DT
        assert stamps[1000] != 10.0  # the point of the test
        offsets = {s: (0.3 if 1000 <= k < 2500 else 0.1) for k, s in enumerate(stamps)}
        rec = make_record(offset=lambda s: (offsets[s], 0.0, 0.0), stamps=stamps)
    else:
        rec = make_record(offset=_window_offset)
    m = compute_metrics(rec, PARAMS)
    n_in, n_out = 1500, N - 1500
    assert m['rmse_3d_wind'] == pytest.approx(0.3, abs=TOL)
    assert m['rmse_3d_calm'] == pytest.approx(0.1, abs=TOL)
    assert m['max_error_wind'] == pytest.approx(0.3, abs=TOL)
    want = math.sqrt((n_in * 0.09 + n_out * 0.01) / N)
    assert m['rmse_3d'] == pytest.approx(want, abs=TOL)
    want_after = math.sqrt((n_in * 0.09 + (n_out - 500) * 0.01) / (N - 500))
    assert m['rmse_3d_after_5s'] == pytest.approx(want_after, abs=TOL)


def test_after_5s_excludes_the_start():
    m = compute_metrics(make_record(offset=lambda t: (1.0 if t < 5 - 1e-9 else 0.1, 0, 0)),
                        PARAMS)
    assert m['rmse_3d_after_5s'] == pytest.approx(0.1, abs=TOL)
    assert m['max_error'] == pytest.approx(1.0, abs=TOL)


def test_window_outside_the_run_gives_none():
    m = compute_metrics(make_record(), {**PARAMS, 'wind_start': 100.0, 'wind_end': 200.0})
    assert m['rmse_3d_wind'] is None and m['max_error_wind'] is None
    assert m['rmse_3d_calm'] == 0.0


def test_rows_are_matched_by_stamp():
    # reference misses steps 10..19: they drop out; the offset there would be 5 m otherwise
    rec = make_record(offset=lambda t: (5.0 if 0.095 < t < 0.195 else 0.1, 0, 0),
                      skip_ref=set(range(10, 20)))
    m = compute_metrics(rec, PARAMS)
    assert m['rmse_axis']['x'] == pytest.approx(0.1, abs=TOL)
    assert m['matched_steps'] == N - 10
    keys, (io, ir) = align(rec, 'odometry', 'reference')
    assert len(keys) == N - 10 and io[10] == 20 and ir[10] == 10


def test_attitude_rmse_and_tilt():
    e = (0.1, -0.05, 0.2)
    m = compute_metrics(make_record(euler=lambda t: e,
                                    setpoint=lambda t: (0.1 - 0.01, -0.05 + 0.02, 0.2 + 0.03)),
                        PARAMS)
    assert m['attitude_rmse']['phi'] == pytest.approx(0.01, abs=TOL)
    assert m['attitude_rmse']['theta'] == pytest.approx(0.02, abs=TOL)
    assert m['attitude_rmse']['psi'] == pytest.approx(0.03, abs=TOL)
    assert m['max_tilt'] == pytest.approx(math.acos(math.cos(0.1) * math.cos(-0.05)), abs=TOL)


def test_yaw_error_is_wrapped():
    m = compute_metrics(make_record(euler=lambda t: (0, 0, -math.pi + 0.005),
                                    setpoint=lambda t: (0, 0, math.pi - 0.005)), PARAMS)
    assert m['attitude_rmse']['psi'] == pytest.approx(0.01, abs=TOL)


def test_control_effort_zero_order_hold():
    u = (0.74 * 9.81 + 1.0, 0.1, 0.2, 0.3)
    m = compute_metrics(make_record(control=lambda t: u), PARAMS)
    # held over 4000 steps of 0.01 s; the input stamped at the last odometry stamp never acts
    assert m['control_effort'] == pytest.approx((1.0 + 0.01 + 0.04 + 0.09) * 40.0, rel=TOL)
    m0 = compute_metrics(make_record(), PARAMS)
    assert m0['control_effort'] == 0.0


def test_saturation_and_rotor_extremes():
    m = compute_metrics(make_record(saturated=lambda k: 1.0 if k % 600 == 3 else 0.0), PARAMS)
    assert m['saturation_steps'] == 7  # k = 3, 603, ..., 3603
    assert m['max_rotor_speed'] == pytest.approx(280.0, abs=TOL)
    assert m['min_rotor_speed'] == pytest.approx(196.0, abs=TOL)


def test_observer_rmse_against_true_disturbance():
    m = compute_metrics(make_record(wind_force=lambda t: (0.3, -0.2, 0.5),
                                    wind_torque=lambda t: (1e-3, 2e-3, -1e-3),
                                    euler=lambda t: (0.1, 0.2, 0.3),
                                    pos_obs_err=(0.02, -0.03, 0.04),
                                    att_obs_err=(0.5, 0.0, -0.25)), PARAMS)
    obs = m['observer_rmse']
    assert obs['x'] == pytest.approx(0.02, abs=TOL)
    assert obs['y'] == pytest.approx(0.03, abs=TOL)
    assert obs['z'] == pytest.approx(0.04, abs=TOL)
    assert obs['phi'] == pytest.approx(0.5, abs=TOL)
    assert obs['theta'] == pytest.approx(0.0, abs=TOL)
    assert obs['psi'] == pytest.approx(0.25, abs=TOL)
    assert m['observer_rmse_wind']['x'] == pytest.approx(0.02, abs=TOL)


def test_observer_truth_is_rotated_to_world():
    """Yaw 90 deg: a body-x wind force is a world-y acceleration.  An observer reporting it on
    world y is right (rmse 0); one reporting it on x is wrong by |f|/m on both axes."""
    f = 0.37
    rec = make_record(wind_force=lambda t: (f, 0.0, 0.0), euler=lambda t: (0, 0, math.pi / 2))
    m = compute_metrics(rec, PARAMS)
    assert m['observer_rmse']['x'] == pytest.approx(0.0, abs=TOL)
    assert m['observer_rmse']['y'] == pytest.approx(0.0, abs=TOL)
    col = RECORD_FIELDS['position_observer'].index('dy')
    assert np.allclose(rec.data['position_observer'][:, col], f / 0.74, atol=TOL)
    rec.data['position_observer'][:, RECORD_FIELDS['position_observer'].index('dx')] = f / 0.74
    rec.data['position_observer'][:, col] = 0.0
    m2 = compute_metrics(rec, PARAMS)
    assert m2['observer_rmse']['x'] == pytest.approx(f / 0.74, abs=TOL)
    assert m2['observer_rmse']['y'] == pytest.approx(f / 0.74, abs=TOL)


def test_run_meta():
    run = {'wall_time': 8.0, 'scenario': 'paper', 'seed': 3, 'parameter_hash': 'abc'}
    m = compute_metrics(make_record(meta={'run': run}), PARAMS)
    assert m['wall_time'] == 8.0 and m['real_time_factor'] == pytest.approx(5.0, abs=TOL)
    assert (m['scenario'], m['seed'], m['parameter_hash']) == ('paper', 3, 'abc')
    m2 = compute_metrics(make_record(meta={'parameters': {'seed': 9, **PARAMS}}), PARAMS)
    assert m2['seed'] == 9 and m2['parameter_hash'] == parameter_hash({'seed': 9, **PARAMS})
    assert m2['wall_time'] is None and m2['real_time_factor'] is None


def test_missing_parameters_fall_back_to_defaults():
    m = compute_metrics(make_record(), {})
    assert set(m['defaulted_parameters']) >= {'mass', 'wind_start'}


def test_parameter_hash():
    a = {'mass': 0.74, 'q_z': (25.0, 1.0, 2.0), 'seed': 1}
    b = {'seed': 1, 'q_z': [25.0, 1.0, 2.0], 'mass': np.float64(0.74)}
    assert parameter_hash(a) == parameter_hash(b)
    h = parameter_hash(a)
    assert len(h) == 16 and all(c in '0123456789abcdef' for c in h)
    assert parameter_hash({**a, 'seed': 2}) != h
    assert parameter_hash({**a, 'mass': 0.7400000000000001}) != h


def test_write_metrics(tmp_path):
    m = compute_metrics(make_record(offset=lambda t: (0.1, 0, 0)),
                        {**PARAMS, 'wind_start': 100.0, 'wind_end': 200.0})
    m['nan_value'] = float('nan')
    jpath, mpath = write_metrics(m, tmp_path / 'out', title='test')
    data = json.loads(jpath.read_text())
    assert data['rmse_axis']['x'] == pytest.approx(0.1, abs=TOL)
    assert data['rmse_3d_wind'] is None and data['nan_value'] is None
    text = mpath.read_text()
    assert '| rmse_axis.x | 0.1 | m |' in text and '| rmse_3d_wind | - | m |' in text
    jc, mc = write_comparison([('a', m), ('b', m)], tmp_path / 'cmp')
    assert set(json.loads(jc.read_text())) == {'a', 'b'}
    assert '| quantity | a | b | unit |' in mc.read_text()


# ---- rotations -------------------------------------------------------------------------------

def test_euler_round_trip_and_eq1():
    rng = np.random.default_rng(0)
    roll = rng.uniform(-3, 3, 500)
    pitch = rng.uniform(-1.5, 1.5, 500)
    yaw = rng.uniform(-3, 3, 500)
    q = quaternion_xyzw_from_euler(roll, pitch, yaw)
    r, p, y = euler_from_quaternion_xyzw(*q)
    assert np.allclose(wrap_angle(r - roll), 0, atol=1e-12)
    assert np.allclose(p - pitch, 0, atol=1e-9)  # asin conditioning near +-pi/2
    assert np.allclose(wrap_angle(y - yaw), 0, atol=1e-12)
    assert np.allclose(rotation_matrix_from_quaternion_xyzw(*q),
                       rotation_matrix_from_euler(roll, pitch, yaw), atol=1e-12)
    # SPEC eq 1: third column is [ux, uy, uz]
    rm = rotation_matrix_from_euler(0.3, 0.2, 0.1)
    ux = math.sin(0.3) * math.sin(0.1) + math.cos(0.3) * math.cos(0.1) * math.sin(0.2)
    assert rm[0, 2] == pytest.approx(ux, abs=1e-15)
    assert float(tilt_from_quaternion_xyzw(*quaternion_xyzw_from_euler(0.3, 0.0, 1.0))) == \
        pytest.approx(0.3, abs=1e-12)
    # scalars work, unnormalised quaternions are normalised
    r1, p1, y1 = euler_from_quaternion_xyzw(0.0, 0.0, 2.0 * math.sin(0.25), 2.0 * math.cos(0.25))
    assert float(y1) == pytest.approx(0.5, abs=1e-15) and float(r1) == 0.0


def test_effort_and_last_window_metrics_are_registered_and_analytic():
    """The efforts the baselines are tuned under and the last-5-s RMSE the sweep's stability
    test reads are registered metrics (metrics.json, the sweep table) with closed forms here:
    level flight with U1 = m g + 1 N and moments (0.1, -0.2, 0.3) N m held over the 4000
    integrated steps gives force effort 1^2 * 40 s and moment effort 0.6 * 40 s; an offset of
    0.1 m before t = 35 s and 0.3 m from it gives 0.3 m over the last 5 s.  Tolerance 1e-12
    relative: sums of 4000 equal terms."""
    from quad_analysis.metrics import METRICS
    for name, unit in (('force_effort', 'N^2 s'), ('moment_effort', 'N m s'),
                       ('rmse_3d_last_5s', 'm')):
        assert name in METRICS and unit_of(name) == unit
    u = (0.74 * 9.81 + 1.0, 0.1, -0.2, 0.3)
    m = compute_metrics(make_record(control=lambda t: u,
                                    offset=lambda t: (0.1 if t < 35 - 1e-9 else 0.3, 0, 0)),
                        PARAMS)
    assert m['force_effort'] == pytest.approx(40.0, rel=TOL)
    assert m['moment_effort'] == pytest.approx(0.6 * 40.0, rel=TOL)
    assert m['rmse_3d_last_5s'] == pytest.approx(0.3, rel=TOL)
    assert compute_metrics(make_record(), PARAMS)['force_effort'] == pytest.approx(0.0, abs=TOL)
