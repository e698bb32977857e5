"""A user's own node in the graph: the README's commands with the examples of examples/ (plain
rclpy, default QoS) in place of the attitude controller, the position controller or the
reference; a timer-driven controller flies the free-running plant (sync: free); gains set
at run time."""
from __future__ import annotations

import json
import math
import re
from pathlib import Path

import launching
import numpy as np
import pytest
import yaml

from quad_bringup import inprocess, scenario
from quad_common import graph, topics
from quad_recording.bag_reader import check_complete, read_bag
from quad_ros.node_main import spin_until

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.ros


def _graph(tmp_path, domain, names, overrides, start_after, recorder=True):
    import rclpy
    from rclpy.context import Context

    from quad_ros.node_main import make_executor

    params = scenario.load([scenario.scenario_path('paper')], overrides)
    params['plant']['wait_for_recorder'] = recorder
    params_file = tmp_path / 'parameters.yaml'
    scenario.to_params_file(params, params_file, 'quad')
    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain)
    nodes = inprocess.build_nodes(str(params_file), ctx, names,
                                  ['-p', f'start_after:={start_after}'] if start_after else [])
    ex = make_executor(context=ctx)
    for n in nodes:
        ex.add_node(n)
    return params, ctx, nodes, ex


def _close(ctx, nodes, ex):
    import rclpy
    ex.shutdown()
    for n in nodes:
        n.destroy_node()
    rclpy.shutdown(context=ctx)


#: The README's "Your own node in the graph": the replaced node, the example that replaces
#: it, and the bound on its RMSE over [5, 40] s of the paper scenario (m).  The attitude PD
#: has no wind compensation (the paper's FL + ESO-MPC: 0.031 m); the position PD neither
#: integrates nor observes the wind, so the mean wind pushes it off by a few decimetres; the
#: helix example is the project's own reference computed from the /clock time, so the run
#: is the anchor's to rounding (its stamps give t as sec + nsec 1e-9, not k dt).
OWN_NODES = {
    'attitude_controller': ('pd_attitude_controller.py', 0.2),
    'position_controller': ('pd_position_controller.py', 0.5),
    'reference': ('helix_reference.py', None),
}


def _readme_own_node_commands() -> tuple[list[str], list[str]]:
    """The two commands of the README's "Your own node in the graph", as written there."""
    text = (ROOT / 'README.md').read_text()
    section = text[text.index('## Your own node in the graph'):]
    launch_cmd = re.search(r'\n(\.venv/bin/python ros2_ws/launch\.py --without '
                           r'attitude_controller --out out/own)\n', section).group(1)
    node_cmd = re.search(r'`ROS_DOMAIN_ID=<printed> (\.venv/bin/python '
                         r'examples/pd_attitude_controller\.py --ros-args -r\s+__ns:=/quad)`',
                         section).group(1)
    return launch_cmd.split(), ' '.join(node_cmd.split()).split()


@pytest.mark.slow
@pytest.mark.parametrize('replaced', list(OWN_NODES))
def test_the_readme_commands_fly_your_own_node_with_the_launchers_recorder(tmp_path, replaced):
    """The README's two commands, run as written (in a scratch folder that has the repository's
    .venv, ros2_ws and examples), with the launcher's own recorder: the launcher prints the
    domain, the example joins it, the run completes (exit 0), the bag holds every step of the
    topics the lockstep reads once, the observer topic the example does not publish is listed
    as absent in metrics.json, and the example flies the helix within its bound.  The same
    for the position controller and the reference replaced by their examples."""
    from quad_analysis.anchor import PAPER_SEED_1

    launch_cmd, node_cmd = _readme_own_node_commands()
    example, bound = OWN_NODES[replaced]
    launch_cmd[launch_cmd.index('attitude_controller')] = replaced
    node_cmd[node_cmd.index('examples/pd_attitude_controller.py')] = f'examples/{example}'
    work = tmp_path / 'work'
    work.mkdir()
    for name in ('.venv', 'ros2_ws', 'examples'):
        (work / name).symlink_to(ROOT / name)
    children = launching.Children()
    log = tmp_path / 'launch.log'
    try:
        proc = children.start(launch_cmd, cwd=work, log=log)
        launching.wait_for(lambda: 'ROS_DOMAIN_ID=' in log.read_text(), 60,
                           'the launcher to print the domain')
        domain = re.search(r'ROS_DOMAIN_ID=(\d+)', log.read_text()).group(1)
        node = children.start(node_cmd, cwd=work, log=tmp_path / 'node.log',
                              ROS_DOMAIN_ID=domain)
        proc.wait(timeout=300)
    finally:
        children.close()
    out = work / 'out' / 'own'
    assert proc.returncode == 0, log.read_text()[-3000:] + (tmp_path / 'node.log').read_text()
    assert node.returncode is not None
    metrics = json.loads((out / 'metrics.json').read_text())
    optional = {topics.resolved(t) for t in graph.optional_topics()}
    absent = {topics.resolved(t) for t in graph.node(replaced).outputs} & optional
    assert set(metrics['absent_topics']) == absent
    assert metrics['steps'] == 4000 and not metrics.get('partial')
    rec = read_bag(out / 'bag')
    check_complete(rec)
    for topic in topics.STEP_TOPICS:
        n = 0 if topics.resolved(topic) in absent else 4001
        assert len(rec.data[topic.key]) == n, topic.name
    rmse = metrics['rmse_3d_after_5s']
    if bound is None:
        assert abs(rmse - PAPER_SEED_1['rmse_3d_after_5s']) < 1e-9, rmse
    else:
        assert rmse < bound, rmse


def test_a_timer_driven_controller_hovers_the_free_running_plant(tmp_path, domain_id):
    """sync: free: the plant steps on its own pace holding the latest control; a controller
    that publishes from a 100 Hz wall-clock timer (not in lockstep) holds the vehicle within
    5 cm of its start over 5 s of simulated time."""
    from geometry_msgs.msg import WrenchStamped
    from nav_msgs.msg import Odometry
    from rclpy.qos import QoSProfile
    from rosgraph_msgs.msg import Clock

    over = {'sync': 'free', 'real_time_factor': 2.0, 'duration': 5.0, 'w20': 0.0,
            'initial_position': [0.0, 0.0, 1.0]}
    params, ctx, nodes, ex = _graph(tmp_path, domain_id, ['plant', 'wind'], over, 'wind',
                                    recorder=False)
    import rclpy
    pilot = rclpy.create_node('pilot', namespace='quad', context=ctx)
    nodes.append(pilot)
    state: dict[str, Odometry] = {}
    m, g = params['plant']['mass'], params['plant']['gravity']
    pub = pilot.create_publisher(WrenchStamped, 'control', QoSProfile(depth=10))
    pilot.create_subscription(Odometry, 'ground_truth/odometry', lambda msg: None, 10)
    pilot.create_subscription(Odometry, 'odometry', lambda msg: state.update(o=msg), 10)
    pilot.create_subscription(Odometry, 'odometry', lambda msg: None, 10)
    pilot.create_subscription(Clock, '/clock', lambda msg: None, 10)
    heights: list[float] = []

    def fly() -> None:   # PD on altitude, level attitude: a wall-clock timer, 100 Hz
        out = WrenchStamped()
        o = state.get('o')
        if o is not None:
            z, vz = o.pose.pose.position.z, o.twist.twist.linear.z
            heights.append(z)
            out.header.stamp = o.header.stamp
            out.wrench.force.z = m * (g - 25.0 * (z - 1.0) - 10.0 * vz)
            w = o.twist.twist.angular
            out.wrench.torque.x, out.wrench.torque.y, out.wrench.torque.z = (
                -0.1 * w.x, -0.1 * w.y, -0.1 * w.z)
        else:
            out.wrench.force.z = m * g
        pub.publish(out)

    pilot.create_timer(0.01, fly)
    ex.add_node(pilot)
    plant = nodes[0]
    try:
        ok = spin_until(ex, lambda: plant.finished, 60.0)
        steps = plant.expected_step
    finally:
        _close(ctx, nodes, ex)
    assert ok and plant.failure is None, (steps, plant.failure)
    assert steps == 501          # steps 0..500 done (N = 5 s / 0.01 s)
    assert len(heights) > 50 and max(abs(z - 1.0) for z in heights) < 0.05, \
        (min(heights), max(heights))
    assert not math.isnan(np.mean(heights))


def test_gains_change_at_run_time_from_the_next_step_and_constants_stay(tmp_path, domain_id):
    """Set eso_enabled false on both controllers half-way through a run (parameter service):
    the change is taken from the next step, logged, and in the bag (/parameter_events); the
    run up to it equals the undisturbed one bit for bit and differs after; a vehicle constant
    is refused with its reason."""
    import rclpy
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient

    from quad_bringup import loop
    from quad_recording.bag_reader import read_bag
    from quad_recording.recorder_node import RecorderNode

    over = {'duration': 3.0, 'wind_start': 0.5, 'wind_end': 2.5}
    params, ctx, nodes, ex = _graph(tmp_path, domain_id, None, over, '')
    dt = params['plant']['time_step']
    bag = tmp_path / 'bag'
    recorder = RecorderNode(context=ctx, namespace='quad', parameter_overrides=[
        Parameter('bag_path', value=str(bag)), Parameter('stop_after', value=3.0),
        Parameter('time_step', value=dt)])
    nodes.append(recorder)
    ex.add_node(recorder)
    plant = nodes[0]
    position = next(n for n in nodes if n.get_name() == 'position_controller')
    attitude = next(n for n in nodes if n.get_name() == 'attitude_controller')
    client_node = rclpy.create_node('tuner', context=ctx)   # on wall time, as ros2 param is
    nodes.append(client_node)
    ex.add_node(client_node)
    try:
        assert spin_until(ex, lambda: plant.expected_step >= 150, 60.0)
        client_node.declare_parameter('my_gain', 1.0)   # a /parameter_events on wall time
        results = []
        for name in ('position_controller', 'attitude_controller'):
            client = AsyncParameterClient(client_node, f'/quad/{name}')
            assert client.wait_for_services(timeout_sec=10.0)
            results.append(client.set_parameters([Parameter('eso_enabled', value=False)]))
        mass = AsyncParameterClient(client_node, '/quad/position_controller').set_parameters(
            [Parameter('mass', value=1.0)])
        assert spin_until(
            ex, lambda: all(f.done() for f in (*results, mass)), 10.0)
        changed_at = plant.expected_step
        assert spin_until(ex, lambda: recorder.finished, 60.0)
    finally:
        recorder.close()
        _close(ctx, nodes, ex)
    assert all(r.result().results[0].successful for r in results)
    refused = mass.result().results[0]
    assert not refused.successful and 'read-only' in refused.reason
    assert position.params['eso_enabled'] is False and attitude.params['eso_enabled'] is False
    rec = read_bag(bag)
    ref = loop.run(scenario.load([scenario.scenario_path('paper')], over))
    cut = 140                                # before any node can have taken the change
    for topic in ('ground_truth', 'control', 'attitude_setpoint'):
        assert np.array_equal(rec.data[topic][:cut], ref.data[topic][:cut]), topic
    assert not np.array_equal(rec.data['control'], ref.data['control'])
    assert changed_at < 300
    assert rec.meta['message_counts'].get('/parameter_events', 0) > 0
    # one clock in the bag: every message logged at its receive time on the simulated clock,
    # so the bag lasts the run's 3 s although the tuner stamps its events with wall time
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['starting_time']['nanoseconds_since_epoch'] == 0
    assert info['duration']['nanoseconds'] == 3_000_000_000


def test_a_node_started_alone_gives_up_after_its_startup_timeout(tmp_path, domain_id):
    """``ros2 run quad_wind wind`` on a domain with no graph, ``startup_timeout`` 2 s: the
    node does not wait for ever; it exits 1 within a few seconds with one line naming what
    it waited for."""
    import subprocess
    import sys
    import time

    start = time.monotonic()
    res = subprocess.run([sys.executable, '-m', graph.WIND.module, '--ros-args', '-r',
                          '__ns:=/quad', '-p', 'startup_timeout:=2.0'],
                         env=launching.env(domain_id), capture_output=True, text=True,
                         timeout=60)
    took = time.monotonic() - start
    assert res.returncode == 1, res.stderr
    assert 'not started within startup_timeout = 2 s' in res.stderr, res.stderr
    assert 'a publisher of /quad/ground_truth/odometry' in res.stderr, res.stderr
    assert took < 30, took


@pytest.mark.parametrize('stagger', (0.0, 3.0), ids=('together', 'second_after_the_start'))
def test_two_copies_of_one_node_started_together_leave_exactly_one(tmp_path, domain_id,
                                                                   stagger):
    """``--without wind``, then two copies of the wind node started at once (as two
    ``ros2 run quad_wind wind``): the one with the later claim exits 2 with one line naming
    the other copy, the earlier stays, and the run completes bit for bit as the no-ROS loop
    (the graph does not wait for ever, and nobody else refuses).  Also when the second copy
    comes once the run is under way with the first (as on a loaded machine: CI once saw the
    late-join refusal win the race against the claim): the copy is named, not a late join."""
    import subprocess
    import sys
    import time

    import numpy as np

    from quad_bringup import launch, loop

    out = tmp_path / 'run'
    children = launching.Children()
    try:
        paced = ('--real-time-factor', '1') if stagger else ()
        proc = children.launch('--duration', '6' if stagger else '2', '--timeout', '120', *paced,
                               '--domain-id',
                               str(domain_id), '--without', 'wind', out=out)
        launching.wait_for(lambda: (out / 'parameters.yaml').exists(), 60, 'parameters.yaml')
        cmd = [sys.executable, '-m', graph.WIND.module, '--ros-args', '-r', '__ns:=/quad',
               '--params-file', str(out / 'parameters.yaml')]
        copies = []
        for i in range(2):
            if i and stagger:      # the run (paced at real time) is under way by then
                time.sleep(stagger)
            copies.append(subprocess.Popen(cmd, env=launching.env(domain_id),
                                           stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                           text=True))
        children.procs.extend(copies)
        _, err = proc.communicate(timeout=150)
        results = [c.communicate(timeout=60) for c in copies]
    finally:
        children.close()
    assert proc.returncode == 0, err[-3000:]
    codes = sorted(c.returncode for c in copies)
    assert codes == [0, 2], (codes, [r[1][-1500:] for r in results])
    loser = next(r for c, r in zip(copies, results) if c.returncode == 2)
    lines = [ln for ln in loser[1].splitlines() if ln.startswith('wind: ')]
    assert len(lines) == 1 and 'a second copy of this node' in lines[0], loser[1][-1500:]
    winner = next(c for c in copies if c.returncode == 0)
    assert f'pid {winner.pid}' in lines[0], lines[0]
    rec = launch.load_record(out / 'record.npz')
    ref = loop.run(scenario.load([scenario.scenario_path('paper')],
                                 {'duration': 6.0 if stagger else 2.0}))
    for topic in ref.data:
        assert np.array_equal(rec.data[topic], ref.data[topic]), topic


def test_an_earlier_claim_of_a_copy_not_in_the_run_does_not_stop_the_run(tmp_path, domain_id):
    """The copy the run started with stays: once the paced run is under way, a claim of the
    wind node's name that is earlier than the running node's arrives (as from the earlier of
    two copies started together when DDS discovery let the graph find the later one first:
    CI once saw that run stall at step 90, the running copy gone).  The wind node, in the run,
    keeps it, and the run completes bit for bit as the no-ROS loop."""
    import os
    import time

    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import String

    from quad_bringup import launch, loop
    from quad_ros.qos import announcement_qos

    out = tmp_path / 'run'
    children = launching.Children()
    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain_id)
    node = rclpy.create_node('claimant', namespace=topics.NAMESPACE, context=ctx)
    now = [0.0]
    node.create_subscription(
        Clock, topics.CLOCK.name,
        lambda m: now.__setitem__(0, m.clock.sec + m.clock.nanosec * 1e-9), 10)
    claims = node.create_publisher(String, topics.NODE_CLAIMS.name, announcement_qos())
    wind = f'/{topics.NAMESPACE}/{graph.WIND.name}'
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    try:
        proc = children.launch('--duration', '4', '--timeout', '120', '--real-time-factor', '1',
                               '--domain-id', str(domain_id), out=out)
        deadline = time.monotonic() + 90.0
        while now[0] < 1.0 and proc.poll() is None and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.05)
        assert now[0] >= 1.0, f'the run did not get under way (clock {now[0]} s)'
        claims.publish(String(data=f'{wind} 1 {os.getpid()}'))   # older than any real start
        while proc.poll() is None and time.monotonic() < deadline + 60.0:
            ex.spin_once(timeout_sec=0.05)
        _, err = proc.communicate(timeout=60)
    finally:
        ex.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=ctx)
        children.close()
    assert proc.returncode == 0, err[-3000:]
    rec = launch.load_record(out / 'record.npz')
    ref = loop.run(scenario.load([scenario.scenario_path('paper')], {'duration': 4.0}))
    for topic in ref.data:
        assert np.array_equal(rec.data[topic], ref.data[topic]), topic


def test_a_timer_driven_replacement_is_told_to_run_free(tmp_path, domain_id):
    """``--without attitude_controller`` and a controller that publishes from its own timer
    on simulated time: it can never answer step 0 (the clock stands until it does), so
    within a few seconds the plant says so in one line and names ``--set sync=free``."""
    import sys
    import time

    out = tmp_path / 'run'
    children = launching.Children()
    log = tmp_path / 'launch.log'
    try:
        children.start(launching.launch_cmd('--in-process', '--no-record', '--duration', '2',
                                            '--domain-id', str(domain_id), '--without',
                                            'attitude_controller', '--out', str(out)),
                       log=log)
        launching.wait_for(lambda: (out / 'parameters.yaml').exists(), 60, 'parameters.yaml')
        children.start([sys.executable, str(ROOT / 'tests' / 'timer_attitude_node.py'),
                        '--ros-args', '-r', '__ns:=/quad'], domain=domain_id,
                       log=tmp_path / 'node.log')
        start = time.monotonic()
        launching.wait_for(lambda: 'sent nothing for step 0' in log.read_text(), 30,
                           'the timer-driven hint')
        took = time.monotonic() - start
    finally:
        children.close()
    lines = [ln for ln in log.read_text().splitlines() if 'sent nothing for step 0' in ln]
    assert len(lines) == 1 and '/quad/control' in lines[0] and 'sync=free' in lines[0], lines
    assert took < 15, took


def test_a_node_restarted_mid_run_is_refused_in_one_line(tmp_path, domain_id):
    """The wind node killed at about 1 s of a paced run and started again: the new one sees
    step k > 0 first, cannot take part in the lockstep from there, and exits 2 with one line
    saying so and naming sync=free, instead of waiting silently."""
    import subprocess
    import sys
    import time

    out = tmp_path / 'run'
    children = launching.Children()
    cmd = [sys.executable, '-m', graph.WIND.module, '--ros-args', '-r', '__ns:=/quad',
           '--params-file', str(out / 'parameters.yaml')]
    try:
        children.start(launching.launch_cmd(
            '--in-process', '--no-record', '--duration', '30', '--real-time-factor', '1',
            '--timeout', '60', '--domain-id', str(domain_id), '--without', 'wind', '--out',
            str(out)), out=out, log=tmp_path / 'launch.log')
        launching.wait_for(lambda: (out / 'parameters.yaml').exists(), 60, 'parameters.yaml')
        first = children.start(cmd, domain=domain_id, log=tmp_path / 'wind1.log')
        launching.wait_for(lambda: 'step 0' in (tmp_path / 'launch.log').read_text(), 60,
                           'the run to start')
        time.sleep(1.0)
        first.kill()
        first.wait(timeout=10)
        second = subprocess.run(cmd, env=launching.env(domain_id), capture_output=True,
                                text=True, timeout=60)
    finally:
        children.close()
    assert second.returncode == 2, second.stderr[-2000:]
    lines = [ln for ln in second.stderr.splitlines() if ln.startswith('wind: ')]
    assert len(lines) == 1 and 'joined a run already at step' in lines[0], second.stderr[-2000:]
    assert 'sync=free' in lines[0]
