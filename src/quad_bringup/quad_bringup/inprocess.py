"""The ROS 2 graph in one process: every node of the node table on one executor.

``build_nodes`` constructs the lockstep nodes from ``quad_common.graph`` (their classes and
parameters file); the ``Collector`` subscribes to every step topic and keeps the run's own
step sequence of each (``quad_common.steps``) in a ``RecordBuilder``, with the same codecs the
nodes use, so metrics come from the same values in every mode.  Without a recorder it takes
the recorder's part in the start-up and the back-pressure: it says ``recorder`` on
``graph_ready`` once it has matched the lockstep's topics and acknowledges its progress on
``record_progress``.  The ``ClockMonitor`` follows /clock for progress.
"""
from __future__ import annotations

from typing import Any, Callable, Sequence

from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from quad_common import graph, topics
from quad_common.layouts import MessageError
from quad_common.records import RecordBuilder, RunRecord
from quad_common.steps import Completeness, StepSequence, completeness, waited
from quad_ros import codecs
from quad_ros.lockstep import message_class
from quad_ros.node_main import RunState
from quad_ros.sinks import AcknowledgingSink, LateSubscriptions


class Collector(RunState, AcknowledgingSink):
    """Collects every step topic into a record; ``complete`` once all reach ``last_step``.

    An optional topic (``graph.optional_topics``, e.g. the observers' states, which a user's
    replacement controller need not publish) holds the acknowledgement once it has delivered
    a step, and the end while it has a publisher; one never published is absent
    (``steps.completeness``), not a gap."""

    def __init__(self, last_step: int, dt: float, **kwargs: Any) -> None:
        kwargs.setdefault('namespace', topics.NAMESPACE)
        super().__init__(graph.COLLECTOR_NAME, **kwargs)
        self.last_step = last_step
        self.dt = dt
        # stamps k dt, counted rather than stored while a topic's steps are 0, 1, 2, ...
        self.builder = RecordBuilder(step=dt)
        wanted = topics.STEP_TOPICS
        self.sequences = {t.key: StepSequence(last_step=last_step) for t in wanted}
        self._optional = {t.key for t in graph.optional_topics()}
        self._names = {t.key: t.name for t in wanted}
        self._subs = LateSubscriptions(
            self, {t.name: (message_class(t.type), self._callback(t)) for t in wanted})
        self._required = [t.name for t in wanted if t in graph.required_topics()]
        self.start_acknowledging()
        self._ready_timer = self.create_timer(0.02, self._check_ready,
                                              clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _check_ready(self) -> None:
        if all(self._subs.publisher_count(name) >= 1 for name in self._required):
            self.announce_ready(graph.RECORDER.name)
            self.destroy_timer(self._ready_timer)

    def _advanced(self) -> None:
        # as the recorder: a step never sent (a gap) does not hold the plant back
        self.acknowledge(min(s.newest for s in waited(self.sequences, self._optional)),
                         self.last_step)

    def _callback(self, topic: topics.Topic) -> Callable[[bytes], None]:
        add = self.builder.step_appender(topic.key)
        decode = codecs.sink_decoder(topic, self.dt)
        seq = self.sequences[topic.key]

        def callback(buf: bytes) -> None:
            try:
                k, value = decode(buf)
            except (MessageError, ValueError, OverflowError):
                seq.reject('malformed')
                return
            if seq.offer(k, buf, value):
                add(k, value)
            self._advanced()
        return callback

    def _live(self, key: str) -> bool:
        return self._subs.publisher_count(self._names[key]) > 0

    def waited(self) -> list[StepSequence]:
        """The sequences the run's end waits for (``steps.waited``)."""
        return waited(self.sequences, self._optional, self._live)

    def steps_done(self) -> int:
        """Steps every topic has delivered in sequence (the slowest topic's next step)."""
        return min(s.next for s in self.waited())

    @property
    def complete(self) -> bool:
        """Every topic has delivered the last step (in sequence, or after a gap that
        ``report`` names)."""
        return all(s.newest >= self.last_step for s in self.waited())

    @property
    def sim_time(self) -> float:
        return max(self.steps_done() - 1, 0) * self.dt

    def report(self, last_step: int | None = None) -> Completeness:
        return completeness(self.sequences, self.last_step if last_step is None else last_step,
                            self._optional)

    def record(self, meta: dict | None = None) -> RunRecord:
        """The record (call once, at the end: messages held after a gap join it here)."""
        for key, seq in self.sequences.items():
            add = self.builder.step_appender(key)
            for k, value in seq.finish():
                add(k, value)
        return self.builder.build(meta)


class ClockMonitor(RunState, Node):
    """Follows ``/clock`` for progress: ``next`` is one past the newest step seen (steps
    beyond the run's last are ignored).

    It subscribes as a sink (``quad_ros.sinks``: transient local from the plant), so a monitor
    that matches the plant late (a loaded machine, slow discovery) still gets the plant's
    history; it does not take part in the start-up gate.
    """

    def __init__(self, dt: float, last_step: int, **kwargs: Any) -> None:
        from rosgraph_msgs.msg import Clock
        kwargs.setdefault('namespace', topics.NAMESPACE)
        super().__init__(graph.CLOCK_MONITOR_NAME, **kwargs)
        self.dt = dt
        self.last_step = last_step
        self.next = 0
        decode = codecs.topic_decoder(topics.CLOCK, dt)

        def on_clock(buf: bytes) -> None:
            try:
                k, _ = decode(buf)
            except (MessageError, ValueError, OverflowError):
                return
            if self.next <= k <= self.last_step:
                self.next = k + 1
        self._subs = LateSubscriptions(self, {topics.CLOCK.name: (Clock, on_clock)})

    @property
    def sim_time(self) -> float:
        return max(self.next - 1, 0) * self.dt


def build_nodes(params_file: str, context: Any, names: Sequence[str] | None = None,
                extra_args: Sequence[str] = ()) -> list[Node]:
    """The lockstep nodes of ``names`` (default all), in node-table order, reading
    ``params_file`` (and ``extra_args``, e.g. ``-p start_after:=...``)."""
    cli = ['--ros-args', '--params-file', str(params_file), *extra_args]
    chosen = graph.GRAPH_NODES if names is None else tuple(names)
    return [graph.import_object(spec.node_class)(context=context, cli_args=cli)
            for spec in graph.LOCKSTEP_NODES if spec.name in chosen]
