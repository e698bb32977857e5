"""Scalar cores inside a batch: one scalar object per case, stepped in a loop over the cases.

``ScalarPositionLaw`` / ``ScalarAttitudeLaw`` present any law of ``quad_control``'s
registries (the OSQP variant, a law registered by a test, a law with no batched class yet)
with the batched contract: (B,) arrays in, (B,) arrays out.  Each case's law gets exactly
the floats the scalar loop gives it (the batched measurement is the scalar one element by
element), so the case flies as in the scalar loop.  ``active`` (set by the engine) skips the
cases that have ended (their last output is repeated); a case whose law raises is recorded in
``errors`` and skipped from then on.  ``ScalarWind`` / ``ScalarSensor`` do the same for wind
and sensor models without a batched form.
"""
from __future__ import annotations

from typing import Any, Callable, Mapping, Sequence

import numpy as np

from quad_common.failures import describe
from quad_common.measurement import Measurement
from quad_common.samples import (
    AttitudeCommand,
    AttitudeSetpoint,
    ControlInput,
    OdometryRow,
    ReferenceSample,
)
from quad_control.laws import ATTITUDE_LAWS, POSITION_LAWS
from quad_sim.sensors import SENSORS
from quad_wind.models import WIND_MODELS

Array = np.ndarray


def scalar_measurements(meas: Measurement) -> list[Measurement]:
    """Per case, the scalar ``Measurement`` (the same floats)."""
    rows = np.array((*meas.position, *meas.velocity, *meas.euler, *meas.euler_rates,
                     *meas.body_rates, *meas.thrust_axis, *meas.rotation)).T.tolist()
    return [Measurement(tuple(r[0:3]), tuple(r[3:6]), tuple(r[6:9]), tuple(r[9:12]),
                        tuple(r[12:15]), tuple(r[15:18]), tuple(r[18:27])) for r in rows]


def _per_case(values: Sequence[Any]) -> list[list[float]]:
    return np.array(values, dtype=float).reshape(len(values), -1).T.tolist()


class _PerCase:
    """One scalar object per case, stepped in a loop; ``outputs`` holds each case's last."""

    def __init__(self, params: Sequence[Mapping[str, Any]], make: Callable[[Mapping], Any],
                 width: int) -> None:
        self.n = len(params)
        self.objects: list[Any] = []
        self.errors: dict[int, str] = {}
        for i, p in enumerate(params):
            try:
                self.objects.append(make(p))
            except Exception as exc:  # noqa: BLE001 - the case is recorded as an error
                self.objects.append(None)
                self.errors[i] = describe(exc)
        self.active = np.ones(self.n, dtype=bool)
        self.last = np.zeros((width, self.n))

    def _loop(self, call: Callable[[Any, int], Sequence[float]]) -> Array:
        out = self.last
        active = self.active
        for i, obj in enumerate(self.objects):
            if obj is None or not active[i]:
                continue
            try:
                out[:, i] = call(obj, i)
            except Exception as exc:  # noqa: BLE001 - the case is recorded as an error
                self.errors[i] = describe(exc)
                self.objects[i] = None
        return out

    def update(self, params: Sequence[Mapping[str, Any]]) -> None:
        """``update`` of every case's object."""
        for obj, p in zip(self.objects, params):
            if obj is not None:
                obj.update(p)


class ScalarPositionLaw(_PerCase):
    """A scalar position law per case (batched contract)."""

    def __init__(self, name: str, params: Sequence[Mapping[str, Any]]) -> None:
        super().__init__(params, lambda p: POSITION_LAWS.create(name, p), 4)

    def step(self, meas: Measurement, ref: ReferenceSample, disturbance: Sequence[Array]
             ) -> AttitudeSetpoint:
        ms = scalar_measurements(meas)
        refs = _per_case(ref)
        dist = _per_case(disturbance)
        out = self._loop(lambda law, i: law.step(ms[i], ReferenceSample._make(refs[i]),
                                                 tuple(dist[i])))
        return AttitudeSetpoint(out[0].copy(), out[1].copy(), out[2].copy(), out[3].copy())


class ScalarAttitudeLaw(_PerCase):
    """A scalar attitude law per case (batched contract); output rows U1..U4, V2..V4."""

    def __init__(self, name: str, params: Sequence[Mapping[str, Any]]) -> None:
        super().__init__(params, lambda p: ATTITUDE_LAWS.create(name, p), 7)

    def step(self, meas: Measurement, setpoint: AttitudeSetpoint, disturbance: Sequence[Array]
             ) -> AttitudeCommand:
        ms = scalar_measurements(meas)
        sps = _per_case(setpoint)
        dist = _per_case(disturbance)

        def one(law: Any, i: int) -> tuple[float, ...]:
            c = law.step(ms[i], AttitudeSetpoint._make(sps[i]), tuple(dist[i]))
            return (*c.control, *c.virtual)
        out = self._loop(one)
        return AttitudeCommand(ControlInput(*(out[j].copy() for j in range(4))),
                               (out[4].copy(), out[5].copy(), out[6].copy()))


class ScalarWind(_PerCase):
    """A scalar wind model per case: ``step(k, position, velocity)`` -> 6 rows."""

    def __init__(self, params: Sequence[Mapping[str, Any]]) -> None:
        super().__init__(params, lambda p: WIND_MODELS.create(p['wind_model'], p), 6)
        self.dt = params[0]['time_step']

    def step(self, k: int, position: Sequence[Array], velocity: Sequence[Array]
             ) -> tuple[Array, ...]:
        pos, vel = _per_case(position), _per_case(velocity)
        t = k * self.dt
        out = self._loop(lambda m, i: m.step(t, tuple(pos[i]), tuple(vel[i])))
        return tuple(out[j].copy() for j in range(6))


class ScalarSensor(_PerCase):
    """A scalar sensor model per case: ``measure(k, truth)`` on (13, B) rows."""

    def __init__(self, params: Sequence[Mapping[str, Any]]) -> None:
        super().__init__(params, lambda p: SENSORS.create(p['sensor_model'], p), 13)

    def measure(self, k: int, truth: Array) -> Array:
        rows = truth.T.tolist()
        return self._loop(lambda s, i: s.measure(k, OdometryRow._make(rows[i]))).copy()
