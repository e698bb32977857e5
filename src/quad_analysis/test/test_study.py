"""The study's statistics and effort measures on constructed inputs with known answers.

* ``pair_score`` and ``win_scores``: a hand-built table whose paired scores are known.
* ``bootstrap_ci``: resampling 20 scores of which 10 are 1 gives resampled means distributed
  exactly as Binomial(20, 1/2) / 20, whose 2.5 % and 97.5 % quantiles are 0.30 and 0.70
  (scipy's binomial quantiles, checked below).  With 10000 resamples the empirical CDF at
  those points has a standard error of about 0.0014, and the nearest other outcome is at least
  0.0043 (3 standard errors) away in probability, so the interval is exactly (0.30, 0.70); the
  generator is seeded, so the result is deterministic.  A stratified resample of a stratum of
  ones and a stratum of zeros always has mean 1/2, so its interval is exactly (0.5, 0.5).
* ``budget_efforts``: a constant control on a level vehicle, sums known in closed form
  (relative tolerance 1e-12: 4000 additions of equal terms, each exact to an ulp).
* ``report``: a constructed two-condition table; the report states the win rates it was
  built with and writes one panel figure per metric.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from scipy.stats import binom

from quad_analysis import study
from quad_analysis.metrics import budget_efforts
from quad_common.records import RecordBuilder


def test_pair_score():
    assert study.pair_score(1.0, True, 2.0, True) == 1.0
    assert study.pair_score(2.0, True, 1.0, True) == 0.0
    assert study.pair_score(1.5, True, 1.5, True) == 0.5
    assert study.pair_score(9.0, True, 0.1, False) == 1.0      # a stable run beats one that is not
    assert study.pair_score(0.1, False, 9.0, True) == 0.0
    assert study.pair_score(0.1, False, 0.2, False) == 0.5     # neither stable: a tie


def _row(controller, w20, seed, rmse, stable=True, sensor='none', aero='paper', **extra):
    return {'scenario': 'paper', 'controller': controller, 'form': 'paper', 'drag': 'off',
            'sensor': sensor, 'aero': aero, 'w20': float(w20), 'seed': int(seed),
            'overrides': '{}', 'preset_values': '{}', 'base_overrides': '{}',
            'status': 'ok' if stable else 'diverged', 'stable': stable,
            'failure': None if stable else 'vehicle diverged', 'rmse_3d_after_5s': rmse,
            'max_error_wind': 2.0 * rmse, 'control_effort': 1.0, 'force_effort': 2.0,
            'moment_effort': 0.01, 'case_wall_time': 0.3,
            'finished_at': f'2024-01-01T00:00:{seed:02d}', **extra}


def test_win_scores_of_a_constructed_table():
    # 8 seeds: the other controller is better on seeds 1-4, ties on 5, worse on 6, unstable
    # against a stable reference on 7, stable against an unstable reference on 8.
    rows = []
    for seed, (o, r, o_ok, r_ok) in enumerate([(1, 2, 1, 1)] * 4 + [(3, 3, 1, 1), (4, 3, 1, 1),
                                               (1, 9, 0, 1), (9, 1, 1, 0)], start=1):
        rows.append(_row('x', 10, seed, o, bool(o_ok)))
        rows.append(_row('eso_mpc', 10, seed, r, bool(r_ok)))
    rows.append(_row('x', 5, 99, 1.0))             # no reference run for this one: not paired
    s = study.win_scores(pd.DataFrame(rows), 'x')
    assert list(s.seed) == list(range(1, 9))
    assert list(s.score) == [1, 1, 1, 1, 0.5, 0, 0, 1]
    assert study.win_rate(s.score) == 5.5 / 8


def test_bootstrap_interval_of_a_known_distribution():
    scores = [1.0] * 10 + [0.0] * 10
    lo, hi = study.bootstrap_ci(scores)
    assert (binom.ppf(0.025, 20, 0.5) / 20, binom.ppf(0.975, 20, 0.5) / 20) == (0.3, 0.7)
    assert lo == pytest.approx(0.30, abs=1e-12) and hi == pytest.approx(0.70, abs=1e-12)
    # seeded: the same call gives the same interval; another generator seed may not
    assert study.bootstrap_ci(scores) == (lo, hi)
    assert study.bootstrap_ci([1.0] * 20) == (1.0, 1.0)
    assert study.bootstrap_ci([0.5] * 7) == (0.5, 0.5)
    assert all(math.isnan(v) for v in study.bootstrap_ci([]))


def test_stratified_bootstrap_keeps_each_stratum_whole():
    scores = [1.0] * 10 + [0.0] * 10
    strata = [5.0] * 10 + [10.0] * 10
    lo, hi = study.bootstrap_ci(scores, strata)
    assert lo == pytest.approx(0.5, abs=1e-12) and hi == pytest.approx(0.5, abs=1e-12)
    lo2, hi2 = study.bootstrap_ci(scores)       # unstratified: the binomial spread again
    assert hi2 - lo2 > 0.3


def test_quantiles_count_diverged_runs_as_infinite():
    df = pd.DataFrame([_row('x', 10, s, float(s), stable=s <= 8) for s in range(1, 11)])
    v = study.stat_values(df, 'rmse_3d_after_5s')
    assert list(v[:8]) == list(range(1, 9)) and np.isinf(v[8:]).all()
    assert study.quantile(v, 0.5) == pytest.approx(np.quantile(np.arange(1, 11), 0.5))
    assert study.quantile(v, 0.9) == math.inf          # 2 of 10 diverged: p90 is not finite
    assert study.quantile(v, 0.7) == pytest.approx(np.quantile(np.arange(1, 11), 0.7))
    assert study.quantile([1.0, 2.0, 3.0], 0.9) == pytest.approx(2.8)


def test_budget_efforts_of_a_constant_control():
    p = {'mass': 0.74, 'gravity': 9.81, 'time_step': 0.01}
    b = RecordBuilder()
    n = 4001
    u1, tau = 0.74 * 9.81 + 0.3, (0.01, -0.02, 0.005)
    for k in range(n):
        t = k * 0.01
        b.add('ground_truth', t, (0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0))
        b.add('control', t, (0.0, 0.0, u1, *tau))
    record = b.build()     # build hands the buffers over: build once
    e = budget_efforts(record, p)
    # n - 1 integrated steps of dt each (the last published step is not integrated)
    assert e['force_effort'] == pytest.approx(0.3 ** 2 * (n - 1) * 0.01, rel=1e-12)
    assert e['moment_effort'] == pytest.approx(0.035 * (n - 1) * 0.01, rel=1e-12)
    # the steps that start before 1 s: k = 0 .. 99
    first = budget_efforts(record, p, until=1.0)
    assert first['force_effort'] == pytest.approx(0.3 ** 2 * 100 * 0.01, rel=1e-12)
    assert first['moment_effort'] == pytest.approx(0.035 * 100 * 0.01, rel=1e-12)
    assert budget_efforts(RecordBuilder().build(), p) == {'force_effort': None,
                                                                'moment_effort': None}


def test_key_of_reads_a_table_from_before_the_new_axes():
    old = {'scenario': 'paper', 'controller': 'pid', 'form': 'paper', 'drag': 'off',
           'w20': 5.0, 'seed': 3, 'overrides': '{}'}
    assert study.key_of(old) == ('paper', 'pid', 'paper', 'off', 'none', 'paper', 5.0, 3, '{}',
                                 '{}')


def test_report_of_a_constructed_table(tmp_path):
    # Two conditions x W20 {5, 10} x 8 seeds. Exact state: 'x' wins 7 of 8 at each W20 (14/16
    # pooled; the interval lies above 1/2). VIO: 'x' loses every pairing (0/16).
    rows = []
    for w in (5.0, 10.0):
        for seed in range(1, 9):
            rows.append(_row('eso_mpc', w, seed, 0.02))
            rows.append(_row('x', w, seed, 0.01 if seed <= 7 else 0.03))
            rows.append(_row('eso_mpc', w, seed, 0.05, sensor='vio'))
            rows.append(_row('x', w, seed, 0.08, sensor='vio'))
    table = tmp_path / 't.parquet'
    pd.DataFrame(rows).to_parquet(table, index=False)
    grid = study.StudyGrid(controllers={'eso_mpc': {}, 'x': {'eso_enabled': False}},
                           controller_presets={}, sensors={'none': (), 'vio': ('sensor_vio',)},
                           aero={'paper': ()}, controller_labels={'eso_mpc': 'ESO-MPC'},
                           sensor_labels={'none': 'exact state', 'vio': 'VIO noise'},
                           aero_labels={'paper': 'paper aerodynamics'},
                           defined_in='a_grid_module', presets_in='presets/')
    text = study.report(table, tmp_path / 'docs', grid).read_text()
    # the grid's definitions and labels, as the runner handed them over
    assert 'Controllers (`a_grid_module.CONTROLLERS`)' in text
    assert '`x` = x, overrides `{"eso_enabled":false}`' in text
    assert 'sensor `vio` = `sensor_vio.yaml`' in text and 'quad_bringup' not in text
    lo, hi = study.bootstrap_ci([1] * 7 + [0] + [1] * 7 + [0], [5.0] * 8 + [10.0] * 8)
    assert lo > 0.5
    assert f'| x | 0.88 [{lo:.2f}, {hi:.2f}] | 0.00 [0.00, 0.00] |' in text
    assert 'It loses' in text and 'exact state, paper aerodynamics (to x' in text
    # median and p90 (linear: 1 + 0.3 (3 - 1) cm) of seven 1 cm and one 3 cm
    assert '| x | 10 | 8/8 | 0.0100 / 0.0160 |' in text
    for name in ('study_rmse.png', 'study_max.png'):
        png = tmp_path / 'docs' / 'figures' / name
        assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
        assert f'](figures/{name})' in text


def test_the_equal_effort_section_compares_the_tuned_laws_with_the_tuned_eso_mpc(tmp_path):
    """With ``*_tuned`` controllers in the table the report adds 'All tuned at equal effort':
    8 seeds at W20 5 and 10, the tuned PID better than the tuned ESO-MPC on 6 of 8 at each
    (pooled 12/16 = 0.75), so it wins the median; the published controllers stay compared
    with the published ESO-MPC as before."""
    rows = []
    for w in (5.0, 10.0):
        for seed in range(1, 9):
            rows.append(_row('eso_mpc', w, seed, 0.03))
            rows.append(_row('eso_mpc_tuned', w, seed, 0.02))
            rows.append(_row('pid_tuned', w, seed, 0.01 if seed <= 6 else 0.05))
    table = tmp_path / 't.parquet'
    pd.DataFrame(rows).to_parquet(table, index=False)
    grid = study.StudyGrid(controllers={'eso_mpc': {}, 'eso_mpc_tuned': {}, 'pid_tuned': {}},
                           controller_presets={}, sensors={'none': ()}, aero={'paper': ()},
                           controller_labels={'eso_mpc_tuned': 'ESO-MPC, tuned',
                                              'pid_tuned': 'PID, tuned'},
                           sensor_labels={'none': 'exact state'},
                           aero_labels={'paper': 'paper aerodynamics'})
    text = study.report(table, tmp_path / 'docs', grid).read_text()
    assert '## All tuned at equal effort' in text
    lo, hi = study.bootstrap_ci([1.0] * 6 + [0.0] * 2 + [1.0] * 6 + [0.0] * 2,
                                [5.0] * 8 + [10.0] * 8)
    assert ('| exact state, paper aerodynamics | all | PID, tuned 0.0100 | '
            f'0.75 [{lo:.2f}, {hi:.2f}] |') in text
    assert 'the `_tuned` controllers are (above)' in text
