"""Recorder node: writes every topic of the graph (and /clock) to a rosbag2 bag.

Raw subscriptions (``raw=True``: the CDR bytes go to the bag without a deserialize/serialize
round trip), reliable and KEEP_ALL.  Each topic is subscribed once its first publisher is
discovered, with the durability that publisher offers (transient local for the graph's own
nodes, whose history then covers a recorder that matches late; volatile for a default-QoS
node of a user), as ``ros2 bag record`` adapts its QoS.  The recorder records what the graph
carries, as rosbag2 does: every message, whatever its content; a step message whose step
time cannot be read is recorded all the same (not as a step) and counted.  No message
content can crash it.

Each step message's step is read from its header stamp in the CDR bytes
(``quad_ros.cdr.stamp_reader``).  For every step topic and /clock the recorder follows the
run's own step sequence (``quad_common.steps``):

* it says ``recorder`` on ``graph_ready`` once each topic the lockstep needs has a publisher
  and every discovered publisher is matched (the plant opens step 0 after that);
* it acknowledges on ``record_progress`` the last step written on every topic, every
  ``ACK_EVERY`` steps, and the plant never runs more than ``MAX_LEAD`` steps ahead of it, so
  a recorder that falls behind (a stalled process) slows the run instead of losing messages;
* it finishes (closes the bag; the executable exits 0) once every topic's sequence reaches
  ``stop_after`` (seconds, the run's last step time): stamps in the future do not count.
* an optional topic (``graph.optional_topics``: only sinks read it) counts for both while it
  has a matched publisher; one never published is absent (``steps.waited``), so a user's node
  that publishes only what the lockstep reads is enough.

Bag timestamps are receive times on the simulated clock, as ``ros2 bag record
--use-sim-time`` logs them: the newest step of the run's own /clock sequence when the message
arrives (0 before the first), whatever the message's own stamp (a parameter event of a node on
wall time keeps its header stamp, but is logged on the run's timeline).

Parameters (``quad_recording.params.RECORDER``): ``bag_path``, ``storage`` ('mcap' or
'sqlite3'), ``topics`` (comma-separated, '' = all), ``time_step``, ``metadata_json`` and
``run_json`` (stored as the bag's custom data ``quad_eso_mpc.parameters`` /
``quad_eso_mpc.run``; settable at run time, the value at close is stored), ``stop_after``
(settable at run time: the launcher moves it to a diverged run's last step).  The bag is
closed cleanly by ``close()`` / ``destroy_node()``, on SIGINT, SIGTERM and SIGHUP.

Run: ``python -m quad_recording.recorder_node --ros-args -r __ns:=/quad -p bag_path:=run1``, or
construct :class:`RecorderNode` next to other nodes in one process (kwargs go to ``Node``).
"""
from __future__ import annotations

import json
import sys
import time
from typing import Any, Callable

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.qos import DurabilityPolicy

from quad_common import exit_codes, graph, topics
from quad_common.layouts import MessageError
from quad_common.steps import StepSequence, step_count, waited
from quad_ros.cdr import stamp_reader
from quad_ros.codecs import step_ns, step_of_time
from quad_ros.lockstep import message_class
from quad_ros.node_main import run_node
from quad_ros.qos import ACK_EVERY
from quad_ros.ros_params import InvalidParametersExit, declare_and_validate
from quad_ros.sim_clock import guard_sim_time
from quad_ros.sinks import AcknowledgingSink, Rejections, sink_qos

from .bag_writer import (
    PARAMETERS_KEY,
    RECORDER_KEY,
    RUN_KEY,
    TOPICS_KEY,
    BagError,
    BagWriteError,
    BagWriter,
)
from .offered_qos import offered_qos
from .tf_frames import RecorderFrames

NODE_NAME = graph.RECORDER.name
#: Period of the discovery / readiness check (s, steady clock).
CHECK_PERIOD = 0.02


def default_bag_path() -> str:
    return time.strftime('quad_bag_%Y_%m_%d-%H_%M_%S')


class RecorderNode(AcknowledgingSink):
    """Records the graph's topics to a bag; ``close()`` (or ``destroy_node``) finishes it."""

    def __init__(self, node_name: str = NODE_NAME, **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        self.params = declare_and_validate(self, 'recorder',
                                           mutable=('metadata_json', 'run_json', 'stop_after'))
        self.add_post_set_parameters_callback(self._on_parameters_set)
        for key in ('metadata_json', 'run_json'):
            self._json_param(key, self.params[key], fatal=True)
        self._selected = self._select_topics(self.params['topics'])
        path = self.params['bag_path'] or default_bag_path()
        try:
            self.writer = BagWriter(path, self.params['storage'])
        except BagError as err:
            self.get_logger().fatal(str(err))
            raise InvalidParametersExit(f'{self.get_name()}: {err}') from None
        self.bag_path = str(self.writer.path)
        self.dt = self.params['time_step']
        self._closed = False
        self._bad: dict[str, int] = {}
        self._rejections = Rejections(self)
        self._errors: dict[str, int] = {}
        self._wall_first: float | None = None
        self._wall_last: float | None = None
        self._wall_start = time.time()
        self._started = time.monotonic()
        #: why the recorder gave up, printed as its one line: the start-up timeout (exit 1),
        #: a bag file it cannot write, e.g. on a full disk (exit 2, ``write_failed``)
        self.failure: str | None = None
        self.failure_code = exit_codes.FAILED
        self._last_step: int | None = None
        self.sequences: dict[str, StepSequence] = {}
        self._names: dict[str, topics.Topic] = {}
        # /tf from the ground truth and the visualizer's topics (quad_recording.tf_frames)
        self._sim_ns = 0    # receive time on the simulated clock: the run's newest /clock
        self.frames = RecorderFrames(self, self.writer, self._selected, lambda: self._sim_ns)
        for topic in self._selected:
            name = self.resolve_topic_name(topic.name)
            self._names[name] = topic
            self.writer.add_topic(name, topic.type, qos=offered_qos(topic))
            if topic.per_step or topic is topics.CLOCK:
                self.sequences[name] = StepSequence()
        # the names resolved here (remaps included), so the reader finds the topics
        names = json.dumps({'namespace': self.get_namespace(), 'topics': {
            t.key: name for name, t in self._names.items()}}, sort_keys=True)
        self.writer.set_custom_data(TOPICS_KEY, names)
        # the run's parameters and topic names in the bag from its start (a killed
        # recorder's bag keeps them)
        at_open = {custom: self.params[key] for key, custom in (
            ('metadata_json', PARAMETERS_KEY), ('run_json', RUN_KEY)) if self.params[key]}
        try:
            self.writer.write_run_metadata({**at_open, TOPICS_KEY: names})
        except BagWriteError as err:   # a full disk before the first message: exit 2
            self.writer.close()
            self.get_logger().fatal(str(err))
            raise InvalidParametersExit(f'{self.get_name()}: {err}') from None
        self.set_stop_after(self.params['stop_after'])
        self.sim_clock = guard_sim_time(self, self.dt, lambda: self._last_step)
        self._required = {self.resolve_topic_name(t.name) for t in self._selected
                          if t in graph.required_topics()}
        self._optional = {self.resolve_topic_name(t.name) for t in graph.optional_topics()}
        #: optional topics with a matched publisher (their sequences hold the run)
        self._live: set[str] = set()

        self._subs: dict[str, Any] = {}
        self.start_acknowledging()
        self._check_period = CHECK_PERIOD
        self._check_timer = self.create_timer(CHECK_PERIOD, self._check,
                                              clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(
            f'recording {len(self._selected)} topics to {self.bag_path} '
            f'({self.params["storage"]})')

    # ---- discovery, subscriptions, readiness -------------------------------------------------
    def _subscribe(self, name: str, infos: list) -> None:
        topic = self._names[name]
        qos = sink_qos(infos)
        events = SubscriptionEventCallbacks(incompatible_qos=self._incompatible(name, qos))
        self._subs[name] = self.create_subscription(
            message_class(topic.type), name, self._make_callback(name, topic), qos, raw=True,
            event_callbacks=events)

    def _check(self) -> None:
        """Subscribe topics as their publishers appear; announce readiness once matched."""
        if self._closed:
            return
        matched = True
        for name in self._names:
            infos = self.get_publishers_info_by_topic(name)
            if name not in self._subs:
                if infos:
                    self._subscribe(name, infos)
                if name in self._required:
                    matched = False
                continue
            sub = self._subs[name]
            count = sub.get_publisher_count()
            if name in self._optional:
                # an optional topic holds the run while it has a publisher (steps.waited)
                if count >= 1:
                    self._live.add(name)
                elif name in self._live:
                    self._live.discard(name)
                    self._advanced()
            if count < 1 and name in self._required:
                matched = False
        limit = self.params['startup_timeout']
        if not matched and not self.ready and limit > 0.0 and self.failure is None \
                and time.monotonic() - self._started > limit:
            missing = sorted(n for n in self._required
                             if n not in self._subs or self._subs[n].get_publisher_count() < 1)
            self.failure = (f'not started within startup_timeout = {limit:g} s on domain '
                            f'{self.context.get_domain_id()}: no publisher of '
                            f'{", ".join(missing)}')
            self.get_logger().error(self.failure)
        if matched and not self.ready:
            self.announce_ready(self.get_name())
            self.get_logger().info('every topic of the lockstep is matched: ready')
        if self.ready and len(self._subs) == len(self._names) and self._check_period < 1.0:
            # every topic subscribed: only late publishers are left to discover, rarely
            self.destroy_timer(self._check_timer)
            self._check_period = 1.0
            self._check_timer = self.create_timer(
                self._check_period, self._check, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _on_parameters_set(self, params: list) -> None:
        for p in params:
            if p.name == 'stop_after' and p.value > 0:
                self.set_stop_after(p.value)

    def set_stop_after(self, t: float) -> None:
        """Finish once every step topic's sequence reaches the step of time ``t``."""
        self._last_step = step_count(t, self.dt) if t > 0 else None
        for seq in self.sequences.values():
            seq.last_step = self._last_step

    # ---- set-up helpers ------------------------------------------------------------------
    def _select_topics(self, spec: str) -> list[topics.Topic]:
        if not spec.strip():
            return list(topics.RECORDED)
        by_name: dict[str, topics.Topic] = {}
        for t in topics.RECORDED:
            by_name[t.name] = t
            by_name[self.resolve_topic_name(t.name)] = t
        out: list[topics.Topic] = []
        for raw in spec.split(','):
            name = raw.strip()
            if not name:
                continue
            found = by_name.get(name)
            if found is None:
                msg = (f"invalid parameter 'topics' = {spec!r}: {name!r} is not a topic of the "
                       f"graph (allowed: {', '.join(x.name for x in topics.RECORDED)})")
                self.get_logger().fatal(msg)
                raise InvalidParametersExit(f'{self.get_name()}: {msg}')
            if found not in out:
                out.append(found)
        return out

    def _json_param(self, key: str, text: str, fatal: bool = False) -> str | None:
        if not text:
            return None
        try:
            value = json.loads(text)
            if not isinstance(value, dict):
                raise ValueError('not a JSON object')
        except ValueError as err:
            msg = f"invalid parameter '{key}' = {text[:60]!r}: allowed a JSON object ({err})"
            if fatal:
                self.get_logger().fatal(msg)
                raise InvalidParametersExit(f'{self.get_name()}: {msg}') from None
            self.get_logger().error(msg + '; not stored')
            return None
        return text

    def _incompatible(self, name: str, qos: Any) -> Callable[[Any], None]:
        durability = 'transient local' if qos.durability == DurabilityPolicy.TRANSIENT_LOCAL \
            else 'volatile'

        def callback(event: Any) -> None:
            self.get_logger().error(
                f'{name}: a publisher with incompatible QoS is not recorded (the recorder '
                f'subscribed reliable, {durability}, from the first publisher; last policy '
                f'kind {getattr(event, "last_policy_kind", "?")})', throttle_duration_sec=5.0)
        return callback

    def _make_callback(self, name: str, topic: topics.Topic) -> Callable[[bytes], None]:
        conn = self.writer.add_topic(name, topic.type)   # the connection added at start
        write = self.writer.write_connection
        stamp = stamp_reader(topic.type)
        seq = self.sequences.get(name)
        is_clock = topic is topics.CLOCK
        dt = self.dt
        frames_source, on_ground_truth = self.frames.source, self.frames.on_ground_truth

        def callback(raw: bytes) -> None:
            try:
                step = None
                if seq is not None:
                    try:
                        step = step_of_time(stamp(raw) * 1e-9, dt)
                    except MessageError as err:
                        n = self._bad.get(name, 0)
                        self._bad[name] = n + 1
                        if n == 0:
                            self.get_logger().warning(f'{name}: {err}; recorded, not a step')
                taken = seq is not None and step is not None and seq.offer(step, raw)
                if not taken and seq is not None:
                    self._rejections.note(name, seq)
                if is_clock and taken and step is not None:  # the run's own /clock: the timeline
                    self._sim_ns = step_ns(step, dt)
                t_ns = self._sim_ns
                write(conn, t_ns, raw)
                if name == frames_source:   # the /tf of this ground-truth message
                    on_ground_truth(raw, t_ns)
                if seq is not None and step is not None:
                    # the acknowledged step is the least newest over the topics, so it can
                    # move only when this topic is far enough ahead (or at the end)
                    newest, last = seq.newest, self._last_step
                    if (newest >= self.acknowledged + ACK_EVERY
                            or (last is not None and newest >= last)):
                        self._advanced()
                now = time.time()
                if self._wall_first is None:
                    self._wall_first = now
                self._wall_last = now
            except BagWriteError as err:
                self._write_failed(err)
            except BagError:
                return  # closed: a late message during shutdown
            except Exception as err:  # noqa: BLE001 - nothing a message holds may stop the bag
                n = self._errors.get(name, 0)
                self._errors[name] = n + 1
                if n == 0:
                    self.get_logger().error(f'{name}: message not recorded: '
                                            f'{type(err).__name__}: {err}')
        return callback

    def _write_failed(self, err: BagWriteError) -> None:
        """The bag's file refused a write (a full disk): stop recording, exit 2 with one line;
        ``close`` keeps what the file holds."""
        if self.failure is not None and self.failure_code == exit_codes.BAD_INPUT:
            return
        self.failure = f'{err} (recording stopped at simulated time {self._sim_ns * 1e-9:.2f} s)'
        self.failure_code = exit_codes.BAD_INPUT
        try:
            self.get_logger().error(self.failure)
        except Exception:  # noqa: BLE001 - the log may be on the full disk too
            pass

    def _advanced(self) -> None:
        # every topic has delivered up to ``done`` (in order, one publisher each): the plant
        # may run MAX_LEAD steps beyond it; a step never sent (a gap) does not hold it back
        self.acknowledge(min(s.newest for s in self._waited()), self._last_step)

    def _waited(self) -> list[StepSequence]:
        return waited(self.sequences, self._optional, self._live.__contains__)

    # ---- results -------------------------------------------------------------------------
    @property
    def counts(self) -> dict[str, int]:
        """Messages written so far, by resolved topic name."""
        return dict(self.writer.counts)

    def output_publishers(self) -> list[Any]:
        """``run_node`` waits at exit for the acknowledgements of these (every publisher)."""
        return list(self.publishers)

    @property
    def finished(self) -> bool:
        """True once ``stop_after`` > 0 and every step topic has delivered its last step (in
        sequence or after a gap, which the bag's completeness check then names)."""
        last = self._last_step
        return last is not None and all(s.newest >= last for s in self._waited())

    @property
    def closed(self) -> bool:
        return self._closed

    @property
    def write_failed(self) -> bool:
        """The bag's file refused a write (``failure`` says which file and why)."""
        return self.writer.error is not None and self.failure_code == exit_codes.BAD_INPUT

    def failure_line(self) -> str | None:
        """``failure``, and after ``close`` of a bag that could not be written what the bag
        holds: closed with its summary, or its whole chunks for ``quad-analyze --recover``."""
        if self.failure is None or not (self.write_failed and self._closed):
            return self.failure
        if self.writer.sound:
            kept = 'the bag is closed with the steps written before'
        else:
            kept = ('the bag holds the chunks written before, without its summary: read it '
                    'with quad-analyze --recover')
        return f'{self.failure}; {kept}'

    def close(self) -> None:
        """Store the custom data and close the bag (idempotent)."""
        if self._closed:
            return
        self._closed = True
        for sub in self._subs.values():
            try:
                self.destroy_subscription(sub)
            except Exception:  # noqa: BLE001 - closing must go on
                pass
        self._subs = {}
        for key, custom in (('metadata_json', PARAMETERS_KEY), ('run_json', RUN_KEY)):
            try:
                text = self.get_parameter(key).value
            except Exception:  # noqa: BLE001
                text = self.params[key]
            text = self._json_param(key, text)
            if text:
                self.writer.set_custom_data(custom, text)
        wall_end = time.time()
        info = {
            'bag_path': self.bag_path, 'storage': self.params['storage'],
            'message_counts': self.counts, 'unstamped_messages': dict(self._bad),
            'unrecorded_messages': dict(self._errors), 'acknowledged_step': self.acknowledged,
            # recorded, but not taken as the run's step (stale, duplicate, conflict, ...)
            'rejected_steps': {n: dict(q.skipped) for n, q in self.sequences.items()
                               if q.skipped},
            'wall_start': self._wall_start, 'wall_end': wall_end,
            'wall_first_message': self._wall_first, 'wall_last_message': self._wall_last,
            'wall_time': (None if self._wall_first is None or self._wall_last is None
                          else self._wall_last - self._wall_first),
        }
        self.writer.set_custom_data(RECORDER_KEY, json.dumps(info, sort_keys=True))
        self.writer.close()
        total = sum(info['message_counts'].values())
        try:
            self.get_logger().info(f'closed {self.bag_path}: {total} messages on '
                                   f'{len(info["message_counts"])} topics')
        except Exception:  # noqa: BLE001 - the logger may be gone at interpreter exit
            pass

    def destroy_node(self) -> None:
        self.close()
        super().destroy_node()


def drain(executor: Any, node: RecorderNode, max_seconds: float = 2.0,
          quiet_calls: int = 20) -> None:
    """Handle what the middleware already delivered: spin without blocking until
    ``quiet_calls`` calls in a row write nothing (or ``max_seconds`` pass)."""
    deadline = time.monotonic() + max_seconds
    quiet, last = 0, sum(node.writer.counts.values())
    while quiet < quiet_calls and time.monotonic() < deadline and rclpy.ok():
        executor.spin_once(timeout_sec=0.001)
        now = sum(node.writer.counts.values())
        quiet = quiet + 1 if now == last else 0
        last = now


def _settle(executor: Any, node: RecorderNode) -> None:
    """After the spin: write what the middleware already delivered (:func:`drain`), unless the
    bag refused a write; a failed recorder closes its bag now, so that its line says what the
    bag holds."""
    if not node.write_failed:
        drain(executor, node)
    if node.failure is not None:
        node.close()
        node.failure = node.failure_line()


def main(args: list[str] | None = None) -> int:
    """Run the recorder (``quad_ros.node_main.run_node``) until a stop signal (SIGINT,
    SIGTERM, SIGHUP), ROS shutdown, the launcher's death or ``stop_after``; exit 0 in all these
    cases, the bag always closed.

    Signals set a flag that the spin loop checks, so a signal never interrupts a write half
    way; then the messages already delivered are written (:func:`drain`), the subscriptions
    are destroyed and the bag is closed (custom data, MCAP summary, metadata.yaml).  Exit code
    2 for invalid parameters or arguments and for a bag file that cannot be written (a full
    disk), 1 for the start-up timeout.  ``--help`` prints the usage and exits 0 without
    creating a bag.
    """
    return run_node(RecorderNode, NODE_NAME, args,
                    ended=lambda node: node.finished or node.failure is not None,
                    settle=_settle)


if __name__ == '__main__':
    sys.exit(main())
