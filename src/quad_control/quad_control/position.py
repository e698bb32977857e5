"""The position controller's part of one lockstep round: observers + the selected law.

Per step: the observers' disturbance estimate (zeros with ``eso_enabled: false``) goes to the
law (``position_controller``, registry ``laws.POSITION_LAWS``), which returns the attitude
set-point and thrust; the observers are then fed the applied thrust along the measured thrust
axis (SPEC section 6).  No ROS import.
"""
from __future__ import annotations

from typing import Any, Mapping

from quad_common.interfaces import CoreBase

from .laws import POSITION_LAWS
from .observers import PositionObserver, disturbance_or_zero


class PositionCore(CoreBase):
    """Lockstep core: odometry + reference of step k -> attitude set-point + observer row."""

    takes_updates = True

    def __init__(self, params: Mapping[str, Any]) -> None:
        self.eso_enabled = params['eso_enabled']
        self.observer = PositionObserver(params)
        self.law = POSITION_LAWS.create(params['position_controller'], params)

    def update(self, params: Mapping[str, Any]) -> None:
        """Run-time parameter changes (gains, eso_enabled), from the next step on."""
        self.eso_enabled = params['eso_enabled']
        self.law.update(params)

    def step(self, k: int, inputs: Mapping[str, Any]) -> dict[str, Any]:
        meas, ref = inputs['odometry'], inputs['reference']
        observer = self.observer
        if not observer.started:
            observer.start(meas)
        setpoint = self.law.step(meas, ref, disturbance_or_zero(observer, self.eso_enabled))
        observer.update(meas, setpoint.thrust)
        return {'attitude_setpoint': setpoint, 'position_observer': observer.row()}
