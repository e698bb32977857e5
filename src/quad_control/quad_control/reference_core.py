"""The reference node's part of one lockstep round: /clock of step k -> reference of step k.

Missions (``quad_control.missions``) handed to ``submit`` between steps are applied at the
next step the core computes, in the order received: at step k every mission received before
it replaces the remaining plan, from the reference's state at t = k dt, so the reference stays
continuous.  Without missions the core is the selected trajectory alone.
"""
from __future__ import annotations

from typing import Any, Mapping

from quad_common.interfaces import CoreBase

from . import missions
from .references import REFERENCES, mission_limits


class ReferenceCore(CoreBase):
    """Lockstep core around the selected trajectory, and the missions received over ROS."""

    def __init__(self, params: Mapping[str, Any]) -> None:
        self.dt = params['time_step']
        self.trajectory = REFERENCES.create(params['trajectory'], params)
        self.limits = mission_limits(params)
        #: the plan of the last mission applied (None: the trajectory alone)
        self.plan: missions.Plan | None = None
        self.pending: list[missions.Mission] = []
        #: time of the last step computed (-1 before the first)
        self.now = -1.0
        #: (step, mission) of every mission applied, and of every one refused there
        self.applied: list[tuple[int, missions.Mission]] = []
        self.refused: list[tuple[int, str]] = []

    def submit(self, mission: missions.Mission) -> None:
        """Queue a validated mission for the next step (raises MissionError if malformed)."""
        missions.validate(mission)
        self.pending.append(mission)

    def current_state(self, t: float) -> missions.State:
        """The reference's state at ``t``: the plan's, or the trajectory's (whose yaw
        acceleration is taken as zero: every registered analytic trajectory holds yaw)."""
        plan = self.plan if self.plan is not None else getattr(self.trajectory, 'plan', None)
        if isinstance(plan, missions.Plan):
            return plan.state(t)
        r = self.trajectory.at(t)
        return missions.State((r.x, r.y, r.z, r.yaw), (r.vx, r.vy, r.vz, r.yaw_rate),
                              (r.ax, r.ay, r.az, 0.0))

    def _apply_pending(self, k: int, t: float) -> None:
        pending, self.pending = self.pending, []
        for mission in pending:
            try:
                self.plan = missions.plan_mission(mission, t, self.current_state(t),
                                                  self.limits)
            except missions.MissionError as exc:
                self.refused.append((k, str(exc)))
                continue
            self.applied.append((k, mission))

    def step(self, k: int, inputs: Mapping[str, Any]) -> dict[str, Any]:
        t = k * self.dt
        self.now = t
        if self.pending:
            self._apply_pending(k, t)
        if self.plan is not None:
            return {'reference': self.plan.at(t)}
        return {'reference': self.trajectory.at(t)}
