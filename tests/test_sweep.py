"""quad-sweep (quad_bringup.sweep): dask sweep = one-by-one runs, resumption, failures, report.

Every sweep here is short (12 s with the turbulence window [2, 10) s instead of 40 s and
[10, 25) s) and runs on one LocalCluster of 2 worker processes shared by the module.
"""
import json
import logging

import pandas as pd
import pytest

from quad_analysis import study
from quad_analysis.metrics import budget_efforts, compute_metrics, flatten
from quad_bringup import loop, scenario, sweep
from quad_common.hashing import parameter_hash

SHORT = {'duration': 12.0, 'wind_start': 2.0, 'wind_end': 10.0}
#: Metrics compared for exact equality (bit for bit: same cores, same floats).
EXACT = ('rmse_3d', 'rmse_3d_after_5s', 'rmse_3d_wind', 'rmse_3d_calm', 'max_error_wind',
         'rmse_axis.x', 'rmse_axis.y', 'rmse_axis.z', 'attitude_rmse.phi', 'max_tilt',
         'control_effort', 'observer_rmse.z', 'max_rotor_speed', 'steps')


@pytest.fixture(scope='module')
def client():
    from dask.distributed import Client, LocalCluster
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=':0', silence_logs=logging.ERROR)
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


def small_cases():
    """2 seeds x 2 intensities x 2 controllers."""
    return sweep.make_cases(seeds=(1, 2), w20s=(0.0, 10.0), controllers=('eso_mpc', 'pid'),
                            overrides=SHORT)


@pytest.fixture(scope='module')
def small_table(client, tmp_path_factory):
    out = tmp_path_factory.mktemp('sweep') / 'small.parquet'
    summary = sweep.run_sweep(small_cases(), out, client=client)
    return out, summary


def direct_overrides(controller, w20, seed):
    """The case's overrides written out independently of sweep.Case."""
    ctrl = {'eso_mpc': {},
            'pid': {'position_controller': 'pid', 'attitude_controller': 'pid',
                    'eso_enabled': False}}[controller]
    return {**SHORT, **ctrl, 'wind_model': 'dryden_paper', 'drag_coefficients': [0.0, 0.0, 0.0],
            'w20': w20, 'seed': seed}


def test_sweep_equals_one_by_one(small_table):
    out, summary = small_table
    assert summary['ran'] == 8 and summary['skipped'] == 0
    df = pd.read_parquet(out)
    assert len(df) == 8
    assert set(df.status) == {'ok'} and df.stable.all()
    assert not study.parts_dir(out).exists()          # merged and cleaned up
    for controller in ('eso_mpc', 'pid'):
        for w20 in (0.0, 10.0):
            for seed in (1, 2):
                params = scenario.load([scenario.scenario_path('paper')],
                                       direct_overrides(controller, w20, seed))
                rec = loop.run(params)
                m = flatten(compute_metrics(rec, scenario.flat(params)))
                row = df[(df.controller == controller) & (df.w20 == w20) & (df.seed == seed)]
                assert len(row) == 1
                row = row.iloc[0]
                assert row.parameter_hash == parameter_hash(scenario.flat(params))
                for k in EXACT:
                    assert row[k] == m[k], (controller, w20, seed, k, row[k], m[k])
    # the controllers really differ (the overrides reached the cores)
    a = df[(df.controller == 'eso_mpc') & (df.w20 == 10.0)].rmse_3d_after_5s.to_numpy()
    b = df[(df.controller == 'pid') & (df.w20 == 10.0)].rmse_3d_after_5s.to_numpy()
    assert (a != b).all()


def test_a_set_stop_event_ends_the_sweep_between_batches(client, tmp_path):
    """quad-sweep's Ctrl-C only sets ``stop``; the sweep raises KeyboardInterrupt at its next
    safe point (the interrupt never lands inside dask's code), with every finished row
    written and the rest left to a re-run."""
    import threading

    out = tmp_path / 'stop.parquet'
    cases = small_cases()
    stop = threading.Event()

    def stop_after_one(done, total, rows):
        stop.set()

    with pytest.raises(KeyboardInterrupt):
        sweep.run_sweep(cases, out, client=client, engine='scalar', batch_progress=stop_after_one,
                        stop=stop)
    parts = list(study.parts_dir(out).glob('*.json'))
    # the batches finished when the first is taken are written; the 8 cases take longer
    # than one poll, so the sweep stops before the end
    assert 1 <= len(parts) < len(cases), len(parts)
    assert not out.exists()                      # not merged: a re-run does the rest
    again = sweep.run_sweep(cases, out, client=client, engine='scalar')
    assert again['skipped'] == len(parts) and again['ran'] == len(cases) - len(parts)


def test_interrupted_sweep_resumes_without_redoing(client, tmp_path):
    out = tmp_path / 'resume.parquet'
    cases = small_cases()

    # 1. a subset, completed and merged
    first = sweep.run_sweep(cases[:3], out, client=client)
    assert first['ran'] == 3
    before = pd.read_parquet(out)

    # 2. the full set, stopped (as by Ctrl-C) after two more cases: those stay as parts
    class Stop(Exception):
        pass

    def stop_after_two(done, total, row):
        if done == 2:
            raise Stop

    with pytest.raises(Stop):
        sweep.run_sweep(cases, out, client=client, progress=stop_after_two)
    assert len(list(study.parts_dir(out).glob('*.json'))) == 2
    assert len(pd.read_parquet(out)) == 3               # the table itself is untouched

    # 3. re-run: only the remaining 3 cases are computed
    third = sweep.run_sweep(cases, out, client=client)
    assert third['skipped'] == 5 and third['ran'] == 3
    df = pd.read_parquet(out)
    assert len(df) == 8 and df.stable.all()
    assert not study.parts_dir(out).exists()
    # the first three rows are the original ones (same run id, same finish time)
    keys = [sweep.key_of(r) for r in before.to_dict('records')]
    for r in df.to_dict('records'):
        if sweep.key_of(r) in keys:
            old = before[[sweep.key_of(o) == sweep.key_of(r)
                          for o in before.to_dict('records')]].iloc[0]
            assert r['run_id'] == first['run_id'] == old.run_id
            assert r['finished_at'] == old.finished_at
            assert r['rmse_3d_after_5s'] == old.rmse_3d_after_5s
    assert (df.run_id == first['run_id']).sum() == 3
    assert (df.run_id == third['run_id']).sum() == 3
    assert df.run_id.nunique() == 3

    # 4. nothing left to do
    assert sweep.run_sweep(cases, out, client=client)['ran'] == 0


def test_failing_cases_are_recorded_and_the_sweep_goes_on(client, tmp_path):
    out = tmp_path / 'fail.parquet'
    defs = {'pid_unstable': {**sweep.CONTROLLERS['pid'], 'pid_gains_attitude': [1e5, 0, 0]}}
    cases = sweep.make_cases(seeds=(1,), w20s=(5.0, 1000.0),
                             controllers=('eso_mpc', 'pid_unstable'), overrides=SHORT,
                             definitions=defs)
    # Table 2's attitude weight over the full 40 s: the cascade oscillates with a growing
    # amplitude until the tilt limit (README), which the plant survives: 'unstable'
    cases += sweep.make_cases(seeds=(1,), w20s=(10.0,), controllers=('table2_r',),
                              definitions={'table2_r': {'r_attitude': [0.01, 0.01, 0.01]}})
    summary = sweep.run_sweep(cases, out, client=client)
    assert summary['ran'] == 5 and summary['not_ok'] == 4
    df = pd.read_parquet(out)
    by = {(r['controller'], r['w20']): r for r in df.to_dict('records')}
    assert by[('eso_mpc', 5.0)]['status'] == 'ok'
    for c in ('eso_mpc', 'pid_unstable'):
        bad = by[(c, 1000.0)]
        assert bad['status'] == 'error' and not bad['stable']
        assert "invalid parameter 'w20'" in bad['failure']
    div = by[('pid_unstable', 5.0)]
    assert div['status'] == 'diverged' and not div['stable']
    # the plant's message: step, time, cause
    assert div['failure'].startswith('vehicle diverged at step ')
    t2 = by[('table2_r', 10.0)]
    assert t2['status'] == 'unstable' and t2['rmse_3d_last_5s'] >= sweep.STABLE_BOUND
    assert json.loads(t2['overrides']) == {'r_attitude': [0.01, 0.01, 0.01]}
    # recorded failures are results: a re-run skips them, --retry-errors re-runs the errors
    assert sweep.run_sweep(cases, out, client=client)['ran'] == 0
    again = sweep.run_sweep(cases, out, client=client, retry_errors=True)
    assert again['ran'] == 2
    assert len(pd.read_parquet(out)) == 5


def test_report(small_table, tmp_path):
    out, _ = small_table
    path = study.report(out, tmp_path / 'docs', sweep.GRID)
    text = path.read_text()
    assert '## Summary' in text and 'Paired win rate' in text
    assert '| ESO-MPC (paper) | 10 | 2/2 |' in text and '| cascaded PID | 0 | 2/2 |' in text
    pngs = sorted((tmp_path / 'docs' / 'figures').glob('*.png'))
    assert [p.name for p in pngs] == ['study_max.png', 'study_rmse.png']
    for p in pngs:
        assert p.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
        assert f'](figures/{p.name})' in text


# --------------------------------------------------------------------------------------------
# the sensor and aerodynamics axes: conditions that stand for the params presets
# --------------------------------------------------------------------------------------------

PRESETS = scenario.config_dir() / 'presets'


def test_a_vio_drag_case_gets_the_presets_parameters():
    (case,) = sweep.make_cases(seeds=(3,), w20s=(5.0,), controllers=('eso_mpc',),
                               sensors=('vio',), aeros=('drag',))
    assert (case.sensor, case.aero) == ('vio', 'drag')
    params = scenario.load([scenario.scenario_path(case.scenario)], case.parameter_overrides())
    direct = scenario.load([scenario.scenario_path('paper'), PRESETS / 'sensor_vio.yaml',
                            PRESETS / 'drag.yaml'], {'w20': 5.0, 'seed': 3})
    assert params == direct
    plant = params['plant']
    # the values written in the preset files (read back independently with PyYAML)
    import yaml
    vio = yaml.safe_load((PRESETS / 'sensor_vio.yaml').read_text())['/**']['ros__parameters']
    assert plant['sensor_model'] == 'noisy' and vio['sensor_model'] == 'noisy'
    assert plant['sensor_position_noise'] == vio['sensor_position_noise'] == 0.05
    assert plant['sensor_latency_steps'] == 5 and plant['sensor_latency_scope'] == 'translation'
    assert plant['rotor_drag_coefficient'] == 3.47e-4
    # 'none' and 'paper' add nothing: the paper scenario itself
    (plain,) = sweep.make_cases(seeds=(3,), w20s=(5.0,), controllers=('eso_mpc',))
    assert (plain.sensor, plain.aero, plain.preset_values) == ('none', 'paper', '{}')
    assert plain.key != case.key


def test_se3_and_indi_cases_fly_their_tuned_presets():
    for law in ('se3', 'indi'):
        (case,) = sweep.make_cases(seeds=(1,), w20s=(10.0,), controllers=(law,))
        params = scenario.load([scenario.scenario_path('paper')], case.parameter_overrides())
        direct = scenario.load([scenario.scenario_path('paper'),
                                PRESETS / f'controller_{law}.yaml'], {'w20': 10.0, 'seed': 1})
        assert params == direct
        assert params['position_controller']['position_controller'] == law
        assert params['attitude_controller']['attitude_controller'] == law
        assert params['position_controller']['eso_enabled'] is False


def test_unknown_conditions_are_refused(capsys):
    with pytest.raises(ValueError, match="unknown sensor condition 'lidar'"):
        sweep.make_cases(seeds=(1,), w20s=(0.0,), controllers=('eso_mpc',), sensors=('lidar',))
    assert sweep.main(['run', '--aero', 'storm', '--out', 'x.parquet']) == 2
    assert "unknown aerodynamics condition 'storm'" in capsys.readouterr().err


def test_the_sweep_flies_any_registered_wind_model():
    """A wind model registered at run time (no package file edited) is a sweep axis: its
    case flies it, equal to the direct run with ``wind_model`` set; the Dryden short names
    still mean dryden_paper and dryden_mil, and an unknown name is refused naming the known."""
    from quad_common.samples import WindSample
    from quad_wind.models import WIND_MODELS

    class SteadyBreeze:
        """1 m/s towards +x, whatever the time and the vehicle."""

        def __init__(self, params):
            pass

        def step(self, t, position, velocity):
            return WindSample(1.0, 0.0, 0.0, 1.0, 0.0, 0.0)

    WIND_MODELS.register('test_breeze', SteadyBreeze, (), 'a test breeze')
    try:
        short = {'duration': 2.0, 'wind_start': 0.5, 'wind_end': 1.5}
        (case,) = sweep.make_cases(seeds=(1,), w20s=(0.0,), controllers=('eso_mpc',),
                                   forms=('test_breeze',), overrides=short)
        assert case.parameter_overrides()['wind_model'] == 'test_breeze'
        row = sweep.run_case(case)
        assert row['status'] == 'ok', row['failure']
        params = scenario.load([scenario.scenario_path('paper')],
                               {**short, 'wind_model': 'test_breeze', 'w20': 0.0, 'seed': 1})
        m = flatten(compute_metrics(loop.run(params), scenario.flat(params)))
        assert row['rmse_3d'] == m['rmse_3d']
        calm = sweep.run_case(sweep.make_cases(seeds=(1,), w20s=(0.0,), controllers=('eso_mpc',),
                                               overrides=short)[0])
        assert calm['rmse_3d'] != row['rmse_3d']     # the breeze did blow
    finally:
        WIND_MODELS.unregister('test_breeze')
    assert [sweep.wind_model_of(f) for f in ('paper', 'mil', 'gust')] == \
        ['dryden_paper', 'dryden_mil', 'gust']
    with pytest.raises(ValueError, match="unknown wind model 'storm'.*gust"):
        sweep.make_cases(seeds=(1,), w20s=(0.0,), controllers=('eso_mpc',), forms=('storm',))


def test_a_sensor_case_through_the_cluster_equals_the_direct_run(client, tmp_path):
    out = tmp_path / 'axes.parquet'
    cases = sweep.make_cases(seeds=(2,), w20s=(10.0,), controllers=('eso_mpc',),
                             sensors=('mocap',), aeros=('drag',), overrides=SHORT)
    assert sweep.run_sweep(cases, out, client=client)['ran'] == 1
    row = pd.read_parquet(out).iloc[0]
    params = scenario.load([scenario.scenario_path('paper'), PRESETS / 'sensor_mocap.yaml',
                            PRESETS / 'drag.yaml'], {**SHORT, 'w20': 10.0, 'seed': 2})
    rec = loop.run(params)
    m = flatten(compute_metrics(rec, scenario.flat(params)))
    assert row.parameter_hash == parameter_hash(scenario.flat(params))
    for k in EXACT:
        assert row[k] == m[k], k
    e = budget_efforts(rec, scenario.flat(params))
    assert (row.force_effort, row.moment_effort) == (e['force_effort'], e['moment_effort'])


def test_command_line(tmp_path, capsys):
    out = tmp_path / 'cli.parquet'
    args = ['run', '--seeds', '1', '--first-seed', '3', '--w20', '5', '--controllers',
            'mpc_no_eso', '--forms', 'paper,mil', '--drag', 'on', '--workers', '2',
            '--quiet', '--out', str(out)]
    for k, v in SHORT.items():
        args += ['--set', f'{k}={v}']
    assert sweep.main(args) == 0
    df = pd.read_parquet(out)
    assert sorted(df.form) == ['mil', 'paper'] and set(df.drag) == {'on'}
    assert set(df.seed) == {3} and df.stable.all()
    params = scenario.load([scenario.scenario_path('paper')],
                           {**SHORT, 'eso_enabled': False, 'wind_model': 'dryden_mil',
                            'drag_coefficients': [0.1, 0.1, 0.2], 'w20': 5.0, 'seed': 3})
    assert parameter_hash(scenario.flat(params)) in set(df.parameter_hash)
    assert sweep.main(['run', '--controllers', 'nope', '--out', str(out)]) == 2
    assert sweep.main(['report', '--table', str(out), '--out', str(tmp_path / 'docs')]) == 0
    assert (tmp_path / 'docs' / 'study.md').exists()


@pytest.mark.parametrize('to', ['process', 'group'])
def test_ctrl_c_gives_one_line_exit_130_and_keeps_the_finished_cases(tmp_path, to):
    """Issue 23, item 6: SIGINT to a running ``quad-sweep run`` (``process``: to the sweep
    alone; ``group``: to its whole process group, its dask workers too, as a terminal's
    Ctrl-C does) printed KeyboardInterrupt tracebacks.  Now: one line, exit 130, and the
    cases finished so far stay in the parts folder, where a re-run finds them."""
    import os
    import signal
    import subprocess
    import sys
    from pathlib import Path

    out = tmp_path / 't.parquet'
    exe = Path(sys.executable).with_name('quad-sweep')
    proc = subprocess.Popen([str(exe), 'run', '--seeds', '6', '--w20', '0,10', '--controllers',
                             'eso_mpc', '--set', 'duration=3', '--set', 'wind_start=1',
                             '--set', 'wind_end=2', '--workers', '2', '--out', str(out),
                             '--batch-size', '1'],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        first = proc.stdout.readline()        # a case has finished: the sweep runs
        assert first.startswith('[batch 1/12] '), first   # one case per batch here
        (os.killpg if to == 'group' else os.kill)(proc.pid, signal.SIGINT)
        rest, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(10)
    assert proc.returncode == 130, err
    assert 'Traceback' not in err and 'KeyboardInterrupt' not in err, err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith('quad-sweep: interrupted; '), err
    parts = sorted(study.parts_dir(out).glob('*.json'))
    assert 1 <= len(parts) < 12
    assert f'{len(parts)} finished case' in lines[0], lines[0]
    assert len(study.load_table(out)) == len(parts)   # what a re-run skips
    assert 'cases:' not in rest   # no summary line of a whole sweep
