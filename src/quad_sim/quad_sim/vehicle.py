"""Vehicle constants (Table 1 of Lv, Yang, Chai 2019) as a small immutable config."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

from quad_common.rotors import hover_speed


@dataclass(frozen=True)
class VehicleConfig:
    """Physical constants of the quadrotor, SI units (see ``quad_common.parameters.VEHICLE``)."""

    mass: float
    arm_length: float
    rotor_area: float
    inertia_xx: float
    inertia_yy: float
    inertia_zz: float
    rotor_inertia: float
    thrust_coefficient: float
    torque_coefficient: float
    wind_torque_coefficient: float
    gravity: float
    air_density: float

    @classmethod
    def from_params(cls, values: Mapping[str, Any]) -> 'VehicleConfig':
        """Build from a (validated) parameter dict; extra keys are ignored."""
        return cls(**{k: float(values[k]) for k in cls.__dataclass_fields__})

    @property
    def hover_rotor_speed(self) -> float:
        """w_hover = sqrt(m g / (4 lambda)), about 238 rad/s with Table 1."""
        return hover_speed(self.mass, self.gravity, self.thrust_coefficient)

    @property
    def hover_thrust(self) -> float:
        return self.mass * self.gravity
