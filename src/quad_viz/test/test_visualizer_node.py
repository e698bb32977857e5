"""The visualizer node on its own: fed the four topics by a test publisher, it draws every
10th step once all four hold it, with hand-computed marker poses and colours; rogue, stale
and malformed messages draw nothing; ``--help`` (every parameter) and bad parameters answer as
every node does.

Marker poses are float64 computed from exact inputs (a 90-degree yaw, sin 45 deg); 1e-9 m
leaves room for the float32 colours being compared separately (to 1e-6, float32 resolution)
while catching any wrong rotor position (errors of centimetres or more).
"""
from __future__ import annotations

import math
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from quad_common import samples, topics
from quad_ros import codecs

DT = 0.01
S = math.sqrt(0.5)
HOVER = math.sqrt(0.74 * 9.81 / (4 * 3.2e-5))     # Table 1 defaults: 238.15 rad/s


def _env(domain: int) -> dict[str, str]:
    return dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                PYTHONUNBUFFERED='1')


VISUALIZER = str(Path(sys.executable).parent / 'visualizer')   # what `ros2 run` starts


@pytest.mark.parametrize('cmd', [
    [VISUALIZER, '--help'], [VISUALIZER, '-h', '--ros-args', '-r', '__ns:=/quad'],
    [sys.executable, '-m', 'quad_viz.visualizer_node', '--help'],
], ids=['visualizer --help', 'visualizer -h --ros-args', 'python -m --help'])
def test_help_lists_every_parameter_without_starting_a_node(tmp_path, cmd):
    """As the README starts it (the installed executable, ``python -m``): usage and every
    parameter the node declares with its default, exit 0; no file written in the working
    folder or under a fresh HOME (no ROS log either)."""
    from quad_common import graph
    home = tmp_path / 'home'
    home.mkdir()
    work = tmp_path / 'work'
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if not k.startswith('ROS_')}
    res = subprocess.run(cmd, cwd=work, env=dict(env, HOME=str(home)), capture_output=True,
                         text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    assert res.stdout.startswith('usage: visualizer') and '\nparameters:\n' in res.stdout
    specs = graph.parameter_specs('visualizer')
    assert len(specs) > 20   # the vehicle, lockstep and visualizer groups
    listed = {ln.split()[0] for ln in res.stdout.splitlines() if ln.startswith('  ')}
    assert listed == {p.name for p in specs}, res.stdout
    assert '  publish_every_steps (default 10 [steps]): ' in res.stdout
    assert list(work.iterdir()) == [] and list(home.iterdir()) == [], 'help wrote files'


@pytest.mark.ros
def test_bad_parameter_exits_2_with_one_line(domain_id):
    res = subprocess.run([sys.executable, '-m', 'quad_viz.visualizer_node', '--ros-args',
                          '-r', '__ns:=/quad', '-p', 'publish_every_steps:=0'],
                         env=_env(domain_id), capture_output=True, text=True, timeout=30)
    assert res.returncode == 2, res.stderr
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, res.stderr
    assert "'publish_every_steps' = 0" in lines[0] and '[1, 1e+06]' in lines[0]


def _values(k: int) -> dict[str, tuple]:
    """Inputs of step k: level flight along x until step 20, which is yawed 90 degrees."""
    q = (0.0, 0.0, S, S) if k == 20 else (0.0, 0.0, 0.0, 1.0)
    pos = (1.0, 2.0, 3.0) if k == 20 else (0.01 * k, 0.0, 1.0)
    return {
        'ground_truth': samples.OdometryRow(*pos, *q, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        'reference': samples.ReferenceSample(0.01 * k, 0.5, 1.0, 0, 0, 0, 0, 0, 0,
                                             0.5 * math.pi if k == 20 else 0.0, 0.0),
        'rotor_speeds': samples.RotorSpeeds(HOVER, HOVER + 60.0, HOVER - 60.0, HOVER, 0.0),
        'wind_velocity': samples.WindSample(2.0, -1.0, 0.5, 0.0, 0.0, 0.0),
    }


@pytest.mark.ros
def test_draws_every_tenth_step_with_hand_computed_markers(domain_id):
    import rclpy
    from nav_msgs.msg import Path
    from rclpy.context import Context
    from rclpy.parameter import Parameter
    from visualization_msgs.msg import Marker, MarkerArray

    from quad_ros.lockstep import message_class
    from quad_ros.node_main import make_executor
    from quad_ros.qos import publisher_qos
    from quad_viz.visualizer_node import VisualizerNode

    inputs = (topics.GROUND_TRUTH, topics.REFERENCE, topics.ROTOR_SPEEDS, topics.WIND_VELOCITY)
    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain_id)
    nodes = []
    try:
        viz = VisualizerNode(context=ctx, parameter_overrides=[
            Parameter('time_step', value=DT), Parameter('duration', value=1.0)])
        src = rclpy.create_node('feeder', namespace='quad', context=ctx)
        probe = rclpy.create_node('probe', namespace='quad', context=ctx)
        nodes = [viz, src, probe]
        pubs = {t.key: src.create_publisher(message_class(t.type), t.name, publisher_qos())
                for t in inputs}
        enc = {t.key: codecs.topic_encoder(t, DT) for t in inputs}
        got: dict[str, list] = {'path': [], 'ref': [], 'markers': []}
        probe.create_subscription(Path, 'viz/path', got['path'].append, 100)
        probe.create_subscription(Path, 'viz/reference_path', got['ref'].append, 100)
        probe.create_subscription(MarkerArray, 'viz/markers', got['markers'].append, 100)
        ex = make_executor(context=ctx)
        for n in nodes:
            ex.add_node(n)

        def spin_until(cond, timeout):
            deadline = time.monotonic() + timeout
            while not cond() and time.monotonic() < deadline:
                ex.spin_once(timeout_sec=0.01)
            return cond()

        assert spin_until(lambda: all(p.get_subscription_count() for p in pubs.values())
                          and viz.count_subscribers('viz/markers') > 0, 15.0), 'discovery'
        for k in range(21):
            for key, value in _values(k).items():
                if key == 'rotor_speeds' and k == 20:
                    continue            # frame 20 waits for its rotor speeds
                pubs[key].publish(enc[key](k, value))
        assert spin_until(lambda: viz.published == 2, 10.0), viz.published
        assert viz.frames.missing() == ('rotor_speeds',) and viz.last_frame == 10
        pubs['rotor_speeds'].publish(enc['rotor_speeds'](20, _values(20)['rotor_speeds']))
        assert spin_until(lambda: len(got['markers']) == 3 and len(got['ref']) == 3, 10.0)

        # messages that are not the run's next ones draw nothing
        stale = _values(10)['ground_truth']._replace(x=9.0)
        pubs['ground_truth'].publish(enc['ground_truth'](10, stale))          # stale
        pubs['ground_truth'].publish(b'\x00\x01\x00\x00garbage')             # malformed
        pubs['ground_truth'].publish(enc['ground_truth'](500, stale))         # beyond the run
        spin_until(lambda: False, 0.5)
        assert viz.published == 3 and len(got['markers']) == 3
        seq = viz.sequences['ground_truth']
        assert seq.skipped == {'stale': 1, 'malformed': 1, 'out_of_range': 1}
    finally:
        for n in nodes:
            n.destroy_node()
        rclpy.shutdown(context=ctx)

    path, ref, markers = got['path'][-1], got['ref'][-1], got['markers'][-1]
    assert [len(p.poses) for p in got['path']] == [1, 2, 3]
    assert path.header.frame_id == 'world' and ref.header.frame_id == 'world'
    assert (path.header.stamp.sec, path.header.stamp.nanosec) == (0, 200_000_000)
    last = path.poses[-1].pose
    assert (last.position.x, last.position.y, last.position.z) == (1.0, 2.0, 3.0)
    assert [p.pose.position.x for p in ref.poses] == [0.0, 0.1, 0.2]
    o = ref.poses[-1].pose.orientation                       # reference yaw 90 degrees
    assert (o.x, o.y) == (0.0, 0.0) and abs(o.z - S) < 1e-12 and abs(o.w - S) < 1e-12

    assert len(markers.markers) == 10
    by = {(m.ns, m.id): m for m in markers.markers}
    assert set(by) == {('body', 0), ('wind', 0), *((ns, i) for ns in ('arms', 'rotors')
                                                   for i in range(1, 5))}
    for m in markers.markers:
        assert m.header.frame_id == 'world' and m.action == Marker.ADD
        assert (m.header.stamp.sec, m.header.stamp.nanosec) == (0, 200_000_000)
    # yaw 90 deg at (1, 2, 3), l = 0.21, lift 0.1 l: rotor 1 (+x) at +y, rotor 2 (-y) at +x,
    # rotor 3 (-x) at -y, rotor 4 (+y) at -x
    lift = 0.021
    expected = {1: (1.0, 2.21, 3.0 + lift), 2: (1.21, 2.0, 3.0 + lift),
                3: (1.0, 1.79, 3.0 + lift), 4: (0.79, 2.0, 3.0 + lift)}
    for i, xyz in expected.items():
        p = by[('rotors', i)].pose.position
        assert max(abs(a - b) for a, b in zip((p.x, p.y, p.z), xyz)) < 1e-9, (i, p)
    colours = {i: by[('rotors', i)].color for i in range(1, 5)}
    for i, rgb in {1: (1, 1, 1), 2: (1, 0, 0), 3: (0, 0, 1), 4: (1, 1, 1)}.items():
        c = colours[i]
        assert max(abs(a - b) for a, b in zip((c.r, c.g, c.b), rgb)) < 1e-6, (i, c)
    arm2 = by[('arms', 2)].pose.position                     # half way to rotor 2
    assert max(abs(a - b) for a, b in zip((arm2.x, arm2.y, arm2.z), (1.105, 2.0, 3.0))) < 1e-9
    wind = by[('wind', 0)]
    assert wind.type == Marker.ARROW and len(wind.points) == 2
    head = wind.points[1]
    assert max(abs(a - b) for a, b in zip((head.x, head.y, head.z), (1.2, 1.9, 3.05))) < 1e-9
