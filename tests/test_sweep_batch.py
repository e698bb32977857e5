"""quad-sweep's batched engine (``--engine batch``, the default) against the scalar one: the
same table case by case apart from the timing columns, resumable per case, one Dask task per
batch.

The tolerance is zero: the batched engine flies the same floats (tests/test_batch_engine.py)
and its metrics are quad_analysis's bit for bit.
"""
from __future__ import annotations

import logging

import numpy as np
import pandas as pd
import pytest

from quad_analysis import study
from quad_bringup import sweep

SHORT = {'duration': 6.0, 'wind_start': 1.0, 'wind_end': 5.0}
#: Columns that hold timings or the run's identity, not results.
TIMING = {'case_wall_time', 'finished_at', 'worker', 'run_id', 'wall_time', 'real_time_factor'}


@pytest.fixture(scope='module')
def client():
    from dask.distributed import Client, LocalCluster
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=':0', silence_logs=logging.ERROR)
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


def grid():
    """2 controllers x 2 sensors x 2 W20 x 2 seeds = 16 cases."""
    return sweep.make_cases(seeds=(1, 2), w20s=(0.0, 10.0), controllers=('eso_mpc', 'pid'),
                            sensors=('none', 'vio'), overrides=SHORT)


def _table(path) -> pd.DataFrame:
    t = study.load_table(path)
    return t.sort_values(['controller', 'sensor', 'w20', 'seed']).reset_index(drop=True)


def test_batch_table_equals_scalar_table(client, tmp_path):
    cases = grid()
    done = []
    s_batch = sweep.run_sweep(cases, tmp_path / 'batch.parquet', client=client,
                              batch_size=3, batch_progress=lambda d, t, rows: done.append(
                                  (d, t, len(rows))))
    s_scalar = sweep.run_sweep(cases, tmp_path / 'scalar.parquet', client=client,
                               engine='scalar')
    assert s_batch['ran'] == s_scalar['ran'] == len(cases)
    # 4 groups of 4 cases in batches of at most 3: 8 tasks, one progress call each
    assert s_batch['batches'] == 8 and len(done) == 8
    assert sorted(n for _, _, n in done) == [1] * 4 + [3] * 4
    a, b = _table(tmp_path / 'batch.parquet'), _table(tmp_path / 'scalar.parquet')
    assert set(a.columns) == set(b.columns)
    cols = sorted(set(a.columns) - TIMING)
    assert (a['status'] == 'ok').all()
    pd.testing.assert_frame_equal(a[cols], b[cols], check_exact=True)


def test_batch_sweep_resumes_per_case(client, tmp_path):
    """Only the missing cases run again: a part removed is re-flown, nothing else."""
    cases = grid()[:6]
    out = tmp_path / 'study.parquet'
    sweep.run_sweep(cases, out, client=client)
    before = _table(out)
    more = grid()[:8]
    summary = sweep.run_sweep(more, out, client=client)
    assert summary['skipped'] == 6 and summary['ran'] == 2
    after = _table(out)
    assert len(after) == 8
    keep = sorted(set(before.columns) - TIMING)
    merged = after.merge(before[keep], how='inner', on=list(study.KEY_COLUMNS))
    assert len(merged) == 6


def test_batch_size_for():
    assert sweep.batch_size_for(960, 2, memory=16 << 30) == 240
    assert sweep.batch_size_for(100_000, 2, memory=64 << 30) == sweep.MAX_BATCH
    assert sweep.batch_size_for(10_000, 2, memory=1 << 30) == 128
    assert sweep.batch_size_for(3, 8, memory=16 << 30) == 1


def test_engine_option_is_checked():
    with pytest.raises(ValueError):
        sweep.run_sweep([], '/nonexistent/x.parquet', engine='vector')


def test_a_registered_metric_reaches_the_batched_rows():
    """A metric added to the registry (one decorated function, docs/architecture.md) is a
    column of the batched engine's rows too, with the scalar path's value exactly: the
    engine does not compute it, so ``quad_bringup.batched`` keeps the records and makes it
    with the registry's function.  Before, the batched rows silently lacked the column."""
    from quad_analysis.metrics import METRICS, metric
    from quad_batch.metrics import METRIC_NAMES
    from quad_bringup import batched

    assert METRIC_NAMES <= set(METRICS.names())     # no stale name hides a metric
    before = batched.unbatched_metrics()             # () unless metrics.py gained one

    @metric('toy_sum_abs_z_error', 'm', 'test: sum of |z error| over the run')
    def _toy(ctx):
        return float(np.sum(np.abs(ctx.errors[1][:, 2])))

    try:
        assert batched.unbatched_metrics() == (*before, 'toy_sum_abs_z_error')
        cases = sweep.make_cases(seeds=[1, 2], w20s=(5.0,), controllers=('pid', 'eso_mpc'),
                                 sensors=('vio',), aeros=('drag',),
                                 overrides={'duration': 2.0, 'wind_start': 0.5})
        rows = sweep.run_batch_cases(cases)
        for case, row in zip(cases, rows):
            ref = sweep.run_case(case)
            assert row['status'] == ref['status'] != 'error', row['failure']
            assert row['toy_sum_abs_z_error'] == ref['toy_sum_abs_z_error'] > 0.0
    finally:
        METRICS.unregister('toy_sum_abs_z_error')
    assert batched.unbatched_metrics() == before


def test_the_study_scripts_batched_metrics_are_the_scalar_ones_key_for_key():
    """``flyer.fly_batch`` hands a study summary the metrics ``fly_scalar`` does: the same
    keys in the same order (the run facts None, as a record without run meta gives them;
    before, the batched dicts lacked them, so a summary reading one raised on that engine
    only) and the same values but for the wall times (tolerance 0)."""
    from quad_bringup import flyer, scenario

    cases = [scenario.load([scenario.scenario_path('paper')],
                           {'duration': 1.0, 'wind_start': 0.2, 'seed': s}) for s in (1, 2)]
    timing = {'wall_time', 'real_time_factor'}
    for params, got in zip(cases, flyer.fly_batch(cases)):
        ref = flyer.fly_scalar(params)
        assert list(got.metrics) == list(ref.metrics)
        assert {k: v for k, v in got.metrics.items() if k not in timing} == \
            {k: v for k, v in ref.metrics.items() if k not in timing}
