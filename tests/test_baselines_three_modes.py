"""Acceptance of issue 15: the SE(3) and INDI baselines fly the paper scenario in all modes.

Each law, with its tuned gains (``presets/controller_<law>.yaml``, scripts/tune_baselines.py),
flies the 40 s paper scenario with the paper's wind (W20 = 10 m/s, seed 1) to the end in the
no-ROS loop, the in-process graph and the multi-process graph (ros2_ws/launch.py), through the
same nodes, topics and bag as the paper's controller.  The records are equal bit for bit
(``np.array_equal``: the same cores on the same float64 values; stamps read back from the bag
are integer nanoseconds, compared to within 1 ns), and the 3-D RMSE over [5, 40] s is below
the issue's 0.1 m.  The resolved parameters show that the law and the preset's gains were used.
"""
from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml
from launching import assert_same_record
from launching import launch_into as run_launch

from quad_bringup import launch, scenario

PRESETS = Path(scenario.CONFIG_DIR) / 'presets'
#: The issue's bound on the RMSE over [5, 40] s.
RMSE_BOUND = 0.1


@pytest.mark.ros
@pytest.mark.slow
@pytest.mark.parametrize('law', ['se3', 'indi'])
def test_law_flies_the_paper_scenario_bit_identically_in_all_three_modes(tmp_path, domain_id,
                                                                         law):
    preset = PRESETS / f'controller_{law}.yaml'
    gains = yaml.safe_load(preset.read_text())['/**']['ros__parameters']
    records, metrics = {}, {}
    for mode in ('no-ros', 'in-process', 'graph'):
        out = tmp_path / mode
        flag = [] if mode == 'graph' else [f'--{mode}']
        res = run_launch(['--scenario', 'paper', '--seed', '1', '--params', str(preset), *flag,
                          '--domain-id', str(domain_id)], out, domain_id, timeout=300.0)
        assert res.returncode == 0, (mode, res.stderr[-2000:])
        records[mode] = launch.load_record(out / 'record.npz')
        metrics[mode] = json.loads((out / 'metrics.json').read_text())
        resolved = yaml.safe_load((out / 'parameters.yaml').read_text())
        pos = next(v['ros__parameters'] for k, v in resolved.items()
                   if k.endswith('position_controller'))
        att = next(v['ros__parameters'] for k, v in resolved.items()
                   if k.endswith('attitude_controller'))
        assert pos['position_controller'] == law and att['attitude_controller'] == law
        wind = next(v['ros__parameters'] for k, v in resolved.items() if k.endswith('/wind'))
        assert pos['eso_enabled'] is False and wind['w20'] == 10.0 and wind['seed'] == 1
        for k, v in gains.items():
            if k.startswith(law + '_'):
                assert (pos.get(k, att.get(k))) == v, (mode, k)
    ref = records['no-ros']
    assert len(ref.stamps['ground_truth']) == 4001           # flown to the end: 0 .. 40 s
    assert metrics['no-ros']['steps'] == 4000
    for mode in ('in-process', 'graph'):
        assert_same_record(records[mode], ref, mode)
        assert metrics[mode]['rmse_3d_after_5s'] == metrics['no-ros']['rmse_3d_after_5s']
    rmse = metrics['no-ros']['rmse_3d_after_5s']
    print(f'{law}: rmse_3d_after_5s {rmse:.4f} m, max_error_wind '
          f'{metrics["no-ros"]["max_error_wind"]:.4f} m')
    assert rmse < RMSE_BOUND
    assert metrics['no-ros']['saturation_steps'] == 0
