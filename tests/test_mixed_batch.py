"""Mixed batches (``engine.run(mix=True)``): cases of every batched law, both sensor models and
both aerodynamics in one batch equal the scalar loop bit for bit.

Tolerance: zero, bit for bit (the sign of zero included).  A batched law steps its own
columns (``MixedLaw``), each sensor model its own (``sensors.BatchMixed``) and the plant
keeps its drag terms per case with ``np.where``; none of this changes a case's floats.
Short runs (2 s, turbulence over [0.5, 1.5) s) keep the test to a few seconds.
"""
from __future__ import annotations

import numpy as np

from quad_batch import engine
from quad_bringup import loop, scenario
from quad_bringup.study_grid import AERO, CONTROLLER_PRESETS, CONTROLLERS, SENSORS
from quad_bringup.sweep import preset_values

SHORT = {'duration': 2.0, 'wind_start': 0.5, 'wind_end': 1.5}


def _case(controller: str, sensor: str, aero: str, seed: int, **extra):
    presets = preset_values((*SENSORS[sensor], *AERO[aero],
                             *CONTROLLER_PRESETS.get(controller, ())))
    return scenario.load([scenario.scenario_path('paper')],
                         {**presets, **CONTROLLERS[controller], 'seed': seed, **SHORT, **extra})


def _cases():
    out = []
    seed = 1
    for controller in ('eso_mpc', 'mpc_no_eso', 'pid', 'se3', 'indi'):
        for sensor in ('none', 'vio', 'mocap'):
            for aero in ('paper', 'drag'):
                if (seed + len(sensor)) % 2 or controller == 'indi':  # 17 of the 30
                    out.append(_case(controller, sensor, aero, seed, w20=5.0 + seed % 3))
                seed += 1
    # an attitude law that differs from its position law, in the middle of the batch
    out.insert(5, _case('pid', 'vio', 'drag', 40, attitude_controller='eso_mpc'))
    return out


def test_mixed_batch_equals_scalar_loop():
    cases = _cases()
    assert len(engine.groups(cases, mix=True)) == 1
    assert len(engine.groups(cases)) > 10
    for params, res in zip(cases, engine.run(cases, record=True, mix=True)):
        ref = loop.run(params)
        assert res.failure == ref.meta['run']['failure']
        assert res.record is not None
        for key, rows in ref.data.items():
            got = res.record.data[key]
            np.testing.assert_array_equal(got, rows, err_msg=key)
            # bit for bit: the sign of zero and NaN payloads too
            assert got.dtype == rows.dtype and got.tobytes() == rows.tobytes(), key
