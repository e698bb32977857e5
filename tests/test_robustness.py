"""Robustness of the graph (issue 7): bad parameters, bad messages, divergence, stalls,
interrupts and isolation.

* Invalid parameters: every node exits 2 within seconds with one stderr line naming the
  parameter, the value and the allowed range; so does the launcher, before it starts anything.
* Rogue messages: malformed or off-step messages on the lockstep topics are rejected and
  counted by the nodes, and the trajectory stays equal to the no-ROS loop's bit for bit.
* Divergence: exit 3 naming the step and the cause; the bag holds every step up to it.
* Stalls: a node that misses an input says which topic and step it waits for, and keeps saying.
* Interrupts: SIGINT / SIGTERM at random times give exit 130, no orphan, a readable bag whose
  steps are a contiguous prefix of the run.
* Isolation: per-run domain IDs and localhost-only discovery for the children.
"""
from __future__ import annotations

import json
import math
import os
import random
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from quad_bringup import launch, loop, modes, scenario
from quad_common.steps import step_count
from quad_ros import dds_profile

ROOT = Path(__file__).resolve().parents[1]
LAUNCH = ROOT / 'ros2_ws' / 'launch.py'
DT = 0.01


def child_env(domain: int) -> dict[str, str]:
    return dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                PYTHONUNBUFFERED='1')


def run_launch(args: list[str], domain: int, timeout: float = 120.0
               ) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(LAUNCH), '--quiet', *args], env=child_env(domain),
                          capture_output=True, text=True, timeout=timeout)


def stderr_lines(text: str) -> list[str]:
    return [ln for ln in text.splitlines() if ln.strip()]


def steps_of(stamps) -> np.ndarray:
    return np.asarray(stamps, dtype=float) / DT


def assert_prefix(stamps, name: str) -> None:
    """Stamps are 0, dt, 2 dt, ... with nothing missing or repeated."""
    ks = steps_of(stamps)
    np.testing.assert_allclose(ks, np.arange(len(ks)), rtol=0, atol=1e-6, err_msg=name)


# ============================================================================================
# 1. Parameters
# ============================================================================================
#: (module, -p arguments, parameter named, value as printed, piece of the allowed range)
BAD_PARAMETERS = [
    ('quad_sim.plant_node', ['mass:=-1.0'], 'mass', '-1.0', '[0.001, 1000]'),
    ('quad_sim.plant_node', ['mass:=0.0'], 'mass', '0.0', '[0.001, 1000]'),
    ('quad_sim.plant_node', ['initial_position:=[0.5,.nan,0.5]'], 'initial_position',
     '[0.5, nan, 0.5]', 'a list of 3 finite numbers'),
    ('quad_wind.wind_node', ['wind_start:=10.0', 'wind_end:=5.0'], 'wind_end', '5.0',
     'wind_start = 10'),
    ('quad_wind.wind_node', ['wind_model:=foo'], 'wind_model', "'foo'",
     "'dryden_paper', 'dryden_mil', 'gust'"),
    ('quad_control.reference_node', ['trajectory:=circle'], 'trajectory', "'circle'",
     "'helix', 'hover', 'step', 'figure8'"),
    ('quad_control.reference_node', ['helix_radius:=-0.5'], 'helix_radius', '-0.5',
     '[0, 1000]'),
    ('quad_control.position_node', ['horizon_z:=0'], 'horizon_z', '0', 'an integer in [1, 200]'),
    ('quad_control.position_node', ['position_eso_bandwidth:=60.0'], 'position_eso_bandwidth',
     '60.0', 'w0 <= 50 rad/s'),
    ('quad_control.position_node', ['horizon_z:=8', 'control_horizon_z:=9'], 'control_horizon_z',
     '9', '[1, horizon_z = 8]'),
    ('quad_control.attitude_node', ['attitude_eso_bandwidth:=100.0'], 'attitude_eso_bandwidth',
     '100.0', 'w0 <= 50 rad/s'),
    ('quad_control.attitude_node', ['r_attitude:=[0.0,0.001,0.001]'], 'r_attitude',
     '[0.0, 0.001, 0.001]', 'each in [1e-12, 1e+09]'),
]


@pytest.mark.ros
@pytest.mark.parametrize('module, args, name, value, allowed', BAD_PARAMETERS,
                         ids=[f'{m.split(".")[-1]}-{a[-1]}' for m, a, *_ in BAD_PARAMETERS])
def test_node_exits_2_with_one_line_naming_an_invalid_parameter(module, args, name, value,
                                                                allowed, domain_id):
    cmd = [sys.executable, '-m', module, '--ros-args', '-r', '__ns:=/quad']
    for a in args:
        cmd += ['-p', a]
    start = time.monotonic()
    res = subprocess.run(cmd, env=child_env(domain_id), capture_output=True, text=True,
                         timeout=30)
    elapsed = time.monotonic() - start
    assert res.returncode == 2, res.stderr
    assert elapsed < 10.0, f'{elapsed:.1f} s to refuse the parameter'
    lines = stderr_lines(res.stderr)
    assert len(lines) == 1, f'expected one line on stderr, got:\n{res.stderr}'
    line = lines[0]
    assert f"'{name}' = {value}" in line and allowed in line, line
    assert 'Traceback' not in res.stdout + res.stderr


@pytest.mark.parametrize('mode', [['--no-ros'], ['--in-process'], []],
                         ids=['no-ros', 'in-process', 'processes'])
def test_launcher_exits_2_naming_the_parameter_before_starting_anything(tmp_path, mode,
                                                                        domain_id):
    out = tmp_path / 'run'
    res = run_launch(['--set', 'mass=-1', *mode, '--out', str(out),
                      '--domain-id', str(domain_id)], domain_id, timeout=60)
    assert res.returncode == 2, res.stderr
    lines = stderr_lines(res.stderr)
    assert len(lines) == 1, res.stderr
    assert "'mass' = -1" in lines[0] and '[0.001, 1000]' in lines[0], lines[0]
    assert not out.exists(), 'the launcher wrote outputs for an invalid scenario'


def test_launcher_exits_2_for_a_cross_check_in_a_params_file(tmp_path, domain_id):
    extra = tmp_path / 'bad.yaml'
    extra.write_text('/**:\n  ros__parameters:\n    wind_start: 3.0\n    wind_end: 2.0\n')
    res = run_launch(['--no-ros', '--params', str(extra), '--out', str(tmp_path / 'run')],
                     domain_id, timeout=60)
    assert res.returncode == 2, res.stderr
    lines = stderr_lines(res.stderr)
    assert len(lines) == 1 and "'wind_end' = 2.0" in lines[0] and 'wind_start = 3' in lines[0]


# ============================================================================================
# 2. Rogue messages in an in-process graph
# ============================================================================================
#: Short scenario with turbulence, so every core has something to do.
ROGUE_OVERRIDES = dict(duration=3.0, wind_start=0.5, wind_end=2.5, seed=2)
#: The step at which the rogue strikes (the attitude controller is held before it).
HOLD = 100


def _stamp(k: int):
    from builtin_interfaces.msg import Time

    from quad_ros.codecs import stamp_parts
    sec, ns = stamp_parts(k, DT)
    return Time(sec=sec, nanosec=ns)


def _array(labels, data):
    from std_msgs.msg import Float64MultiArray, MultiArrayDimension
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=lb, size=1, stride=1) for lb in labels]
    msg.data = [float(v) for v in data]
    return msg


def _wrench(k: int, row):
    from geometry_msgs.msg import WrenchStamped
    msg = WrenchStamped()
    msg.header.stamp, msg.header.frame_id = _stamp(k), 'base_link'
    f, t = msg.wrench.force, msg.wrench.torque
    f.x, f.y, f.z, t.x, t.y, t.z = (float(v) for v in row)
    return msg


def _odometry(k: int, row):
    from nav_msgs.msg import Odometry
    msg = Odometry()
    msg.header.stamp, msg.header.frame_id, msg.child_frame_id = _stamp(k), 'world', 'base_link'
    p, q = msg.pose.pose.position, msg.pose.pose.orientation
    v, w = msg.twist.twist.linear, msg.twist.twist.angular
    (p.x, p.y, p.z, q.x, q.y, q.z, q.w, v.x, v.y, v.z, w.x, w.y, w.z) = (float(x) for x in row)
    return msg


def _collector(last_step: int, context):
    """The in-process collector: it keeps each topic's own step sequence and counts what it
    skips (``quad_common.steps``), so the rogue's messages stay out of its record."""
    from quad_bringup import inprocess
    return inprocess.Collector(last_step, DT, context=context)


def _discarded(collector) -> dict:
    """Messages each topic's sequence set aside: skipped, or held ahead of the sequence."""
    counts = {k: sum(s.skipped.values()) + len(s.ahead) for k, s in collector.sequences.items()}
    return {k: n for k, n in counts.items() if n}


class _Graph:
    """The five nodes from a params file plus test nodes on one context; the attitude
    controller spins on an executor of its own so that the test can hold it at a step."""

    def __init__(self, params_file: Path, domain: int, names=None) -> None:
        import rclpy
        from rclpy.context import Context

        from quad_bringup import inprocess
        from quad_ros.node_main import make_executor

        self.ctx = Context()
        rclpy.init(context=self.ctx, domain_id=domain)
        self.nodes = []
        self.extra = []
        self.executors = []
        self.hold_at = None
        self.by_name = {}
        try:
            self.nodes = inprocess.build_nodes(str(params_file), self.ctx, names)
            self.by_name = {n.get_name(): n for n in self.nodes}
            self.main = make_executor(context=self.ctx)
            self.side = make_executor(context=self.ctx)
            self.executors = [self.main, self.side]
            for n in self.nodes:
                (self.side if n.get_name() == 'attitude_controller' else self.main).add_node(n)
        except BaseException:
            self.close()
            raise

    def add(self, node) -> None:
        self.extra.append(node)
        self.main.add_node(node)

    def state(self) -> dict:
        return {n.get_name(): (n.expected_step, n.rejected) for n in self.nodes}

    def spin(self, until, timeout: float, info=lambda: '') -> None:
        att = self.by_name.get('attitude_controller')
        deadline = time.monotonic() + timeout
        while not until():
            assert time.monotonic() < deadline, (f'timed out; (expected step, rejected): '
                                                 f'{self.state()} {info()}')
            self.main.spin_once(timeout_sec=0.005)
            if att is not None and (self.hold_at is None or att.expected_step < self.hold_at):
                self.side.spin_once(timeout_sec=0.001)

    def spin_for(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        self.spin(lambda: time.monotonic() > end, seconds + 5.0)

    def close(self) -> None:
        import rclpy
        for ex in self.executors:
            ex.shutdown()
        for n in self.nodes + self.extra:
            n.destroy_node()
        rclpy.shutdown(context=self.ctx)


@pytest.mark.ros
def test_rogue_messages_are_rejected_and_leave_the_trajectory_unchanged(tmp_path, domain_id,
                                                                        capfd):
    import rclpy
    from geometry_msgs.msg import WrenchStamped
    from nav_msgs.msg import Odometry
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import Float64MultiArray

    from quad_common import layouts as lay
    from quad_ros.qos import publisher_qos

    params = scenario.load([scenario.scenario_path('paper')], ROGUE_OVERRIDES)
    params_file = tmp_path / 'parameters.yaml'
    scenario.to_params_file(params, params_file, 'quad')
    last = step_count(ROGUE_OVERRIDES['duration'], DT)
    expected = loop.run(params)
    assert expected.meta['run']['failure'] is None

    g = _Graph(params_file, domain_id)
    try:
        plant, wind, reference, position, attitude = (
            g.by_name[n] for n in scenario.GRAPH_NODES)
        collector = _collector(last, g.ctx)
        g.add(collector)
        # Hold the attitude controller once it has done step HOLD - 1: the plant then waits
        # for the control of step HOLD, the wind, reference and position nodes for step
        # HOLD + 1.  Nothing can legitimately arrive for another step while the rogue strikes.
        # (No well-formed rogue message carries the step a node or the collector waits for on
        # its topic, so that they can tell them from the graph's.)
        g.hold_at = HOLD
        g.spin(lambda: (plant.expected_step, wind.expected_step, reference.expected_step,
                        position.expected_step) == (HOLD, HOLD + 1, HOLD + 1, HOLD + 1), 60)
        g.spin_for(0.3)  # let what the graph published so far arrive
        assert attitude.expected_step == HOLD and plant.expected_step == HOLD
        assert all(n.rejected == 0 for n in g.nodes), g.state()

        # the rogue joins during the run (before step 0 a second publisher would make the
        # graph refuse to start: test_second_graph_on_a_busy_domain_is_refused)
        rogue = rclpy.create_node('rogue', namespace='quad', context=g.ctx)
        g.add(rogue)
        types = {'control': WrenchStamped, 'wind_velocity': Float64MultiArray,
                 'reference': Float64MultiArray, 'attitude_setpoint': Float64MultiArray,
                 'odometry': Odometry, 'ground_truth/odometry': Odometry, '/clock': Clock}
        pubs = {name: rogue.create_publisher(t, name, publisher_qos())
                for name, t in types.items()}
        g.spin(lambda: all(p.get_subscription_count() >= 2 for p in pubs.values()), 10)

        now, nxt = HOLD, HOLD + 1
        odom = plant.core.plant.odometry_row()   # a well-formed odometry of step HOLD
        hover = (0.0, 0.0, 7.26, 0.0, 0.0, 0.0)
        ref_fields = lay.REFERENCE.fields
        zeros = (0.0,) * 12
        injected = [
            # plant (waits for step HOLD of control and wind_velocity)
            ('control', _wrench(now, (0.0, 0.0, math.nan, 0.0, 0.0, 0.0))),
            ('control', _wrench(now, (0.0, 0.0, 7.26, math.inf, 0.0, 0.0))),
            ('control', _wrench(now - 2, hover)),                          # stale
            ('control', _wrench(now + 1, hover)),                          # future
            ('wind_velocity', _array(['t', 'a', 'b', 'c', 'd', 'e', 'f'], (now * DT, *zeros[:6]))),
            ('wind_velocity', _array(lay.WIND_VELOCITY.fields,
                                     ((nxt + 1) * DT, *zeros[:6]))),              # future
            # position (waits for step HOLD + 1), attitude (held at step HOLD)
            ('odometry', _odometry(nxt, (*odom[:3], 0.9, 0.0, 0.0, 0.9, *odom[7:]))),  # |q| != 1
            ('odometry', _odometry(now - 2, odom)),                        # stale for both
            ('odometry', _odometry(nxt + 1, odom)),                        # future for both
            # wind (waits for the ground truth of step HOLD + 1)
            ('ground_truth/odometry', _odometry(nxt, (*odom[:3], 0.9, 0.0, 0.0, 0.9,
                                                      *odom[7:]))),       # |q| != 1
            ('ground_truth/odometry', _odometry(now - 1, odom)),           # stale
            ('ground_truth/odometry', _odometry(nxt + 1, odom)),           # future
            # position (waits for the reference of step HOLD + 1)
            ('reference', _array(ref_fields, (nxt * DT, *zeros[:len(ref_fields) - 2]))),  # short
            ('reference', _array(ref_fields, ((now - 1) * DT,
                                             *zeros[:len(ref_fields) - 1]))),  # stale
            ('reference', _array(ref_fields, ((nxt + 1) * DT, *zeros[:len(ref_fields) - 1]))),
            # attitude (held at step HOLD; reads this once released)
            ('attitude_setpoint', _array(lay.ATTITUDE_SETPOINT.fields,
                                         (now * DT, 0.0, 0.0, 0.0, math.inf))),
            # reference (waits for /clock of step HOLD + 1)
            ('/clock', Clock(clock=_stamp(now - 1))),                      # stale
            ('/clock', Clock(clock=_stamp(nxt + 1))),                      # future
        ]
        for topic, msg in injected:
            pubs[topic].publish(msg)
        rejects = {'plant': 6, 'wind': 3, 'reference': 2, 'position_controller': 6,
                   'attitude_controller': 4}
        discards = {'control': 4, 'wind_velocity': 2, 'odometry': 3, 'ground_truth': 3,
                    'reference': 3, 'attitude_setpoint': 1}
        running = [n for n in g.nodes if n is not attitude]
        g.spin(lambda: all(n.rejected >= rejects[n.get_name()] for n in running)
               and sum(_discarded(collector).values()) >= sum(discards.values()), 10,
               lambda: _discarded(collector))
        g.spin_for(0.3)
        # nothing the rogue sent was taken for a step
        assert (plant.expected_step, wind.expected_step, reference.expected_step,
                position.expected_step, attitude.expected_step) == (
                    HOLD, HOLD + 1, HOLD + 1, HOLD + 1, HOLD), g.state()

        g.hold_at = None
        g.spin(lambda: collector.complete, 120)
        g.spin_for(0.3)
        assert {n.get_name(): n.rejected for n in g.nodes} == rejects
        assert _discarded(collector) == discards
        assert plant.failure is None and plant.finished

        rec = collector.record()
        for topic in expected.data:
            assert rec.data[topic].shape == expected.data[topic].shape, topic
            np.testing.assert_allclose(rec.stamps[topic], expected.stamps[topic], rtol=0,
                                       atol=1e-9, err_msg=topic)
            assert np.array_equal(rec.data[topic], expected.data[topic]), (
                f'{topic}: max difference '
                f'{np.abs(rec.data[topic] - expected.data[topic]).max():g}')
    finally:
        g.close()

    # each node logged (throttled) at least one rejection, naming one of the topics it reads
    err = capfd.readouterr().err
    reads = {'plant': {'/quad/control', '/quad/wind_velocity'},
             'wind': {'/quad/ground_truth/odometry'},
             'reference': {'/clock'},
             'position_controller': {'/quad/odometry', '/quad/reference'},
             'attitude_controller': {'/quad/odometry', '/quad/attitude_setpoint'}}
    for node, names in reads.items():
        logged = set(re.findall(rf'\[quad\.{node}\]: rejected message on (\S+) \(\w+\): ',
                                err))
        assert logged and logged <= names, f'{node}: {logged}\n{err[-3000:]}'


@pytest.mark.ros
def test_a_huge_step_time_is_rejected_not_fatal(tmp_path, domain_id):
    """An array stamped t = 1e304 (t / dt overflows) is a bad message, not a node crash."""
    import rclpy
    from std_msgs.msg import Float64MultiArray

    from quad_common import layouts as lay
    from quad_ros.qos import publisher_qos

    params = scenario.load([scenario.scenario_path('paper')], dict(duration=1.0))
    params_file = tmp_path / 'parameters.yaml'
    scenario.to_params_file(params, params_file, 'quad')
    g = _Graph(params_file, domain_id, ['plant'])
    try:
        plant = g.by_name['plant']
        rogue = rclpy.create_node('rogue', namespace='quad', context=g.ctx)
        g.add(rogue)
        pub = rogue.create_publisher(Float64MultiArray, 'wind_velocity', publisher_qos())
        g.spin(lambda: pub.get_subscription_count() > 0, 10)
        pub.publish(_array(lay.WIND_VELOCITY.fields, (1e304, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)))
        # (the plant alone never starts: no controller, so nothing else can arrive)
        g.spin(lambda: plant.rejected == 1, 10)
        g.spin_for(0.2)
        assert plant.expected_step == 0
    finally:
        g.close()


# ============================================================================================
# 3. Divergence
# ============================================================================================
#: A step to x = 5 m at t = 0.5 s with the crash tilt below the controller's tilt limit:
#: the vehicle tilts past 0.2 rad within half a second of the step.
DIVERGE = dict(trajectory='step', hover_position=[5.0, 0.0, 3.0], step_time=0.5,
               max_tilt_crash=0.2, duration=5.0)


def _set_args(values: dict) -> list[str]:
    out = []
    for k, v in values.items():
        if k == 'duration':
            out += ['--duration', str(v)]
        else:
            out += ['--set', f'{k}={json.dumps(v)}']
    return out


def _diverging_reference():
    params = scenario.load([scenario.scenario_path('paper')], DIVERGE)
    rec = loop.run(params)
    failure = rec.meta['run']['failure']
    assert failure and 'max_tilt_crash' in failure, failure
    step = int(re.match(r'vehicle diverged at step (\d+) ', failure).group(1))
    return rec, step


def _assert_diverged_message(stderr: str, step: int) -> None:
    lines = [ln for ln in stderr_lines(stderr) if ln.startswith('launch.py:')]
    assert len(lines) == 1, stderr
    assert lines[0].startswith(f'launch.py: error: plant: vehicle diverged at step {step} '), \
        lines[0]
    assert 'tilt' in lines[0] and 'max_tilt_crash = 0.2' in lines[0], lines[0]
    assert 'Traceback' not in stderr, stderr


def test_no_ros_divergence_exits_3_naming_step_and_cause(tmp_path, domain_id):
    _, step = _diverging_reference()
    res = run_launch(['--no-ros', '--out', str(tmp_path / 'run'), *_set_args(DIVERGE)],
                     domain_id)
    assert res.returncode == launch.EXIT_DIVERGED, res.stderr
    _assert_diverged_message(res.stderr, step)


@pytest.mark.ros
@pytest.mark.parametrize('mode', [['--in-process'], []], ids=['in-process', 'processes'])
def test_graph_divergence_exits_3_and_the_bag_holds_every_step(tmp_path, domain_id, mode):
    """Steps 0 .. F-1 ran (F = the step whose state diverged): every topic has them all."""
    from quad_recording.bag_reader import BagError, read_bag

    expected, step = _diverging_reference()
    out = tmp_path / 'run'
    res = run_launch([*mode, '--out', str(out), '--domain-id', str(domain_id),
                      *_set_args(DIVERGE)], domain_id)
    assert res.returncode == launch.EXIT_DIVERGED, res.stderr
    _assert_diverged_message(res.stderr, step)
    try:
        rec = read_bag(out / 'bag')
    except BagError as err:
        pytest.fail(f'the bag of the diverged run cannot be read: {err}')
    assert not rec.meta['truncated']
    for topic in expected.data:
        assert len(expected.stamps[topic]) == step, topic
        assert_prefix(rec.stamps[topic], topic)
        assert len(rec.stamps[topic]) == step, (
            f'{topic}: the bag holds steps 0..{len(rec.stamps[topic]) - 1}, the run did '
            f'0..{step - 1}')
        assert np.array_equal(rec.data[topic], expected.data[topic]), topic


# ============================================================================================
# 4. Stalls
# ============================================================================================
WAITING = re.compile(r'\[quad\.(\w+)\]: waiting for (.+) at step (\d+) \(([\d.]+) s without')


class _LineReader(threading.Thread):
    """Collects a child's output lines with their arrival time."""

    def __init__(self, stream) -> None:
        super().__init__(daemon=True)
        self.stream = stream
        self.lines: list[tuple[float, str]] = []

    def run(self) -> None:
        for line in iter(self.stream.readline, ''):
            self.lines.append((time.monotonic(), line.rstrip('\n')))


@pytest.mark.ros
def test_plant_alone_keeps_saying_what_it_waits_for(domain_id):
    proc = subprocess.Popen([sys.executable, '-m', 'quad_sim.plant_node', '--ros-args', '-r',
                             '__ns:=/quad', '-p', 'input_timeout:=0.5'], env=child_env(domain_id),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    reader = _LineReader(proc.stdout)
    reader.start()
    try:
        deadline = time.monotonic() + 20.0
        waits = []
        while time.monotonic() < deadline and len(waits) < 3:
            time.sleep(0.1)
            waits = [(t, m) for t, ln in list(reader.lines) if (m := WAITING.search(ln))]
        assert len(waits) >= 3, '\n'.join(ln for _, ln in reader.lines)
        # alone, the plant never passes its start-up gate, and says what it lacks
        for _, m in waits:
            assert m.group(1) == 'plant' and m.group(3) == '0', m.group(0)
            assert set(m.group(2).split(', ')) == {
                'a publisher of /quad/control', 'a publisher of /quad/wind_velocity',
                '1 more subscriber(s) of /clock',
                '1 more subscriber(s) of /quad/ground_truth/odometry',
                '2 more subscriber(s) of /quad/odometry'}, m.group(2)
        # it keeps logging, about every input_timeout (0.5 s), with the stall time growing
        gaps = np.diff([t for t, _ in waits])
        assert gaps.max() < 2.0, gaps
        stalled = [float(m.group(4)) for _, m in waits]
        assert stalled == sorted(stalled) and stalled[0] >= 0.5, stalled
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            code = proc.wait(timeout=15)
        finally:
            if proc.poll() is None:
                proc.kill()
    reader.join(timeout=5)
    assert code == 0, '\n'.join(ln for _, ln in reader.lines)


@pytest.mark.ros
def test_graph_without_attitude_controller_stalls_and_says_where(tmp_path, domain_id, capfd):
    """Four nodes, no attitude controller: the graph never passes its start-up gate, and
    each node says what it waits for (the missing node's topics, or step 0)."""
    params = scenario.load([scenario.scenario_path('paper')], dict(input_timeout=0.5))
    params_file = tmp_path / 'parameters.yaml'
    scenario.to_params_file(params, params_file, 'quad')
    names = ['plant', 'wind', 'reference', 'position_controller']
    g = _Graph(params_file, domain_id, names)
    try:
        g.spin_for(2.5)
        steps = {n.get_name(): n.expected_step for n in g.nodes}
        assert steps == {'plant': 0, 'wind': 0, 'reference': 0, 'position_controller': 0}
    finally:
        g.close()
    found: dict[str, list] = {}
    for m in WAITING.finditer(capfd.readouterr().err):
        found.setdefault(m.group(1), []).append((m.group(2), int(m.group(3))))
    expected = {'plant': ('a publisher of /quad/control, 1 more subscriber(s) of '
                          '/quad/odometry', 0),
                'wind': ('/quad/ground_truth/odometry', 0), 'reference': ('/clock', 0),
                'position_controller': ('1 more subscriber(s) of /quad/attitude_setpoint', 0)}
    for node, what in expected.items():
        assert len(found.get(node, [])) >= 2, (node, found)
        assert set(found[node]) == {what}, (node, found[node])


# ============================================================================================
# 5. Interrupts
# ============================================================================================
def _children_of_run(out: Path) -> list[int]:
    """PIDs of live processes whose command line names this run's output folder."""
    marker = str(out).encode()
    pids = []
    for d in Path('/proc').iterdir():
        if not d.name.isdigit() or int(d.name) == os.getpid():
            continue
        try:
            if marker in (d / 'cmdline').read_bytes():
                pids.append(int(d.name))
        except OSError:
            pass
    return pids


def _check_interrupted_bag(bag: Path) -> int:
    """The bag of an interrupted run: readable, every topic a contiguous prefix of the steps.
    Returns the number of odometry steps it holds."""
    from rosbags.highlevel import AnyReader

    from quad_recording.bag_reader import BagError, read_bag

    try:
        rec = read_bag(bag)
    except BagError as err:
        if 'truncated' in str(err):
            rec = read_bag(bag, recover=True)
        elif 'no messages' in str(err) or 'empty bag' in str(err):
            # interrupted before every topic had its first message: still a closed bag
            rec = None
        else:
            raise
    if rec is not None:
        for topic, stamps in rec.stamps.items():
            assert_prefix(stamps, f'{bag}: {topic}')
        return len(rec.stamps['odometry'])
    with AnyReader([bag]) as reader:
        stamps = [reader.deserialize(raw, c.msgtype).header.stamp
                  for c, _, raw in reader.messages(
                      [c for c in reader.connections if c.topic == '/quad/odometry'])]
    assert_prefix([s.sec + s.nanosec * 1e-9 for s in stamps], f'{bag}: odometry')
    return len(stamps)


@pytest.mark.ros
@pytest.mark.slow
def test_interrupted_launch_exits_130_stops_everything_and_leaves_a_readable_bag(tmp_path,
                                                                                domain_id):
    rng = random.Random(7)
    runs = []
    for i in range(10):
        sig = signal.SIGINT if i % 2 == 0 else signal.SIGTERM
        delay = rng.uniform(1.0, 6.0)
        out = tmp_path / f'run{i}'
        proc = subprocess.Popen([sys.executable, str(LAUNCH), '--quiet', '--duration', '30',
                                 '--real-time-factor', '4', '--out', str(out),
                                 '--domain-id', str(domain_id)], env=child_env(domain_id),
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        time.sleep(delay)
        assert proc.poll() is None, proc.communicate()
        proc.send_signal(sig)
        sent = time.monotonic()
        try:
            _, err = proc.communicate(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            _, err = proc.communicate()
            pytest.fail(f'run {i} ({sig.name} after {delay:.1f} s): no exit within 20 s\n{err}')
        took = time.monotonic() - sent
        what = f'run {i} ({sig.name} after {delay:.1f} s, exit after {took:.1f} s)'
        assert proc.returncode == launch.EXIT_INTERRUPTED, f'{what}: {proc.returncode}\n{err}'
        assert 'Traceback' not in err, f'{what}:\n{err}'
        pids_file = out / 'logs' / 'pids.json'
        pids = json.loads(pids_file.read_text()) if pids_file.exists() else {}
        for name, pid in pids.items():
            with pytest.raises(ProcessLookupError):
                os.kill(pid, 0)
                print(f'{what}: {name} (pid {pid}) is still running')
        assert _children_of_run(out) == [], f'{what}: orphans'
        steps = _check_interrupted_bag(out / 'bag') if (out / 'bag').exists() else None
        runs.append((sig.name, round(delay, 1), round(took, 1), len(pids), steps))
    print('\n'.join(map(str, runs)))
    # the interrupts hit the graph while it was running, not only while it was starting
    assert any(steps for *_, steps in runs), runs


def _catches(pid: int, sig: signal.Signals) -> bool:
    """Whether process ``pid`` has a handler for ``sig`` (the SigCgt mask of /proc/PID/status)."""
    try:
        status = Path(f'/proc/{pid}/status').read_text()
    except OSError:
        return False
    mask = next(ln.split()[1] for ln in status.splitlines() if ln.startswith('SigCgt:'))
    return bool(int(mask, 16) >> (int(sig) - 1) & 1)


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM, signal.SIGHUP],
                         ids=lambda s: s.name)
def test_an_interrupt_during_the_start_up_exits_130_in_one_line(tmp_path, domain_id, sig):
    """A signal while the launcher still imports and resolves its parameters (a second or
    more; several on a loaded machine, where a random-delay interrupt above once hit it and
    got a KeyboardInterrupt traceback and exit -2).  The signal is sent as soon as the
    entry point's handlers are in place (SigCgt), so it lands in the imports: exit 130, one
    line, nothing written."""
    out = tmp_path / 'run'
    proc = subprocess.Popen([sys.executable, str(LAUNCH), '--quiet', '--duration', '2',
                             '--out', str(out), '--domain-id', str(domain_id)],
                            env=child_env(domain_id), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 30
        while not _catches(proc.pid, signal.SIGTERM) and proc.poll() is None:
            assert time.monotonic() < deadline, 'the launcher never set its handlers'
            time.sleep(0.002)
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
        proc.wait()
    assert proc.returncode == launch.EXIT_INTERRUPTED, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and 'interrupted while starting up' in lines[0], err
    assert not out.exists()


# ============================================================================================
# 6. Isolation
# ============================================================================================
def test_default_domain_id_depends_on_the_pid(monkeypatch):
    monkeypatch.delenv('ROS_DOMAIN_ID', raising=False)
    ids = []
    for pid in (4242, 4243, 4244, 99_999, 100_000):
        monkeypatch.setattr(os, 'getpid', lambda pid=pid: pid)
        ids.append(launch.default_domain_id())
    assert len(set(ids)) == len(ids), ids
    assert all(1 <= d <= 100 for d in ids), ids   # valid ROS 2 domain IDs (0..101 on Linux)
    monkeypatch.setenv('ROS_DOMAIN_ID', '57')
    assert launch.default_domain_id() == 57


def test_default_domain_id_differs_between_processes():
    code = 'import os; from quad_bringup.launch import default_domain_id as d; ' \
           'print(os.getpid(), d())'
    env = {k: v for k, v in os.environ.items() if k != 'ROS_DOMAIN_ID'}
    seen = {}
    for _ in range(3):
        out = subprocess.run([sys.executable, '-c', code], env=env, capture_output=True,
                             text=True, timeout=60, check=True).stdout.split()
        pid, dom = int(out[0]), int(out[1])
        assert dom == 1 + pid % 100
        seen[pid] = dom
    assert len(seen) == 3
    if len({p % 100 for p in seen}) == 3:
        assert len(set(seen.values())) == 3, seen


@pytest.mark.ros
@pytest.mark.parametrize('explicit, dds', [(True, None), (False, None), (True, 'network')],
                         ids=['--domain-id', 'default', '--dds-network'])
def test_launcher_children_get_localhost_discovery_and_the_domain(tmp_path, monkeypatch,
                                                                  domain_id, explicit, dds):
    """The environment the launcher gives its node processes (captured, nothing started):
    the loopback DDS profile (discovery range SYSTEM_DEFAULT, the profile keeps it on
    127.0.0.1), or with ``--dds network`` no profile and localhost discovery."""
    captured = {}

    class Captured(Exception):
        pass

    class Group(launch.ProcessGroup):
        def start(self, name, module, ros_args):
            captured['env'] = dict(self.env)
            raise Captured

    monkeypatch.setattr(modes, 'ProcessGroup', Group)   # where run_processes takes it
    monkeypatch.delenv('ROS_AUTOMATIC_DISCOVERY_RANGE', raising=False)
    monkeypatch.delenv('ROS_DOMAIN_ID', raising=False)
    # launch.main selects the DDS profile in os.environ: setenv records both variables, so
    # that they are restored afterwards (empty counts as unset)
    monkeypatch.setenv(dds_profile.PROFILES_ENV, '')
    monkeypatch.setenv(dds_profile.CHOICE_ENV, '')
    args = ['--quiet', '--duration', '1', '--out', str(tmp_path / 'run')]
    if dds is not None:
        args += ['--dds', dds]
    if explicit:
        args += ['--domain-id', str(domain_id)]
    else:
        monkeypatch.setattr(os, 'getpid', lambda: 1000 + domain_id)  # default 1 + pid % 100
    with pytest.raises(Captured):
        launch.main(args)
    env = captured['env']
    if dds == 'network':
        assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
        assert not env.get(dds_profile.PROFILES_ENV)
    else:
        assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'SYSTEM_DEFAULT'
        assert env[dds_profile.PROFILES_ENV] == dds_profile.profile_path()
    assert env['ROS_DOMAIN_ID'] == str(domain_id if explicit else 1 + (1000 + domain_id) % 100)
