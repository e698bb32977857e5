"""The reference node's mission decoding (no graph, no rclpy.init): Path, MultiDOFJointTrajectory
and PoseStamped to missions; malformed messages raise MissionError with the reason."""
from __future__ import annotations

import math

import pytest
from builtin_interfaces.msg import Duration
from geometry_msgs.msg import PoseStamped, Transform, Twist
from nav_msgs.msg import Path
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

from quad_control import missions as M
from quad_control.reference_node import decode_goal, decode_path, decode_trajectory


def pose(x, y, z, yaw, sec=0, frame='world'):
    msg = PoseStamped()
    msg.header.frame_id = frame
    msg.header.stamp.sec = sec
    msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = x, y, z
    msg.pose.orientation.z, msg.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return msg


def test_goal_and_path_decode_positions_yaw_and_stamps():
    goal = decode_goal(pose(1.0, 2.0, 3.0, 0.7))
    assert goal.point[:3] == (1.0, 2.0, 3.0) and goal.point[3] == pytest.approx(0.7)
    path = Path()
    path.poses = [pose(0, 0, 1, 0), pose(1, 0, 1, 0)]
    assert decode_path(path).times is None                 # all stamps zero: speed-limited
    path.poses = [pose(0, 0, 1, 0, sec=5), pose(1, 0, 1, 0, sec=7)]
    assert decode_path(path).times == (5.0, 7.0)


def test_trajectory_decodes_every_point_relative_to_its_stamp():
    msg = MultiDOFJointTrajectory()
    tr = Transform()
    tr.translation.x, tr.rotation.w = 1.5, 1.0
    v = Twist()
    v.linear.y, v.angular.z = 0.2, 0.1
    msg.points = [MultiDOFJointTrajectoryPoint(transforms=[tr], velocities=[v],
                                               time_from_start=Duration(sec=1, nanosec=5 * 10**8))]
    mission = decode_trajectory(msg)
    assert mission.base is None
    (pt,) = mission.points
    assert pt.time == 1.5 and pt.p == (1.5, 0.0, 0.0, 0.0)
    assert pt.v == (0.0, 0.2, 0.0, 0.1) and pt.a == M.ZERO4
    msg.header.stamp.sec = 3
    assert decode_trajectory(msg).base == 3.0


@pytest.mark.parametrize('make, why', [
    (lambda: pose(0, 0, 1, 0, frame='map'), "frame 'map'"),
    (lambda: _scaled(pose(0, 0, 1, 0), 2.0), 'not a unit quaternion'),
    (lambda: pose(math.inf, 0, 1, 0), 'finite'),
])
def test_malformed_goals_are_refused_with_the_reason(make, why):
    with pytest.raises(M.MissionError, match=why):
        mission = decode_goal(make())
        M.validate(mission)


def test_malformed_paths_and_trajectories_are_refused():
    path = Path()
    with pytest.raises(M.MissionError, match='without poses'):
        decode_path(path)
    path.poses = [pose(0, 0, 1, 0, sec=5), pose(1, 0, 1, 0)]
    with pytest.raises(M.MissionError, match='some stamps zero'):
        decode_path(path)
    path.poses = [pose(0, 0, 1, 0, sec=7), pose(1, 0, 1, 0, sec=5)]
    with pytest.raises(M.MissionError, match='increase'):
        M.validate(decode_path(path))
    msg = MultiDOFJointTrajectory()
    msg.points = [MultiDOFJointTrajectoryPoint()]
    with pytest.raises(M.MissionError, match='without a transform'):
        decode_trajectory(msg)


def _scaled(msg, k):
    q = msg.pose.orientation
    q.x, q.y, q.z, q.w = q.x * k, q.y * k, q.z * k, q.w * k
    return msg
