"""Field layouts of every ``std_msgs/Float64MultiArray`` in the graph, derived from ``samples``.

Each array carries its step time as element 0 (field ``t``) and then the fields of its named
step type, and names them in ``layout.dim``, so a bag is self-describing.  No ROS import:
nodes build messages from these layouts, the analysis decodes them, the tests check them.

``layout.dim`` describes the 1-D array as std_msgs/MultiArrayLayout intends: one dimension
whose size and stride are the number of values, labelled with the field names joined by
``LABEL_SEPARATOR`` ("t,x,y,z,...").  Readers also accept the form of earlier bags, one
dimension per field (label = the field, size = stride = 1): ``field_names`` reads both.
An empty ``layout`` (what a plain ``Float64MultiArray(data=[...])`` carries) is read by
position in the documented field order; its length and values are still checked.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

from . import samples

#: Joins the field names into the label of the array's one dimension.
LABEL_SEPARATOR = ','


def field_names(labels: Sequence[str]) -> tuple[str, ...]:
    """The field names an array's ``layout.dim`` labels carry: split the label of a single
    dimension on ``LABEL_SEPARATOR``; several dimensions (earlier bags) are one field each;
    no dimension at all (a plain message) gives ``()``, read by position."""
    if len(labels) == 1:
        return tuple(labels[0].split(LABEL_SEPARATOR)) if labels[0] else ('',)
    return tuple(labels)


class MessageError(ValueError):
    """A message that must be rejected (wrong layout or length, non-finite value, ...)."""


@dataclass(frozen=True)
class Layout:
    """Ordered field names of one array type: ``t``, then the fields of ``sample``."""

    name: str
    sample: type

    @property
    def fields(self) -> tuple[str, ...]:
        return ('t',) + tuple(self.sample._fields)  # type: ignore[attr-defined]

    @property
    def size(self) -> int:
        return len(self.sample._fields) + 1  # type: ignore[attr-defined]

    @property
    def label(self) -> str:
        """Label of the array's one dimension: the field names in order."""
        return LABEL_SEPARATOR.join(self.fields)

    def index(self, field: str) -> int:
        return self.fields.index(field)

    def check(self, labels: Sequence[str], data: Sequence[float]) -> tuple[float, ...]:
        """Validate labels and values; return the data as a tuple of floats or raise.

        Empty labels (no ``layout.dim``) mean "by position": only the length and the values
        are checked then."""
        names = field_names(labels)
        if names and names != self.fields:
            raise MessageError(f'layout {list(labels)} is not the {self.name} layout '
                               f'{list(self.fields)}')
        if len(data) != self.size:
            raise MessageError(f'{len(data)} values, the {self.name} layout has {self.size}')
        values = tuple(float(v) for v in data)
        for name, v in zip(self.fields, values):
            if not math.isfinite(v):
                raise MessageError(f'field {name} is not finite ({v})')
        return values


REFERENCE = Layout('reference', samples.ReferenceSample)
ATTITUDE_SETPOINT = Layout('attitude_setpoint', samples.AttitudeSetpoint)
WIND_VELOCITY = Layout('wind_velocity', samples.WindSample)
ROTOR_SPEEDS = Layout('rotor_speeds', samples.RotorSpeeds)
POSITION_OBSERVER = Layout('position_observer', samples.PositionObserverRow)
ATTITUDE_OBSERVER = Layout('attitude_observer', samples.AttitudeObserverRow)

ALL = (REFERENCE, ATTITUDE_SETPOINT, WIND_VELOCITY, ROTOR_SPEEDS, POSITION_OBSERVER,
       ATTITUDE_OBSERVER)
