"""A user's own node in the graph (issue 12): the example PD attitude controller of examples/,
plain rclpy with default QoS, flies the paper scenario in place of the attitude controller;
and a timer-driven controller flies the free-running plant (sync: free)."""
from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from quad_analysis.metrics import compute_metrics
from quad_bringup import inprocess, scenario
from quad_common import graph
from quad_ros.node_main import spin_until

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / 'examples' / 'pd_attitude_controller.py'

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


@pytest.mark.slow
def test_the_example_attitude_controller_flies_the_paper_scenario(tmp_path, domain_id):
    """The graph without its attitude controller, the example in a process of its own: the
    run reaches its last step, every topic of the lockstep holds steps 0..N once, and the
    PD loop tracks the helix (RMSE over [5, 40] s below 0.2 m; the paper's FL + ESO-MPC gets
    0.031 m, a plain PD without the observers has no wind compensation in attitude)."""
    names = [n for n in graph.GRAPH_NODES if n != 'attitude_controller']
    params, ctx, nodes, ex = _graph(tmp_path, domain_id, names, {},
                                    'wind,reference,position_controller')
    dt = params['plant']['time_step']
    last = int(round(params['plant']['duration'] / dt))
    collector = inprocess.Collector(last, dt, without=['attitude_controller'], context=ctx)
    nodes.append(collector)
    ex.add_node(collector)
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id))
    proc = subprocess.Popen([sys.executable, str(EXAMPLE), '--ros-args', '-r', '__ns:=/quad'],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        plant = nodes[0]
        ok = spin_until(ex, lambda: collector.complete or plant.failure is not None,
                                  240.0)
    finally:
        proc.kill()
        out = proc.communicate(timeout=10)[0]
        _close(ctx, nodes, ex)
    assert ok, f'stalled at step {collector.steps_done()}\n{out[-2000:]}'
    assert plant.failure is None, plant.failure
    report = collector.report()
    assert report.complete, report.reason()
    metrics = compute_metrics(collector.record(), scenario.flat(params))
    assert metrics['steps'] == last
    assert metrics['rmse_3d_after_5s'] < 0.2, metrics['rmse_3d_after_5s']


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
    client_node = rclpy.create_node('tuner', context=ctx)
    nodes.append(client_node)
    ex.add_node(client_node)
    try:
        assert spin_until(ex, lambda: plant.expected_step >= 150, 60.0)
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
