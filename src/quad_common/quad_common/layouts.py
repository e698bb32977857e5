"""Field layouts of every ``std_msgs/Float64MultiArray`` in the graph, defined once.

Each array carries its step time as element 0 (field ``t``) and names its fields in
``layout.dim`` (one ``MultiArrayDimension`` per field, label = field name, size = 1), so a
bag is self-describing.  No ROS import here: nodes build messages from these layouts, the
analysis decodes them, the tests check them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence


class MessageError(ValueError):
    """A message that must be rejected (wrong layout or length, non-finite value, ...)."""


@dataclass(frozen=True)
class Layout:
    """Ordered field names of one array type; ``fields[0]`` is always ``t``."""

    name: str
    fields: tuple[str, ...]

    def __post_init__(self) -> None:
        assert self.fields[0] == 't'

    @property
    def size(self) -> int:
        return len(self.fields)

    def index(self, field: str) -> int:
        return self.fields.index(field)

    def check(self, labels: Sequence[str], data: Sequence[float]) -> tuple[float, ...]:
        """Validate labels and values; return the data as a tuple of floats or raise."""
        if tuple(labels) != self.fields:
            raise MessageError(f'layout {list(labels)} is not the {self.name} layout '
                               f'{list(self.fields)}')
        if len(data) != self.size:
            raise MessageError(f'{len(data)} values, the {self.name} layout has {self.size}')
        values = tuple(float(v) for v in data)
        for name, v in zip(self.fields, values):
            if not math.isfinite(v):
                raise MessageError(f'field {name} is not finite ({v})')
        return values


REFERENCE = Layout('reference', (
    't', 'x', 'y', 'z', 'vx', 'vy', 'vz', 'ax', 'ay', 'az', 'yaw', 'yaw_rate'))

ATTITUDE_SETPOINT = Layout('attitude_setpoint', ('t', 'roll', 'pitch', 'yaw', 'thrust'))

WIND_VELOCITY = Layout('wind_velocity', ('t', 'vx', 'vy', 'vz', 'u', 'v', 'w'))

ROTOR_SPEEDS = Layout('rotor_speeds', ('t', 'w1', 'w2', 'w3', 'w4', 'saturated'))

POSITION_OBSERVER = Layout('position_observer', (
    't', 'x', 'vx', 'dx', 'y', 'vy', 'dy', 'z', 'vz', 'dz'))

ATTITUDE_OBSERVER = Layout('attitude_observer', (
    't', 'roll', 'roll_rate', 'd_roll', 'pitch', 'pitch_rate', 'd_pitch',
    'yaw', 'yaw_rate', 'd_yaw'))

ALL = (REFERENCE, ATTITUDE_SETPOINT, WIND_VELOCITY, ROTOR_SPEEDS, POSITION_OBSERVER,
       ATTITUDE_OBSERVER)
