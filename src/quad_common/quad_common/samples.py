"""Named step types: what one node hands the next for one step, field by field.

Each type is a ``NamedTuple`` of floats, so the hot path keeps tuple speed while code reads
``ref.az`` instead of ``ref[8]``.  The ``Float64MultiArray`` layouts of ``layouts`` are
derived from these (time ``t`` first, then these fields), and the record columns of
``records`` too, so a field order is written exactly once.  No ROS import.
"""
from __future__ import annotations

from typing import NamedTuple


class OdometryRow(NamedTuple):
    """The 13 numbers of a nav_msgs/Odometry: pose in ``world``, twist in ``base_link``.

    The quaternion is in ROS order (x, y, z, w); ``vx, vy, vz`` is the body-frame linear
    velocity and ``wx, wy, wz`` the body rates (REP 105: the twist is in the child frame).
    """

    x: float
    y: float
    z: float
    qx: float
    qy: float
    qz: float
    qw: float
    vx: float
    vy: float
    vz: float
    wx: float
    wy: float
    wz: float


class WrenchRow(NamedTuple):
    """Force then torque of a geometry_msgs/Wrench (frame given by the message header)."""

    fx: float
    fy: float
    fz: float
    tx: float
    ty: float
    tz: float


class ControlInput(NamedTuple):
    """The paper's inputs: collective thrust U1 (N) and body moments U2..U4 (N m)."""

    thrust: float
    roll_moment: float
    pitch_moment: float
    yaw_moment: float

    def wrench(self) -> WrenchRow:
        """As published on ``control``: force (0, 0, U1), torque (U2, U3, U4), base_link."""
        return WrenchRow(0.0, 0.0, self.thrust, self.roll_moment, self.pitch_moment,
                         self.yaw_moment)

    @classmethod
    def from_wrench(cls, row: WrenchRow | tuple) -> 'ControlInput':
        """Inverse of :meth:`wrench` (the force's x and y are not inputs of this model)."""
        return cls._make(row[2:6])


class ReferenceSample(NamedTuple):
    """Reference of one step: position, velocity, acceleration (world), yaw and its rate."""

    x: float
    y: float
    z: float
    vx: float
    vy: float
    vz: float
    ax: float
    ay: float
    az: float
    yaw: float
    yaw_rate: float


class AttitudeSetpoint(NamedTuple):
    """Position law -> attitude law: reference roll, pitch, yaw (rad) and thrust U1 (N)."""

    roll: float
    pitch: float
    yaw: float
    thrust: float


class WindSample(NamedTuple):
    """Wind of one step: velocity in ``world`` and the raw turbulence u, v, w (mean-wind axes)."""

    vx: float
    vy: float
    vz: float
    u: float
    v: float
    w: float


class RotorSpeeds(NamedTuple):
    """Rotor speeds (rad/s) the plant applied over the step and a saturation flag (1.0/0.0)."""

    w1: float
    w2: float
    w3: float
    w4: float
    saturated: float


class PositionObserverRow(NamedTuple):
    """Position LESO states per axis: position, velocity, total disturbance (m/s^2)."""

    x: float
    vx: float
    dx: float
    y: float
    vy: float
    dy: float
    z: float
    vz: float
    dz: float


class AttitudeObserverRow(NamedTuple):
    """Attitude LESO states per angle: angle, rate, total disturbance (rad/s^2)."""

    roll: float
    roll_rate: float
    d_roll: float
    pitch: float
    pitch_rate: float
    d_pitch: float
    yaw: float
    yaw_rate: float
    d_yaw: float


class AttitudeCommand(NamedTuple):
    """What an attitude law returns: the control and the virtual input it applies.

    ``virtual`` is the angular acceleration command V2..V4 in the paper's feedback-linearised
    coordinates (eq 27); the attitude observers are fed it (SPEC section 7), whatever the law.
    """

    control: ControlInput
    virtual: tuple[float, float, float]


Vec3 = tuple[float, float, float]
