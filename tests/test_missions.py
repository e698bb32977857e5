"""Missions flown end to end (issue 22 item 6): a waypoint mission from a params file in the
no-ROS loop (and bit for bit in both graph modes), and goal, path and trajectory messages sent
mid-run by a plain rclpy publisher (best effort) to a running in-process graph.

Tracking bounds, and why they are loose for the paper's ESO-MPC: its position law is an
integral error-model MPC (eq 19-24) whose horizontal loop answers a change of reference
acceleration with a slow, lightly damped overshoot (period about 4 s).  On the preset mission
(0.5 m/s, 0.25 m/s^2, paper wind) it measures 0.115 m RMSE and 0.232 m max; the INDI preset
flies the same reference at 0.009 m RMSE, which shows the reference itself (position,
velocity and acceleration consistent) is flyable.  The bounds are the measured values plus
about 30 %, for other turbulence realisations.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from launching import assert_same_record
from launching import launch_into as run_launch

from quad_bringup import launch, loop, scenario
from quad_common.steps import step_count

ROOT = Path(__file__).resolve().parents[1]
PRESET = Path(scenario.CONFIG_DIR) / 'presets' / 'mission_waypoints.yaml'
INDI = Path(scenario.CONFIG_DIR) / 'presets' / 'controller_indi.yaml'


def _load(*extra: Path, **over):
    return scenario.load([scenario.scenario_path('paper'), PRESET, *extra], over)


def _errors(rec) -> np.ndarray:
    truth = rec.data['ground_truth'][:, 0:3]
    return np.linalg.norm(truth - rec.data['reference'][:, 0:3], axis=1)


def _rmse(err: np.ndarray) -> float:
    return math.sqrt(float(np.mean(err ** 2)))


def test_the_preset_mission_is_flown_within_its_limits_by_the_eso_mpc_and_by_indi():
    params = _load()
    ref_params = params['reference']
    rec = loop.run(params)
    assert rec.meta['run']['failure'] is None
    ref = rec.data['reference']
    speed = np.linalg.norm(ref[:, 3:6], axis=1)
    accel = np.linalg.norm(ref[:, 6:9], axis=1)
    # rest-to-rest minimum-jerk legs: the limits hold exactly (1e-9 for rounding)
    assert speed.max() <= ref_params['max_speed'] * (1 + 1e-9)
    assert accel.max() <= ref_params['max_acceleration'] * (1 + 1e-9)
    assert np.abs(ref[:, 10]).max() <= ref_params['max_yaw_rate'] * (1 + 1e-9)
    wp = np.reshape(ref_params['waypoints'], (-1, 4))
    assert np.array_equal(ref[0, 0:3], wp[0, 0:3]) and np.array_equal(ref[-1, 0:3], wp[-1, 0:3])
    err = _errors(rec)
    print(f'ESO-MPC: RMSE {_rmse(err):.4f} m, max {err.max():.4f} m, final {err[-1]:.4f} m')
    assert _rmse(err) < 0.15 and err.max() < 0.30 and err[-1] < 0.10
    rec_indi = loop.run(_load(INDI))
    err = _errors(rec_indi)
    print(f'INDI: RMSE {_rmse(err):.4f} m, max {err.max():.4f} m')
    assert rec_indi.meta['run']['failure'] is None
    assert _rmse(err) < 0.015 and err.max() < 0.05


def test_timed_waypoints_from_parameters_pass_at_their_times():
    wp = [0.5, 0.0, 0.5, 0.0, 0.5, 0.0, 1.5, 0.0, 1.0, 0.5, 1.5, 0.5, 0.5, 0.0, 1.0, 0.0]
    times = [1.0, 5.0, 9.0, 14.0]
    params = _load(duration=16.0, waypoints=wp, waypoint_timing='times', waypoint_times=times)
    rec = loop.run(params)
    assert rec.meta['run']['failure'] is None
    ref, t = rec.data['reference'], rec.stamps['reference']
    for i, ti in enumerate(times):
        k = int(round(ti / 0.01))
        assert t[k] == pytest.approx(ti)
        assert np.allclose(ref[k, [0, 1, 2, 9]], wp[4 * i:4 * i + 4], atol=1e-9)
    assert _rmse(_errors(rec)) < 0.15


@pytest.mark.ros
@pytest.mark.slow
def test_a_mission_from_a_params_file_is_bit_identical_in_the_three_modes(tmp_path, domain_id):
    """8 s of the preset mission (two legs) through the in-process and the multi-process
    graph: the records equal the no-ROS loop's bit for bit."""
    ref = loop.run(_load(duration=8.0))
    for mode in (['--in-process'], []):
        out = tmp_path / ('inproc' if mode else 'procs')
        res = run_launch([*mode, '--params', str(PRESET), '--duration', '8',
                          '--domain-id', str(domain_id)], out, domain_id)
        assert res.returncode == 0, res.stderr
        assert_same_record(launch.load_record(out / 'record.npz'), ref, mode[0] if mode else
                           'processes')


# --- missions over ROS --------------------------------------------------------------------
GOAL = (1.5, 0.5, 1.5, 0.6)
PATH = ((1.5, 1.5, 1.5, 0.0), (0.5, 1.0, 1.0, -0.4))
#: trajectory points (time from start, x, y, z, yaw, vx, vy, vz, yaw rate)
TRAJECTORY = ((2.0, 0.6, 0.8, 1.0, -0.4, 0.15, -0.15, 0.0, 0.0),
              (4.0, 0.9, 0.5, 1.0, -0.4, 0.15, -0.15, 0.0, 0.0))
#: the preset's limits (gentle: the ESO-MPC's slow horizontal mode, see the module docstring)
LIMITS = dict(max_speed=0.5, max_acceleration=0.25, max_yaw_rate=0.5)


def _quaternion(yaw: float):
    from geometry_msgs.msg import Quaternion
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))


def _pose(x, y, z, yaw, frame='world'):
    from geometry_msgs.msg import PoseStamped
    msg = PoseStamped()
    msg.header.frame_id = frame
    msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = x, y, z
    msg.pose.orientation = _quaternion(yaw)
    return msg


def _path(points):
    from nav_msgs.msg import Path as PathMsg
    msg = PathMsg()
    msg.header.frame_id = 'world'
    msg.poses = [_pose(*p) for p in points]       # stamps zero: timed by the speed limits
    return msg


def _trajectory(points):
    from builtin_interfaces.msg import Duration
    from geometry_msgs.msg import Transform, Twist
    from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint
    msg = MultiDOFJointTrajectory()
    msg.header.frame_id = 'world'                 # stamp zero: relative to the step applied
    for t, x, y, z, yaw, vx, vy, vz, wz in points:
        tr = Transform()
        tr.translation.x, tr.translation.y, tr.translation.z = x, y, z
        tr.rotation = _quaternion(yaw)
        v = Twist()
        v.linear.x, v.linear.y, v.linear.z, v.angular.z = vx, vy, vz, wz
        msg.points.append(MultiDOFJointTrajectoryPoint(
            transforms=[tr], velocities=[v], accelerations=[Twist()],
            time_from_start=Duration(sec=int(t), nanosec=int(round((t % 1) * 1e9)))))
    return msg


@pytest.mark.ros
@pytest.mark.slow
def test_goal_path_and_trajectory_sent_mid_run_are_flown_continuously(tmp_path, domain_id):
    """A plain rclpy node publishes, best effort, a goal at 2 s, a malformed goal and a path in
    another frame at 8.5 s (both rejected, the run goes on), a path at 9 s and, reliable, a
    trajectory at 20 s.  From the collected reference: each mission is applied at the next
    step, the goal and the path's end are reached exactly, the reference never jumps
    (|dp| <= v_max dt, |dv| <= a_max dt, |dyaw| <= yaw_rate_max dt per step, and
    |da| <= 0.02 m/s^2 per step, a jerk of 2 m/s^3: these legs' minimum-jerk peak is about
    0.45 m/s^3, a jump would be of the order of a_max), and the vehicle tracks it (RMSE
    < 0.15 m, max < 0.35 m: the ESO-MPC's slow horizontal mode, see the module docstring;
    measured 0.095 / 0.254 m)."""
    import rclpy
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path as PathMsg
    from rclpy.context import Context
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from trajectory_msgs.msg import MultiDOFJointTrajectory

    from quad_bringup import inprocess
    from quad_ros.node_main import make_executor, spin_until

    over = dict(duration=32.0, waypoints=[0.5, 0.0, 0.5, 0.0], **LIMITS)
    params = _load(**over)
    params['plant']['wait_for_recorder'] = True
    params_file = tmp_path / 'parameters.yaml'
    scenario.to_params_file(params, params_file, 'quad')
    dt = params['plant']['time_step']
    last = step_count(params['plant']['duration'], dt)
    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain_id)
    nodes = inprocess.build_nodes(str(params_file), ctx)
    collector = inprocess.Collector(last, dt, context=ctx)
    sender = rclpy.create_node('mission_sender', namespace='quad', context=ctx)
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
    pub_goal = sender.create_publisher(PoseStamped, 'mission/goal', qos)
    pub_path = sender.create_publisher(PathMsg, 'mission/path', qos)
    pub_traj = sender.create_publisher(MultiDOFJointTrajectory, 'mission/trajectory', 10)
    ex = make_executor(context=ctx)
    for n in (*nodes, collector, sender):
        ex.add_node(n)
    plant = nodes[0]
    reference = next(n for n in nodes if n.get_name() == 'reference')
    sent = {}
    try:
        assert spin_until(ex, lambda: pub_goal.get_subscription_count() > 0
                          and pub_path.get_subscription_count() > 0
                          and pub_traj.get_subscription_count() > 0, 30.0)
        for step, what in ((200, 'goal'), (850, 'bad'), (900, 'path'), (2000, 'trajectory')):
            assert spin_until(ex, lambda: plant.expected_step >= step
                              or plant.failure is not None, 120.0)
            sent[what] = plant.expected_step
            if what == 'goal':
                pub_goal.publish(_pose(*GOAL))
            elif what == 'bad':
                pub_goal.publish(_pose(math.nan, 0.0, 1.0, 0.0))
                pub_path.publish(_bad_frame_path())
            elif what == 'path':
                pub_path.publish(_path(PATH))
            else:
                pub_traj.publish(_trajectory(TRAJECTORY))
        assert spin_until(ex, lambda: collector.complete or plant.failure is not None, 180.0)
    finally:
        ex.shutdown()
        for n in (*nodes, collector, sender):
            n.destroy_node()
        rclpy.shutdown(context=ctx)
    assert plant.failure is None, plant.failure
    core = reference.core
    applied = [(k, type(m).__name__) for k, m in core.applied]
    print('sent at', sent, 'applied', applied, 'rejected', reference.missions_rejected)
    assert [name for _, name in applied] == ['GoalMission', 'WaypointMission',
                                             'TrajectoryMission']
    assert reference.missions_rejected == {'mission_goal': 1, 'mission_path': 1}
    assert not core.refused
    (k_goal, _), (k_path, _), (k_traj, _) = core.applied
    for k, what in zip((k_goal, k_path, k_traj), ('goal', 'path', 'trajectory')):
        assert sent[what] <= k < sent[what] + 50, (what, k)   # within 0.5 s of simulated time
    rec = collector.record()
    ref = rec.data['reference']
    assert np.allclose(ref[k_path - 1, [0, 1, 2, 9]], GOAL, atol=1e-9)       # goal reached
    assert np.allclose(ref[k_traj - 1, [0, 1, 2, 9]], PATH[-1], atol=1e-9)   # path's end
    assert np.allclose(ref[-1, 3:9], 0.0)                                     # at rest again
    dp = np.linalg.norm(np.diff(ref[:, 0:3], axis=0), axis=1)
    dv = np.linalg.norm(np.diff(ref[:, 3:6], axis=0), axis=1)
    da = np.linalg.norm(np.diff(ref[:, 6:9], axis=0), axis=1)
    dyaw = np.abs(np.diff(ref[:, 9]))
    print(f'largest step change: |dp| {dp.max():.5f} m, |dv| {dv.max():.5f} m/s, '
          f'|da| {da.max():.5f} m/s^2, |dyaw| {dyaw.max():.5f} rad')
    assert dp.max() <= LIMITS['max_speed'] * dt * (1 + 1e-6)
    assert dv.max() <= LIMITS['max_acceleration'] * dt * (1 + 1e-6)
    assert da.max() <= 0.02
    assert dyaw.max() <= LIMITS['max_yaw_rate'] * dt * (1 + 1e-6)
    err = _errors(rec)
    print(f'tracking: RMSE {_rmse(err):.4f} m, max {err.max():.4f} m')
    assert _rmse(err) < 0.15 and err.max() < 0.35


def _bad_frame_path():
    msg = _path(PATH)
    msg.poses[0].header.frame_id = 'map'
    return msg
