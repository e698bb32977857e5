"""The study scripts on the batched engine: the same numbers as the scalar loop.

scripts/tune_baselines.py, bandwidth_sweep.py, bandwidth_noise_sweep.py and scenario_table.py
fly their runs through ``quad_bringup.flyer`` (``--engine batch``, the default, or
``scalar``).  Each script's own parameters and summary, on a few short (6 s) runs of its
grid, give the same summary from either engine: compared as JSON text (every float's repr),
so the tolerance is zero.  Only the wall time may differ.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any, Mapping

import pytest

from quad_bringup import flyer

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'scripts'))
import bandwidth_noise_sweep  # noqa: E402
import bandwidth_sweep  # noqa: E402
import scenario_table  # noqa: E402
import tune_baselines  # noqa: E402

#: A 6 s run with the wind in [1, 5) s (as tests/test_pareto.py's trial).
SHORT = {'duration': 6.0, 'wind_start': 1.0, 'wind_end': 5.0}


def short(params: Mapping[str, Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
    """The parameters with the run cut to 6 s (every node that has the parameter)."""
    return {node: {**p, **{k: v for k, v in SHORT.items() if k in p}}
            for node, p in params.items()}


def both(summary, params: list, record: bool = False) -> tuple[list[str], list[str]]:
    """The summaries of the cases by the batched engine and by the scalar loop, as JSON."""
    def text(s: Any) -> str:
        s = dict(s)
        s.pop('wall_time', None)
        return json.dumps(s, sort_keys=True)
    batch = [text(summary(p, f)) for p, f in zip(params, flyer.fly_batch(params, record))]
    scalar = [text(summary(p, flyer.fly_scalar(p, record))) for p in params]
    return batch, scalar


def test_tuning_runs_are_the_same_from_both_engines():
    gains = json.loads((ROOT / 'results' / 'tuning' / 'pid.json').read_text())['chosen']['gains']
    key = tune_baselines.Evaluator.key(gains)
    jobs = [(None, None, 5.0, 101), ('pid', key, 0.0, 101), ('pid', key, 5.0, 102)]
    params = [short(tune_baselines.run_params(j)) for j in jobs]
    batch, scalar = both(tune_baselines.run_summary, params, record=True)
    assert batch == scalar
    assert all(json.loads(s)['failure'] is None for s in batch)


def test_bandwidth_sweep_runs_are_the_same_from_both_engines():
    params = [short(bandwidth_sweep.run_params(j)) for j in ((20.0, 40.0, 1), (5.0, 50.0, 2))]
    batch, scalar = both(bandwidth_sweep.run_summary, params)
    assert batch == scalar
    assert json.loads(batch[0])['rmse_3d_after_5s'] is not None


def test_noise_sweep_runs_are_the_same_from_both_engines():
    jobs = [('vio', 20.0, 40.0, 1), ('vio', None, None, 2), ('mocap', 50.0, 5.0, 3)]
    params = [short(bandwidth_noise_sweep.run_params(j)) for j in jobs]
    batch, scalar = both(bandwidth_noise_sweep.run_summary, params)
    assert batch == scalar


def test_scenario_table_runs_are_the_same_from_both_engines():
    jobs = [('realistic', 'realistic', True, 1, {}),
            ('paper_drag', 'paper_drag', False, 2, {})]
    params = [short(scenario_table.run_params(j)) for j in jobs]
    batch, scalar = both(scenario_table.run_summary, params, record=True)
    assert batch == scalar
    assert json.loads(batch[0])['true_std_x'] > 0.0


def test_the_flyer_keeps_the_order_and_flies_short_lists_one_by_one():
    """A list split into chunks comes back in order; a list too short for a batch on each
    process is flown by the scalar loop (the same floats, faster)."""
    params = [short(bandwidth_sweep.run_params((20.0, 40.0, s))) for s in (1, 2, 3)]
    with flyer.Flyer(1, 'batch', bandwidth_sweep.run_summary) as fly:
        assert not fly.batched(3) and fly.batched(flyer.MIN_BATCH)
        one_by_one = fly(params)
    cut = flyer.chunks(params, 2)
    assert [len(c) for c in cut] == [2, 1] and [p for c in cut for p in c] == params
    with flyer.Flyer(1, 'batch', bandwidth_sweep.run_summary, min_batch=1) as fly:
        assert fly.batched(3)
        batched = fly(params)
    assert [r['rmse_3d_after_5s'] for r in batched] == [r['rmse_3d_after_5s']
                                                         for r in one_by_one]
    assert len({r['rmse_3d_after_5s'] for r in batched}) == 3
    with pytest.raises(ValueError, match='engine'):
        flyer.Flyer(1, 'gpu', bandwidth_sweep.run_summary)
