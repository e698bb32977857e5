"""The reference generator node: the lockstep node of ``graph.REFERENCE`` (inputs, outputs and
core from the node table), which also takes missions from any publisher.

Missions (``topics.MISSIONS``, docs/missions.md): ``nav_msgs/Path`` on ``mission/path``,
``trajectory_msgs/MultiDOFJointTrajectory`` on ``mission/trajectory`` and
``geometry_msgs/PoseStamped`` on ``mission/goal``, subscribed best effort (depth 10,
volatile), which matches reliable and best-effort publishers alike.  Each message is decoded
and checked here (finite, sane, frame ``world`` or empty, unit quaternions, increasing
times); a malformed one is rejected, counted and logged with its topic.  A good one goes to
the core, which applies it at the next step it computes (``ReferenceCore.submit``).
"""
from __future__ import annotations

import math
import sys
from typing import Any, Callable, cast

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from quad_common import graph, topics
from quad_ros.lockstep import LockstepNode, message_class
from quad_ros.node_main import run_node

from . import missions
from .reference_core import ReferenceCore

#: Frames a mission may be given in (no TF here: the world frame, or unnamed).
FRAMES = ('', topics.WORLD_FRAME)
#: How far a quaternion's norm may be from 1 (the graph's own inputs: the same test).
QUATERNION_TOLERANCE = 1e-2


def mission_qos() -> QoSProfile:
    """Best effort, volatile, depth 10: matches reliable and best-effort publishers."""
    return QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST,
                      reliability=ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.VOLATILE)


def _stamp(stamp: Any) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def _duration(d: Any) -> float:
    return d.sec + d.nanosec * 1e-9


def _frame(frame_id: str, what: str) -> None:
    if frame_id not in FRAMES:
        raise missions.MissionError(f'{what} in frame {frame_id!r}: only {topics.WORLD_FRAME!r} '
                                    'or empty')


def yaw_of(q: Any, what: str) -> float:
    """Yaw (ZYX) of a geometry_msgs Quaternion; MissionError unless finite and unit."""
    x, y, z, w = q.x, q.y, q.z, q.w
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if not math.isfinite(n) or abs(n - 1.0) > QUATERNION_TOLERANCE:
        raise missions.MissionError(f'{what}: quaternion norm {n!r}, not a unit quaternion')
    x, y, z, w = x / n, y / n, z / n, w / n
    return math.atan2(2.0 * (x * y + w * z), 1.0 - 2.0 * (y * y + z * z))


def _point(position: Any, orientation: Any, what: str) -> missions.Vec4:
    return (position.x, position.y, position.z, yaw_of(orientation, what))


def decode_goal(msg: Any) -> missions.GoalMission:
    """geometry_msgs/PoseStamped -> a goal (its stamp is not used: a goal starts at once)."""
    _frame(msg.header.frame_id, 'goal')
    return missions.GoalMission(_point(msg.pose.position, msg.pose.orientation, 'goal'))


def decode_path(msg: Any) -> missions.WaypointMission:
    """nav_msgs/Path -> waypoints: each pose's stamp is its absolute time on the simulated
    clock; if every stamp is zero, the speed limits time them."""
    _frame(msg.header.frame_id, 'path')
    if not msg.poses:
        raise missions.MissionError('path without poses')
    points, times = [], []
    for i, ps in enumerate(msg.poses):
        _frame(ps.header.frame_id, f'pose {i}')
        points.append(_point(ps.pose.position, ps.pose.orientation, f'pose {i}'))
        times.append(_stamp(ps.header.stamp))
    if all(t == 0.0 for t in times):
        return missions.WaypointMission(tuple(points))
    if any(t == 0.0 for t in times):
        raise missions.MissionError('path with some stamps zero and some not: stamp every '
                                    'pose (absolute times) or none (timed by the speed limits)')
    return missions.WaypointMission(tuple(points), tuple(times))


def _vec(twists: Any, what: str) -> missions.Vec4:
    """(x, y, z, yaw) rate of the first Twist of ``twists`` (zeros if there is none)."""
    if not twists:
        return missions.ZERO4
    t = twists[0]
    return (t.linear.x, t.linear.y, t.linear.z, t.angular.z)


def decode_trajectory(msg: Any) -> missions.TrajectoryMission:
    """trajectory_msgs/MultiDOFJointTrajectory -> points: transforms[0] (translation, yaw of
    the rotation), velocities[0] and accelerations[0] (linear, angular z for yaw) at
    time_from_start after the header stamp (after the step it is applied at if zero)."""
    _frame(msg.header.frame_id, 'trajectory')
    if not msg.points:
        raise missions.MissionError('trajectory without points')
    points = []
    for i, pt in enumerate(msg.points):
        if not pt.transforms:
            raise missions.MissionError(f'point {i} without a transform')
        tr = pt.transforms[0]
        p = _point(tr.translation, tr.rotation, f'point {i}')
        points.append(missions.TrajectoryPoint(_duration(pt.time_from_start), p,
                                               _vec(pt.velocities, 'velocity'),
                                               _vec(pt.accelerations, 'acceleration')))
    base = _stamp(msg.header.stamp)
    return missions.TrajectoryMission(tuple(points), None if base == 0.0 else base)


DECODERS: dict[str, Callable[[Any], missions.Mission]] = {
    topics.MISSION_PATH.key: decode_path,
    topics.MISSION_TRAJECTORY.key: decode_trajectory,
    topics.MISSION_GOAL.key: decode_goal,
}


class ReferenceNode(LockstepNode):
    """See ``graph.REFERENCE``; plus the mission subscriptions (``topics.MISSIONS``)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(graph.REFERENCE, **kwargs)
        #: the core, with its mission queue (the node table's ``ReferenceCore``)
        self.reference = cast(ReferenceCore, self.core)
        #: missions taken and rejected, by topic key
        self.missions_received: dict[str, int] = {}
        self.missions_rejected: dict[str, int] = {}
        qos = mission_qos()
        self._mission_subs = [
            self.create_subscription(message_class(t.type), t.name, self._on_mission(t), qos)
            for t in topics.MISSIONS]

    def _on_mission(self, topic: topics.Topic) -> Callable[[Any], None]:
        decode = DECODERS[topic.key]

        def callback(msg: Any) -> None:
            name = self.resolve_topic_name(topic.name)
            try:
                mission = decode(msg)
                self.reference.submit(mission)
            except (missions.MissionError, ValueError, TypeError, AttributeError,
                    OverflowError) as exc:
                self.missions_rejected[topic.key] = self.missions_rejected.get(topic.key, 0) + 1
                self.reject(topic, 'malformed', str(exc))
                return
            self.missions_received[topic.key] = self.missions_received.get(topic.key, 0) + 1
            self.get_logger().info(f'mission on {name} ({type(mission).__name__}), applied at '
                                   f'step {self.expected_step}')
        return callback

    def after_step(self, k: int) -> None:
        """Log the missions the core could not plan at step ``k`` (validated ones rarely)."""
        refused = self.reference.refused
        while refused and refused[-1][0] == k:
            step, why = refused.pop()
            self.get_logger().error(f'mission refused at step {step}: {why}')


def main(args: list[str] | None = None) -> int:
    """Run the node alone (``ros2 run quad_control reference``)."""
    return run_node(ReferenceNode, 'reference', args)


if __name__ == '__main__':
    sys.exit(main())
