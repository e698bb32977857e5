"""Subscriptions of a sink (the recorder, the visualizer, the launcher's collector and clock
monitor): made once a topic's publishers are found, with the durability they offer.

Transient local when every publisher offers it: a sink may see a publisher before that
publisher sees the sink (discovery is asymmetric), and then gets what was published in
between from the publisher's history: ``LOCKSTEP_DEPTH`` steps, more than the ``MAX_LEAD``
the plant may run ahead of the recorder's acknowledgements.  Volatile otherwise:
a default-QoS publisher (a user's node written like ros2/examples) offers volatile, and a
transient-local subscription would not match it.  No publisher of our graph is volatile, so
the history is there whenever the graph's own nodes publish.
"""
from __future__ import annotations

from typing import Any, Callable, Iterable

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile

from .qos import ACK_EVERY, announcement_qos, subscription_qos

#: Seconds between two looks for the publishers of the topics not subscribed yet.
LOOK_PERIOD = 0.02


def sink_qos(publishers: Iterable[Any]) -> QoSProfile:
    """What a sink requests from these publishers (``TopicEndpointInfo`` of each)."""
    infos = list(publishers)
    qos = subscription_qos()
    if infos and all(i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
                     for i in infos):
        qos.durability = DurabilityPolicy.TRANSIENT_LOCAL
    return qos


class LateSubscriptions:
    """Subscribe each wanted topic of ``node`` (raw, ``sink_qos``) once it has a publisher.

    ``wanted`` maps a topic name (relative to the node's namespace or absolute) to its
    message class and raw callback.  ``on_subscribed(name)`` is called after each new
    subscription.
    """

    def __init__(self, node: Node, wanted: dict[str, tuple[type, Callable[[bytes], None]]],
                 on_subscribed: Callable[[str], None] | None = None) -> None:
        self.node = node
        self._wanted = {node.resolve_topic_name(n): v for n, v in wanted.items()}
        self._on_subscribed = on_subscribed
        self.subscriptions: dict[str, Any] = {}
        self._look()
        self._timer = None if self.complete else node.create_timer(
            LOOK_PERIOD, self._look, clock=Clock(clock_type=ClockType.STEADY_TIME))

    @property
    def complete(self) -> bool:
        return len(self.subscriptions) == len(self._wanted)

    def publisher_count(self, name: str) -> int:
        """Matched publishers of ``name`` (0 while it is not subscribed)."""
        sub = self.subscriptions.get(self.node.resolve_topic_name(name))
        return 0 if sub is None else sub.get_publisher_count()

    def _look(self) -> None:
        for name, (msg_class, callback) in self._wanted.items():
            if name in self.subscriptions:
                continue
            infos = self.node.get_publishers_info_by_topic(name)
            if not infos:
                continue
            self.subscriptions[name] = self.node.create_subscription(
                msg_class, name, callback, sink_qos(infos), raw=True)
            if self._on_subscribed is not None:
                self._on_subscribed(name)
        timer = getattr(self, '_timer', None)
        if self.complete and timer is not None:
            self.node.destroy_timer(timer)
            self._timer = None


class AcknowledgingSink(Node):
    """The sink that takes the recorder's part in the lockstep (the recorder, or without one the
    launcher's collector): it says its name on ``graph_ready`` once matched (the plant opens
    step 0 after that) and acknowledges on ``record_progress`` the step every topic it waits
    for has delivered, every ``ACK_EVERY`` steps and at the run's last step, so the plant never
    runs more than ``MAX_LEAD`` steps ahead of it.  Call :meth:`start_acknowledging` once."""

    ready: bool = False
    acknowledged: int = -1

    def start_acknowledging(self) -> None:
        """Create the announcement publishers and say -1 (nothing delivered yet)."""
        from std_msgs.msg import Int64, String

        from quad_common import topics
        self._int64 = Int64
        self._string = String
        self.ready = False
        self.acknowledged = -1
        self._ready_pub = self.create_publisher(String, topics.GRAPH_READY.name,
                                                announcement_qos())
        self._progress_pub = self.create_publisher(Int64, topics.RECORD_PROGRESS.name,
                                                   announcement_qos())
        self._progress_pub.publish(Int64(data=-1))

    def announce_ready(self, name: str) -> None:
        """Say ``name`` (the recorder's node name) on ``graph_ready``."""
        self.ready = True
        self._ready_pub.publish(self._string(data=name))

    def acknowledge(self, done: int, last: int | None) -> None:
        """Every waited topic has delivered up to step ``done`` (a step never sent, a gap,
        does not hold it back); ``last``: the run's last step, when known."""
        if done >= self.acknowledged + ACK_EVERY or (last is not None and done >= last
                                                      and done > self.acknowledged):
            self.acknowledged = done
            self._progress_pub.publish(self._int64(data=done))


class Rejections:
    """Logs what a sink's step sequences reject (``StepSequence.skipped``: stale, duplicate,
    conflict, out_of_range, malformed), as the lockstep nodes log their rejections: the first
    of each reason on each topic at once, then at most every ``THROTTLE`` s, with the count.

    Call :meth:`note` after an offer that returned False (the accepted path costs nothing).
    """

    THROTTLE = 5.0

    def __init__(self, node: Node) -> None:
        self.node = node
        self._seen: dict[str, dict[str, int]] = {}

    def note(self, name: str, sequence: Any) -> None:
        seen = self._seen.setdefault(name, {})
        for reason, n in sequence.skipped.items():
            if n == seen.get(reason, 0):
                continue
            seen[reason] = n
            line = f'rejected message on {name} as a step ({reason}, {n} so far)'
            if n == 1:   # rclpy wants one throttle per call site: two sites
                self.node.get_logger().warning(line)
            else:
                self.node.get_logger().warning(line, throttle_duration_sec=self.THROTTLE)


__all__ = ['AcknowledgingSink', 'LOOK_PERIOD', 'LateSubscriptions', 'Rejections', 'sink_qos']
