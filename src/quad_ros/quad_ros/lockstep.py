"""The lockstep node every node of the round is: inputs, outputs and core from the node table.

A ``LockstepNode`` is built from one ``graph.NodeSpec``: it declares the node's parameters,
builds its pure core (``spec.core``) from them, subscribes the spec's inputs and publishes its
outputs, all as serialized CDR through ``codecs``.  It acts on step ``k`` once it holds every
input stamped with step ``k``, matched by stamp, never by arrival order: then it calls
``core.step(k, inputs)`` and publishes the returned values stamped ``k``.  A node with lead
outputs (the plant) publishes ``core.lead(k)`` to open each step.  The contract a node of the
graph keeps is written down in docs/protocol.md.

Start-up.  A node is *ready* once every input has exactly one publisher and it is matched,
every output has no other publisher than this node and at least as many matched subscribers
as the node table has lockstep consumers for it, and that has held for ``SETTLE`` seconds
(discovery of another graph on the domain has time to show); it then says so on
``graph_ready``.  A second publisher of an input or an output before step 0 means a second
graph on this domain: the node refuses to start (``failure``, exit code 2) naming the domain
and the node already there.

Which messages are taken.  In the lockstep no node can legitimately receive an input stamped
for another step than the one it waits for: step ``k + 1`` of any input needs this node's
own output of step ``k``.  So, and since rclpy gives a callback no publisher identity to check:

* an input stamped before the awaited step is ``stale`` (rejected, counted, logged);
* one stamped after it is ``premature``: it cannot come from this run's publisher (rejected);
* a second message for a step already held, or for the step just answered, is a duplicate
  when byte-identical (rejected) and otherwise a *conflict*: two publishers of one topic, one
  of whose messages was taken for the other's.  The run can no longer be trusted, so the node
  fails loudly (``failure``, exit code 1) instead of computing on.
* anything malformed (layout, length, non-finite, non-unit quaternion, off the step grid) is
  rejected before all of this.

Free running (``sync: free``).  A node other than the plant then acts on a timer at ``1/dt`` of
its own clock (simulated time with ``use_sim_time``, else wall time): at each tick it takes the
newest message of each input, whatever its stamp (best-effort subscriptions, which match
reliable and best-effort publishers), and publishes the outputs of step ``round(now / dt)``.
An odometry older than ``max_input_age`` is counted (``stale_input``) and logged, and a node
with a ``safe_outputs`` hook (the controllers) publishes that instead of computing on stale
data.  Such a run is not deterministic.

A steady-clock watchdog logs which topics the node waits for, and keeps logging, when no step
completes within ``input_timeout`` s; it also reports a publisher that appears on an input
during the run.  After its last step a node finishes; ``run_node`` then makes sure every
subscriber has acknowledged its messages before the process exits.
"""
from __future__ import annotations

import importlib
import os
import time
from typing import Any, Callable

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from std_msgs.msg import String

from quad_common import exit_codes, graph, topics
from quad_common.graph import NodeSpec
from quad_common.interfaces import LockstepCore
from quad_common.layouts import MessageError
from quad_common.measurement import input_view
from quad_common.steps import step_count
from quad_common.topics import NAMESPACE, Topic

from . import cdr, codecs
from .node_main import RunState
from .qos import (
    announcement_qos,
    announcement_subscription_qos,
    free_subscription_qos,
    join_probe_qos,
    publisher_qos,
    subscription_qos,
)
from .ros_params import declare_and_validate
from .sim_clock import guard_sim_time

#: Seconds the start-up conditions must hold before a node says it is ready.
SETTLE = 0.25
#: Period of the start-up check (s, steady clock).
STARTUP_PERIOD = 0.02
#: Seconds to wait for the node name of a second publisher before refusing anyway.
NAME_WAIT = 2.0
#: Seconds publishers that share a node name may stand before they count as another graph
#: (a second copy of a node exits on the claims well within this).
COPY_WAIT = 10.0
#: How long a node that joined a run under way waits before it says so (s, wall time): a
#: claim of an earlier copy of it, which names that copy instead, arrives within this (the
#: claim comes once DDS discovery has found the copy's participant: under two test workers
#: CI once saw it come more than 1 s after the /clock history).
JOIN_SETTLE = 3.0


def message_class(type_name: str) -> type:
    """'nav_msgs/msg/Odometry' -> nav_msgs.msg.Odometry."""
    pkg, sub, name = type_name.split('/')
    return getattr(importlib.import_module(f'{pkg}.{sub}'), name)


def publishers_of(node: Node, name: str) -> list[str]:
    """'/ns/node' of every publisher of the fully qualified topic ``name``."""
    out = []
    for info in node.get_publishers_info_by_topic(name):
        ns = info.node_namespace.rstrip('/')
        out.append(f'{ns}/{info.node_name}')
    return out


class LockstepNode(RunState, Node):
    """A node of the lockstep round: the spec's inputs -> ``core.step`` -> the spec's outputs."""

    def __init__(self, spec: NodeSpec, **kwargs: Any) -> None:
        kwargs.setdefault('namespace', NAMESPACE)
        super().__init__(spec.name, **kwargs)
        self.spec = spec
        # controller gains and switches may change at run time if the core takes them
        core_class = graph.core_class(spec)       # refused here when it is no LockstepCore
        mutable = ([p.name for p in graph.parameter_specs(spec.name) if p.mutable]
                   if core_class.takes_updates else [])
        self.params = declare_and_validate(self, spec.name, mutable=mutable)
        self._changed: dict[str, Any] = {}
        if mutable:
            self.add_post_set_parameters_callback(self._on_parameters_set)
        self.dt = self.params['time_step']
        self.last_step = step_count(self.params['duration'], self.dt)
        self.sim_clock = guard_sim_time(self, self.dt, self.last_step)  # checks /clock
        self.core: LockstepCore = core_class(self.params)
        self.expected_step = 0
        self.rejected = 0
        self.counts: dict[str, int] = {}        # rejections by reason
        self.finished = False
        self.failure: str | None = None
        self.failure_code = exit_codes.FAILED
        self.ready = False
        #: set while the node waits for something other than its step inputs (logged)
        self.waiting_for: str | None = None
        self._inbox: dict[str, Any] = {}
        self._held_raw: dict[str, bytes] = {}    # bytes of the inputs held for the step
        self._last_raw: dict[str, bytes] = {}    # bytes of the inputs of the step answered
        self._n_inputs = len(spec.inputs)
        self._input_timeout = self.params['input_timeout']
        self._last_progress = time.monotonic()
        self._started = self._last_progress
        self._last_wait_log = 0.0
        self._out_pubs: list[tuple[Topic, str, Any, codecs.Encoder]] = []
        pub_qos = publisher_qos()
        for topic in spec.all_outputs:
            pub = self.create_publisher(message_class(topic.type), topic.name, pub_qos)
            self._out_pubs.append((topic, topic.key, pub, self.encoder(topic)))
        lead = {t.key for t in spec.lead_outputs}
        self._lead = [(k, p, e) for t, k, p, e in self._out_pubs if k in lead]
        self._step_outputs = [(k, p, e) for t, k, p, e in self._out_pubs if k not in lead]
        self.free = self.params['sync'] == 'free'
        self._newest: dict[str, tuple[int, Any]] = {}     # free running: (stamp ns, value)
        self._free_timer: Any = None
        self._last_free_step = -1
        self._max_age_ns = int(self.params['max_input_age'] * 1e9)
        self._subs: dict[str, Any] = {}
        # free running, any publisher matches; the plant keeps its own pace and hold (offer)
        free_timed = self.free and not spec.lead_outputs
        sub_qos = free_subscription_qos() if self.free else subscription_qos()
        for topic in spec.inputs:
            callback = self._free_callback(topic) if free_timed else self._callback(topic)
            self._subs[topic.key] = self.create_subscription(
                message_class(topic.type), topic.name, callback, sub_qos, raw=True)
        self._ready_pub = self.create_publisher(String, topics.GRAPH_READY.name,
                                                announcement_qos())
        # a node that joins a lockstep run under way learns it from the /clock history
        self._join_probe = None
        if not self.free and not spec.lead_outputs:
            self._join_probe = self.create_subscription(
                message_class(topics.CLOCK_TYPE), topics.CLOCK.name, self._on_join_probe,
                join_probe_qos(), raw=True)
        # two copies of this node (two `ros2 run`s): a copy in the run stays; of two that are
        # both in it or both not yet, the earlier claim stays; the other exits
        self._claim = (time.time_ns(), os.getpid())
        self._in_run = False            # this node has answered (or, the plant, opened) a step
        self._fqn = f'{self.get_namespace().rstrip("/")}/{self.get_name()}'
        self._claims_pub = self.create_publisher(String, topics.NODE_CLAIMS.name,
                                                 announcement_qos())
        self.create_subscription(String, topics.NODE_CLAIMS.name, self._on_claim,
                                 announcement_subscription_qos())
        self._publish_claim()
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._settled_since: float | None = None
        self._busy_since: float | None = None
        self._copies_since: float | None = None
        self._late_join: Any = None
        self._timer_hint = False
        self._lead_out = False          # a lead output (the plant's step) has gone out
        self._startup = self.create_timer(STARTUP_PERIOD, self._check_startup, clock=steady)
        self._watchdog = self.create_timer(min(0.5, self._input_timeout / 2.0),
                                           self._check_waiting, clock=steady)

    # --- hooks --------------------------------------------------------------------------------
    def encoder(self, topic: Topic) -> codecs.Encoder:
        """How ``topic`` is serialized: an odometry with the core's covariances."""
        covariances = self.core.covariances(topic.key)
        if covariances is None:
            return codecs.topic_encoder(topic, self.dt)
        pose, twist = covariances
        return codecs.topic_encoder(topic, self.dt, (cdr.covariance_bytes(pose),
                                                     cdr.covariance_bytes(twist)))

    def on_ready(self) -> None:
        """Called once the node is ready (the plant opens step 0 from here)."""

    def after_step(self, k: int) -> None:
        """Called once step ``k``'s outputs are out; a source node opens step ``k + 1``."""

    # --- start-up -----------------------------------------------------------------------------
    def _publish_claim(self) -> None:
        """Claim this node's name (``topics.NODE_CLAIMS``), marked ``running`` once it is in
        the run (transient local, depth 1: the newest claim replaces the first)."""
        running = ' running' if self._in_run else ''
        self._claims_pub.publish(
            String(data=f'{self._fqn} {self._claim[0]} {self._claim[1]}{running}'))

    def _enter_run(self) -> None:
        """This node takes part in the run from now (its first step out): say so in its
        claim, so that a copy not in the run exits instead of this one."""
        self._in_run = True
        self._publish_claim()

    def _on_claim(self, msg: String) -> None:
        """Another node's claim.  Of two copies of this node, one already in the run stays
        (DDS discovery, not the claims, decides which copy the graph finds first, so the
        later claim may be the one the run started with); of two both in the run or both
        not yet, the earlier claim stays.  The one that does not stay exits (2)."""
        parts = msg.data.split(' ')
        if len(parts) not in (3, 4) or parts[3:] not in ([], ['running']):
            return
        try:
            claim = (int(parts[1]), int(parts[2]))
        except ValueError:
            return
        fqn, running = parts[0], len(parts) == 4
        if fqn != self._fqn or claim == self._claim:
            return
        if running and not self._in_run:
            self.fail(f'domain {self._domain()} already has {fqn} in the run (pid {claim[1]}): '
                      'a second copy of this node or another graph on this domain; this copy '
                      'exits (a second graph needs another ROS_DOMAIN_ID)',
                      exit_codes.BAD_INPUT)
        elif self._in_run and not running:
            self.get_logger().warn(f'a second copy of {fqn} (pid {claim[1]}) started while '
                                   'this one is in the run: it exits, this one stays')
        elif claim < self._claim:
            ahead = (self._claim[0] - claim[0]) * 1e-9
            self.fail(f'domain {self._domain()} already has {fqn} (pid {claim[1]}, started '
                      f'{ahead:.3f} s before this one): a second copy of this node or another '
                      'graph on this domain; this copy exits (a second graph needs another '
                      'ROS_DOMAIN_ID)', exit_codes.BAD_INPUT)
        else:
            self.get_logger().warn(f'a second copy of {fqn} (pid {claim[1]}) started after '
                                   'this one: it exits, this one stays')

    def expected_subscribers(self, topic: Topic) -> int:
        """Lockstep consumers of ``topic`` in the node table (sinks are not waited for)."""
        return len(graph.subscribers_of(topic))

    def _domain(self) -> int:
        return self.context.get_domain_id()

    def fail(self, message: str, code: int) -> None:
        """End the node's run: ``run_node`` prints ``message`` and exits with ``code``."""
        if self.failure is None:
            self.failure, self.failure_code = message, code
            self.finished = True
            self.get_logger().error(message)

    def _startup_conditions(self) -> str | None:
        """None when ready to start; else what is missing (for the watchdog's log)."""
        me = f'{self.get_namespace().rstrip("/")}/{self.get_name()}'
        missing: list[str] = []
        for topic in self.spec.inputs:
            name = self.resolve_topic_name(topic.name)
            pubs = publishers_of(self, name)
            if len(pubs) > 1 and len(set(pubs)) == 1 and not self._busy_copies():
                # copies of one node (two `ros2 run`s): all but one exit on their claims
                return f'one of the {len(pubs)} copies of {pubs[0]} publishing {name} to exit'
            if len(pubs) > 1:
                if self._busy(pubs):
                    self.fail(f'domain {self._domain()} already has a second publisher of '
                              f'{name} ({", ".join(sorted(pubs))}): another graph on this '
                              'domain? choose another ROS_DOMAIN_ID', exit_codes.BAD_INPUT)
                    return 'refused'
                return f'the name of a second publisher of {name}'
            if not pubs or self._subs[topic.key].get_publisher_count() < 1:
                missing.append(f'a publisher of {name}')
        for topic, _, pub, _ in self._out_pubs:
            name = self.resolve_topic_name(topic.name)
            rivals = publishers_of(self, name)
            if me in rivals:      # this node once; another graph's node may have its name
                rivals.remove(me)
            if rivals and set(rivals) == {me} and not self._busy_copies():
                return f'the later copy of {me} to exit'   # it exits on the claims
            if rivals:
                if self._busy(rivals):
                    self.fail(f'domain {self._domain()} already has '
                              f'{", ".join(sorted(rivals))} publishing {name}: another graph '
                              'on this domain? choose another ROS_DOMAIN_ID',
                              exit_codes.BAD_INPUT)
                    return 'refused'
                return f'the name of another publisher of {name}'
            # the consumers the node table names, by count: sinks (recorder, visualizer,
            # the launcher's listeners) never stand in for one, and every subscriber found
            # must be matched (discovery is asymmetric: found is not yet matched)
            need = self.expected_subscribers(topic)
            found = self.get_subscriptions_info_by_topic(name)
            # another lockstep node that the table does not list as a consumer (its guarded
            # /clock, its join probe) never stands in for one, nor does a sink
            others = set(graph.GRAPH_NODES) - {n.name for n in graph.subscribers_of(topic)}
            consumers = sum(1 for i in found if i.node_name not in graph.SINK_NAMES
                            and i.node_name not in others
                            and '_UNKNOWN_' not in i.node_name)
            matched = pub.get_subscription_count()
            if consumers < need:
                missing.append(f'{need - consumers} more subscriber(s) of {name}')
            elif matched < len(found):
                missing.append(f'{len(found) - matched} subscriber(s) of {name} to match')
        return ', '.join(missing) or None

    def _busy_copies(self) -> bool:
        """Publishers that share this node's name for longer than ``COPY_WAIT`` s (claims
        resolve copies within a second): another graph, refused as such."""
        now = time.monotonic()
        if self._copies_since is None:
            self._copies_since = now
        return now - self._copies_since > COPY_WAIT

    def _busy(self, publishers: list[str]) -> bool:
        """Refuse now: the other publishers' node names are known (the graph cache learns
        them a moment after their endpoints), or ``NAME_WAIT`` s have passed."""
        now = time.monotonic()
        if self._busy_since is None:
            self._busy_since = now
        known = not any('_UNKNOWN_' in p for p in publishers)
        return known or now - self._busy_since > NAME_WAIT

    def _check_startup(self) -> None:
        if self.ready or self.failure is not None:
            self.destroy_timer(self._startup)
            return
        missing = self._startup_conditions()
        if self.failure is not None:
            return
        now = time.monotonic()
        if missing is not None:
            self._settled_since = None
            self.waiting_for = missing
            return
        if self._settled_since is None:
            self._settled_since = now
        if now - self._settled_since < SETTLE:
            return
        self.ready = True
        self.waiting_for = None
        self.destroy_timer(self._startup)
        self._ready_pub.publish(String(data=self.get_name()))
        self._last_progress = time.monotonic()
        if self.free and not self.spec.lead_outputs:
            self._free_timer = self.create_timer(self.dt, self._free_tick)
        self.on_ready()
        if self._n_inputs and len(self._inbox) == self._n_inputs:
            self._run_held(self.expected_step)

    # --- input side ---------------------------------------------------------------------------
    def _checked(self, topic: Topic, decode: codecs.Decoder,
                 take: Callable[[str, int, Any, bytes], None]) -> Callable[[bytes], None]:
        """The raw callback of ``topic``: decode, check as every consumer does (e.g. a unit
        quaternion), reject the malformed (counted, logged), hand the rest to ``take``."""
        view = input_view(topic.type)
        key = topic.key

        def callback(buf: bytes) -> None:
            try:
                k, value = decode(buf)
                if view is not None:
                    value = view(value)
            except (MessageError, ValueError, TypeError, OverflowError) as exc:
                self.reject(topic, 'malformed', str(exc))
                return
            take(key, k, value, buf)
        return callback

    def _callback(self, topic: Topic) -> Callable[[bytes], None]:
        """Lockstep: each message is offered for the step of its stamp."""
        def take(key: str, k: int, value: Any, buf: bytes) -> None:
            self.offer(topic, key, k, value, buf)
        return self._checked(topic, codecs.topic_decoder(topic, self.dt), take)

    # --- free running -------------------------------------------------------------------------
    def _free_callback(self, topic: Topic) -> Callable[[bytes], None]:
        """Keep the newest well-formed message of ``topic`` and its stamp (any stamp)."""
        def take(key: str, stamp_ns: int, value: Any, buf: bytes) -> None:
            self._newest[key] = (stamp_ns, value)
            if self._last_free_step < 0 and self.ready:
                # step 0 as soon as its inputs are in: the simulated clock stands until the
                # free plant has a first control and wind, so no timer would fire before
                self._free_tick()
        return self._checked(topic, codecs.free_decoder(topic), take)

    def safe_outputs(self, k: int) -> dict[str, Any] | None:
        """What a free-running node publishes for step ``k`` when its odometry is older than
        ``max_input_age`` (None: publish nothing; the controllers hold a safe command)."""
        return None

    def _free_tick(self) -> None:
        """One free-running step on the node's clock, with the newest inputs."""
        if self.finished or self.failure is not None:
            return
        now = self.get_clock().now().nanoseconds
        k = int(round(now / (self.dt * 1e9)))
        if k <= self._last_free_step:
            return
        k = min(k, self.last_step)
        inputs: dict[str, Any] = {}
        stale: list[str] = []
        for topic in self.spec.inputs:
            if topic is topics.CLOCK:       # the time is the node's clock
                inputs[topic.key] = None
                continue
            held = self._newest.get(topic.key)
            if held is None:
                return                      # not every input has arrived yet
            stamp_ns, value = held
            if topic.type == topics.ODOMETRY_TYPE and now - stamp_ns > self._max_age_ns:
                stale.append(f'{self.resolve_topic_name(topic.name)} '
                             f'{(now - stamp_ns) * 1e-9:.3f} s old')
            inputs[topic.key] = value
        self._last_free_step = k
        if stale:
            self.counts['stale_input'] = self.counts.get('stale_input', 0) + 1
            self.get_logger().warn(f'step {k}: {", ".join(stale)} (max_input_age '
                                   f'{self.params["max_input_age"]:g} s): holding a safe '
                                   'command', throttle_duration_sec=1.0)
            values = self.safe_outputs(k)
            if values is not None:
                for key, pub, encode in self._step_outputs:
                    if key in values:
                        pub.publish(encode(k, values[key]))
            self._end_free_step(k)
            return
        self._run_step(k, inputs)
        self._end_free_step(k)

    def _end_free_step(self, k: int) -> None:
        self._last_progress = time.monotonic()
        if k >= self.last_step and not self.finished:
            self.finished = True
            self.get_logger().info(f'run complete (free running): t = {k * self.dt:.2f} s')

    def reject(self, topic: Topic, reason: str, detail: str) -> None:
        self.rejected += 1
        self.counts[reason] = self.counts.get(reason, 0) + 1
        self.get_logger().error(
            f'rejected message on {self.resolve_topic_name(topic.name)} ({reason}): {detail}',
            throttle_duration_sec=1.0)

    def offer(self, topic: Topic, key: str, k: int, value: Any, raw: bytes = b'') -> None:
        """Hold ``value`` for step ``k``; act when every input of the expected step is in."""
        expected = self.expected_step
        if k != expected:
            if k == expected - 1 and key in self._last_raw:
                self._second_copy(topic, k, raw, self._last_raw[key])
            elif k < expected:
                self.reject(topic, 'stale', f'step {k}, this node waits for step {expected}')
            elif self.finished:
                self.reject(topic, 'after_end', f'step {k} arrived after the run ended')
            else:
                self.reject(topic, 'premature', f'step {k} before this node answered step '
                            f'{expected}: not from this run\'s publisher')
            return
        if self.finished:
            self.reject(topic, 'after_end', f'step {k} arrived after the run ended')
            return
        if key in self._inbox:
            self._second_copy(topic, k, raw, self._held_raw.get(key, b''))
            return
        self._inbox[key] = value
        self._held_raw[key] = raw
        # before the node is ready (its start-up gate still checks the domain) the inputs
        # of the first step are held, not acted on; ``_check_startup`` runs them then.  A
        # source that does not wait for this node (``--without``: a replacement) may send
        # step 0 a moment before the node's own gate has settled.
        if len(self._inbox) == self._n_inputs and self.ready:
            self._run_held(k)

    def _on_join_probe(self, buf: bytes) -> None:
        """The plant's /clock history (transient local): a step after 0 before this node has
        answered step 0 means it joined a run under way (step 1 needs every node's step 0).
        The lockstep cannot take it in (its core would start from another state than the
        run's, and the step it waits for went out before it subscribed), so it is refused in
        one line instead of waiting for ever."""
        try:
            k = codecs.parse_clock(buf, self.dt)
        except (MessageError, ValueError, OverflowError):
            return
        if k <= 0 or self.expected_step != 0 or self._inbox or self.finished:
            return
        name = topics.CLOCK.name
        if len(publishers_of(self, name)) != 1:
            return              # not the run's plant alone: a rogue clock proves nothing
        if self._late_join is not None:
            return
        message = (f'joined a run already at step {k} on domain {self._domain()} ({name}): a '
                   'node cannot join the lockstep after step 0; restart the whole graph, or '
                   'run it free (--set sync=free), where a node may join at any time')
        # Said after JOIN_SETTLE s: a copy of this node that is the run's own has claimed the
        # name before this one, and its claim (transient local) may arrive a moment after the
        # /clock history; that refusal names the copy, and the first refusal is the one said.
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._late_join = self.create_timer(
            JOIN_SETTLE, lambda: self._say_late_join(message), clock=steady)

    def _say_late_join(self, message: str) -> None:
        if self._late_join is not None:
            self.destroy_timer(self._late_join)
        self.fail(message, exit_codes.BAD_INPUT)

    def _run_held(self, k: int) -> None:
        inputs, self._inbox = self._inbox, {}
        self._last_raw, self._held_raw = self._held_raw, {}
        self._run_step(k, inputs)

    def _second_copy(self, topic: Topic, k: int, raw: bytes, taken: bytes) -> None:
        if raw == taken:
            self.reject(topic, 'duplicate', f'a copy of step {k}')
            return
        name = self.resolve_topic_name(topic.name)
        self.counts['conflict'] = self.counts.get('conflict', 0) + 1
        self.fail(f'two different messages for step {k} on {name} (publishers: '
                  f'{", ".join(sorted(publishers_of(self, name))) or "gone"}): a second '
                  'publisher on this topic, or a node that publishes on its own timer (run '
                  'such a node with --set sync=free); the run cannot be trusted',
                  exit_codes.FAILED)

    # --- output side --------------------------------------------------------------------------
    def publish_lead(self, k: int) -> None:
        """Publish the lead outputs of step ``k`` (the plant's state and /clock)."""
        values = self.core.lead(k)
        for key, pub, encode in self._lead:
            pub.publish(encode(k, values[key]))
        self._lead_out = True
        if not self._in_run:
            self._enter_run()

    def _on_parameters_set(self, params: list) -> None:
        """Validated run-time changes (the on-set check ran): applied from the next step."""
        specs = {p.name: p for p in graph.parameter_specs(self.spec.name)}
        for p in params:
            spec = specs.get(p.name)
            if spec is not None and spec.mutable:
                value = list(p.value) if spec.type == 'float_list' else p.value
                self._changed[p.name] = spec.validate(value)

    def _apply_changes(self, k: int) -> None:
        changed, self._changed = self._changed, {}
        self.params = {**self.params, **changed}
        self.core.update(self.params)
        self.get_logger().info(f'parameters changed at run time, applied from step {k}: '
                               + ', '.join(f'{n} = {v!r}' for n, v in sorted(changed.items())))

    def _run_step(self, k: int, inputs: dict[str, Any]) -> None:
        if self._changed:
            self._apply_changes(k)
        values = self.core.step(k, inputs)
        for key, pub, encode in self._step_outputs:
            pub.publish(encode(k, values[key]))
        if not self._in_run:
            self._enter_run()
        self.expected_step = k + 1
        if self._join_probe is not None:      # in the run from step 0: no late join
            self.destroy_subscription(self._join_probe)
            self._join_probe = None
        self._last_progress = time.monotonic()
        failure = self.core.failure
        if failure is not None:
            self.fail(failure, exit_codes.DIVERGED)
            return
        if k >= self.last_step:
            self.finished = True
            self.get_logger().info(f'run complete: {k} steps, t = {k * self.dt:.2f} s')
            return
        self.after_step(k)

    def output_publishers(self) -> list[Any]:
        """Every publisher of the node's outputs (``run_node`` waits for their acks)."""
        return [p for _, _, p, _ in self._out_pubs]

    # --- watchdog -----------------------------------------------------------------------------
    def missing_inputs(self) -> list[str]:
        return [t.name for t in self.spec.inputs if t.key not in self._inbox]

    def _check_foreign_publishers(self) -> None:
        for topic in self.spec.inputs:
            name = self.resolve_topic_name(topic.name)
            pubs = publishers_of(self, name)
            if len(pubs) > 1:
                self.get_logger().warn(
                    f'{len(pubs)} publishers on {name} ({", ".join(sorted(pubs))}) at step '
                    f'{self.expected_step}: a message of a foreign publisher that carries the '
                    'step this node waits for cannot be told from the run\'s own; a conflict '
                    'ends the run', throttle_duration_sec=5.0)

    def _check_startup_timeout(self, now: float) -> None:
        """Give up (exit 1, one line) when the start-up gate has not passed in time."""
        limit = self.params['startup_timeout']
        if self.ready or limit <= 0.0 or now - self._started < limit:
            return
        self.fail(f'not started within startup_timeout = {limit:g} s on '
                  f'domain {self._domain()}: waiting for '
                  f'{self.waiting_for or "the start-up conditions"}', exit_codes.FAILED)

    def _check_waiting(self) -> None:
        if self.finished:
            return
        self._check_startup_timeout(time.monotonic())
        if self.finished:
            return
        if self.ready:
            self._check_foreign_publishers()
        now = time.monotonic()
        if now - self._last_progress < self._input_timeout:
            return
        if now - self._last_wait_log < self._input_timeout:
            return
        self._last_wait_log = now
        if self.waiting_for:
            missing = self.waiting_for
        else:
            missing = ', '.join(self.resolve_topic_name(n) for n in self.missing_inputs())
        self.get_logger().warn(f'waiting for {missing} at step {self.expected_step} '
                               f'({now - self._last_progress:.1f} s without progress)')
        self._hint_timer_driven()

    def _hint_timer_driven(self) -> None:
        """Step 0 went out, the inputs have their publishers, and nothing came: say once that a
        node driven by its own timer cannot answer in the lockstep (its simulated clock stands
        until it answers), and what to do instead."""
        if self._timer_hint or not self.ready or self.expected_step != 0 or self.waiting_for:
            return
        if not self._inbox and not self._lead_out:
            return      # step 0 is not out yet (no input of it here, no lead published)
        silent = [self.resolve_topic_name(t.name) for t in self.spec.inputs
                  if t.key not in self._inbox and t is not topics.CLOCK
                  and self._subs[t.key].get_publisher_count() > 0]
        if not silent:
            return
        self._timer_hint = True
        self.get_logger().error(
            f'{", ".join(silent)}: a publisher is matched but sent nothing for step 0: a node '
            'driven by its own timer cannot take part in the lockstep (simulated time stands '
            'until it answers each step); answer each input message, or run the whole graph '
            'free: --set sync=free --set real_time_factor=1 (docs/protocol.md)')


__all__ = ['LockstepNode', 'SETTLE', 'message_class', 'publishers_of']
