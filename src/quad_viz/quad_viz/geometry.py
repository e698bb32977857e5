"""What the visualizer draws, as plain numbers: vehicle geometry, rotor colours, paths, frames.

No ROS import (the node turns these into messages).  Quaternions are ``(x, y, z, w)`` (ROS
order, as in ``OdometryRow``), vectors ``(x, y, z)``; poses are in ``world`` (ENU, REP 103),
the body frame is ``base_link`` (FLU).  Plain floats instead of numpy: the vectors are three
long and numpy's per-call overhead would dominate.
"""
from __future__ import annotations

import math
from typing import Any, Generic, Hashable, Iterable, Sequence, TypeVar

from quad_common.finite import clamp
from quad_common.rotations import quaternion_product_xyzw
from quad_common.rotors import ARM_YAWS, ROTOR_DIRECTIONS
from quad_common.steps import StepSequence

Vec = tuple[float, float, float]
Quat = tuple[float, float, float, float]
Rgba = tuple[float, float, float, float]

#: Colour of a rotor whose speed was clamped at the limit (magenta: not on the blue-red scale).
SATURATED: Rgba = (1.0, 0.0, 1.0, 1.0)


# --- rotations -------------------------------------------------------------------------------
def axis_angle_quaternion_xyzw(axis: Sequence[float], angle: float) -> Quat:
    """Rotation by ``angle`` (rad) about the unit vector ``axis``."""
    s = math.sin(0.5 * angle)
    return (axis[0] * s, axis[1] * s, axis[2] * s, math.cos(0.5 * angle))


def yaw_quaternion_xyzw(yaw: float) -> Quat:
    """Rotation by ``yaw`` about world z (the reference's heading)."""
    return (0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw))


def rotate_xyzw(q: Sequence[float], v: Sequence[float]) -> Vec:
    """``R(q) v`` for a unit quaternion ``q`` (v' = v + 2w (u x v) + 2 u x (u x v))."""
    x, y, z, w = q
    vx, vy, vz = v
    cx, cy, cz = y * vz - z * vy, z * vx - x * vz, x * vy - y * vx
    dx, dy, dz = y * cz - z * cy, z * cx - x * cz, x * cy - y * cx
    return (vx + 2.0 * (w * cx + dx), vy + 2.0 * (w * cy + dy), vz + 2.0 * (w * cz + dz))


def body_to_world(position: Sequence[float], q: Sequence[float], v_body: Sequence[float]) -> Vec:
    """The world point of the body-frame point ``v_body``."""
    r = rotate_xyzw(q, v_body)
    return (position[0] + r[0], position[1] + r[1], position[2] + r[2])


# --- the vehicle -------------------------------------------------------------------------------
def rotor_positions(position: Sequence[float], q: Sequence[float], arm_length: float,
                    lift: float = 0.0) -> tuple[Vec, ...]:
    """World positions of rotors 1..4 (SPEC section 2), ``lift`` above the arms (body z)."""
    return tuple(body_to_world(position, q, (arm_length * d[0], arm_length * d[1], lift))
                 for d in ROTOR_DIRECTIONS)


#: A cylinder marker's axis is its z axis: turning z onto body +x (a pitch of +90 degrees)
#: and then yawing by ``ARM_YAWS[i]`` lays it along arm i.
_Z_TO_X = axis_angle_quaternion_xyzw((0.0, 1.0, 0.0), 0.5 * math.pi)
ARM_ORIENTATIONS: tuple[Quat, ...] = tuple(
    quaternion_product_xyzw(axis_angle_quaternion_xyzw((0.0, 0.0, 1.0), yaw), _Z_TO_X)
    for yaw in ARM_YAWS)


def arm_poses(position: Sequence[float], q: Sequence[float], arm_length: float
              ) -> tuple[tuple[Vec, Quat], ...]:
    """(centre, orientation) in world of a cylinder along each arm, centre to rotor i."""
    half = 0.5 * arm_length
    return tuple((body_to_world(position, q, (half * d[0], half * d[1], 0.0)),
                  quaternion_product_xyzw(q, arm))
                 for d, arm in zip(ROTOR_DIRECTIONS, ARM_ORIENTATIONS))


def rotor_radius(rotor_area: float) -> float:
    """Radius of a propeller disk of area ``rotor_area`` (Table 1's A)."""
    return math.sqrt(rotor_area / math.pi)


def rotor_colour(speed: float, hover: float, span: float, saturated: bool = False) -> Rgba:
    """Diverging colour map: white at ``hover``, blue ``span`` below, red ``span`` above
    (clamped beyond); magenta when the plant clamped the rotor speeds this step."""
    if saturated:
        return SATURATED
    s = clamp((speed - hover) / span, -1.0, 1.0)
    if s <= 0.0:
        return (1.0 + s, 1.0 + s, 1.0, 1.0)
    return (1.0, 1.0 - s, 1.0 - s, 1.0)


def wind_arrow(position: Sequence[float], wind: Sequence[float], scale: float) -> tuple[Vec, Vec]:
    """(tail, head) of an arrow from the vehicle along the wind velocity (world), ``scale`` m
    per m/s."""
    tail = (float(position[0]), float(position[1]), float(position[2]))
    return tail, (tail[0] + scale * wind[0], tail[1] + scale * wind[1], tail[2] + scale * wind[2])


# --- paths --------------------------------------------------------------------------------------
T = TypeVar('T')


class DecimatedPath(Generic[T]):
    """A path of at most ``max_items`` poses that keeps covering the whole run.

    Poses are offered in order, one per published frame.  While the path is short every pose
    is kept; when it would exceed ``max_items``, every other kept pose is dropped and from then
    on only every other offered pose is kept (the stride doubles), so the kept poses stay
    evenly spaced in time.  The newest pose offered is always the path's last (as a ``tail``
    until the stride keeps one), so the path ends at the vehicle.
    """

    def __init__(self, max_items: int) -> None:
        if max_items < 2:
            raise ValueError(f'max_items must be at least 2 (got {max_items})')
        self.max_items = max_items
        self.stride = 1
        self.offered = 0
        self._kept: list[T] = []
        self._tail: T | None = None

    def add(self, item: T) -> None:
        index = self.offered
        self.offered += 1
        if index % self.stride:
            self._tail = item
            return
        self._tail = None
        self._kept.append(item)
        if len(self._kept) + 1 > self.max_items:   # room for a tail
            newest = self._kept[-1]
            self._kept = self._kept[::2]
            self.stride *= 2
            if (len(self._kept) - 1) * self.stride != index:   # the newest was dropped
                self._tail = newest

    def items(self) -> list[T]:
        """The kept poses, then the newest one if it is not kept."""
        return self._kept + [self._tail] if self._tail is not None else list(self._kept)

    def __len__(self) -> int:
        return len(self._kept) + (self._tail is not None)


# --- which messages draw -------------------------------------------------------------------------
def resync(seq: StepSequence, min_held: int) -> list[tuple[int, Any]]:
    """Once ``seq`` holds at least ``min_held`` messages ahead of its next step, the steps
    before them were lost (the sink joined late or fell behind: a rogue message is one, not a
    run of them): accept the contiguous run of held messages from the oldest one, counting the
    steps skipped as a gap, and return them ``(k, value)`` in order.  Otherwise ``[]``.

    Unlike ``StepSequence.finish`` this keeps a held message that does not continue the run
    (e.g. a rogue one far ahead) held, so it cannot pull the sequence away from the run.
    """
    if len(seq.ahead) < min_held:
        return []
    k = min(seq.ahead)
    seq.gaps.append((seq.next, k - 1))
    seq.next = k
    taken = []
    while k in seq.ahead:
        data, value = seq.ahead.pop(k)
        seq.offer(k, data, value)   # k == seq.next: accepted
        taken.append((k, value))
        k += 1
    return taken


class FrameAssembler:
    """Collects the values of one step from several topics; a frame is every ``every``-th step.

    ``add(key, k, value)`` returns the complete frame ``{key: value}`` of step ``k`` once every
    key has delivered step ``k`` (each topic delivers its steps in order, so an older frame
    still incomplete then can never complete and is dropped).  At most ``max_pending`` frames
    wait; beyond, the oldest is dropped (a topic that never arrives).
    """

    def __init__(self, keys: Iterable[Hashable], every: int, max_pending: int = 64) -> None:
        self.keys = tuple(keys)
        self.every = every
        self.max_pending = max_pending
        self.pending: dict[int, dict[Hashable, Any]] = {}
        self.dropped = 0

    def add(self, key: Hashable, k: int, value: Any) -> dict[Hashable, Any] | None:
        if k % self.every:
            return None
        frame = self.pending.setdefault(k, {})
        frame[key] = value
        if len(frame) == len(self.keys):
            for old in [j for j in self.pending if j <= k]:
                if old != k:
                    self.dropped += 1
                del self.pending[old]
            return frame
        while len(self.pending) > self.max_pending:
            del self.pending[min(self.pending)]
            self.dropped += 1
        return None

    def missing(self) -> tuple[Hashable, ...]:
        """Keys the oldest waiting frame still lacks (what the visualizer waits for)."""
        if not self.pending:
            return ()
        frame = self.pending[min(self.pending)]
        return tuple(key for key in self.keys if key not in frame)
