"""Topics of the graph, defined once: name, message type, value type, meaning.

Names are relative, so they land under the nodes' namespace (``/quad`` by default) and can
be remapped with ``--ros-args -r``; ``/clock`` is absolute as ROS requires.  Who publishes
and who subscribes each topic is the node table's business (``graph``).  Each step topic's
value is one named step type of ``samples`` (also its record row); ``key`` is its short name
in records, bags read back and the lockstep cores.
"""
from __future__ import annotations

import builtins
from dataclasses import dataclass

from . import layouts, samples

NAMESPACE = 'quad'

#: Frames (REP 105): pose in ``world`` (ENU, REP 103), twist in the body frame ``base_link`` (FLU).
WORLD_FRAME = 'world'
BODY_FRAME = 'base_link'

ODOMETRY_TYPE = 'nav_msgs/msg/Odometry'
WRENCH_TYPE = 'geometry_msgs/msg/WrenchStamped'
ARRAY_TYPE = 'std_msgs/msg/Float64MultiArray'
CLOCK_TYPE = 'rosgraph_msgs/msg/Clock'


@dataclass(frozen=True)
class Topic:
    """One topic: relative (or absolute) name, ROS type, the value it carries."""

    name: str
    type: str
    sample: builtins.type | None = None      # `type` is the ROS type field here
    layout: layouts.Layout | None = None
    description: str = ''
    #: one message per simulation step (everything but /clock and the bookkeeping topics)
    per_step: bool = True
    #: short name in records and cores (default: the last path element, e.g. 'odometry')
    short: str = ''

    @property
    def key(self) -> str:
        """Short name (records, cores)."""
        return self.short or self.name.rsplit('/', 1)[-1]

    @property
    def fields(self) -> tuple[str, ...]:
        """Record columns: the sample's fields (for arrays, the layout without ``t``)."""
        sample = self.sample        # a NamedTuple class (its _fields are not in `type`)
        return tuple(sample._fields) if sample is not None else ()  # type: ignore[attr-defined]


def _array(name: str, layout: layouts.Layout, description: str) -> Topic:
    return Topic(name, ARRAY_TYPE, layout.sample, layout, description)


CLOCK = Topic('/clock', CLOCK_TYPE, None, None, 'simulated time, one tick per step',
              per_step=False)
GROUND_TRUTH = Topic('ground_truth/odometry', ODOMETRY_TYPE, samples.OdometryRow, None,
                     'true state at the step: pose in world, twist in base_link',
                     short='ground_truth')
ODOMETRY = Topic('odometry', ODOMETRY_TYPE, samples.OdometryRow, None,
                 'measured state at the step (the sensor model of the truth): pose in world, '
                 'twist in base_link, covariances of the sensor model')
WIND_WRENCH = Topic('wind_wrench', WRENCH_TYPE, samples.WrenchRow, None,
                    'wind force and torque the plant applied over the step (base_link); '
                    'ground truth for the observers')
ROTOR_SPEEDS = _array('rotor_speeds', layouts.ROTOR_SPEEDS,
                      'rotor speeds applied over the step, saturation flag')
WIND_VELOCITY = _array('wind_velocity', layouts.WIND_VELOCITY,
                       'wind velocity in world and the raw Dryden u, v, w')
REFERENCE = _array('reference', layouts.REFERENCE,
                   'reference position, velocity, acceleration, yaw, yaw rate')
ATTITUDE_SETPOINT = _array('attitude_setpoint', layouts.ATTITUDE_SETPOINT,
                           'reference roll, pitch, yaw and thrust U1')
POSITION_OBSERVER = _array('position_observer', layouts.POSITION_OBSERVER,
                           'LESO states per axis (position, velocity, disturbance m/s^2)')
CONTROL = Topic('control', WRENCH_TYPE, samples.WrenchRow, None,
                'force.z = U1, torque = [U2, U3, U4] (base_link)')
ATTITUDE_OBSERVER = _array('attitude_observer', layouts.ATTITUDE_OBSERVER,
                           'LESO states per angle (angle, rate, disturbance rad/s^2)')

GRAPH_READY = Topic('graph_ready', 'std_msgs/msg/String', None, None,
                    "once per node: its name, when each of its inputs has exactly its one "
                    'publisher matched and each output its subscribers (step 0 waits for all)',
                    per_step=False)
NODE_CLAIMS = Topic('node_claims', 'std_msgs/msg/String', None, None,
                    "per lockstep node: '<name> <start time ns> <pid>', again with ' running' "
                    'once it is in the run; of two copies of one node on a domain one in the '
                    'run stays, else the earlier claim; the other exits 2',
                    per_step=False)
RECORD_PROGRESS = Topic('record_progress', 'std_msgs/msg/Int64', None, None,
                        'the last step the recorder has written on every topic (-1: none yet); '
                        'the plant runs at most MAX_LEAD steps ahead of it',
                        per_step=False)

#: Every topic of the graph's data (what the recorder records by default).
ALL = (CLOCK, GROUND_TRUTH, ODOMETRY, WIND_WRENCH, ROTOR_SPEEDS, WIND_VELOCITY, REFERENCE,
       ATTITUDE_SETPOINT, POSITION_OBSERVER, CONTROL, ATTITUDE_OBSERVER)

#: Parameter changes of every node (rclpy publishes them): recorded, so that a gain changed
#: at run time is in the bag.
PARAMETER_EVENTS = Topic('/parameter_events', 'rcl_interfaces/msg/ParameterEvent', None, None,
                         "every node's parameter changes (rclpy)", per_step=False)

#: What the recorder records by default.
RECORDED = ALL + (PARAMETER_EVENTS,)

#: Topics published once per step (100 Hz at dt = 0.01 s), everything but /clock.
STEP_TOPICS = tuple(t for t in ALL if t.per_step)

BY_KEY = {t.key: t for t in STEP_TOPICS}

#: Topics that bags written before they existed lack, and what stands in for them there
#: (before the sensor models, the odometry was the truth).
STAND_INS = {GROUND_TRUTH: ODOMETRY}


def resolved(topic: Topic, namespace: str = NAMESPACE) -> str:
    """Fully qualified name of ``topic`` under ``namespace``."""
    if topic.name.startswith('/'):
        return topic.name
    ns = namespace.strip('/')
    return f'/{ns}/{topic.name}' if ns else f'/{topic.name}'


# --- Visualisation (issue 12): the visualizer's outputs and /tf ------------------------------
# Not step topics and not in ``ALL``: no lockstep node reads them, the recorder's readiness and
# ``stop_after`` do not wait for them (``quad_recording.tf_frames`` records them when present).
TF_TYPE = 'tf2_msgs/msg/TFMessage'
PATH_TYPE = 'nav_msgs/msg/Path'
MARKER_ARRAY_TYPE = 'visualization_msgs/msg/MarkerArray'

TF = Topic('/tf', TF_TYPE, None, None,
           'world -> base_link from the ground truth: in the bag one per step (written by the '
           'recorder), live every publish_every_steps where tf2_msgs is importable',
           per_step=False)
VIZ_PATH = Topic('viz/path', PATH_TYPE, None, None,
                 'flown path (ground truth) in world, every publish_every_steps steps',
                 per_step=False, short='viz_path')
VIZ_REFERENCE_PATH = Topic('viz/reference_path', PATH_TYPE, None, None,
                           'reference path in world, every publish_every_steps steps',
                           per_step=False, short='viz_reference_path')
VIZ_MARKERS = Topic('viz/markers', MARKER_ARRAY_TYPE, None, None,
                    'body, four arms, rotors coloured by speed, wind arrow (world), every '
                    'publish_every_steps steps', per_step=False, short='viz_markers')

#: The visualizer's topics (recorded when a visualizer publishes them).
VIZ = (VIZ_PATH, VIZ_REFERENCE_PATH, VIZ_MARKERS)
# --- end of the visualisation block -----------------------------------------------------------


# --- Missions (issue 22): what any node may send the reference node --------------------------
# Not step topics and not in ``ALL``: sent at any time by any publisher (best effort or
# reliable), applied by the reference at the next step it computes (docs/missions.md).
TRAJECTORY_TYPE = 'trajectory_msgs/msg/MultiDOFJointTrajectory'
POSE_STAMPED_TYPE = 'geometry_msgs/msg/PoseStamped'

MISSION_PATH = Topic('mission/path', PATH_TYPE, None, None,
                     'waypoints (world): pose stamps are absolute times on the simulated clock, '
                     'or all zero for the speed limits', per_step=False, short='mission_path')
MISSION_TRAJECTORY = Topic('mission/trajectory', TRAJECTORY_TYPE, None, None,
                           'trajectory points (world): transforms[0], velocities[0], '
                           'accelerations[0] at time_from_start after the header stamp',
                           per_step=False, short='mission_trajectory')
MISSION_GOAL = Topic('mission/goal', POSE_STAMPED_TYPE, None, None,
                     'go to this pose (world) along one minimum-jerk segment within the limits',
                     per_step=False, short='mission_goal')

#: The reference node's mission inputs.
MISSIONS = (MISSION_PATH, MISSION_TRAJECTORY, MISSION_GOAL)
# --- end of the missions block ----------------------------------------------------------------
