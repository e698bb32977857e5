"""Topic names, message types and the lockstep QoS of the graph, defined once.

Names are relative, so they land under the nodes' namespace (``/quad`` by default) and can
be remapped with ``--ros-args -r``; ``/clock`` is absolute as ROS requires.
"""
from __future__ import annotations

from dataclasses import dataclass

from . import layouts

NAMESPACE = 'quad'

#: Frames (REP 105): pose in ``world`` (ENU, REP 103), twist in the body frame ``base_link`` (FLU).
WORLD_FRAME = 'world'
BODY_FRAME = 'base_link'

#: Depth of every reliable lockstep queue: large enough that a plant running far ahead of a
#: slow subscriber (the recorder) never drops a message.
LOCKSTEP_DEPTH = 1000


@dataclass(frozen=True)
class Topic:
    """A topic of the graph: name, ROS type string, publisher, subscribers, array layout."""

    name: str
    type: str
    publisher: str
    subscribers: tuple[str, ...]
    layout: layouts.Layout | None = None
    description: str = ''


CLOCK = Topic('/clock', 'rosgraph_msgs/msg/Clock', 'plant', ('reference', 'all (sim time)'),
              description='simulated time, one tick per step')
ODOMETRY = Topic('odometry', 'nav_msgs/msg/Odometry', 'plant',
                 ('wind', 'position_controller', 'attitude_controller'),
                 description='state at the step: pose in world, twist in base_link')
WIND_WRENCH = Topic('wind_wrench', 'geometry_msgs/msg/WrenchStamped', 'plant', (),
                    description='wind force and torque the plant applied over the step '
                    '(base_link); ground truth for the observers')
ROTOR_SPEEDS = Topic('rotor_speeds', 'std_msgs/msg/Float64MultiArray', 'plant', (),
                     layouts.ROTOR_SPEEDS, 'rotor speeds applied over the step, saturation flag')
WIND_VELOCITY = Topic('wind_velocity', 'std_msgs/msg/Float64MultiArray', 'wind', ('plant',),
                      layouts.WIND_VELOCITY, 'wind velocity in world and the raw Dryden u, v, w')
REFERENCE = Topic('reference', 'std_msgs/msg/Float64MultiArray', 'reference',
                  ('position_controller',), layouts.REFERENCE,
                  'reference position, velocity, acceleration, yaw, yaw rate')
ATTITUDE_SETPOINT = Topic('attitude_setpoint', 'std_msgs/msg/Float64MultiArray',
                          'position_controller', ('attitude_controller',),
                          layouts.ATTITUDE_SETPOINT, 'reference roll, pitch, yaw and thrust U1')
POSITION_OBSERVER = Topic('position_observer', 'std_msgs/msg/Float64MultiArray',
                          'position_controller', (), layouts.POSITION_OBSERVER,
                          'LESO states per axis (position, velocity, disturbance m/s^2)')
CONTROL = Topic('control', 'geometry_msgs/msg/WrenchStamped', 'attitude_controller', ('plant',),
                description='force.z = U1, torque = [U2, U3, U4] (base_link)')
ATTITUDE_OBSERVER = Topic('attitude_observer', 'std_msgs/msg/Float64MultiArray',
                          'attitude_controller', (), layouts.ATTITUDE_OBSERVER,
                          'LESO states per angle (angle, rate, disturbance rad/s^2)')

RECORDER_READY = Topic('recorder_ready', 'std_msgs/msg/Empty', 'recorder', ('plant',),
                       description='once: the recorder has discovered a publisher on every '
                       'topic it records (the plant starts after it when wait_for_recorder)')

#: Every topic of the graph's data (what the recorder records by default).
ALL = (CLOCK, ODOMETRY, WIND_WRENCH, ROTOR_SPEEDS, WIND_VELOCITY, REFERENCE, ATTITUDE_SETPOINT,
       POSITION_OBSERVER, CONTROL, ATTITUDE_OBSERVER)

#: Topics published once per step (100 Hz at dt = 0.01 s), everything but /clock.
STEP_TOPICS = tuple(t for t in ALL if t is not CLOCK)


def resolved(topic: Topic, namespace: str = NAMESPACE) -> str:
    """Fully qualified name of ``topic`` under ``namespace``."""
    if topic.name.startswith('/'):
        return topic.name
    ns = namespace.strip('/')
    return f'/{ns}/{topic.name}' if ns else f'/{topic.name}'
