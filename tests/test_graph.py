"""The ROS 2 graph: lockstep in one process and in many, equal to the no-ROS loop bit for bit.

Data equality is exact (``np.array_equal``): every node calls the same cores on the same
float64 values the plain loop uses (messages carry float64, step times are rebuilt as
``k * dt``), so any difference at all is a bug in the lockstep or in a conversion, not
round-off.  Records of recorded runs are read back from the bag, whose header stamps are
integer nanoseconds: those stamps are compared to ``k * dt`` within 1 ns, their resolution.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from launching import launch_into as run_launch
from launching import wait_for_log

from quad_bringup import launch, loop, scenario
from quad_common import graph

ROOT = Path(__file__).resolve().parents[1]
LAUNCH = ROOT / 'ros2_ws' / 'launch.py'

#: Short scenario with wind: 6 s, turbulence inside [1, 5] s.
SHORT = ['--duration', '6', '--set', 'wind_start=1.0', '--set', 'wind_end=5.0']


def no_ros_record(overrides: dict):
    return loop.run(scenario.load([scenario.scenario_path('paper')], overrides))


def assert_records_equal(rec, ref) -> None:
    for topic in ref.data:
        assert rec.data[topic].shape == ref.data[topic].shape, topic
        np.testing.assert_allclose(rec.stamps[topic], ref.stamps[topic], rtol=0, atol=1e-9,
                                   err_msg=topic)
        assert np.array_equal(rec.data[topic], ref.data[topic]), (
            f'{topic}: max difference {np.abs(rec.data[topic] - ref.data[topic]).max():g}')


@pytest.mark.ros
@pytest.mark.slow
def test_in_process_paper_scenario_equals_no_ros_loop(tmp_path, domain_id):
    """All five nodes (and the recorder) on one executor fly the 40 s paper scenario."""
    out = tmp_path / 'run'
    res = run_launch(['--in-process', '--domain-id', str(domain_id)], out, domain_id)
    assert res.returncode == 0, res.stderr
    rec = launch.load_record(out / 'record.npz')
    assert len(rec.stamps['odometry']) == 4001
    assert_records_equal(rec, no_ros_record({}))
    metrics = json.loads((out / 'metrics.json').read_text())
    assert metrics['steps'] == 4000 and metrics['rmse_3d_after_5s'] < 0.04


@pytest.mark.ros
def test_multi_process_launch_equals_no_ros_loop(tmp_path, domain_id):
    out = tmp_path / 'run'
    res = run_launch([*SHORT, '--seed', '3', '--domain-id', str(domain_id)], out, domain_id)
    assert res.returncode == 0, res.stderr
    assert 'RMSE' in res.stdout
    rec = launch.load_record(out / 'record.npz')
    assert_records_equal(rec, no_ros_record(dict(duration=6.0, wind_start=1.0, wind_end=5.0,
                                                 seed=3)))


@pytest.mark.ros
def test_two_graphs_on_different_domains_do_not_interfere(tmp_path, domain_id, other_domain_id):
    """Two multi-process graphs at once, different seeds: each equals its own plain loop."""
    other = other_domain_id
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    procs = []
    for seed, dom in ((4, domain_id), (5, other)):
        procs.append(subprocess.Popen(
            [sys.executable, str(LAUNCH), '--quiet', '--no-record', *SHORT, '--seed', str(seed),
             '--domain-id', str(dom), '--out', str(tmp_path / f'seed{seed}')],
            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True))
    for p in procs:
        _, err = p.communicate(timeout=300)
        assert p.returncode == 0, err
    for seed in (4, 5):
        rec = launch.load_record(tmp_path / f'seed{seed}' / 'record.npz')
        assert_records_equal(rec, no_ros_record(dict(duration=6.0, wind_start=1.0,
                                                     wind_end=5.0, seed=seed)))


@pytest.mark.ros
def test_killed_node_stops_the_launch_and_is_named(tmp_path, domain_id):
    """SIGKILL the wind node mid-run: non-zero exit within seconds, naming 'wind'."""
    out = tmp_path / 'run'
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    proc = subprocess.Popen([sys.executable, str(LAUNCH), '--quiet', '--duration', '60',
                             '--real-time-factor', '2', '--domain-id', str(domain_id),
                             '--out', str(out)], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    pids = out / 'logs' / 'pids.json'
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        if pids.exists() and len(json.loads(pids.read_text() or '{}')) == len(graph.NODES):
            break
        time.sleep(0.2)
    wait_for_log(out, 'plant', 'every node is matched')
    time.sleep(1.0)  # let the run get going
    assert proc.poll() is None, proc.communicate()
    os.kill(json.loads(pids.read_text())['wind'], signal.SIGKILL)
    killed_at = time.monotonic()
    _, err = proc.communicate(timeout=60)
    assert time.monotonic() - killed_at < 15.0
    assert proc.returncode == launch.EXIT_NODE_DIED
    assert "node 'wind' died" in err
    for pid in json.loads(pids.read_text()).values():  # no orphan left behind
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)
