"""The attitude controller's part of one lockstep round: observers + the selected law.

Per step: the observers' disturbance estimate (zeros with ``eso_enabled: false``) goes to the
law (``attitude_controller``, registry ``laws.ATTITUDE_LAWS``), which returns the control and
the virtual input it applies; the observers are fed that input (SPEC section 7).  No ROS
import.
"""
from __future__ import annotations

from typing import Any, Mapping

from quad_common.interfaces import CoreBase

from .laws import ATTITUDE_LAWS
from .observers import AttitudeObserver, disturbance_or_zero


class AttitudeCore(CoreBase):
    """Lockstep core: odometry + attitude set-point of step k -> control + observer row."""

    takes_updates = True

    def __init__(self, params: Mapping[str, Any]) -> None:
        self.eso_enabled = params['eso_enabled']
        self.observer = AttitudeObserver(params)
        self.law = ATTITUDE_LAWS.create(params['attitude_controller'], params)

    def update(self, params: Mapping[str, Any]) -> None:
        """Run-time parameter changes (gains, eso_enabled), from the next step on."""
        self.eso_enabled = params['eso_enabled']
        self.law.update(params)

    def step(self, k: int, inputs: Mapping[str, Any]) -> dict[str, Any]:
        meas, setpoint = inputs['odometry'], inputs['attitude_setpoint']
        observer = self.observer
        if not observer.started:
            observer.start(meas)
        command = self.law.step(meas, setpoint, disturbance_or_zero(observer, self.eso_enabled))
        observer.update(meas, command.virtual)
        return {'control': command.control.wrench(), 'attitude_observer': observer.row()}
