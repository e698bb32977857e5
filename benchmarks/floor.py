#!/usr/bin/env python3
"""The messaging floor: the real graph's nodes, topics, messages and QoS, with no computation.

A *graph description* (JSON, written by ``worker.py`` from the nodes the real launcher built
in this benchmark run: ``describe_nodes``) lists every node of the graph by name and
namespace, its ``use_sim_time``, and every publisher and subscription with its topic, message
type, QoS and raw flag, plus the real serialized message of step 0 of every topic (taken
from the run's bag).  A ``FloorNode`` rebuilds one lockstep node from it: the same endpoints,
but on step ``k`` it only counts arrivals, and once it holds one message of each step input
it publishes its outputs of step ``k`` as the pre-serialized bytes, restamped to ``k``
(``benchlib``: two slices and a ``struct.pack``).  The source node (lead outputs: the plant)
publishes step 0 once every publisher of its own has matched every subscription of its topic
in the description, and once it holds one message of each side input (the recorder's
announcement), then step ``k + 1`` after its step ``k``.  A ``FloorSink`` stands for the
recorder: it subscribes like it, publishes its announcement once every subscription has a
publisher, counts, and is ``done`` once every topic has delivered all steps; it writes nothing.

What is left out, on purpose: the watchdog and readiness timers of the real nodes (a wake-up
every 0.05-0.5 s, nothing per step).

Run one node as a process (as the launcher runs the real ones, ``--ros-args -r __ns:=/quad``):

    python benchmarks/floor.py DESCRIPTION.json NODE_NAME --ros-args -r __ns:=/quad

A lockstep node runs under ``quad_ros.node_main.run_node`` (the real nodes' main: the same
executor, spin loop and signal handling); the sink runs until it is done and exits 0, as the
recorder does with ``stop_after``.
"""
from __future__ import annotations

import json
import signal
import sys
from pathlib import Path
from typing import Any, Callable

from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    LivelinessPolicy,
    QoSProfile,
    ReliabilityPolicy,
)

from quad_ros.node_main import RunState

sys.path.insert(0, str(Path(__file__).resolve().parent))
import benchlib  # noqa: E402

LOCKSTEP, SINK, MONITOR = 'lockstep', 'sink', 'monitor'
#: How often the source checks its gate and a node its announcement (s, steady clock).
GATE_PERIOD = 0.01


def message_class(type_name: str) -> type:
    """'nav_msgs/msg/Odometry' -> nav_msgs.msg.Odometry."""
    import importlib
    pkg, sub, name = type_name.split('/')
    return getattr(importlib.import_module(f'{pkg}.{sub}'), name)


def qos_from_dict(d: dict[str, Any]) -> QoSProfile:
    """A QoSProfile from ``worker.qos_dict``'s form (policy names, durations in ns)."""
    return QoSProfile(
        history=HistoryPolicy[d['history']], depth=d['depth'],
        reliability=ReliabilityPolicy[d['reliability']],
        durability=DurabilityPolicy[d['durability']],
        liveliness=LivelinessPolicy[d['liveliness']],
        lifespan=Duration(nanoseconds=d['lifespan_ns']),
        deadline=Duration(nanoseconds=d['deadline_ns']),
        liveliness_lease_duration=Duration(nanoseconds=d['liveliness_lease_duration_ns']),
        avoid_ros_namespace_conventions=d['avoid_ros_namespace_conventions'])


def restampers(description: dict[str, Any]) -> dict[str, Callable[[int], bytes]]:
    """``f(k) -> bytes`` per resolved topic, from the description's step-0 messages."""
    dt = description['dt']
    out: dict[str, Callable[[int], bytes]] = {}
    for topic, m in description['messages'].items():
        raw = bytes.fromhex(m['hex'])
        if m['restamp'] == 'time':
            out[topic] = benchlib.time_restamper(raw, dt)
        elif m['restamp'] == 'value':
            out[topic] = benchlib.value_restamper(raw, m['offset'], dt)
        else:
            out[topic] = benchlib.constant(raw)
    return out


def expected_subscriptions(description: dict[str, Any]) -> dict[str, int]:
    """Subscriptions per resolved topic in the whole graph (a use_sim_time node's time
    source subscribes /clock too)."""
    out: dict[str, int] = {}
    for node in description['nodes']:
        for sub in node['subscriptions']:
            out[sub['topic']] = out.get(sub['topic'], 0) + 1
        if node['use_sim_time']:
            out['/clock'] = out.get('/clock', 0) + 1
    return out


class _FloorBase(RunState, Node):
    """Endpoints of one described node; side outputs announced once everything is matched
    (``RunState``: what ``run_node`` reads of a node, with its defaults)."""

    def __init__(self, d: dict[str, Any], description: dict[str, Any], **kwargs: Any) -> None:
        super().__init__(d['name'], namespace=d['namespace'],
                         parameter_overrides=[Parameter('use_sim_time',
                                                        value=d['use_sim_time'])], **kwargs)
        self.desc = d
        self.dt = description['dt']
        self.last_step = description['last_step']
        self.failure: str | None = None
        self.finished = False
        stamps = restampers(description)
        self._pubs: dict[str, list[tuple[Any, Callable[[int], bytes]]]] = {
            'lead': [], 'step': [], 'side': []}
        self._all_pubs = []
        for p in d['publishers']:
            pub = self.create_publisher(message_class(p['type']), p['topic'],
                                        qos_from_dict(p['qos']))
            self._all_pubs.append((pub, p['topic']))
            self._pubs[p['kind']].append((pub, stamps[p['topic']]))
        self._side_pending = bool(self._pubs['side'])
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._announce_timer = (self.create_timer(GATE_PERIOD, self._announce, clock=self._steady)
                                if self._side_pending else None)

    def _subscribe(self, s: dict[str, Any], callback: Callable[[Any], None]) -> None:
        self.create_subscription(message_class(s['type']), s['topic'], callback,
                                 qos_from_dict(s['qos']), raw=s['raw'])

    def _announce(self) -> None:
        """Publish the side outputs once every subscription of this node has a publisher
        (the recorder's readiness rule)."""
        if not self._side_pending:
            return
        if all(self.count_publishers(s['topic']) > 0 for s in self.desc['subscriptions']):
            for pub, stamp in self._pubs['side']:
                pub.publish(stamp(0))
            self._side_pending = False
            self.destroy_timer(self._announce_timer)


class FloorNode(_FloorBase):
    """A lockstep node without its core: count the step inputs, publish restamped bytes."""

    def __init__(self, d: dict[str, Any], description: dict[str, Any], **kwargs: Any) -> None:
        super().__init__(d, description, **kwargs)
        self.k = 0
        step_inputs = [s for s in d['subscriptions'] if s['kind'] == 'step']
        self._counts = [0] * len(step_inputs)
        for i, s in enumerate(step_inputs):
            self._subscribe(s, self._on_input(i))
        side_inputs = [s for s in d['subscriptions'] if s['kind'] != 'step']
        self._side_seen = [False] * len(side_inputs)
        for i, s in enumerate(side_inputs):
            self._subscribe(s, self._on_side(i))
        self._lead = self._pubs['lead']
        self._step = self._pubs['step']
        self._gate_timer = None
        if self._lead:
            expected = expected_subscriptions(description)
            self._expected = [(pub, expected.get(topic, 0)) for pub, topic in self._all_pubs]
            self._gate_timer = self.create_timer(GATE_PERIOD, self._gate, clock=self._steady)

    @property
    def expected_step(self) -> int:
        return self.k

    def _on_input(self, i: int) -> Callable[[Any], None]:
        counts = self._counts

        def callback(_msg: Any) -> None:
            counts[i] += 1
            if min(counts) > self.k:
                self._run_step()
        return callback

    def _on_side(self, i: int) -> Callable[[Any], None]:
        def callback(_msg: Any) -> None:
            self._side_seen[i] = True
        return callback

    def gate_open(self) -> bool:
        """Every subscription of every own topic matched, and every side input seen."""
        return (all(self._side_seen)
                and all(pub.get_subscription_count() >= n for pub, n in self._expected))

    def _gate(self) -> None:
        if self._gate_timer is None:
            return
        if not self.gate_open():
            return
        self.destroy_timer(self._gate_timer)
        self._gate_timer = None
        for pub, stamp in self._lead:
            pub.publish(stamp(0))

    def _run_step(self) -> None:
        k = self.k
        for pub, stamp in self._step:
            pub.publish(stamp(k))
        self.k = k + 1
        if not self._lead:
            return
        if k >= self.last_step:
            self.finished = True
            return
        for pub, stamp in self._lead:
            pub.publish(stamp(k + 1))


class FloorSink(_FloorBase):
    """The recorder without a bag: every recorded topic counted until all steps are in."""

    def __init__(self, d: dict[str, Any], description: dict[str, Any], **kwargs: Any) -> None:
        super().__init__(d, description, **kwargs)
        recorded = [s for s in d['subscriptions'] if s['kind'] == 'step']
        self._counts = [0] * len(recorded)
        self._need = self.last_step + 1
        self._short = len(recorded)        # topics still short of every step
        for i, s in enumerate(recorded):
            self._subscribe(s, self._on_message(i))
        for s in d['subscriptions']:
            if s['kind'] != 'step':
                self._subscribe(s, lambda _msg: None)

    def _on_message(self, i: int) -> Callable[[Any], None]:
        counts = self._counts
        need = self._need

        def callback(_msg: Any) -> None:
            counts[i] += 1
            if counts[i] == need:
                self._short -= 1
        return callback

    @property
    def done(self) -> bool:
        return self._short == 0


def build(d: dict[str, Any], description: dict[str, Any], **kwargs: Any) -> _FloorBase:
    """The floor node of one described node (lockstep or sink)."""
    if d['role'] == LOCKSTEP:
        return FloorNode(d, description, **kwargs)
    if d['role'] == SINK:
        return FloorSink(d, description, **kwargs)
    raise ValueError(f"node {d['name']} has role {d['role']!r}: the floor builds only "
                     f"{LOCKSTEP!r} and {SINK!r} nodes")


def load(path: str | Path) -> dict[str, Any]:
    return json.loads(Path(path).read_text())


def _run_sink(d: dict[str, Any], description: dict[str, Any]) -> int:
    """The recorder's main, minus the bag: spin (0.1 s) until done or a signal; exit 0."""
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    from quad_ros.node_main import make_executor
    stop: list[int] = []
    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, lambda signum, _frame: stop.append(signum))
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = build(d, description)
    executor = make_executor()
    executor.add_node(node)
    try:
        while not stop and not node.done and rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
    finally:
        executor.remove_node(node)
        node.destroy_node()
        executor.shutdown()
        rclpy.try_shutdown()
    return 0


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) < 2 or args[0].startswith('-'):
        print('usage: floor.py DESCRIPTION.json NODE_NAME [--ros-args ...]', file=sys.stderr)
        return 2
    from quad_ros.dds_profile import apply_localhost_profile
    from quad_ros.node_main import run_node
    apply_localhost_profile()
    description = load(args[0])
    nodes = {n['name']: n for n in description['nodes']}
    if args[1] not in nodes:
        print(f'floor.py: error: no node {args[1]!r} in {args[0]} '
              f"(nodes: {', '.join(nodes)})", file=sys.stderr)
        return 2
    d = nodes[args[1]]
    if d['role'] == SINK:
        return _run_sink(d, description)
    return run_node(lambda: build(d, description), d['name'], None)


if __name__ == '__main__':
    sys.exit(main())
