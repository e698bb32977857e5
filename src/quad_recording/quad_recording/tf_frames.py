"""/tf in the bag (world -> base_link from the ground truth) and the visualizer's topics.

The recorder calls :class:`RecorderFrames` (its only hook, in ``recorder_node``):

* ``/tf`` (``tf2_msgs/msg/TFMessage``): one transform per accepted ground-truth message,
  ``world`` -> ``base_link`` at the true pose, stamped with its step time (logged, as every
  message, at the recorder's receive time on the simulated clock), so a bag opened in
  Foxglove or played to RViz shows the vehicle move.  No tf2_msgs wheel exists for Jazzy on
  PyPI, so the bytes are encoded directly (``cdr.encode_transform``), and a test checks them
  against the rosbags type store's serializer (ROS 2 Jazzy definitions).  Written when the
  ground truth is recorded.
* The visualizer's paths and markers (``topics.VIZ``), recorded as they arrive once a
  visualizer publishes them (a topic enters the bag with its first message, as with rosbag2),
  when the recorder records every topic.  They are not step topics: the recorder's readiness
  and ``stop_after`` do not wait for them.
"""
from __future__ import annotations

import math
import struct
from typing import Any, Callable, Sequence

from quad_common import topics
from quad_common.layouts import MessageError
from quad_ros import cdr
from quad_ros.qos import tf_qos, visualization_qos

from .bag_writer import BagError, BagWriter
from .offered_qos import offered_qos

#: Bag and live topic of the transforms (absolute: tf is global, like /clock).
TF_TOPIC = topics.TF.name
_ONE_BILLION = 1_000_000_000


def tf_message(row: Sequence[float], stamp_ns: int, typestore: Any) -> Any:
    """The rosbags ``TFMessage`` of one ground-truth odometry row (x, y, z, qx, qy, qz, qw,
    ...): ``world`` -> ``base_link`` stamped ``stamp_ns``."""
    t = typestore.types
    stamp = t['builtin_interfaces/msg/Time'](sec=stamp_ns // _ONE_BILLION,
                                             nanosec=stamp_ns % _ONE_BILLION)
    transform = t['geometry_msgs/msg/Transform'](
        translation=t['geometry_msgs/msg/Vector3'](x=float(row[0]), y=float(row[1]),
                                                   z=float(row[2])),
        rotation=t['geometry_msgs/msg/Quaternion'](x=float(row[3]), y=float(row[4]),
                                                   z=float(row[5]), w=float(row[6])))
    header = t['std_msgs/msg/Header'](stamp=stamp, frame_id=topics.WORLD_FRAME)
    return t[topics.TF_TYPE](transforms=[t['geometry_msgs/msg/TransformStamped'](
        header=header, child_frame_id=topics.BODY_FRAME, transform=transform)])


def tf_message_bytes(row: Sequence[float], stamp_ns: int, typestore: Any = None) -> bytes:
    """CDR bytes of :func:`tf_message` (rosbags' serializer, ROS 2 Jazzy type store)."""
    if typestore is None:
        typestore = jazzy_typestore()
    return bytes(typestore.serialize_cdr(tf_message(row, stamp_ns, typestore), topics.TF_TYPE))


def tf_bytes(row: Sequence[float], stamp_ns: int) -> bytes:
    """The same bytes as :func:`tf_message_bytes`, encoded directly (``cdr.encode_transform``:
    1.5 us instead of the serializer's 12 here)."""
    return cdr.encode_transform(row, stamp_ns // _ONE_BILLION, stamp_ns % _ONE_BILLION,
                                topics.WORLD_FRAME, topics.BODY_FRAME)


def jazzy_typestore() -> Any:
    from rosbags.typesys import Stores, get_typestore
    return get_typestore(Stores.ROS2_JAZZY)


class TfFrames:
    """Writes /tf to ``writer`` for each ground-truth message it is handed."""

    def __init__(self, writer: BagWriter) -> None:
        self.writer = writer
        self.connection = writer.add_topic(TF_TOPIC, topics.TF_TYPE, qos=tf_qos())
        self.written = 0
        #: ground-truth messages not turned into a transform, by reason
        self.skipped: dict[str, int] = {}
        self._last_ns = -1

    def _skip(self, reason: str) -> None:
        self.skipped[reason] = self.skipped.get(reason, 0) + 1

    def on_ground_truth(self, raw: bytes, log_ns: int) -> bool:
        """Write the transform of the serialized ground-truth odometry ``raw``, stamped with
        its header stamp and logged at ``log_ns`` (the recorder's receive time); one per step:
        a stamp not after the last one is skipped."""
        try:
            (sec, nsec), _frame, _child, row = cdr.decode_odometry(raw)
        except (MessageError, ValueError, struct.error):
            self._skip('malformed')
            return False
        t_ns = sec * _ONE_BILLION + nsec
        if t_ns <= self._last_ns:
            self._skip('not_after_last')
            return False
        if not all(math.isfinite(v) for v in row[:7]):
            self._skip('not_finite')
            return False
        try:
            self.writer.write_connection(self.connection, log_ns, tf_bytes(row, t_ns))
        except BagError:
            return False  # closed: a late message during shutdown
        self._last_ns = t_ns
        self.written += 1
        return True


def _marker_array_stamp_ns(buf: bytes) -> int:
    """Stamp of the first marker of a serialized MarkerArray (its header follows the
    sequence length)."""
    cdr.check_encapsulation(buf)
    if len(buf) < 16 or struct.unpack_from('<I', buf, 4)[0] == 0:
        raise MessageError('no marker to take a stamp from')
    sec, nsec = struct.unpack_from('<iI', buf, 8)
    if sec < 0 or nsec >= _ONE_BILLION:
        raise MessageError(f'time stamp {sec} s {nsec} ns is not a valid simulated time')
    return sec * _ONE_BILLION + nsec


def viz_stamp_reader(topic: topics.Topic) -> Callable[[bytes], int]:
    """``f(buf) -> ns``: the stamp of a serialized message of a visualizer topic."""
    if topic.type == topics.MARKER_ARRAY_TYPE:
        return _marker_array_stamp_ns
    return cdr.time_stamp_ns  # nav_msgs/Path: header first


class RecorderFrames:
    """The recorder's issue-12 additions: /tf from the ground truth and the visualizer's
    topics.  ``source`` is the resolved ground-truth topic (None when not recorded): the
    recorder calls ``on_ground_truth(raw, log_ns)`` for each message of it that it writes.
    ``clock_ns()`` is the recorder's receive time on the simulated clock (every bag time)."""

    def __init__(self, node: Any, writer: BagWriter, selected: Sequence[topics.Topic],
                 clock_ns: Callable[[], int] = lambda: 0) -> None:
        self.node = node
        self.writer = writer
        self.clock_ns = clock_ns
        self.source: str | None = None
        self.tf: TfFrames | None = None
        if topics.GROUND_TRUTH in selected:
            self.source = node.resolve_topic_name(topics.GROUND_TRUTH.name)
            self.tf = TfFrames(writer)
        self.unstamped: dict[str, int] = {}
        self._subs: list[Any] = []
        if set(selected) >= set(topics.ALL):
            for topic in topics.VIZ:
                self._subscribe(topic)

    def on_ground_truth(self, raw: bytes, log_ns: int) -> None:
        if self.tf is not None:
            self.tf.on_ground_truth(raw, log_ns)

    def _subscribe(self, topic: topics.Topic) -> None:
        from quad_ros.lockstep import message_class
        name = self.node.resolve_topic_name(topic.name)
        try:
            msg_class = message_class(topic.type)
        except (ImportError, AttributeError):  # e.g. visualization_msgs not installed
            self.node.get_logger().warning(f'{name} ({topic.type}) is not recorded: its '
                                           'message package is not importable')
            return
        stamp = viz_stamp_reader(topic)
        state: dict[str, Any] = {'conn': None}
        writer, clock_ns = self.writer, self.clock_ns

        def callback(raw: bytes) -> None:
            try:
                stamp(raw)
            except (MessageError, struct.error):   # recorded all the same, and counted
                self.unstamped[name] = self.unstamped.get(name, 0) + 1
            try:
                if state['conn'] is None:  # the topic enters the bag with its first message
                    state['conn'] = writer.add_topic(name, topic.type, qos=offered_qos(topic))
                writer.write_connection(state['conn'], clock_ns(), raw)
            except BagError:
                return  # closed: a late message during shutdown

        self._subs.append(self.node.create_subscription(
            msg_class, name, callback, visualization_qos(), raw=True))

    def close(self) -> None:
        """Stop recording the visualizer's topics (the recorder's subscriptions end too)."""
        for sub in self._subs:
            try:
                self.node.destroy_subscription(sub)
            except Exception:
                pass
        self._subs = []
