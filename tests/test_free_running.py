"""``sync: free``: the controllers and the reference on timers of their own clock, the plant
on its own pace.  The whole graph at real-time factor 1 through the launcher, a plant that
publishes its odometry at 50 Hz or at 200 Hz, and the hold on stale odometry.  Such runs are
not deterministic, so the checks are bounds, each stated with its reason."""
from __future__ import annotations

import json

import pytest
from launching import launch_into

pytestmark = pytest.mark.ros

#: RMSE over [5, T] s of a free-running paper helix (m).  The lockstep run flies 0.031 m
#: over [5, 40] s; free running, the controllers act on the newest odometry, which may be one
#: step old, and a tick can be missed on a loaded machine, so the bound is 3x that: a
#: vehicle that held its start or lost the helix would be off by 0.5 m or more.
FREE_RMSE_BOUND = 0.1


def _metrics(out) -> dict:
    return json.loads((out / 'metrics.json').read_text())


@pytest.mark.slow
def test_the_whole_graph_free_running_at_real_time_flies_the_paper_helix(tmp_path, domain_id):
    """``--set sync=free --set real_time_factor=1`` as a user types it (one process, no bag):
    exit 0, every plant step, the metrics say sync: free and list the steps the timers did
    not publish, and the helix is tracked within FREE_RMSE_BOUND through the wind window."""
    out = tmp_path / 'free'
    res = launch_into(['--in-process', '--no-record', '--set', 'sync=free', '--set',
                       'real_time_factor=1', '--duration', '15'], out, domain_id, timeout=120)
    assert res.returncode == 0, res.stderr[-3000:]
    m = _metrics(out)
    assert m['sync'] == 'free' and m['steps'] == 1500 and not m.get('partial')
    assert isinstance(m['free_running_skipped'], dict)
    assert m['rmse_3d_after_5s'] < FREE_RMSE_BOUND, m['rmse_3d_after_5s']
    assert 0.5 < m['real_time_factor'] < 1.5, m['real_time_factor']


@pytest.mark.slow
@pytest.mark.parametrize('plant_dt, rate', [(0.02, 50), (0.005, 200)], ids=['50Hz', '200Hz'])
def test_odometry_at_50_and_200_hz_from_a_free_running_plant_both_fly(tmp_path, domain_id,
                                                                      plant_dt, rate):
    """The plant steps (and publishes its odometry) at ``rate`` while the controllers tick
    at 100 Hz on the simulated clock with the newest odometry: both fly the helix within the
    bound (at 50 Hz a controller sees each odometry twice; at 200 Hz it skips every other)."""
    params = tmp_path / 'plant_rate.yaml'
    params.write_text(f'/**:\n  ros__parameters:\n    sync: free\n    real_time_factor: 1.0\n'
                      f'    duration: 10.0\nplant:\n  ros__parameters:\n'
                      f'    time_step: {plant_dt}\n')
    out = tmp_path / f'rate{rate}'
    res = launch_into(['--in-process', '--no-record', '--params', str(params)], out,
                      domain_id, timeout=120)
    assert res.returncode == 0, res.stderr[-3000:]
    m = _metrics(out)
    assert m['sync'] == 'free'
    holds = [ln for ln in res.stderr.splitlines() if 'holding a safe command' in ln]
    assert m['rmse_3d_after_5s'] < FREE_RMSE_BOUND, (m['rmse_3d_after_5s'], holds[:5])


def test_stale_odometry_makes_a_free_running_controller_hold_a_safe_command(tmp_path,
                                                                            domain_id):
    """A free-running position controller fed an odometry stamped 1 s before its clock:
    the input is counted as stale and the node publishes level attitude and hover thrust
    (m g) instead of computing on it."""
    import rclpy
    from nav_msgs.msg import Odometry
    from rclpy.context import Context
    from rclpy.parameter import Parameter
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import Float64MultiArray

    from quad_control.position_node import PositionNode
    from quad_ros.node_main import make_executor, spin_until

    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain_id)
    got: list[list[float]] = []
    try:
        node = PositionNode(context=ctx, parameter_overrides=[
            Parameter('sync', value='free'), Parameter('use_sim_time', value=True),
            Parameter('max_input_age', value=0.1)])
        feeder = rclpy.create_node('feeder', namespace='quad', context=ctx)
        clock = feeder.create_publisher(Clock, '/clock', 10)
        odom = feeder.create_publisher(Odometry, 'odometry', 10)
        ref = feeder.create_publisher(Float64MultiArray, 'reference', 10)
        feeder.create_subscription(Float64MultiArray, 'attitude_setpoint',
                                   lambda msg: got.append(list(msg.data)), 10)
        feeder.create_subscription(Float64MultiArray, 'position_observer', lambda m: None, 10)
        ex = make_executor(context=ctx)
        ex.add_node(node)
        ex.add_node(feeder)
        assert spin_until(ex, lambda: node.ready, 20.0), node.waiting_for
        o = Odometry()
        o.header.stamp.sec, o.pose.pose.position.z, o.pose.pose.orientation.w = 1, 1.0, 1.0
        for k in range(200, 230):          # the node's clock runs 2.00 .. 2.29 s
            msg = Clock()
            msg.clock.sec, msg.clock.nanosec = divmod(k * 10_000_000, 1_000_000_000)
            clock.publish(msg)
            odom.publish(o)                # always stamped t = 1 s: 1 s old and older
            ref.publish(Float64MultiArray(data=[k * 0.01] + [0.0] * 11))
            spin_until(ex, lambda: False, 0.02)
        assert spin_until(ex, lambda: len(got) >= 5, 10.0), got
    finally:
        rclpy.shutdown(context=ctx)
    hover = node.params['mass'] * node.params['gravity']
    assert node.counts.get('stale_input', 0) >= 5, node.counts
    assert all(m[1:] == [0.0, 0.0, 0.0, hover] for m in got), got[:3]
