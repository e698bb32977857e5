"""Extension points from outside the packages (issue 13): a toy wind model, a toy position
law and a toy sensor are written and registered in this module (no package file edited), then
flown through the real launcher, in the no-ROS loop and in the in-process ROS 2 graph.

Each toy has a property the test checks against an independent fact:

* ``toy_steady`` wind: a constant world wind, so every recorded ``wind_velocity`` row must be
  exactly ``(toy_wind_x, 0, 0, 0, 0, 0)``;
* ``toy_pd`` position law: PD plus gravity feed-forward with the vehicle's own mass, no
  integral; at rest it must stand off the set-point by exactly F_wind / (m kp), the wind force
  the plant reports divided by the law's stiffness;
* ``toy_offset`` sensor: reports the true altitude plus ``toy_z_offset``; the law holds the
  *measured* altitude, so the *true* one must sit ``toy_z_offset`` lower.

The two modes must also agree bit for bit: the graph runs the registered toys through the
same cores as the loop.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from quad_bringup import launch, scenario
from quad_common.interfaces import Params
from quad_common.measurement import Measurement
from quad_common.parameters import float_spec, list_spec
from quad_common.rotations import rotation_matrix_from_quaternion_xyzw
from quad_common.samples import AttitudeSetpoint, OdometryRow, ReferenceSample, Vec3, WindSample
from quad_control.laws import POSITION_LAWS
from quad_sim.sensors import SENSORS
from quad_wind.models import WIND_MODELS

ZERO36 = (0.0,) * 36
HOVER = (0.0, -0.25, 2.0)
Z_OFFSET = 0.2      # m, the toy sensor's altitude offset
WIND_X = 3.0        # m/s, the toy wind
DURATION = 12.0
TOY_GAINS = '[4.0, 3.0]'
#: The attitude loop under the toy law: the PID baseline.  The paper's ESO-MPC attitude loop
#: lags too much for these PD gains (w_n = 2 rad/s): the hover oscillates and diverges in
#: about 10 s (with w_n = 1 rad/s it is lightly damped); the paper's position MPC is slower.
ATTITUDE_LAW = 'pid'


class ToySteadyWind:
    """A constant wind along world x, all the time."""

    def __init__(self, params: Params) -> None:
        self.sample = WindSample(params['toy_wind_x'], 0.0, 0.0, 0.0, 0.0, 0.0)

    def step(self, t: float, position: Vec3, velocity: Vec3) -> WindSample:
        return self.sample


class ToyPdLaw:
    """a = kp e + kd de/dt + a_ref + g e3; U1 = m |a|; roll and pitch turn the thrust axis
    onto a (ZYX Euler angles at the reference yaw).  Ignores the observers."""

    def __init__(self, params: Params) -> None:
        self.kp, self.kd = params['toy_gains']
        self.mass, self.gravity = params['mass'], params['gravity']

    def update(self, params: Params) -> None:
        self.kp, self.kd = params['toy_gains']

    def step(self, meas: Measurement, ref: ReferenceSample, disturbance: Vec3
             ) -> AttitudeSetpoint:
        (x, y, z), (vx, vy, vz) = meas.position, meas.velocity
        ax = self.kp * (ref.x - x) + self.kd * (ref.vx - vx) + ref.ax
        ay = self.kp * (ref.y - y) + self.kd * (ref.vy - vy) + ref.ay
        az = self.kp * (ref.z - z) + self.kd * (ref.vz - vz) + ref.az + self.gravity
        c, s = math.cos(ref.yaw), math.sin(ref.yaw)
        forward, left = ax * c + ay * s, -ax * s + ay * c
        roll = math.atan2(-left, math.hypot(forward, az))
        pitch = math.atan2(forward, az)
        return AttitudeSetpoint(roll, pitch, ref.yaw, self.mass * math.sqrt(ax * ax + ay * ay
                                                                            + az * az))


class ToyOffsetSensor:
    """The truth with the altitude raised by ``toy_z_offset``."""

    covariance = (ZERO36, ZERO36)

    def __init__(self, params: Params) -> None:
        self.offset = params['toy_z_offset']

    def measure(self, k: int, truth: OdometryRow) -> OdometryRow:
        return truth._replace(z=truth.z + self.offset)


@pytest.fixture
def toys():
    """Register the three toys (with their parameter specs) for one test, then remove them."""
    WIND_MODELS.register('toy_steady', ToySteadyWind, (
        float_spec('toy_wind_x', 0.0, 'toy constant wind along x', 'm/s', -20.0, 20.0),),
        'test: constant wind')
    POSITION_LAWS.register('toy_pd', ToyPdLaw, (
        list_spec('toy_gains', (4.0, 3.0), 'toy PD gains kp, kd', '1/s^2, 1/s', 0.0, 100.0,
                  2),), 'test: PD with gravity feed-forward')
    SENSORS.register('toy_offset', ToyOffsetSensor, (
        float_spec('toy_z_offset', 0.0, 'toy altitude offset', 'm', -1.0, 1.0),),
        'test: altitude offset')
    yield
    WIND_MODELS.unregister('toy_steady')
    POSITION_LAWS.unregister('toy_pd')
    SENSORS.unregister('toy_offset')


def _toy_args(out, domain: int | None, *extra: str) -> list[str]:
    sets = {'wind_model': 'toy_steady', 'toy_wind_x': WIND_X,
            'position_controller': 'toy_pd', 'toy_gains': TOY_GAINS,
            'sensor_model': 'toy_offset', 'toy_z_offset': Z_OFFSET,
            'trajectory': 'hover', 'attitude_controller': ATTITUDE_LAW,
            'hover_position': f'[{HOVER[0]}, {HOVER[1]}, {HOVER[2]}]'}
    args = ['--scenario', 'paper', '--duration', str(DURATION), '--out', str(out), '--quiet',
            '--no-viz']
    for name, value in sets.items():
        args += ['--set', f'{name}={value}']
    if domain is not None:
        args += ['--domain-id', str(domain)]
    return args + list(extra)


def _record(out) -> Any:
    return launch.load_record(out / 'record.npz')


def test_toy_wind_law_and_sensor_fly_in_the_loop_and_the_graph_alike(toys, tmp_path,
                                                                      domain_id):
    assert launch.main(_toy_args(tmp_path / 'loop', None, '--no-ros')) == 0
    assert launch.main(_toy_args(tmp_path / 'graph', domain_id, '--in-process')) == 0
    loop, graph = _record(tmp_path / 'loop'), _record(tmp_path / 'graph')

    steps = int(round(DURATION / 0.01)) + 1
    for rec in (loop, graph):
        for key, stamps in rec.stamps.items():
            assert len(stamps) == steps, key
    # the graph runs the same cores: every topic equal bit for bit
    assert sorted(loop.data) == sorted(graph.data)
    for key in loop.data:
        np.testing.assert_array_equal(graph.data[key], loop.data[key], err_msg=key)
        np.testing.assert_array_equal(graph.stamps[key], loop.stamps[key], err_msg=key)

    wind = loop.columns('wind_velocity', ('vx', 'vy', 'vz', 'u', 'v', 'w'))
    np.testing.assert_array_equal(wind, np.tile([WIND_X, 0, 0, 0, 0, 0], (steps, 1)))

    t = loop.stamps['ground_truth']
    late = t >= DURATION - 3.0
    measured = loop.columns('odometry', ('x', 'y', 'z'))
    truth = loop.columns('ground_truth', ('x', 'y', 'z'))
    np.testing.assert_array_equal(measured[:, :2], truth[:, :2])
    # (z + offset) - z in doubles: exact to a few ulps of z (z < 4 m)
    np.testing.assert_allclose(measured[:, 2] - truth[:, 2], Z_OFFSET, rtol=0, atol=1e-14)

    # At rest, thrust + wind force = m g e3 and thrust = m (kp (r - p_measured) + g e3): a PD
    # law without an integral stands off by p_measured - r = F_wind / (m kp), F_wind the
    # world force the plant reports on wind_wrench (the toy wind's rotor effect).
    flat = scenario.flat(scenario.load([scenario.scenario_path('paper')], {}))
    kp = float(TOY_GAINS.strip('[]').split(',')[0])
    force_body = loop.columns('wind_wrench', ('fx', 'fy', 'fz'))
    q = loop.columns('ground_truth', ('qx', 'qy', 'qz', 'qw'))
    rot = rotation_matrix_from_quaternion_xyzw(q[:, 0], q[:, 1], q[:, 2], q[:, 3])
    force_world = np.einsum('kij,kj->ki', rot, force_body)
    stand_off = force_world / (flat['mass'] * kp)
    # the paper's aerodynamics (no drag): a level rotor in a side wind gains thrust along its
    # axis, so the toy wind lifts the vehicle by ~15 cm and pushes it sideways not at all
    assert np.all(stand_off[late, 2] > 0.05)
    # 1e-4 m: 9 s after the start the PD transient (e^(-zeta w_n t) = e^-13.5) is gone; what
    # is left is the small step-to-step variation of the force as the rotors settle
    np.testing.assert_allclose(measured[late] - np.array(HOVER), stand_off[late], rtol=0,
                               atol=1e-4)
    # the toy sensor: the true altitude sits Z_OFFSET below what the law holds
    np.testing.assert_allclose(truth[late, 2] - (HOVER[2] + stand_off[late, 2]), -Z_OFFSET,
                               rtol=0, atol=1e-4)


def test_toy_parameters_are_validated_like_the_packages_own(toys, tmp_path, capsys):
    code = launch.main(_toy_args(tmp_path / 'bad', None, '--no-ros', '--set',
                                 'toy_z_offset=5.0'))
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and 'toy_z_offset' in err[0], err
    assert not (tmp_path / 'bad' / 'record.npz').exists()


def test_an_unregistered_toy_is_an_unknown_name(tmp_path, capsys):
    """Without the fixture the names do not exist: registration, not the test, adds them."""
    code = launch.main(_toy_args(tmp_path / 'none', None, '--no-ros'))
    assert code == 2
    err = capsys.readouterr().err
    assert 'toy_' in err


def test_a_scenario_file_is_checked_against_the_registries_of_now(tmp_path):
    """A parsed scenario file is cached per process (a sweep loads one file per case), but
    its names are checked against the registries: a file that names a law's parameter loads
    while the law is registered and is refused once it is gone, as a fresh parse would."""
    from quad_bringup import scenario
    path = tmp_path / 'toy.yaml'
    path.write_text("/**:\n  ros__parameters:\n    position_controller: toy_pd\n"
                    "    toy_gains: [5.0, 2.0]\n")
    POSITION_LAWS.register('toy_pd', ToyPdLaw, (
        list_spec('toy_gains', (4.0, 3.0), 'toy PD gains kp, kd', '1/s^2, 1/s', 0.0, 100.0,
                  2),), 'test: PD with gravity feed-forward')
    try:
        loaded = scenario.load([path])
        assert tuple(loaded['position_controller']['toy_gains']) == (5.0, 2.0)
    finally:
        POSITION_LAWS.unregister('toy_pd')
    with pytest.raises(scenario.ScenarioError, match='toy_gains'):
        scenario.load([path])


class ToyFragileReference:
    """A reference undefined after ``toy_fail_time`` (it raises, as a user's plan might)."""

    def __init__(self, params: Params) -> None:
        self.t_fail = params['toy_fail_time']

    def at(self, t: float) -> ReferenceSample:
        if t > self.t_fail:
            raise ValueError(f'toy reference: undefined after {self.t_fail} s')
        return ReferenceSample(0.5, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


class ToyBadSensor:
    """From step 5, odometry the scalar ``measure`` refuses: mode 1 a non-unit quaternion,
    mode 2 a NaN; mode 9 refuses its parameters."""

    covariance = (ZERO36, ZERO36)

    def __init__(self, params: Params) -> None:
        self.mode = params['toy_bad_mode']
        if self.mode == 9:
            raise ValueError('toy sensor refuses mode 9')

    def measure(self, k: int, truth: OdometryRow) -> OdometryRow:
        if k < 5:
            return truth
        if self.mode == 1:
            return truth._replace(qw=truth.qw * 1.1)
        return truth._replace(z=float('nan')) if self.mode == 2 else truth


class ToyPickyLaw(ToyPdLaw):
    """The toy PD refusing a proportional gain above 50 when built."""

    def __init__(self, params: Params) -> None:
        super().__init__(params)
        if params['toy_gains'][0] > 50.0:
            raise ValueError('toy law: kp too large')


def test_the_batched_engine_names_each_cases_error_as_the_scalar_loop(toys):
    """Errors through the batched engine (quad-sweep's default) are the scalar loop's, per
    case, and leave the other cases of the call alone: a reference that raises mid-run
    (before: every case of its batch got its error), odometry the plant's reader refuses
    (before: one generic text without the value or the line), and a case whose sensor and
    law both refuse their parameters (the first core in node order is named, as the scalar
    loop builds them; before: the last)."""
    from quad_batch import engine
    from quad_bringup import loop
    from quad_common.failures import describe
    from quad_control.references import REFERENCES

    REFERENCES.register('toy_fragile', ToyFragileReference, (
        float_spec('toy_fail_time', 0.5, 'toy: last defined time', 's', 0.0, 100.0),), 'test')
    SENSORS.register('toy_bad', ToyBadSensor, (
        float_spec('toy_bad_mode', 0.0, 'toy: which fault', '', 0.0, 10.0),), 'test')
    POSITION_LAWS.register('toy_picky', ToyPickyLaw, POSITION_LAWS.entry('toy_pd').parameters,
                           'test: refuses kp > 50')
    try:
        short = {'duration': 1.0, 'attitude_controller': 'pid'}
        overrides = [short, {**short, 'trajectory': 'toy_fragile'},
                     {**short, 'trajectory': 'hover'},
                     {**short, 'sensor_model': 'toy_bad', 'toy_bad_mode': 1.0},
                     {**short, 'sensor_model': 'toy_bad', 'toy_bad_mode': 2.0},
                     {**short, 'sensor_model': 'toy_bad', 'toy_bad_mode': 9.0,
                      'position_controller': 'toy_picky', 'toy_gains': [60.0, 3.0]}]
        cases = [scenario.load([scenario.scenario_path('paper')], o) for o in overrides]
        expected = []
        for params in cases:
            try:
                loop.run(params)
                expected.append(None)
            except Exception as exc:  # noqa: BLE001 - the scalar loop's error text
                expected.append(describe(exc))
        assert expected[0] is None and expected[2] is None
        assert 'undefined after 0.5' in expected[1] and 'not unit' in expected[3]
        assert 'non-finite' in expected[4] and 'mode 9' in expected[5]
        for mix in (False, True):
            got = [r.error for r in engine.run(cases, mix=mix)]
            assert got == expected, mix
    finally:
        REFERENCES.unregister('toy_fragile')
        SENSORS.unregister('toy_bad')
        POSITION_LAWS.unregister('toy_picky')
