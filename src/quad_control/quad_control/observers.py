"""The extended state observers of the paper, one bank per controller (SPEC sections 6, 7).

They run whatever the law: a law reads their disturbance estimates (zero when
``eso_enabled`` is false) and they are fed what the law applied, so the published observer
rows are comparable across laws.  Position: one third-order LESO per world axis fed the
applied thrust along the measured thrust axis (b = U1/m); z also carries gravity.  Attitude:
one per Euler angle fed the applied virtual input V (b = 1), yaw unwrapped around its own
estimate.  Both start from the first measurement with a zero disturbance.
"""
from __future__ import annotations

from typing import Any, Mapping, Sequence

from quad_common.measurement import Measurement
from quad_common.rotations import wrap_angle
from quad_common.samples import AttitudeObserverRow, PositionObserverRow, Vec3

from .eso import LinearESO

_ZERO3: Vec3 = (0.0, 0.0, 0.0)


class _ObserverBank:
    """Three LESOs, one per axis (``eso``), started from the first measurement."""

    eso: tuple[LinearESO, LinearESO, LinearESO]

    @property
    def disturbance(self) -> Vec3:
        e0, e1, e2 = self.eso
        return (e0.state[2], e1.state[2], e2.state[2])      # LinearESO.disturbance


class PositionObserver(_ObserverBank):
    """x, y, z LESOs (eq 21-24)."""

    def __init__(self, params: Mapping[str, Any]) -> None:
        w0, dt, form = (params['position_eso_bandwidth'], params['time_step'],
                        params['eso_discretisation'])
        self.mass = params['mass']
        self.eso = (LinearESO(w0, dt, form, 0.0), LinearESO(w0, dt, form, 0.0),
                    LinearESO(w0, dt, form, params['gravity']))
        self.started = False

    def start(self, meas: Measurement) -> None:
        for i in range(3):
            self.eso[i].reset(meas.position[i], meas.velocity[i])
        self.started = True

    def update(self, meas: Measurement, thrust: float) -> None:
        """Feed the applied thrust along the measured thrust axis (SPEC section 6)."""
        b_applied = thrust / self.mass
        axis, pos = meas.thrust_axis, meas.position
        e0, e1, e2 = self.eso
        e0.update(pos[0], b_applied * axis[0])
        e1.update(pos[1], b_applied * axis[1])
        e2.update(pos[2], b_applied * axis[2])

    def row(self) -> PositionObserverRow:
        e = self.eso
        return PositionObserverRow(*e[0].state, *e[1].state, *e[2].state)


class AttitudeObserver(_ObserverBank):
    """Roll, pitch, yaw LESOs (b = 1) of eq 28-32."""

    def __init__(self, params: Mapping[str, Any]) -> None:
        w0, dt, form = (params['attitude_eso_bandwidth'], params['time_step'],
                        params['eso_discretisation'])
        self.eso = (LinearESO(w0, dt, form), LinearESO(w0, dt, form), LinearESO(w0, dt, form))
        self.started = False

    def start(self, meas: Measurement) -> None:
        for i in range(3):
            self.eso[i].reset(meas.euler[i], meas.euler_rates[i])
        self.started = True

    def update(self, meas: Measurement, virtual: Sequence[float]) -> None:
        """Feed the applied virtual input; yaw is continuous around the observer's estimate."""
        e0, e1, e2 = self.eso
        angles, yaw_est = meas.euler, e2.state[0]
        e0.update(angles[0], virtual[0])
        e1.update(angles[1], virtual[1])
        e2.update(yaw_est + wrap_angle(angles[2] - yaw_est), virtual[2])

    def row(self) -> AttitudeObserverRow:
        e = self.eso
        return AttitudeObserverRow(*e[0].state, *e[1].state, *e[2].state)


def disturbance_or_zero(observer: PositionObserver | AttitudeObserver, enabled: bool) -> Vec3:
    """What the law is given: the estimate, or zeros with the compensation off."""
    return observer.disturbance if enabled else _ZERO3
