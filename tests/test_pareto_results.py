"""The committed equal-effort comparison (results/pareto.parquet, its presets): honesty checks.

* every tuned point respects its budget on its tuning runs and stays inside its law's stated
  search box;
* a tuned preset re-flown with the documented command gives the table's numbers exactly (the
  same parameters, so the same floats: tolerance zero), one per law;
* a tuned gain set re-flown on a tuning run saturates no rotor (the search's feasibility);
* quad-sweep's ``<law>_tuned`` controllers fly the committed equal-effort presets.
"""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'scripts'))
import pareto  # noqa: E402

TABLE = ROOT / 'results' / 'pareto.parquet'


@pytest.fixture(scope='module')
def table() -> pd.DataFrame:
    return pd.read_parquet(TABLE)


def test_the_table_covers_every_law_condition_and_budget(table):
    """Every law and condition, the study's 20 seeds, the published gains, and a point at
    every budget level except those below the law's cheapest rotor-safe gain set: a budget
    left out while a point of at most its effort exists would be a search that lost it."""
    assert set(table.law) == set(pareto.LAWS)
    assert set(table.condition) == set(pareto.CONDITIONS)
    assert set(table.seed) == set(pareto.STUDY_SEEDS)
    assert len(pareto.BUDGETS) >= 12
    for (law, cond), g in table.groupby(['law', 'condition']):
        assert 'published' in set(g.budget_label), (law, cond)
        tuned = g[g.budget.notna()]
        assert len(tuned), (law, cond)
        cheapest = tuned.tuning_effort.min()
        for b in pareto.BUDGETS:
            if pareto.budget_label(b) not in set(tuned.budget_label):
                assert b < cheapest, (law, cond, b)


def test_every_point_respects_its_budget_and_its_search_box(table):
    spaces = pareto.spaces()
    tuned = table[table.budget.notna()].drop_duplicates(['law', 'condition', 'budget_label'])
    assert (tuned.tuning_effort <= tuned.budget).all()
    for r in tuned.itertuples():
        assert spaces[r.law].inside(json.loads(r.coordinates)), (r.law, r.condition, r.budget)


def _refly(preset: Path, seed: int, w20: float, out: Path) -> dict:
    cmd = [sys.executable, 'ros2_ws/launch.py', '--no-ros', '--quiet', '--params', str(preset),
           '--seed', str(seed), '--set', f'w20={w20:g}', '--out', str(out)]
    res = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-2000:]
    return json.loads((out / 'metrics.json').read_text())


@pytest.mark.slow
@pytest.mark.parametrize('law', pareto.LAWS)
def test_an_equal_effort_preset_re_flies_its_row_exactly(table, law, tmp_path):
    row = table[(table.law == law) & (table.condition == 'vio') & (table.budget_label == '1x')
                & (table.seed == 3)].iloc[0]
    preset = ROOT / 'src' / 'quad_bringup' / 'config' / 'presets' / f'controller_{law}_vio.yaml'
    assert preset.read_text() == (ROOT / row.preset).read_text()
    m = _refly(preset, 3, row.w20, tmp_path / 'refly')
    assert m['rmse_3d_after_5s'] == row.rmse
    assert (m['force_effort'], m['moment_effort']) == (row.force_effort, row.moment_effort)


@pytest.mark.slow
def test_a_tuned_gain_set_saturates_no_rotor_on_its_tuning_run(table, tmp_path):
    """The highest-budget point of the ESO-MPC under VIO noise (the most aggressive gains of
    the noisiest condition) on the tuning run the search weighed it on."""
    row = table[(table.law == 'eso_mpc') & (table.condition == 'vio') & table.budget.notna()]
    row = row[row.budget == row.budget.max()].iloc[0]
    w20, seed = pareto.TUNING_CASES[-1]
    m = _refly(ROOT / row.preset, seed, w20, tmp_path / 'tuning')
    assert m['saturation_steps'] == 0


def test_the_sweeps_tuned_controllers_fly_the_committed_presets():
    from quad_bringup import scenario, sweep
    for sensor, aero, cond in (('vio', 'paper', 'vio'), ('mocap', 'drag', 'mocap'),
                               ('none', 'drag', 'drag')):
        (case,) = sweep.make_cases(seeds=(4,), w20s=(10.0,), controllers=('se3_tuned',),
                                   sensors=(sensor,), aeros=(aero,))
        params = scenario.load([scenario.scenario_path('paper')], case.parameter_overrides())
        preset = ROOT / 'src' / 'quad_bringup' / 'config' / 'presets' / \
            f'controller_se3_{cond}.yaml'
        direct = scenario.load([scenario.scenario_path('paper'),
                                *[sweep.preset_path(p) for p in
                                  (*sweep.SENSORS[sensor], *sweep.AERO[aero])], preset],
                               {'w20': 10.0, 'seed': 4})
        assert params == direct
    with pytest.raises(ValueError, match='no tuned preset'):
        sweep.make_cases(seeds=(1,), w20s=(0.0,), controllers=('pid_tuned',),
                         sensors=('gps_ins',))
