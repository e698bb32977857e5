"""The wind node's part of one lockstep round: true state of step k -> wind of step k.

The wind model reads the ground truth, not the sensors: the turbulence at the vehicle
depends on where it really is and how fast it really moves through the air (its altitude
and airspeed), not on what its state estimate says, and so turning sensor noise on leaves
the wind sequence unchanged.
"""
from __future__ import annotations

from typing import Any, Mapping

from quad_common.interfaces import CoreBase

from .models import WIND_MODELS


class WindCore(CoreBase):
    """Lockstep core around the selected ``WindModel``."""

    def __init__(self, params: Mapping[str, Any]) -> None:
        self.dt = params['time_step']
        self.model = WIND_MODELS.create(params['wind_model'], params)

    def step(self, k: int, inputs: Mapping[str, Any]) -> dict[str, Any]:
        meas = inputs['ground_truth']
        return {'wind_velocity': self.model.step(k * self.dt, meas.position, meas.velocity)}
