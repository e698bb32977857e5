"""The lockstep pattern every node of the graph follows (rclpy).

A node acts on step ``k`` once it holds every one of its inputs stamped with step ``k``,
matched by stamp, never by arrival order.  In the lockstep nothing can legitimately arrive
for another step (step k + 1 of any topic needs this node's output for step k), so an input
stamped in the past or the future, a duplicate, or one that fails validation is rejected and
logged (throttled) with its topic, and nothing derived from it is published.  A steady-clock
watchdog logs which topics the node still waits for, and keeps logging, if no step completes
within ``input_timeout`` seconds of wall time.
"""
from __future__ import annotations

import time
from typing import Any, Callable, Sequence

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from .layouts import MessageError
from .topics import LOCKSTEP_DEPTH, NAMESPACE, Topic


def lockstep_qos() -> QoSProfile:
    """Reliable, deep, transient-local: late joiners still get step 0, nothing is dropped."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=LOCKSTEP_DEPTH,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


def ready_qos() -> QoSProfile:
    """Reliable, transient-local, depth 1: a one-off announcement late joiners still get."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


class LockstepNode(Node):
    """Base class: collects stamped inputs per step and calls ``on_step(k, inputs)``."""

    def __init__(self, name: str, inputs: Sequence[str], input_timeout: float = 2.0,
                 **kwargs: Any) -> None:
        kwargs.setdefault('namespace', NAMESPACE)
        super().__init__(name, **kwargs)
        self.expected_step = 0
        self._input_names = tuple(inputs)
        self._inbox: dict[str, Any] = {}
        self._input_timeout = input_timeout
        self._last_progress = time.monotonic()
        self._last_wait_log = 0.0
        self.rejected = 0
        self.finished = False
        #: set while the node waits for something other than its step inputs (logged)
        self.waiting_for: str | None = None
        self._watchdog = None

    def start_watchdog(self, input_timeout: float) -> None:
        """Log missing inputs after ``input_timeout`` s of wall time without a step."""
        self._input_timeout = input_timeout
        self._watchdog = self.create_timer(min(0.5, input_timeout / 2.0), self._check_waiting,
                                           clock=Clock(clock_type=ClockType.STEADY_TIME))

    def subscribe(self, topic: Topic, msg_type: type, parse: Callable[[Any], tuple],
                  input_name: str | None = None, raw: bool = True) -> None:
        """Subscribe with the lockstep QoS; ``parse(msg) -> (step, value)`` may raise.

        With ``raw`` (the default) ``parse`` receives the serialized bytes (see ``cdr``).
        """
        name = input_name or topic.name

        def callback(msg: Any) -> None:
            try:
                k, value = parse(msg)
            except (MessageError, ValueError, TypeError, AttributeError, OverflowError) as exc:
                self.reject(topic, str(exc))
                return
            self.offer(topic, name, k, value)

        self.create_subscription(msg_type, topic.name, callback, lockstep_qos(), raw=raw)

    def reject(self, topic: Topic, reason: str) -> None:
        self.rejected += 1
        self.get_logger().error(
            f'rejected message on {self.resolve_topic_name(topic.name)}: {reason}',
            throttle_duration_sec=1.0)

    def offer(self, topic: Topic, name: str, k: int, value: Any) -> None:
        """Hold ``value`` for step ``k``; act when every input of the expected step is in."""
        if self.finished:
            self.reject(topic, f'step {k} arrived after the run ended')
            return
        if k != self.expected_step:
            when = 'past' if k < self.expected_step else 'future'
            self.reject(topic, f'stamp of step {k} is from the {when} (expected step '
                        f'{self.expected_step})')
            return
        if name in self._inbox:
            self.reject(topic, f'duplicate message for step {k}')
            return
        self._inbox[name] = value
        if len(self._inbox) == len(self._input_names):
            inputs, self._inbox = self._inbox, {}
            self.on_step(k, inputs)
            self.expected_step = k + 1
            self._last_progress = time.monotonic()

    def on_step(self, k: int, inputs: dict[str, Any]) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def missing_inputs(self) -> list[str]:
        return [n for n in self._input_names if n not in self._inbox]

    def _check_waiting(self) -> None:
        now = time.monotonic()
        if self.finished or now - self._last_progress < self._input_timeout:
            return
        if now - self._last_wait_log < self._input_timeout:
            return
        self._last_wait_log = now
        names = [self.waiting_for] if self.waiting_for else self.missing_inputs()
        missing = ', '.join(self.resolve_topic_name(n) for n in names)
        self.get_logger().warn(f'waiting for {missing} at step {self.expected_step} '
                               f'({now - self._last_progress:.1f} s without progress)')
