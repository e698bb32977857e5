"""The batched rotation helpers (quad_batch.laws.so3) against quad_control.so3, bit for bit,
on random and edge-case inputs (straight-down and vertical axes, zero and NaN components)."""
from __future__ import annotations

import math

import numpy as np
from batch_law_runs import assert_bits

from quad_batch.laws import so3 as bso3
from quad_common import rotations
from quad_control import so3


def _axes(rng, n):
    v = rng.normal(0.0, 1.0, (3, n))
    v[2] += rng.choice([-1.5, 0.0, 1.5], n)
    v[:2, :4] = 0.0                                  # vertical: up and down
    v[2, :4] = (1.0, -1.0, 1.0, -1.0)
    v[:, 4] = (0.0, -0.0, -1.0)
    v[:, 5] = (np.nan, 0.0, 1.0)
    v[:, 6] = (1e-300, 0.0, -1.0)
    return v / np.sqrt((v * v).sum(axis=0))


def test_limit_tilt_and_angles_from_axes():
    rng = np.random.default_rng(2)
    n = 400
    b3 = _axes(rng, n)
    tilt = rng.uniform(0.01, 1.5, n)
    yaw = rng.uniform(-4.0, 4.0, n)
    sin_max, cos_max = bso3.limit_constants(tilt)
    got = bso3.limit_tilt(b3, tilt, sin_max, cos_max)
    want = np.array([so3.limit_tilt(tuple(b3[:, b]), float(tilt[b])) for b in range(n)]).T
    assert_bits(got, want, 'limit_tilt')
    angles = np.stack(bso3.desired_rotation_euler(got, yaw))
    want = np.array([so3.euler_from_rotation(so3.desired_rotation(tuple(got[:, b]),
                                                                  float(yaw[b])))
                     for b in range(n)]).T
    assert_bits(angles, want, 'desired_rotation + euler_from_rotation')
    rp = np.stack(bso3.roll_pitch_from_axis(b3, yaw))
    want = np.array([so3.roll_pitch_from_axis(tuple(b3[:, b]), float(yaw[b]))
                     for b in range(n)]).T
    assert_bits(rp, want, 'roll_pitch_from_axis')


def test_rotation_errors():
    rng = np.random.default_rng(4)
    n = 300
    e_d = rng.uniform(-math.pi, math.pi, (3, n))
    e = rng.uniform(-math.pi, math.pi, (3, n))
    e[:, :3] = e_d[:, :3]                             # no error, zero rates
    rates = rng.normal(0.0, 2.0, (3, n))
    rates[:, :3] = (0.0, -0.0, 0.0)
    r_d = bso3.rotation_from_euler(*e_d)
    r = bso3.rotation_from_euler(*e)
    want_rd = [rotations.rotation_from_euler(*map(float, e_d[:, b])) for b in range(n)]
    assert_bits(r_d.reshape(9, n), np.array(want_rd).T, 'rotation_from_euler')
    want_r = [rotations.rotation_from_euler(*map(float, e[:, b])) for b in range(n)]
    assert_bits(bso3.attitude_error(r_d, r),
                np.array([so3.attitude_error(want_rd[b], want_r[b]) for b in range(n)]).T,
                'attitude_error')
    assert_bits(bso3.angular_velocity_error(rates, r, r_d),
                np.array([so3.angular_velocity_error(tuple(rates[:, b]), want_r[b],
                                                     want_rd[b]) for b in range(n)]).T,
                'angular_velocity_error')
