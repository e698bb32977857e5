"""The regression anchor (the paper scenario, seed 1) and the parameter presets.

The anchor: the no-ROS loop on the paper scenario with seed 1 gives exactly the numbers every
change since the paper reproduction has kept (README; a change that moves them must say why
in its commit).  The graph modes equal the no-ROS loop bit for bit (tests/test_graph.py), so
this pins all three.  The values are the same whichever OpenBLAS kernel or numpy SIMD level
runs (the controllers' gains avoid BLAS: quad_control.linalg); a test below forces two
kernels and numpy's baseline SIMD to show it.
"""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from quad_analysis.anchor import PAPER_SEED_1
from quad_analysis.metrics import compute_metrics
from quad_bringup import loop, scenario
from quad_common.parameters import resolve
from quad_common.samples import OdometryRow
from quad_sim.sensors import NOISY_PARAMETERS, SENSORS, NoisySensor
from quad_wind.dryden import DrydenConfig, DrydenWind

PRESETS = Path(scenario.CONFIG_DIR) / 'presets'
ANCHOR = PAPER_SEED_1   # the regression anchor (quad_analysis.anchor)


def test_paper_scenario_seed_1_is_the_anchor():
    params = scenario.load([scenario.scenario_path('paper')])
    m = compute_metrics(loop.run(params), scenario.flat(params))
    assert {k: m[k] for k in ANCHOR} == ANCHOR, (
        'the anchor moved; on a CPU without FMA or with another C library only the last '
        'digits may (quad_analysis.anchor says which)')


ANCHOR_SCRIPT = """
import json
from quad_analysis.metrics import compute_metrics
from quad_bringup import loop, scenario
params = scenario.load([scenario.scenario_path('paper')])
m = compute_metrics(loop.run(params), scenario.flat(params))
print(json.dumps({k: m[k] for k in ('rmse_3d_after_5s', 'max_error_wind', 'control_effort')}))
"""


@pytest.mark.parametrize('env', [{'OPENBLAS_CORETYPE': 'Prescott'},
                                 {'OPENBLAS_CORETYPE': 'Sandybridge'},
                                 {'NPY_DISABLE_CPU_FEATURES': 'X86_V3 X86_V4 AVX512_ICL'}],
                         ids=['sse3-kernel', 'avx-kernel', 'no-numpy-simd'])
def test_the_anchor_holds_under_another_blas_kernel_or_simd_level(env):
    """The anchor is a property of the model, not of the BLAS build: forcing an OpenBLAS
    kernel, or numpy's baseline SIMD, gives the same floats (json round-trips them exactly).
    It failed before the gains left BLAS (quad_control.linalg)."""
    res = subprocess.run([sys.executable, '-c', ANCHOR_SCRIPT], env={**os.environ, **env},
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout) == ANCHOR, env


def test_drag_preset_loads():
    params = scenario.load([scenario.scenario_path('paper'), PRESETS / 'drag.yaml'])['plant']
    assert params['rotor_drag_coefficient'] > 0.0
    assert all(c > 0.0 for c in params['parasitic_drag_coefficients'])


def test_motor_preset_loads():
    params = scenario.load([scenario.scenario_path('paper'), PRESETS / 'motor.yaml'])['plant']
    assert params['motor_time_constant'] > 0.0 and params['motor_slew_limit'] == 0.0


def test_wind_stream_unchanged_by_sensor_noise():
    """The wind's generator (default_rng(seed)) is untouched by the sensor's draws: at the
    same (true) states the Dryden model gives the same wind with the noise on or off."""
    wind_params = scenario.load([scenario.scenario_path('paper')])['wind']
    sigmas = dict(sensor_position_noise=0.01, sensor_velocity_noise=0.02,
                  sensor_attitude_noise=0.005, sensor_rate_noise=0.01)
    truth = OdometryRow(0.5, 0.0, 3.0, 0.0, 0.0, 0.0, 1.0, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0)

    def winds(with_sensor):
        w = DrydenWind(DrydenConfig.from_params({**wind_params, 'wind_start': 0.0}, 'paper'))
        s = NoisySensor(resolve(NOISY_PARAMETERS, {**sigmas, 'seed': wind_params['seed']}))
        out = []
        for k in range(2000):
            if with_sensor:
                s.measure(k, truth)
            out.append(w.step(k * 0.01, (0.5, 0.0, 3.0), (0.3, 0.0, 0.0)))
        return out

    a, b = winds(False), winds(True)
    assert a == b and np.std([x[0][0] for x in a]) > 0.1   # the wind did blow


@pytest.mark.parametrize('name', ['sensor_mocap', 'sensor_vio', 'sensor_gps_ins'])
def test_sensor_presets_are_valid_and_every_number_is_commented(name):
    doc = yaml.safe_load((PRESETS / f'{name}.yaml').read_text())
    values = dict(doc['/**']['ros__parameters'])
    assert values.pop('sensor_model') == 'noisy'
    resolved = resolve(NOISY_PARAMETERS, {'seed': 1, **values}, strict=True)
    model = SENSORS.create('noisy', resolved)
    assert all(s > 0 for s in model.sigmas)
    assert all(math.isfinite(s) for s in model.sigmas)
    # every number carries a comment (its source or derivation) above it, possibly shared
    # by a group of consecutive parameters
    lines = [ln.strip() for ln in (PRESETS / f'{name}.yaml').read_text().splitlines()]
    for i, line in enumerate(lines):
        if line.startswith('sensor_') and not line.startswith('sensor_model'):
            j = i - 1
            while lines[j].startswith('sensor_'):
                j -= 1
            assert lines[j].startswith('#'), line
