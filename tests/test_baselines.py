"""The cascaded-PID baseline (docs/pid_tuning.md) against the ESO-MPC, and the tuned SE(3) and
INDI presets (scripts/tune_baselines.py, docs/baseline_tuning.md).

The baseline is ``position_controller: pid``, ``attitude_controller: pid``,
``eso_enabled: false`` (classic PID, no observer compensation), with the tuned default gains.
All runs are the paper scenario without ROS (``quad_bringup.loop``).
"""
import json
import re
from pathlib import Path

import pytest
import yaml

from quad_analysis.metrics import budget_efforts, compute_metrics
from quad_bringup import loop, scenario, sweep
from quad_bringup.study_grid import CONTROLLER_PRESETS
from quad_common.graph import all_parameter_specs

ROOT = Path(__file__).resolve().parents[1]
PID = {'position_controller': 'pid', 'attitude_controller': 'pid', 'eso_enabled': False}
#: Wind seeds for the comparison: the README's acceptance seeds, none of them a tuning seed.
SEEDS = (2, 3, 4, 5, 6)
_CACHE = {}


def run(**overrides):
    key = tuple(sorted((k, tuple(v) if isinstance(v, list) else v) for k, v in overrides.items()))
    if key not in _CACHE:
        params = scenario.load([scenario.scenario_path('paper')], overrides)
        rec = loop.run(params)
        _CACHE[key] = (params, rec, compute_metrics(rec, scenario.flat(params)))
    return _CACHE[key]


def test_sweep_pid_is_the_classic_baseline():
    assert sweep.CONTROLLERS['pid'] == PID
    params, _, _ = run(**PID, w20=0.0)
    assert params['position_controller']['position_controller'] == 'pid'
    assert params['attitude_controller']['attitude_controller'] == 'pid'
    assert params['position_controller']['eso_enabled'] is False
    assert params['attitude_controller']['eso_enabled'] is False


def test_defaults_are_the_documented_tuned_gains():
    text = (ROOT / 'docs' / 'pid_tuning.md').read_text()
    specs = all_parameter_specs()
    for name in ('pid_gains_z', 'pid_gains_xy', 'pid_gains_attitude'):
        m = re.search(rf'\| `{name}` \| `\[([^\]]*)\]` \|', text)
        assert m, name
        documented = [float(x) for x in m.group(1).split(',')]
        assert list(specs[name].default) == documented, name


def test_pid_without_wind_is_stable_and_tracks():
    # Measured with the tuned gains: rmse_3d_after_5s 0.0347 m, largest error after 5 s
    # 0.048 m, final error 0.02 m (seed irrelevant without wind). The bounds (0.05, 0.08,
    # 0.05 m) leave about 40 % for numerical drift of the platform, while an unstable or
    # badly tuned loop is far outside them (the untuned guesses still met them; the Table 2
    # attitude weight gives about 4 m). No rotor may saturate: the budget that tuned the
    # gains assumed none.
    params, rec, m = run(**PID, w20=0.0)
    assert rec.meta['run']['failure'] is None
    assert len(rec.stamps['odometry']) == 4001
    assert m['rmse_3d_after_5s'] < 0.05
    assert m['max_error_wind'] < 0.08          # the window [10, 25) s, here without wind
    assert m['final_error'] < 0.05
    assert m['saturation_steps'] == 0
    assert m['max_tilt'] < 0.1


@pytest.mark.parametrize('seed', SEEDS)
def test_eso_mpc_beats_pid_in_wind(seed):
    # Paper wind (W20 = 10 m/s). Measured over seeds 2-6: the ESO-MPC's rmse_3d_after_5s is
    # 0.016-0.032 m and the PID's 2.1-4.0x larger; the maximum error in the window is
    # smaller for the ESO-MPC too. The assertion is the plain ordering, per seed (the same
    # turbulence for both), with a 1.5x margin on the RMSE.
    _, rec_e, e = run(w20=10.0, seed=seed)
    _, rec_p, p = run(**PID, w20=10.0, seed=seed)
    assert rec_e.meta['run']['failure'] is None and rec_p.meta['run']['failure'] is None
    print(f"seed {seed}: rmse [5,40] ESO-MPC {e['rmse_3d_after_5s']:.4f} m, PID "
          f"{p['rmse_3d_after_5s']:.4f} m; max in wind {e['max_error_wind']:.4f} / "
          f"{p['max_error_wind']:.4f} m")
    assert 1.5 * e['rmse_3d_after_5s'] < p['rmse_3d_after_5s']
    assert e['rmse_3d_wind'] < p['rmse_3d_wind']
    assert e['max_error_wind'] < p['max_error_wind']


# --------------------------------------------------------------------------------------------
# SE(3) and INDI: the tuned presets (scripts/tune_baselines.py, docs/baseline_tuning.md)
# --------------------------------------------------------------------------------------------

PRESETS = Path(scenario.CONFIG_DIR) / 'presets'
TUNED = ('se3', 'indi')


def test_generic_tuner_reproduces_the_pid_defaults():
    # scripts/tune_baselines.py tunes the PID under the force and the moment budget; the
    # moment budget never binds, so it finds the former scripts/tune_pid.py's gains (the
    # defaults).
    values = yaml.safe_load((PRESETS / 'controller_pid.yaml').read_text())['/**'][
        'ros__parameters']
    specs = all_parameter_specs()
    for name in ('pid_gains_z', 'pid_gains_xy', 'pid_gains_attitude'):
        assert values[name] == list(specs[name].default), name
    assert {k: v for k, v in values.items() if not k.startswith('pid_')} == PID


@pytest.mark.parametrize('law', ('pid', *TUNED))
def test_tuned_preset_is_the_tuning_result_with_its_command_line(law):
    path = PRESETS / f'controller_{law}.yaml'
    text = path.read_text()
    result = json.loads((ROOT / 'results' / 'tuning' / f'{law}.json').read_text())
    assert f'#   {result["command"]}\n' in text
    assert f'scripts/tune_baselines.py run --law {law}' in result['command']
    values = yaml.safe_load(text)['/**']['ros__parameters']
    assert values['position_controller'] == values['attitude_controller'] == law
    assert values['eso_enabled'] is False
    gains = {k: v for k, v in values.items() if k.startswith(law + '_')}
    assert gains == result['chosen']['gains']
    doc = (ROOT / 'docs' / 'baseline_tuning.md').read_text()
    for k, v in gains.items():
        assert f'| `{k}` | `[{", ".join(f"{x:.6g}" for x in v)}]` |' in doc, k
    assert CONTROLLER_PRESETS[law] == (f'controller_{law}',)


def _budget_runs(law: str | None, w20: float, seed: int):
    files = [scenario.scenario_path('paper')]
    if law is not None:
        files.append(PRESETS / f'controller_{law}.yaml')
    params = scenario.load(files, {'w20': w20, 'seed': seed})
    rec = loop.run(params)
    flat = scenario.flat(params)
    return rec, compute_metrics(rec, flat), budget_efforts(rec, flat)


@pytest.mark.parametrize('law', TUNED)
def test_tuned_gains_respect_the_eso_mpc_budget_on_the_tuning_runs(law):
    # The tuner's constraint, re-checked on its three runs: each effort at most the ESO-MPC's
    # on the same run. Tolerance 1e-9 relative: the same runs give the same floats, and the
    # tuner accepted the rounded gains only after re-evaluating them.
    cases = json.loads((ROOT / 'results' / 'tuning' / f'{law}.json').read_text())['tuning_cases']
    for w20, seed in cases:
        _, _, ref = _budget_runs(None, w20, seed)
        rec, m, eff = _budget_runs(law, w20, seed)
        assert rec.meta['run']['failure'] is None and m['saturation_steps'] == 0
        for k in ('force_effort', 'moment_effort'):
            assert eff[k] <= ref[k] * (1 + 1e-9), (law, w20, seed, k, eff[k], ref[k])
