"""scripts/pareto.py: one tuning procedure for every law, its budgets, fronts and presets.

The logic is checked on constructed points (the front, the budget choice); the whole pipeline
on a trial of 6 s runs through the documented command line, whose point presets must re-fly
their table rows exactly with ``launch.py --no-ros --params FILE --seed S --set w20=10``
(the same parameters, so the same floats: tolerance zero).
"""
from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'scripts'))
import pareto  # noqa: E402

TRIAL = ('--set', 'duration=6', '--set', 'wind_start=1', '--set', 'wind_end=5')


def test_the_front_is_the_non_dominated_set():
    pts = [(1.0, 0.5), (2.0, 0.2), (2.0, 0.3), (0.5, 0.9), (3.0, 0.2), (1.0, 0.5)]
    # (2, 0.3) is dominated by (2, 0.2), (3, 0.2) by (2, 0.2); the two equal points both stay
    assert pareto.pareto_front(pts) == [0, 1, 3, 5]


def test_a_budget_takes_the_lowest_rmse_within_it_and_never_an_infeasible_point():
    P = pareto.Point
    pts = [P((0.0,), {}, [], True, 0.10, 0.9), P((1.0,), {}, [], True, 0.05, 1.5),
           P((2.0,), {}, [], False, math.inf, math.inf), P((3.0,), {}, [], True, 0.08, 1.0)]
    assert pareto.best_within(pts, 1.0).x == (3.0,)
    assert pareto.best_within(pts, 2.0).x == (1.0,)
    assert pareto.best_within(pts, 0.5) is None
    assert pareto.BUDGETS[0] == 0.25 and pareto.BUDGETS[-1] == 8.0 and len(pareto.BUDGETS) >= 12
    assert pareto.EQUAL_EFFORT in pareto.BUDGETS


def test_each_incumbent_is_the_published_law():
    """The search starts from the gains the study flies today: the paper's ESO-MPC (its
    weights and bandwidths exactly) and the tuned baselines (to the 6 digits flown)."""
    spaces = pareto.spaces()
    assert set(spaces) == set(pareto.LAWS)
    for law, space in spaces.items():
        x = space.incumbent()
        assert space.inside(x), law
        over = space.overrides_of(x)
        pub = pareto.published(law)
        flat = pareto._paper()
        for k, v in over.items():
            want = pub.get(k, flat.get(k))
            if isinstance(v, list):
                assert np.allclose(v, want, rtol=1e-5, atol=0), (law, k, v, want)
            elif isinstance(v, float):
                assert v == pytest.approx(want, rel=1e-5), (law, k)
            else:
                assert v == want, (law, k)
    eso = spaces['eso_mpc'].overrides_of(spaces['eso_mpc'].incumbent())
    assert eso['q_z'] == [25.0, 1.0, 2.0] and eso['position_eso_bandwidth'] == 20.0


@pytest.fixture(scope='module')
def trial(tmp_path_factory):
    out = tmp_path_factory.mktemp('pareto')
    cmd = [sys.executable, 'scripts/pareto.py', 'run', '--laws', 'eso_mpc,se3', '--conditions',
           'mocap', '--samples', '6', '--rounds', '1', '--per-round', '1', '--seeds', '2',
           '--jobs', '2', '--engine', 'scalar', *TRIAL, '--out', str(out / 'p.parquet'),
           '--point-presets', str(out / 'presets')]
    res = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    return out, pd.read_parquet(out / 'p.parquet')


def test_every_point_respects_its_budget_and_its_bounds(trial):
    _, table = trial
    spaces = pareto.spaces()
    tuned = table[table.budget.notna()]
    assert len(tuned) and set(tuned.law) == {'eso_mpc', 'se3'}
    assert (tuned.tuning_effort <= tuned.budget).all()
    for r in tuned.drop_duplicates(['law', 'budget_label']).itertuples():
        assert spaces[r.law].inside(json.loads(r.coordinates)), (r.law, r.coordinates)
    published = table[table.budget.isna()]
    assert sorted(published.law.unique()) == ['eso_mpc', 'se3']
    assert (published[published.law == 'eso_mpc'].effort == 1.0).all()   # its own reference


def test_a_point_preset_re_flies_its_row_exactly(trial, tmp_path):
    out, table = trial
    row = table[(table.law == 'se3') & (table.budget_label == '1x')].iloc[1]
    cmd = [sys.executable, 'ros2_ws/launch.py', '--no-ros', '--quiet', '--params',
           str(ROOT / row.preset) if not Path(row.preset).is_absolute() else row.preset,
           '--seed', str(int(row.seed)), '--set', f'w20={pareto.EVAL_W20:g}',
           '--out', str(tmp_path / 'refly')]
    res = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-2000:]
    m = json.loads((tmp_path / 'refly' / 'metrics.json').read_text())
    assert m['rmse_3d_after_5s'] == row.rmse
    assert m['force_effort'] == row.force_effort


def test_the_report_names_the_equal_effort_winner(trial, tmp_path):
    out, table = trial
    doc = pareto.report(out / 'p.parquet', tmp_path / 'pareto.md', tmp_path / 'pareto.png')
    text = doc.read_text()
    assert '## At equal effort (budget 1x)' in text and 'mocap noise' in text
    assert (tmp_path / 'pareto.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    rate, lo, hi, n = pareto.paired_wins(table, 'mocap', '1x', 'se3', 'eso_mpc')
    assert n == 2 and lo <= rate <= hi
    assert f'win rate {rate:.2f} [{lo:.2f}, {hi:.2f}]' in text
