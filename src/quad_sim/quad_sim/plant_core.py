"""The plant's part of one lockstep round, shared by the plant node and the no-ROS loop.

``lead(k)`` is the state of step ``k`` (published as /clock, the ground truth and, through the
sensor model, the measured odometry before anything else of the step); ``step(k, inputs)``
applies the control and the wind of step ``k``, integrates to ``k + 1`` (at the last step it
only reports what it would apply) and returns what it applied over the step.  After a crash
or divergence ``failure`` names the step and the cause.  No ROS import.
"""
from __future__ import annotations

from typing import Any, Mapping

from quad_common.interfaces import CoreBase, Covariances
from quad_common.samples import ControlInput
from quad_common.steps import step_count
from quad_common.topics import ODOMETRY

from .plant import Plant, PlantConfig
from .sensors import SENSORS


class PlantCore(CoreBase):
    """Lockstep core around ``Plant``."""

    def __init__(self, params: Mapping[str, Any]) -> None:
        self.dt = params['time_step']
        self.last_step = step_count(params['duration'], self.dt)
        self.plant = Plant(PlantConfig.from_params(params))
        self.sensor = SENSORS.create(params['sensor_model'], params)
        self.failure: str | None = None

    def covariances(self, key: str) -> Covariances | None:
        """The measured odometry carries the sensor model's covariances."""
        return self.sensor.covariance if key == ODOMETRY.key else None

    def lead(self, k: int) -> dict[str, Any]:
        truth = self.plant.odometry_row()
        return {'clock': None, 'ground_truth': truth, 'odometry': self.sensor.measure(k, truth)}

    def step(self, k: int, inputs: Mapping[str, Any]) -> dict[str, Any]:
        control = ControlInput.from_wrench(inputs['control'])
        wind = inputs['wind_velocity'][:3]
        plant = self.plant
        report = plant.apply(control, wind) if k >= self.last_step else plant.step(control, wind)
        if plant.failure is not None:
            self.failure = (f'vehicle diverged at step {k + 1} (t = {(k + 1) * self.dt:.2f} s): '
                            f'{plant.failure}')
        return {'wind_wrench': report.wrench_row(), 'rotor_speeds': report.rotor_row()}
