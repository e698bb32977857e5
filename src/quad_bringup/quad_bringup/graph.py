"""The ROS 2 graph in one process: every node on one executor, plus a collector.

The collector subscribes to every step topic (lockstep QoS) and fills a ``RunRecord`` with
the same row functions the bag reader uses, so metrics come from the same code in every
mode; it also tells when the run is complete (every step topic has its last step).
"""
from __future__ import annotations

import time
from typing import Any, Callable, Sequence

from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray

from quad_common import cdr, topics
from quad_common.lockstep import lockstep_qos
from quad_common.records import RecordBuilder, RunRecord, stamp_seconds

def _odometry(buf: bytes) -> tuple[float, tuple]:
    (sec, ns), _, _, row = cdr.decode_odometry(buf)
    return sec + ns * 1e-9, row


def _wrench(buf: bytes) -> tuple[float, tuple]:
    (sec, ns), _, row = cdr.decode_wrench(buf)
    return sec + ns * 1e-9, row


def _array(buf: bytes) -> tuple[float, tuple]:
    _, data = cdr.decode_array(buf)
    return data[0], data[1:]


#: Message class (for the type support) and raw decoder -> (stamp, row) per topic type.
_TYPES = {'nav_msgs/msg/Odometry': (Odometry, _odometry),
          'geometry_msgs/msg/WrenchStamped': (WrenchStamped, _wrench),
          'std_msgs/msg/Float64MultiArray': (Float64MultiArray, _array)}


def node_factories() -> dict[str, Callable[..., Node]]:
    """Constructors of the five graph nodes by node name (imported lazily)."""
    from quad_control.attitude_node import AttitudeNode
    from quad_control.position_node import PositionNode
    from quad_control.reference_node import ReferenceNode
    from quad_sim.plant_node import PlantNode
    from quad_wind.wind_node import WindNode
    return {'plant': PlantNode, 'wind': WindNode, 'reference': ReferenceNode,
            'position_controller': PositionNode, 'attitude_controller': AttitudeNode}


class Collector(Node):
    """Collects every step topic into a record; ``complete`` once all reach ``last_step``."""

    def __init__(self, last_step: int, dt: float, **kwargs: Any) -> None:
        kwargs.setdefault('namespace', topics.NAMESPACE)
        super().__init__('collector', **kwargs)
        self.last_step_time = last_step * dt
        self.dt = dt
        self.builder = RecordBuilder()
        self.latest: dict[str, float] = {}
        self._done: set[str] = set()
        for topic in topics.STEP_TOPICS:
            msg_type, decode = _TYPES[topic.type]
            self.create_subscription(msg_type, topic.name, self._callback(topic.name, decode),
                                     lockstep_qos(), raw=True)

    def _callback(self, name: str, decode: Callable) -> Callable:
        add = self.builder.add
        end = self.last_step_time - 1e-9
        dt = self.dt

        def callback(buf: bytes) -> None:
            stamp, row = decode(buf)
            t = round(stamp / dt) * dt   # the step time as the cores see it: k dt
            add(name, t, row)
            self.latest[name] = t
            if t >= end:
                self._done.add(name)
        return callback

    @property
    def complete(self) -> bool:
        return len(self._done) == len(topics.STEP_TOPICS)

    @property
    def sim_time(self) -> float:
        return min(self.latest.values()) if len(self.latest) == len(topics.STEP_TOPICS) else 0.0

    def record(self, meta: dict | None = None) -> RunRecord:
        return self.builder.build(meta)


class ClockMonitor(Node):
    """Follows ``/clock`` only (one delivery per step): progress while a recorder records."""

    def __init__(self, **kwargs: Any) -> None:
        from rosgraph_msgs.msg import Clock
        kwargs.setdefault('namespace', topics.NAMESPACE)
        super().__init__('clock_monitor', **kwargs)
        self.sim_time = 0.0
        self.create_subscription(Clock, topics.CLOCK.name, self._on_clock, lockstep_qos())

    def _on_clock(self, msg: Any) -> None:
        self.sim_time = stamp_seconds(msg.clock)


def spin_until(executor: Any, done: Callable[[], bool], timeout: float,
               tick: Callable[[], None] | None = None) -> bool:
    """Spin ``executor`` until ``done()``; False on wall-clock ``timeout``."""
    deadline = time.monotonic() + timeout
    while not done():
        if time.monotonic() > deadline:
            return False
        executor.spin_once(timeout_sec=0.05)
        if tick is not None:
            tick()
    return True


def build_nodes(params_file: str, context: Any, names: Sequence[str] | None = None
                ) -> list[Node]:
    """The graph nodes of ``names`` (default all five), reading ``params_file``."""
    factories = node_factories()
    cli = ['--ros-args', '--params-file', str(params_file)]
    return [factories[n](context=context, cli_args=cli) for n in (names or factories)]
