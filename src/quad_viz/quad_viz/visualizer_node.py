"""Visualizer node: the flown and reference paths, the vehicle and the wind, for RViz/Foxglove.

A sink (like the recorder, ``graph.VISUALIZER``): it subscribes to the ground truth, the
reference, the rotor speeds and the wind velocity, and publishes in frame ``world`` at every
step ``k`` that is a multiple of ``publish_every_steps`` (10: every 0.1 s of simulated time),
once it holds step ``k`` of all four, stamped ``k dt``:

* ``viz/path`` and ``viz/reference_path`` (``nav_msgs/Path``): one pose per published step
  (``path_max_poses`` at most, evenly thinned, the newest always last);
* ``viz/markers`` (``visualization_msgs/MarkerArray``): the body (ns ``body``), the four arms
  (ns ``arms``, ids 1-4, arm 1 at +x orange) and rotors (ns ``rotors``, id = rotor number, at
  SPEC section 2's positions, coloured white at hover speed, blue slower, red faster, magenta
  when saturated), and the wind velocity at the vehicle as an arrow (ns ``wind``);
* ``/tf`` (world -> base_link), where ``tf2_msgs`` is importable.

Inputs are read as the other sinks read them: raw CDR through ``quad_ros.codecs.sink_decoder``
with each topic's own ``StepSequence``, so rogue, stale or malformed messages never draw; a
sink that joined late (or lost messages) takes up the run where its messages continue.  It
never blocks the lockstep: a message of a step that does not draw costs a stamp read and a
sequence check (a few microseconds); the full decode and publishing happen only every
``publish_every_steps`` steps; the paths are serialized from cached per-pose bytes
(``path_cdr``).

Run: ``python -m quad_viz.visualizer_node --ros-args -r __ns:=/quad --params-file run.yaml``
(``ros2 run quad_viz visualizer``), or construct :class:`VisualizerNode` in one process.
"""
from __future__ import annotations

import struct
import sys
from collections import Counter
from typing import Any, Callable

from geometry_msgs.msg import Point
from rclpy.node import Node
from visualization_msgs.msg import Marker, MarkerArray

from quad_common import graph, topics
from quad_common.layouts import MessageError
from quad_common.rotors import hover_speed
from quad_common.steps import StepSequence, step_count
from quad_ros import cdr, codecs
from quad_ros.lockstep import message_class
from quad_ros.node_main import RunState, run_node
from quad_ros.qos import tf_qos, visualization_qos
from quad_ros.ros_params import declare_and_validate
from quad_ros.sim_clock import guard_sim_time
from quad_ros.sinks import LateSubscriptions, Rejections

from . import geometry as geo
from .path_cdr import PathEncoder

try:  # no Jazzy wheel of tf2_msgs on PyPI: /tf live only where it is installed
    from geometry_msgs.msg import TransformStamped
    from tf2_msgs.msg import TFMessage
except ImportError:  # pragma: no cover - depends on the installation
    TFMessage = None

SPEC = graph.VISUALIZER
#: Messages held ahead of a topic's sequence before the visualizer takes them up after a gap.
RESYNC_HELD = 20

#: Marker colours (RGBA).
BODY_COLOUR = (0.25, 0.25, 0.3, 1.0)
ARM_COLOUR = (0.35, 0.35, 0.35, 1.0)
FRONT_ARM_COLOUR = (1.0, 0.55, 0.0, 1.0)     # arm 1, body +x: the heading
WIND_COLOUR = (0.1, 0.75, 1.0, 1.0)


def _marker(ns: str, marker_id: int, kind: int, scale: tuple[float, float, float],
            colour: tuple[float, ...]) -> Marker:
    m = Marker()
    m.header.frame_id = topics.WORLD_FRAME
    m.ns, m.id, m.type, m.action = ns, marker_id, kind, Marker.ADD
    m.scale.x, m.scale.y, m.scale.z = scale
    m.color.r, m.color.g, m.color.b, m.color.a = colour
    m.pose.orientation.w = 1.0
    return m


def _set_pose(m: Marker, position: tuple[float, ...], q: tuple[float, ...]) -> None:
    p, o = m.pose.position, m.pose.orientation
    p.x, p.y, p.z = position
    o.x, o.y, o.z, o.w = q


class VisualizerNode(RunState, Node):
    """Paths, markers (and /tf) from the graph's topics; see the module docstring."""

    def __init__(self, node_name: str = SPEC.name, **kwargs: Any) -> None:
        kwargs.setdefault('namespace', topics.NAMESPACE)
        super().__init__(node_name, **kwargs)
        p = self.params = declare_and_validate(self, SPEC.name)
        self.dt = p['time_step']
        self.every = p['publish_every_steps']
        last_step = step_count(p['duration'], self.dt)
        self.sim_clock = guard_sim_time(self, self.dt, last_step)
        self.arm_length = p['arm_length']
        self.hover_speed = hover_speed(p['mass'], p['gravity'], p['thrust_coefficient'])
        self.colour_span = p['rotor_colour_span']
        self.arrow_scale = p['wind_arrow_scale']
        #: frames published, and the step of the last one
        self.published = 0
        self.last_frame: int | None = None
        self.rejected: Counter = Counter()
        self._rejections = Rejections(self)

        self.sequences = {t.key: StepSequence(last_step=last_step) for t in SPEC.inputs}
        self.last_step = last_step
        #: ``quad_ros.node_main.run_node`` reads these: a sink never fails the run
        self.failure: str | None = None
        self.failure_code = 0
        self.frames = geo.FrameAssembler([t.key for t in SPEC.inputs], self.every)
        self.path: geo.DecimatedPath = geo.DecimatedPath(p['path_max_poses'])
        self.reference_path: geo.DecimatedPath = geo.DecimatedPath(p['path_max_poses'])
        self._encoder = PathEncoder(topics.WORLD_FRAME)

        qos = visualization_qos()
        self._path_pub = self.create_publisher(message_class(topics.VIZ_PATH.type),
                                               topics.VIZ_PATH.name, qos)
        self._reference_pub = self.create_publisher(
            message_class(topics.VIZ_REFERENCE_PATH.type), topics.VIZ_REFERENCE_PATH.name, qos)
        self._marker_pub = self.create_publisher(MarkerArray, topics.VIZ_MARKERS.name, qos)
        self._tf_pub = None
        if TFMessage is not None:
            self._tf_pub = self.create_publisher(TFMessage, topics.TF.name, tf_qos())
            self._transform = TransformStamped()
            self._transform.header.frame_id = topics.WORLD_FRAME
            self._transform.child_frame_id = topics.BODY_FRAME
            self._tf_message = TFMessage(transforms=[self._transform])
        self._build_markers(geo.rotor_radius(p['rotor_area']))

        # as a sink (quad_ros.sinks): the publishers' history if this node matches late
        self._subs = LateSubscriptions(self, {t.name: (message_class(t.type), self._callback(t))
                                              for t in SPEC.inputs})
        self.get_logger().info(
            f'drawing every {self.every} steps in {topics.WORLD_FRAME}'
            + ('' if self._tf_pub else ' (no /tf: tf2_msgs is not importable)'))

    @property
    def finished(self) -> bool:
        """Every input has reached the run's last step: the last frame is out."""
        return all(q.next > self.last_step for q in self.sequences.values())

    # ---- markers ---------------------------------------------------------------------------
    def _build_markers(self, radius: float) -> None:
        arm = self.arm_length   # sizes in proportion to the arm (Table 1's l)
        self._body = _marker('body', 0, Marker.CUBE, (0.5 * arm, 0.5 * arm, 0.15 * arm),
                             BODY_COLOUR)
        self._arms = [_marker('arms', i + 1, Marker.CYLINDER, (0.06 * arm, 0.06 * arm, arm),
                              FRONT_ARM_COLOUR if i == 0 else ARM_COLOUR) for i in range(4)]
        self._rotors = [_marker('rotors', i + 1, Marker.CYLINDER,
                                (2.0 * radius, 2.0 * radius, 0.05 * arm), (1.0, 1.0, 1.0, 1.0))
                        for i in range(4)]
        self._wind = _marker('wind', 0, Marker.ARROW, (0.01, 0.025, 0.04), WIND_COLOUR)
        self._wind_points = (Point(), Point())
        self._wind.points = list(self._wind_points)
        self._all_markers = [self._body, *self._arms, *self._rotors, self._wind]
        self._marker_array = MarkerArray(markers=self._all_markers)

    def _update_markers(self, sec: int, nanosec: int, position: tuple[float, ...],
                        q: tuple[float, ...], rotors: Any, wind: Any) -> None:
        for m in self._all_markers:
            m.header.stamp.sec, m.header.stamp.nanosec = sec, nanosec
        _set_pose(self._body, position, q)
        for m, (centre, orientation) in zip(self._arms,
                                            geo.arm_poses(position, q, self.arm_length)):
            _set_pose(m, centre, orientation)
        speeds = (rotors.w1, rotors.w2, rotors.w3, rotors.w4)
        saturated = rotors.saturated > 0.5
        hubs = geo.rotor_positions(position, q, self.arm_length, lift=0.1 * self.arm_length)
        for m, hub, speed in zip(self._rotors, hubs, speeds):
            _set_pose(m, hub, q)
            c = m.color
            c.r, c.g, c.b, c.a = geo.rotor_colour(speed, self.hover_speed, self.colour_span,
                                                  saturated)
        tail, head = geo.wind_arrow(position, (wind.vx, wind.vy, wind.vz), self.arrow_scale)
        for point, xyz in zip(self._wind_points, (tail, head)):
            point.x, point.y, point.z = xyz
        self._wind.points = list(self._wind_points)

    # ---- inputs ----------------------------------------------------------------------------
    def _callback(self, topic: topics.Topic) -> Callable[[bytes], None]:
        """Each message's step from its stamp (as the recorder reads it); the full decode
        and checks of ``sink_decoder`` only at the steps that draw (one in ``every``)."""
        decode = codecs.sink_decoder(topic, self.dt)
        stamp_ns = cdr.stamp_reader(topic.type)
        step_of_time = codecs.step_of_time
        seq = self.sequences[topic.key]
        key = topic.key
        add = self.frames.add
        publish = self._publish
        dt, every = self.dt, self.every
        name = self.resolve_topic_name(topic.name)
        note = self._rejections.note

        def callback(buf: bytes) -> None:
            try:
                k = step_of_time(stamp_ns(buf) * 1e-9, dt)
                value = None
                if k % every == 0:
                    k, value = decode(buf)
            except (MessageError, ValueError, OverflowError, struct.error) as err:
                seq.reject('malformed')
                self._reject(topic, str(err))
                note(name, seq)
                return
            if seq.offer(k, buf, value):
                frame = add(key, k, value)
                if frame is not None:
                    publish(k, frame)
                return
            note(name, seq)
            if seq.ahead:
                for held_k, held in geo.resync(seq, RESYNC_HELD):
                    frame = add(key, held_k, held)
                    if frame is not None:
                        publish(held_k, frame)
        return callback

    def _reject(self, topic: topics.Topic, reason: str) -> None:
        self.rejected[topic.key] += 1
        self.get_logger().warning(f'{topic.name}: message rejected ({reason}); not drawn',
                                  throttle_duration_sec=5.0)

    # ---- output ----------------------------------------------------------------------------
    def _publish(self, k: int, frame: dict) -> None:
        sec, nanosec = codecs.stamp_parts(k, self.dt)
        t_ns = sec * 1_000_000_000 + nanosec
        gt = frame[topics.GROUND_TRUTH.key]
        ref = frame[topics.REFERENCE.key]
        position = (gt.x, gt.y, gt.z)
        q = (gt.qx, gt.qy, gt.qz, gt.qw)
        encoder = self._encoder
        self.path.add(encoder.pose(t_ns, position + q))
        self.reference_path.add(
            encoder.pose(t_ns, (ref.x, ref.y, ref.z) + geo.yaw_quaternion_xyzw(ref.yaw)))
        self._path_pub.publish(encoder.message(t_ns, self.path.items()))
        self._reference_pub.publish(encoder.message(t_ns, self.reference_path.items()))
        self._update_markers(sec, nanosec, position, q, frame[topics.ROTOR_SPEEDS.key],
                             frame[topics.WIND_VELOCITY.key])
        self._marker_pub.publish(self._marker_array)
        if self._tf_pub is not None:
            tr = self._transform
            tr.header.stamp.sec, tr.header.stamp.nanosec = sec, nanosec
            v, r = tr.transform.translation, tr.transform.rotation
            v.x, v.y, v.z = position
            r.x, r.y, r.z, r.w = q
            self._tf_pub.publish(self._tf_message)
        self.published += 1
        self.last_frame = k


def main(args: list[str] | None = None) -> int:
    """Run the visualizer alone (``ros2 run quad_viz visualizer``); ``--help`` prints its usage
    and every parameter it declares (``node_usage``, as the other nodes do) and exits 0."""
    return run_node(VisualizerNode, SPEC.name, args)


if __name__ == '__main__':
    sys.exit(main())
