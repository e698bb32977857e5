"""The closed loop without ROS: the same cores the nodes wrap, stepped in a plain loop.

Step ``k`` (``t = k dt``, ``k = 0..N``) runs exactly what the graph runs for that step, in
the same order and on the same floats: the plant's odometry row, the wind for it, the
reference, the position and attitude controllers, then the plant integrates (for ``k < N``;
at ``k = N`` it only reports what it would apply).  Every topic therefore has ``N + 1``
rows, like the bag of a graph run.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Mapping

from quad_common.measurement import measure
from quad_common.records import RecordBuilder, RunRecord, control_row
from quad_control.attitude import AttitudeConfig, AttitudeController
from quad_control.position import PositionConfig, PositionController
from quad_control.reference import Reference, ReferenceConfig
from quad_sim.plant import Plant, PlantConfig, step_count
from quad_wind.dryden import DrydenConfig, DrydenWind


@dataclass
class Cores:
    """One instance of every core, built from validated per-node parameters."""

    plant: Plant
    wind: DrydenWind
    reference: Reference
    position: PositionController
    attitude: AttitudeController

    @classmethod
    def build(cls, params: Mapping[str, Mapping[str, Any]]) -> 'Cores':
        return cls(Plant(PlantConfig.from_params(params['plant'])),
                   DrydenWind(DrydenConfig.from_params(params['wind'])),
                   Reference(ReferenceConfig.from_params(params['reference'])),
                   PositionController(PositionConfig.from_params(params['position_controller'])),
                   AttitudeController(AttitudeConfig.from_params(params['attitude_controller'])))


def run(params: Mapping[str, Mapping[str, Any]], meta: Mapping[str, Any] | None = None
        ) -> RunRecord:
    """Fly one scenario; the record's meta holds wall time and any failure."""
    cores = Cores.build(params)
    dt = params['plant']['time_step']
    n = step_count(params['plant']['duration'], dt)
    rec = RecordBuilder()
    add = rec.add
    plant, wind, ref_at = cores.plant, cores.wind, cores.reference.at
    pos_step, att_step = cores.position.step, cores.attitude.step
    failure = None
    start = time.perf_counter()
    for k in range(n + 1):
        t = k * dt
        odom = plant.odometry_row()
        meas = measure(odom)
        wind_world, uvw = wind.step(t, meas.position, meas.velocity)
        ref = ref_at(t)
        setpoint, pos_obs = pos_step(meas, ref)
        control, att_obs = att_step(meas, setpoint)
        report = plant.step(control, wind_world) if k < n else plant.apply(control, wind_world)
        add('odometry', t, odom)
        add('wind_velocity', t, (*wind_world, *uvw))
        add('reference', t, ref)
        add('attitude_setpoint', t, setpoint)
        add('position_observer', t, pos_obs)
        add('control', t, control_row(control))
        add('attitude_observer', t, att_obs)
        add('wind_wrench', t, report.wrench_row())
        add('rotor_speeds', t, report.rotor_row())
        if plant.failure is not None:
            failure = f'step {k + 1} (t = {(k + 1) * dt:.2f} s): {plant.failure}'
            break
    wall = time.perf_counter() - start
    info = dict(meta or {})
    info.update(wall_time=wall, failure=failure, steps=n)
    return rec.build({'run': info})
