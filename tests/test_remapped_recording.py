"""Issue 22 item 7: a graph recorded under remapped topic names is analysed as the plain run.

The graph is started by hand as a user does it (``quad-run --prepare``, then each node with
``--ros-args -r __ns:=/quad --params-file ...``), every node and the recorder with
``-r odometry:=est_odom``, so the odometry travels, and is recorded, as ``/quad/est_odom``.
The recorder stores the names it resolved in the bag (custom data ``quad_eso_mpc.topics``);
``quad-analyze`` as typed by the user must find the topics through them and give the same
metrics, float for float, as the same graph started the same way without the remap
(wall-clock facts aside; every graph equals the no-ROS loop bit for bit, tests/test_graph.py,
but the launcher's graph modes hash ``wait_for_recorder: true`` into ``parameter_hash``).
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from launching import Children, env

from quad_common import graph

BIN = Path(sys.executable).parent
#: One second of the paper scenario with the wind window inside it.
SCENARIO = ['--scenario', 'paper', '--seed', '2', '--duration', '1', '--set', 'wind_start=0.2',
            '--set', 'wind_end=0.8']
REMAP = ['-r', 'odometry:=est_odom']
#: Metrics of wall-clock time or of where the files are: not the run's.
NOT_THE_RUN = {'wall_time', 'real_time_factor', 'recorder_wall_time',
               'recorder_real_time_factor', 'run_name', 'bag'}


@pytest.fixture
def children():
    c = Children()
    yield c
    c.close()


def _run_by_hand(out: Path, remap: list[str], domain: int, children: Children,
                 logs: Path, analyze: str = 'quad-analyze bag --out analysis') -> dict:
    """Prepare the run's files, start every lockstep node and the recorder with ``remap``,
    wait for each to exit 0, analyse the bag with ``analyze`` typed in a shell in ``out``;
    the metrics.json."""
    prep = subprocess.run([str(BIN / 'quad-run'), '--prepare', '--out', str(out), *SCENARIO],
                          env=env(domain), capture_output=True, text=True, timeout=60)
    assert prep.returncode == 0, prep.stderr
    procs = {}
    for spec in (*graph.LOCKSTEP_NODES, graph.RECORDER):
        params = out / ('recorder.yaml' if spec is graph.RECORDER else 'parameters.yaml')
        procs[spec.name] = children.start(
            [sys.executable, '-m', spec.module, '--ros-args', '-r', '__ns:=/quad',
             '--params-file', str(params), *remap], domain=domain,
            log=logs / f'{out.name}_{spec.name}.log')
    for name, proc in procs.items():
        try:
            code = proc.wait(timeout=180)
        except subprocess.TimeoutExpired:
            code = None
        log = (logs / f'{out.name}_{name}.log').read_text(errors='replace')
        assert code == 0, f'{name} exited {code}:\n{log[-3000:]}'
    # as typed in a shell with the venv activated (README "How to run")
    res = subprocess.run(['bash', '-c', analyze], cwd=out,
                         env=env(PATH=f'{BIN}:{os.environ["PATH"]}'), capture_output=True,
                         text=True, timeout=180)
    assert res.returncode == 0, res.stderr
    assert 'warning' not in res.stderr, res.stderr
    return json.loads((out / 'analysis' / 'metrics.json').read_text())


@pytest.mark.ros
def test_a_remapped_recording_is_analysed_like_the_plain_run(tmp_path, domain_id, children):
    remapped = _run_by_hand(tmp_path / 'remapped', REMAP, domain_id, children, tmp_path)
    # the bag holds the odometry under the remapped name only, and says so
    from quad_recording.bag_reader import read_bag
    rec = read_bag(tmp_path / 'remapped' / 'bag')
    counts = rec.meta['message_counts']
    assert counts.get('/quad/est_odom') == 101 and '/quad/odometry' not in counts, counts
    assert rec.meta['topics']['odometry'] == '/quad/est_odom'

    plain = _run_by_hand(tmp_path / 'plain', [], domain_id, children, tmp_path,
                         'quad-analyze bag --out analysis --no-figures')   # the same metrics
    keys = (set(plain) | set(remapped)) - NOT_THE_RUN
    assert {k: remapped.get(k) for k in keys} == {k: plain.get(k) for k in keys}
    assert remapped['steps'] == 100 and remapped['absent_topics'] == []
    assert remapped['observer_rmse']['phi'] is not None
