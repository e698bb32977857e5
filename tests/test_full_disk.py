"""A full disk during a run, in every mode: a real small tmpfs, mounted from outside.

Each case mounts a 1 MiB tmpfs in a private mount namespace (``unshare -rm``: no root, no
LD_PRELOAD) and launches the paper scenario into it, as a user whose disk fills up would:
the bag (about 150 kB per simulated second) or, without ROS, record.npz (2 MB) does not fit.
Required: exit 2 and one line naming the file that could not be written; the graph stopped
with no process left; the bag closed with what it holds (or readable by ``--recover``), its
steps equal to the plain loop's bit for bit; then, with the space freed (the tmpfs grown), a
rerun into the same ``--out`` replaces the incomplete run and ends with exit 0, and a run
after that complete one is refused as before (exit 2, nothing overwritten).
"""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from launching import alive, env, error_line, launch_cmd

from quad_bringup import launch, loop, scenario
from quad_recording.bag_reader import BagError, read_bag

MODES = {'processes': [], 'in-process': ['--in-process'], 'no-ros': ['--no-ros']}


def _unshare_works() -> bool:
    try:
        return subprocess.run(['unshare', '-rm', 'true'], capture_output=True,
                              timeout=10).returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        return False


def _full_disk_script(mnt: Path, keep: Path, mode: list[str]) -> str:
    """Mount 1 MiB, run, keep what the failed run left, grow the tmpfs, rerun twice."""
    run = f'{mnt}/run'
    cmd = ' '.join([*launch_cmd(), *mode, '--quiet'])
    return '\n'.join([
        f'mount -t tmpfs -o size=1m none {mnt} || exit 99',
        f'{cmd} --out {run} 2> {keep}/failed.err; echo "$?" > {keep}/failed.rc',
        f'ls -A {run} > {keep}/failed.ls',
        f'cp -a {run} {keep}/failed',
        f'mount -o remount,size=64m {mnt} || exit 98',
        f'{cmd} --duration 1 --out {run} 2> {keep}/rerun.err; echo "$?" > {keep}/rerun.rc',
        f'ls -A {run} > {keep}/rerun.ls',
        f'{cmd} --duration 1 --out {run} 2> {keep}/again.err; echo "$?" > {keep}/again.rc',
    ])


@pytest.mark.ros
@pytest.mark.skipif(not _unshare_works(), reason='no user namespaces: no private tmpfs')
@pytest.mark.parametrize('mode', list(MODES), ids=list(MODES))
def test_a_full_disk_gives_one_line_keeps_the_bag_and_the_rerun_replaces_it(tmp_path, mode):
    mnt, keep = tmp_path / 'small', tmp_path / 'keep'
    mnt.mkdir()
    keep.mkdir()
    res = subprocess.run(['unshare', '-rm', 'sh', '-c', _full_disk_script(mnt, keep, MODES[mode])],
                         env=env(), capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr

    def text(name: str) -> str:
        return (keep / name).read_text()

    def own_line(name: str) -> str:
        # in one process the nodes' log records ('[LEVEL] [time] [node]: ...') share stderr
        return error_line('\n'.join(ln for ln in text(name).splitlines()
                                     if not ln.startswith('[')))

    # the failed run: exit 2, one line naming the file, no result that looks complete
    assert text('failed.rc').strip() == '2', text('failed.err')
    line = own_line('failed.err')
    assert 'No space left on device' in line, line
    left = text('failed.ls').split()
    assert 'metrics.json' not in left and launch.INCOMPLETE in left, left
    assert not [n for n in left if n.endswith('.tmp')], left
    failed = keep / 'failed'
    ref = loop.run(scenario.load([scenario.scenario_path('paper')], {}))
    if mode == 'no-ros':
        assert 'record.npz' in line and 'record.npz' not in left, line
    else:
        assert f'cannot write {mnt}/run/bag/bag.mcap: ' in line, line
        # no node of the graph is left running
        pids = json.loads((failed / 'logs' / 'pids.json').read_text()) \
            if (failed / 'logs' / 'pids.json').exists() else {}
        assert mode == 'in-process' or pids, left
        assert not [n for n, p in pids.items() if alive(p)], pids
        # the bag holds what was written before, bit for bit the plain loop's steps
        if 'the bag is closed' in line:
            rec = read_bag(failed / 'bag')
        else:
            assert '--recover' in line, line
            with pytest.raises(BagError):
                read_bag(failed / 'bag')
            rec = read_bag(failed / 'bag', recover=True)
        n = len(rec.stamps['odometry'])
        assert n >= 100, n      # at least one chunk (1 s) was written before the disk filled
        for topic in ('odometry', 'control', 'attitude_setpoint', 'wind_velocity'):
            assert np.array_equal(rec.data[topic], ref.data[topic][:len(rec.data[topic])]), topic
        res_an = subprocess.run(
            [str(Path(sys.executable).parent / 'quad-analyze'), str(failed / 'bag'),
             '--recover', '--allow-partial', '--out', str(tmp_path / 'analysis')],
            capture_output=True, text=True, timeout=120)
        assert res_an.returncode == 0, res_an.stderr
    # the space freed: the rerun replaces the incomplete run (exit 0, a note when not quiet)
    assert text('rerun.rc').strip() == '0', text('rerun.err')
    after = text('rerun.ls').split()
    assert 'metrics.json' in after and launch.INCOMPLETE not in after, after
    # a complete run is never replaced without --force
    assert text('again.rc').strip() == '2', text('again.err')
    assert 'holds the results of an earlier run' in own_line('again.err')


def test_an_incomplete_run_is_replaced_only_when_no_launch_writes_it(tmp_path):
    """The mark of an incomplete run held (flock) by a running launch: a second launch into
    that --out is refused (exit 2, one line); once released, the next launch replaces it.
    Planted outputs without the mark stay refused (``test_earlier_results_are_never_...``)."""
    import fcntl
    import os

    from launching import run_launch
    out = tmp_path / 'run'
    out.mkdir()
    (out / 'parameters.yaml').write_text('left over\n')
    fd = os.open(out / launch.INCOMPLETE, os.O_RDWR | os.O_CREAT, 0o644)
    os.write(fd, f'{launch.INCOMPLETE_TAG}\npid 1234\n'.encode())
    fcntl.flock(fd, fcntl.LOCK_EX)
    try:
        res = run_launch(['--no-ros', '--quiet', '--duration', '1', '--out', str(out)])
        assert res.returncode == 2, res.stderr
        assert 'is being written by a running launch (pid 1234)' in error_line(res.stderr)
        assert (out / 'parameters.yaml').read_text() == 'left over\n'
    finally:
        os.close(fd)
    res = run_launch(['--no-ros', '--duration', '1', '--out', str(out)])
    assert res.returncode == 0, res.stderr
    assert f'replacing the incomplete run left in {out} (parameters.yaml; no metrics.json)' \
        in res.stderr, res.stderr
    assert (out / 'metrics.json').exists() and not (out / launch.INCOMPLETE).exists()
