"""A guarded sim-time source: ``use_sim_time`` without letting a rogue /clock stop the node.

rclpy's own ``TimeSource`` (every node has one) subscribes /clock when ``use_sim_time`` is
true and hands each message to ``Time.from_msg``: one /clock with ``sec = -1`` from any
process on the domain raises "Seconds value must not be negative" inside the executor and
the node dies.  ``guard_sim_time(node, dt, last_step)`` takes the node's time source over:

* rclpy's ``TimeSource`` is detached before the node is spun (its /clock subscription is
  destroyed, its parameter callback removed), so it never sees a message;
* ``GuardedSimTime`` subscribes /clock raw, with rclpy's time-source QoS (best effort,
  depth 1: only the newest time matters, and the plant's reliable publisher matches it),
  and takes a message only if it is a step of this run (``check_clock``): well formed
  (``nanosec`` < 1e9), not negative, on the ``dt`` step grid, not after the run's last step
  (so a huge clock is never taken, which would freeze the clock for the rest of the run), and
  not before the newest time taken (time never runs backwards).  Anything else is rejected,
  counted in ``counts`` by reason and logged with the topic (the first of each reason at
  once, later ones throttled);
* a taken time is set as the ROS-time override of the node's clock, exactly as rclpy's
  source does, so ``get_clock().now()`` is sim time and timers on the node's clock fire on
  sim time (rcl wakes them through the clock's jump callbacks).

``use_sim_time`` keeps its meaning: the parameter still reads what it was given, and setting
it at run time switches the clock between sim time (/clock subscribed) and system time, as
with rclpy's source; a non-bool value is refused.

What content cannot tell: an on-grid time inside the run and ahead of the newest is taken
from any publisher (rclpy gives a callback no publisher identity: Jazzy's message info holds
no publisher GID, and the events executor passes none).  Such a time moves only this node's
clock, never a lockstep input; the lockstep nodes' watchdog names a second /clock publisher.

The plant publishes /clock and, with ``use_sim_time``, follows it through this source like
every other node (its own messages are steps of the run, so they are taken).
"""
from __future__ import annotations

from typing import Any, Callable, Union

from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import ROSClock
from rclpy.clock_type import ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.time import Time
from rosgraph_msgs.msg import Clock

from quad_common.layouts import MessageError

from . import cdr, codecs

CLOCK_TOPIC = '/clock'
USE_SIM_TIME = 'use_sim_time'
#: Seconds between two log lines of a reason already logged once.
LOG_THROTTLE = 1.0
#: Nanoseconds per second.
_NS = 1_000_000_000

LastStep = Union[int, None, Callable[[], Union[int, None]]]


class ClockRejected(ValueError):
    """A /clock message that is not a time of this run: ``reason`` (a short key) and text."""

    def __init__(self, reason: str, detail: str) -> None:
        super().__init__(detail)
        self.reason = reason


def check_clock(buf: bytes, dt: float, last_step: int | None, newest: int | None
                ) -> tuple[int, int, int]:
    """(step, sec, nanosec) of a serialized /clock that is a step of the run; else raise
    ``ClockRejected`` with the reason: ``malformed``, ``negative``, ``off_grid``,
    ``beyond_run`` (after ``last_step``; None = no known end) or ``backwards`` (before the
    step ``newest`` taken last)."""
    try:
        sec, nanosec = cdr.decode_clock(buf)
    except (MessageError, ValueError, TypeError) as exc:
        raise ClockRejected('malformed', str(exc)) from None
    if nanosec >= _NS:
        raise ClockRejected('malformed', f'nanosec = {nanosec} is not below 1e9')
    if sec < 0:
        raise ClockRejected('negative', f'sec = {sec}: a time before the run')
    try:
        k = codecs.step_of_time(sec + nanosec * 1e-9, dt)
    except MessageError as exc:
        raise ClockRejected('off_grid', str(exc)) from None
    if last_step is not None and k > last_step:
        raise ClockRejected('beyond_run', f'step {k} (t = {sec}.{nanosec:09d} s) is after the '
                            f"run's last step {last_step}")
    if newest is not None and k < newest:
        raise ClockRejected('backwards', f'step {k} is before step {newest}, the newest time '
                            'taken: time does not run backwards')
    return k, sec, nanosec


class GuardedSimTime:
    """The node's time source: validated /clock -> the ROS-time override of its clock."""

    def __init__(self, node: Node, dt: float, last_step: LastStep = None) -> None:
        self._node = node
        self.dt = dt
        self._last_step = last_step
        self._clock: ROSClock = node.get_clock()  # type: ignore[assignment]
        self._sub: Any = None
        self.newest: int | None = None      # step of the newest time taken
        self.taken = 0
        self.rejected = 0
        self.counts: dict[str, int] = {}
        self._active = False
        node.add_on_set_parameters_callback(self._validate_parameters)
        node.add_post_set_parameters_callback(self._apply_parameters)
        param = node.get_parameter(USE_SIM_TIME)
        self.active = param.type_ == Parameter.Type.BOOL and bool(param.value)

    # rclpy's benchmarks and tools look for the time source's subscription under this name
    @property
    def _clock_sub(self) -> Any:
        return self._sub

    @property
    def active(self) -> bool:
        """True while the node's clock runs on sim time (/clock subscribed)."""
        return self._active

    @active.setter
    def active(self, enabled: bool) -> None:
        self._active = enabled
        self._clock._set_ros_time_is_active(enabled)   # what rclpy's TimeSource calls
        if enabled and self._sub is None:
            qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
            self._sub = self._node.create_subscription(Clock, CLOCK_TOPIC, self._on_clock,
                                                       qos, raw=True)
        elif not enabled and self._sub is not None:
            self._node.destroy_subscription(self._sub)
            self._sub = None

    def last_step(self) -> int | None:
        """The run's last step (None: no known end)."""
        last = self._last_step
        return last() if callable(last) else last

    def _on_clock(self, buf: bytes) -> None:
        try:
            k, sec, nanosec = check_clock(buf, self.dt, self.last_step(), self.newest)
        except ClockRejected as exc:
            self._reject(exc.reason, str(exc))
            return
        self.newest = k
        self.taken += 1
        self._clock.set_ros_time_override(
            Time(seconds=sec, nanoseconds=nanosec, clock_type=ClockType.ROS_TIME))

    def _reject(self, reason: str, detail: str) -> None:
        self.rejected += 1
        n = self.counts[reason] = self.counts.get(reason, 0) + 1
        line = (f'rejected message on {CLOCK_TOPIC} as sim time ({reason}, {n} so far): '
                f'{detail}')
        if n == 1:
            self._node.get_logger().error(line)
        else:
            self._node.get_logger().error(line, throttle_duration_sec=LOG_THROTTLE)

    def _validate_parameters(self, params: list[Parameter]) -> SetParametersResult:
        for p in params:
            if p.name == USE_SIM_TIME and p.type_ != Parameter.Type.BOOL:
                return SetParametersResult(successful=False,
                                           reason=f'{USE_SIM_TIME} must be a bool')
        return SetParametersResult(successful=True)

    def _apply_parameters(self, params: list[Parameter]) -> None:
        for p in params:
            if p.name == USE_SIM_TIME:
                self.active = bool(p.value)


def guard_sim_time(node: Node, dt: float, last_step: LastStep = None) -> GuardedSimTime:
    """Replace ``node``'s rclpy time source by a ``GuardedSimTime`` (call in the
    constructor, before the node is spun); ``last_step`` is the run's last step, or a
    callable giving it (None: no known end)."""
    rclpy_source = getattr(node, '_time_source', None)
    if rclpy_source is not None and not isinstance(rclpy_source, GuardedSimTime):
        # rclpy has no public way to replace a node's time source: detach it (destroys its
        # /clock subscription), drop its parameter callback and its hold on the clock
        rclpy_source.detach_node()
        node.remove_on_set_parameters_callback(rclpy_source._on_parameter_event)
        rclpy_source._associated_clocks.discard(node.get_clock())
    guarded = GuardedSimTime(node, dt, last_step)
    node._time_source = guarded  # type: ignore[assignment]
    return guarded


__all__ = ['ClockRejected', 'GuardedSimTime', 'check_clock', 'guard_sim_time']
