"""Issue 11, launcher and scenario side: faults injected from outside the launcher.

* Completeness (item 1): a run whose step topics do not hold exactly steps 0..N once is
  refused (exit 1, one line naming the topic and the step ranges) or, with --allow-partial,
  kept with a warning and ``"partial": true`` in metrics.json.  The gap is made from outside:
  the real position controller runs beside the launcher (``--without``) with its observer
  topic remapped, and a relay republishes it without steps 50-59.
* Domains (item 2): concurrent default launches take different domains (a lock per domain),
  the chosen one is printed, a node that refuses to start (exit 2) gives exit 2 and its line.
* Signals (item 3): SIGKILL of the launcher leaves no node behind (2 s); SIGHUP is SIGTERM;
  repeated Ctrl-C cannot cut the SIGINT, SIGTERM, SIGKILL escalation short, even for a
  SIGSTOPped node.
* Future stamps (item 6): messages stamped t = 1e6 s on every topic change nothing.
* Bad input (items 7, 8, 10): one line, exit 2, nothing started or written.
* Outputs (items 9, 10): no overwrite without --force, no symlink followed, no truncated
  output on a full disk.
* ``--without`` and the node table (issue 12).

Every wait is bounded; every process a test starts is killed by its PID at the end.
"""
from __future__ import annotations

import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
from launching import (
    DOMAIN_RANGE,
    Children,
    alive,
    env,
    error_line,
    launch_cmd,
    read_pids,
    run_launch,
    wait_for,
    wait_for_log,
    wait_gone,
)

from quad_bringup import launch, loop, outputs, scenario
from quad_common import graph

FAST = ['--no-ros', '--quiet', '--duration', '1']


@pytest.fixture
def children():
    c = Children()
    yield c
    c.close()


def no_ros_record(**overrides):
    return loop.run(scenario.load([scenario.scenario_path('paper')], overrides))


def assert_same_run(rec, ref) -> None:
    """Bit-identical data; stamps within 1 ns (a bag's integer nanoseconds)."""
    for topic in ref.data:
        assert rec.data[topic].shape == ref.data[topic].shape, topic
        np.testing.assert_allclose(rec.stamps[topic], ref.stamps[topic], rtol=0, atol=1e-9)
        assert np.array_equal(rec.data[topic], ref.data[topic]), topic


# ============================================================================================
# Bad input (items 7, 8, 10): one line, exit 2, nothing written
# ============================================================================================
#: (arguments, a piece of the one error line)
BAD_ARGUMENTS = [
    (['--duration', '0'], 'at least one step'),
    (['--duration', '0.004'], 'at least one step'),
    (['--duration', 'nan'], "'duration' = nan"),
    (['--timeout', '-1'], 'argument --timeout'),
    (['--timeout', 'nan'], 'argument --timeout'),
    (['--timeout', 'inf'], 'argument --timeout'),
    (['--timeout', '0'], 'argument --timeout'),
    (['--set', 'mas=0.8'], "unknown parameter 'mas' (did you mean 'mass'?)"),
    (['--set', 'eso_enable=false'], "(did you mean 'eso_enabled'?)"),
    (['--set', '=5'], 'expected NAME=VALUE'),
    (['--set', 'mass'], 'expected NAME=VALUE'),
    (['--set', 'mass='], 'no value'),
    (['--set', 'mass=[1,'], '--set mass: invalid YAML at line 1'),
    (['--set', 'initial_position=[0.5, 0, 0.5]'], 'mixed types'),
    (['--set', 'mass=0.74.1'], "'mass' = '0.74.1'"),
    (['--set', 'storage=sqlite3'], 'use --storage'),
    (['--set', 'bag_path=/tmp/x'], 'use --out'),
    (['--set', 'stop_after=3'], 'use --duration'),
    (['--set', 'topics=/clock'], 'records every topic'),
    (['--set', 'metadata_json={}'], 'stores the resolved parameters'),
    (['--set', 'run_json={}'], 'stores the run description'),
    (['--scenario', 'papr'], "unknown scenario 'papr' (did you mean 'paper'?)"),
    (['--params', 'no/such.yaml'], 'does not exist'),
    (['--scenario', 'no/such.yaml'], "scenario file 'no/such.yaml' does not exist"),
    # issue 23, item 5: an existing path that is not a scenario said "does not exist"
    (['--scenario', '/etc/passwd'], "--scenario '/etc/passwd' is a file, not a scenario"),
    (['--scenario', '/'], "--scenario '/' is a folder, not a scenario"),
    (['--scenario', '/dev/null'], "--scenario '/dev/null' is a special file, not a scenario"),
    (['--domain-id', '300'], 'argument --domain-id'),
    (['--without', 'plant'], '--without needs a graph'),
    (['--no-such-option'], 'unrecognized arguments'),
]


@pytest.mark.parametrize('args, piece', BAD_ARGUMENTS, ids=[' '.join(a) for a, _ in BAD_ARGUMENTS])
def test_bad_arguments_give_one_line_and_exit_2(tmp_path, args, piece):
    out = tmp_path / 'run'
    res = run_launch([*FAST, *args, '--out', str(out)], timeout=60, cwd=tmp_path)
    assert res.returncode == 2, res.stderr
    assert piece in error_line(res.stderr)
    assert not out.exists(), 'outputs written for refused input'


@pytest.mark.parametrize('mode', [['--in-process'], []], ids=['in-process', 'processes'])
def test_graph_modes_refuse_zero_steps_before_starting_anything(tmp_path, mode):
    """--duration 0 hung until the timeout; now it is refused before any node starts."""
    out = tmp_path / 'run'
    start = time.monotonic()
    res = run_launch([*mode, '--quiet', '--duration', '0', '--out', str(out)], timeout=60)
    took = time.monotonic() - start
    assert res.returncode == 2 and 'at least one step' in error_line(res.stderr)
    assert took < 15, f'{took:.1f} s to refuse'   # interpreter start + imports, no graph
    assert not out.exists()


#: (params file text, a piece of the one error line); line numbers are the file's
BAD_FILES = [
    ('/**:\n  ros__parameters:\n    mass: 0.8\n    mas: 0.8\n', 'bad.yaml:4: unknown parameter '
     "'mas' (did you mean 'mass'?)"),
    ('plnt:\n  ros__parameters:\n    mass: 0.8\n', "bad.yaml:1: unknown node section 'plnt' "
     "(did you mean 'plant'?)"),
    ('/quad/wnd:\n  ros__parameters:\n    w20: 5.0\n', "(did you mean 'wind'?)"),
    ('plant:\n  ros__parameters:\n    w20: 5.0\n', "bad.yaml:3: 'w20' is not a parameter of "
     'plant (it is one of wind'),
    ('recorder:\n  ros__parameters:\n    storage: mcap\n', "the launcher sets the recorder's"),
    ('/**:\n  ros__parameters:\n    stop_after: 3.0\n', "'stop_after' is a recorder parameter"),
    ('/**:\n  ros__parameters:\n    mass: [0.8,\n', 'bad.yaml: invalid YAML at line 4'),
    ('/**:\n  ros__parameters:\n  mass: 0.8\n   w20: 1\n', 'bad.yaml: invalid YAML at line 4'),
    ('/**:\n  ros__parameters:\n    mean_wind: [1, 0.0, 0.0]\n', 'bad.yaml: line 3: a '
     'sequence of mixed types'),
    ('/**:\n  ros__parameters:\n    mass:\n', 'bad.yaml: line 3: no value'),
    ('/**:\n  ros__parameters:\n    mass: "0.8"\n', "'mass' = '0.8'"),  # quoted: a string
    ('- 1\n- 2\n', 'expected a mapping of node names'),
    ('/**:\n  mass: 0.8\n', "section '/**': unexpected key 'mass'"),
    # issue 23, item 4: PyYAML kept the last of two equal keys silently
    ('/**:\n  ros__parameters:\n    mass: 0.8\n    mass: 0.9\n', "bad.yaml: line 4: duplicate "
     "key 'mass' (first at line 3)"),
    ('plant:\n  ros__parameters:\n    mass: 0.8\nplant:\n  ros__parameters:\n    mass: 0.9\n',
     "bad.yaml: line 4: duplicate key 'plant' (first at line 1)"),
]


@pytest.mark.parametrize('text, piece', BAD_FILES, ids=[str(i) for i in range(len(BAD_FILES))])
def test_bad_params_files_give_one_line_with_file_and_line(tmp_path, text, piece):
    bad = tmp_path / 'bad.yaml'
    bad.write_text(text)
    res = run_launch([*FAST, '--params', str(bad), '--out', str(tmp_path / 'run')], timeout=60)
    assert res.returncode == 2, res.stderr
    line = error_line(res.stderr)
    assert piece in line, line


def test_numbers_are_typed_as_ros_types_them(tmp_path):
    """``r_z: 4e-2`` is a double (PyYAML alone reads a string, which the spec refuses), a
    hex integer an integer; ``--set`` values are typed the same way.  The values differ from
    the defaults (r_z 0.05, horizon_z 10, q_z [25, 1, 2]), so a value dropped would show."""
    extra = tmp_path / 'extra.yaml'
    extra.write_text('/**:\n  ros__parameters:\n    r_z: 4e-2\n    horizon_z: 0x0c\n')
    out = tmp_path / 'run'
    res = run_launch([*FAST, '--params', str(extra), '--set', 'q_z=[2e1, 1e0, 3e0]', '--out',
                      str(out)], timeout=60)
    assert res.returncode == 0, res.stderr
    written = scenario.raw_values([out / 'parameters.yaml'])['position_controller']
    assert (written['r_z'], written['horizon_z'], written['q_z']) == (0.04, 12, [20.0, 1.0, 3.0])


#: (scalar text, what rcl_yaml_param_parser makes of it): ros2/rcl,
#: rcl_yaml_param_parser/src/parse.c, get_value(): bool words, then strtol(s, 0) over the
#: whole text (errno 0), then strtod (errno 0, plus .nan/.inf spellings), else a string
ROS_SCALARS = [
    ('true', True), ('On', True), ('y', True), ('NO', False), ('off', False), ('tRue', 'tRue'),
    ('5', 5), ('-7', -7), ('+5', 5), ('0x1f', 31), ('010', 8), ('08', 8.0),
    ('9223372036854775807', 2**63 - 1), ('9223372036854775808', 9.223372036854775808e18),
    ('5e-2', 0.05), ('1e3', 1000.0), ('.5', 0.5), ('5.', 5.0), ('0x1p3', 8.0),
    ('1e999', '1e999'), ('1e-400', '1e-400'), ('1_000', '1_000'), ('abc', 'abc'),
    ('null', 'null'), ('~', '~'),
]


@pytest.mark.parametrize('text, value', ROS_SCALARS, ids=[t for t, _ in ROS_SCALARS])
def test_scalars_are_typed_as_rcl_yaml_param_parser_types_them(text, value):
    got = scenario.ros_scalar(text)
    assert type(got) is type(value) and got == value, (text, got)
    assert scenario.ros_scalar(text, quoted=True) == text
    for special, want in (('.nan', math.nan), ('-.Inf', -math.inf), ('inf', math.inf)):
        got = scenario.ros_scalar(special)
        assert isinstance(got, float) and (math.isnan(got) if math.isnan(want) else got == want)


# ============================================================================================
# Outputs (items 9, 10)
# ============================================================================================
@pytest.mark.parametrize('name', launch.OUTPUTS)
def test_earlier_results_are_never_overwritten_without_force(tmp_path, name):
    out = tmp_path / 'run'
    out.mkdir()
    planted = out / name
    if name in ('bag', 'logs'):
        planted.mkdir()
        (planted / 'keep').write_text('earlier')
        keep = planted / 'keep'
    else:
        planted.write_text('earlier')
        keep = planted
    res = run_launch([*FAST, '--out', str(out)], timeout=60)
    assert res.returncode == 2, res.stderr
    assert name in error_line(res.stderr) and '--force' in res.stderr
    assert keep.read_text() == 'earlier'
    assert sorted(p.name for p in out.iterdir()) == [name], 'something was written'
    res = run_launch([*FAST, '--out', str(out), '--force'], timeout=60)
    assert res.returncode == 0, res.stderr
    assert json.loads((out / 'metrics.json').read_text())['steps'] == 100


def test_a_planted_symlink_is_replaced_not_followed(tmp_path):
    outside = tmp_path / 'outside.txt'
    outside.write_text('not yours')
    out = tmp_path / 'run'
    out.mkdir()
    for name in ('parameters.yaml', 'record.npz', 'metrics.json', 'metrics.md'):
        (out / name).symlink_to(outside)
    res = run_launch([*FAST, '--out', str(out)], timeout=60)
    assert res.returncode == 2, res.stderr
    res = run_launch([*FAST, '--out', str(out), '--force'], timeout=60)
    assert res.returncode == 0, res.stderr
    assert outside.read_text() == 'not yours'
    for name in ('parameters.yaml', 'record.npz', 'metrics.json', 'metrics.md'):
        assert not (out / name).is_symlink() and (out / name).is_file(), name


def test_a_dangling_bag_symlink_is_refused_before_any_node_starts(tmp_path):
    out = tmp_path / 'run'
    out.mkdir()
    (out / 'bag').symlink_to(tmp_path / 'nowhere')
    start = time.monotonic()
    res = run_launch(['--quiet', '--duration', '1', '--out', str(out)], timeout=60)
    assert res.returncode == 2 and 'bag' in error_line(res.stderr)
    assert time.monotonic() - start < 15
    assert sorted(p.name for p in out.iterdir()) == ['bag'], 'a node was started'


def test_out_that_is_a_file_or_under_a_file(tmp_path):
    f = tmp_path / 'file'
    f.write_text('x')
    for out, piece in ((f, 'is not a folder'), (f / 'sub', f'{f} is not a folder')):
        res = run_launch([*FAST, '--out', str(out)], timeout=60)
        assert res.returncode == 2 and piece in error_line(res.stderr)
    assert f.read_text() == 'x'


@pytest.fixture
def read_only_dir(tmp_path):
    """A folder nobody may write to: chmod 0555 (not root) or chattr +i (root)."""
    d = tmp_path / 'ro'
    d.mkdir()
    if os.geteuid() != 0:
        d.chmod(0o555)
        yield d
        d.chmod(0o755)
        return
    if shutil.which('chattr') is None or subprocess.run(['chattr', '+i', str(d)],
                                                        capture_output=True).returncode:
        pytest.skip('root without chattr +i on this file system: no read-only folder')
    yield d
    subprocess.run(['chattr', '-i', str(d)], check=True)


def test_a_read_only_folder_gives_one_line(read_only_dir):
    res = run_launch([*FAST, '--out', str(read_only_dir / 'run')], timeout=60)
    assert res.returncode == 2
    line = error_line(res.stderr)
    assert 'cannot use --out' in line and ('ermission denied' in line or 'not permitted' in line)
    res = run_launch([*FAST, '--out', str(read_only_dir)], timeout=60)
    assert res.returncode == 2 and 'cannot write' in error_line(res.stderr)


@pytest.mark.parametrize('victim', ['parameters.yaml', 'record.npz', 'metrics.json'])
def test_a_full_disk_leaves_no_truncated_output(tmp_path, monkeypatch, capsys, victim):
    """ENOSPC from the kernel: the temporary file of ``victim`` is written through /dev/full
    (the launcher runs in this process so that its sink can be swapped; no LD_PRELOAD, no
    tiny file system needed).  One line, exit 2, no output that looks like a result, no
    temporary file left."""
    real = outputs._sink

    def full(fd, path):
        if path.name.startswith(f'.{victim}.'):
            os.close(fd)
            return open('/dev/full', 'wb')
        return real(fd, path)
    monkeypatch.setattr(outputs, '_sink', full)
    out = tmp_path / 'run'
    code = launch.main([*FAST, '--out', str(out)])
    err = capsys.readouterr().err
    assert code == 2, err
    line = error_line(err)
    assert 'No space left on device' in line and victim in line, line
    left = sorted(p.name for p in out.iterdir())
    assert victim not in left and 'metrics.json' not in left, left
    assert not [n for n in left if n.endswith('.tmp')], left


def _unshare_works() -> bool:
    try:
        return subprocess.run(['unshare', '-rm', 'true'], capture_output=True,
                              timeout=10).returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        return False


@pytest.mark.skipif(not _unshare_works(), reason='no user namespaces: no private tmpfs')
def test_a_full_tmpfs_leaves_no_truncated_record(tmp_path):
    """A real full file system: a 256 KiB tmpfs in a private mount namespace (unshare -rm)
    holds parameters.yaml (5 kB) but not the 2 MB record.npz of the paper run."""
    mnt = tmp_path / 'small'
    mnt.mkdir()
    script = (f'mount -t tmpfs -o size=256k none {mnt} && '
              f'{sys.executable} {launch_cmd()[1]} --no-ros --quiet --out {mnt}/run; '
              f'echo "rc=$?"; ls -a {mnt}/run')
    res = subprocess.run(['unshare', '-rm', 'sh', '-c', script], env=env(), capture_output=True,
                         text=True, timeout=120)
    assert 'rc=2' in res.stdout, res.stdout + res.stderr
    line = error_line(res.stderr)
    assert 'record.npz' in line and 'No space left on device' in line, line
    listing = res.stdout.split('rc=2', 1)[1].split()
    assert 'record.npz' not in listing and 'metrics.json' not in listing, listing
    assert not [n for n in listing if n.endswith('.tmp')], listing


# ============================================================================================
# Domains (item 2)
# ============================================================================================
DOMAIN_LINE = re.compile(r'^launch\.py: domain (\d+) \((.+)\)$', re.M)


@pytest.mark.ros
def test_concurrent_default_launches_get_different_domains_and_unmixed_results(
        tmp_path, children):
    runs = [children.launch('--in-process', '--duration', '3', '--real-time-factor', '1.5',
                            out=tmp_path / f'run{i}') for i in range(2)]
    outs = [p.communicate(timeout=120) for p in runs]
    domains = []
    for p, (_, err) in zip(runs, outs):
        assert p.returncode == 0, err
        m = DOMAIN_LINE.search(err)
        assert m and m.group(2).startswith('free'), err
        domains.append(int(m.group(1)))
    assert domains[0] != domains[1], domains
    assert all(DOMAIN_RANGE[0] <= d <= DOMAIN_RANGE[1] for d in domains), domains
    ref = no_ros_record(duration=3.0, real_time_factor=1.5)
    for i in range(2):   # each bag holds its own graph only: equal to the plain loop
        assert_same_run(launch.load_record(tmp_path / f'run{i}' / 'record.npz'), ref)


def test_no_free_domain_gives_one_line(tmp_path, monkeypatch):
    """Every domain of the range held (here by this process) -> exit 2, nothing started."""
    first, last = DOMAIN_RANGE[0], DOMAIN_RANGE[0] + 1
    monkeypatch.setenv('QUAD_DOMAIN_RANGE', f'{first}-{last}')
    monkeypatch.delenv('ROS_DOMAIN_ID', raising=False)
    leases = [launch.choose_domain(None) for _ in range(2)]
    try:
        assert sorted(le.domain_id for le in leases) == [first, last]
        out = tmp_path / 'run'
        res = subprocess.run(launch_cmd('--in-process', '--duration', '1', '--out', str(out)),
                             env=env(QUAD_DOMAIN_RANGE=f'{first}-{last}'), capture_output=True,
                             text=True, timeout=60)
        assert res.returncode == 2
        assert f'every domain {first}-{last} is held' in error_line(res.stderr)
        assert not out.exists()
    finally:
        for le in leases:
            le.release()
    assert launch.choose_domain(None).domain_id in (first, last)  # released: free again


@pytest.mark.ros
@pytest.mark.parametrize('how', ['--domain-id', 'ROS_DOMAIN_ID'])
def test_a_given_domain_is_used_and_said_where_from(tmp_path, domain_id, how):
    args = ['--in-process', '--duration', '0.5', '--out', str(tmp_path / 'run')]
    if how == '--domain-id':
        res = run_launch([*args, '--domain-id', str(domain_id)], timeout=60)
    else:
        res = run_launch(args, timeout=60, domain=domain_id)
    assert res.returncode == 0, res.stderr
    m = DOMAIN_LINE.search(res.stderr)
    assert m and int(m.group(1)) == domain_id and m.group(2).startswith(f'from {how}'), \
        res.stderr


BUSY_NODE = '''
import sys
print('[INFO] starting', flush=True)
print('wind: domain {domain} already has a wind node (pid 4242); another graph runs there',
      file=sys.stderr, flush=True)
print('[INFO] [1.0] [quad.wind]: shutting down', flush=True)   # rclpy's records may follow
sys.exit(2)
'''


@pytest.mark.ros
def test_a_node_refusing_a_busy_domain_gives_exit_2_and_its_line(tmp_path, domain_id):
    """The node-side contract (a node exits 2 before step 0 with one line saying the domain
    is busy) turned into the launcher's exit 2 with that line.  The wind node is swapped in
    the node table for a module that keeps that contract, in a launcher started for this."""
    (tmp_path / 'busy_wind.py').write_text(BUSY_NODE.format(domain=domain_id))
    code = textwrap.dedent('''
        import dataclasses, sys
        from quad_common import graph
        spec = dataclasses.replace(graph.WIND, module='busy_wind')
        graph.NODES = tuple(spec if n.name == 'wind' else n for n in graph.NODES)
        graph.LOCKSTEP_NODES = tuple(spec if n.name == 'wind' else n
                                     for n in graph.LOCKSTEP_NODES)
        from quad_bringup import launch
        sys.exit(launch.main(sys.argv[1:]))
    ''')
    out = tmp_path / 'run'
    res = subprocess.run([sys.executable, '-c', code, '--quiet', '--duration', '2', '--out',
                          str(out), '--domain-id', str(domain_id)],
                         env=env(PYTHONPATH=f'{tmp_path}{os.pathsep}'
                                 f'{os.environ.get("PYTHONPATH", "")}'),
                         capture_output=True, text=True, timeout=90)
    assert res.returncode == 2, res.stderr
    line = error_line(res.stderr)
    assert line == (f'launch.py: error: wind: domain {domain_id} already has a wind node '
                    '(pid 4242); another graph runs there'), line
    for pid in read_pids(out).values():
        assert not alive(pid), 'a node outlived the refused launch'


@pytest.mark.ros
def test_a_second_launch_on_a_held_domain_is_refused_and_writes_nothing(tmp_path, domain_id,
                                                                        children):
    """Issue 23, item 3: a launch given the domain of a running launch (--domain-id or
    ROS_DOMAIN_ID) is refused before it starts anything: exit 2, one line naming the domain
    and the launch already there (its pid and --out), no --out written (it exited 1, "plant
    died with exit code 2", and left bag/, logs/ and parameters.yaml).  The running graph
    is not disturbed."""
    first = tmp_path / 'first'
    proc = children.launch('--quiet', '--duration', '5', '--real-time-factor', '1',
                           '--no-record', '--no-viz', '--domain-id', str(domain_id), out=first)
    wait_for_log(first, 'plant', 'every node is matched')
    for i, how in enumerate((['--domain-id', str(domain_id)], ['--in-process'])):
        out = tmp_path / f'second{i}'
        res = run_launch(['--duration', '1', '--out', str(out), *how], timeout=60,
                         domain=domain_id)
        assert res.returncode == 2, res.stderr
        line = error_line(res.stderr)
        assert f'domain {domain_id} (from ' in line and 'is busy' in line, line
        assert f'launch pid {proc.pid} (--out {first})' in line, line
        assert not out.exists(), sorted(p.name for p in out.iterdir())
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 0, err
    assert_same_run(launch.load_record(first / 'record.npz'), no_ros_record(duration=5.0))


#: A wind node that keeps the busy-domain contract late: never ready, it refuses (exit 2,
#: one line) after 3 s, when the launcher has seen the other graph's /clock (the launcher
#: took that /clock for its own run having started and reported "wind died with exit code
#: 2").
LATE_BUSY_WIND = '''
import sys, time
from quad_wind.wind_node import WindNode
from quad_ros.node_main import run_node
LINE = 'domain {domain} already has /quad/wind publishing /quad/wind_velocity: another graph'


class LateBusyWind(WindNode):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._refuse_at = time.monotonic() + 3.0

    def _check_startup(self):   # never ready; refuses after 3 s
        if time.monotonic() > self._refuse_at:
            self.fail(LINE, 2)


if __name__ == '__main__':
    sys.exit(run_node(LateBusyWind, 'wind'))
'''

LATE_BUSY_LAUNCH = '''
import dataclasses, sys
from quad_common import graph
spec = dataclasses.replace(graph.WIND, module='late_busy_wind',
                           node_class='late_busy_wind:LateBusyWind')
graph.NODES = tuple(spec if n.name == 'wind' else n for n in graph.NODES)
graph.LOCKSTEP_NODES = tuple(spec if n.name == 'wind' else n for n in graph.LOCKSTEP_NODES)
from quad_bringup import launch
sys.exit(launch.main(sys.argv[1:]))
'''


#: Another graph's /clock, at step 500, every 50 ms for argv[1] seconds (default QoS).
OTHER_CLOCK = '''
import sys, time
from quad_ros.dds_profile import apply_localhost_profile
apply_localhost_profile()
import rclpy
from rosgraph_msgs.msg import Clock
rclpy.init()
node = rclpy.create_node('other_plant', namespace='quad')
pub = node.create_publisher(Clock, '/clock', 10)
msg = Clock()
msg.clock.sec = 5
end = time.monotonic() + float(sys.argv[1])
while time.monotonic() < end:
    pub.publish(msg)
    rclpy.spin_once(node, timeout_sec=0.05)
'''


@pytest.mark.ros
@pytest.mark.parametrize('mode', [[], ['--in-process']], ids=['processes', 'in-process'])
def test_a_node_refusing_beside_another_graphs_clock_gives_exit_2(tmp_path, domain_id,
                                                                  children, mode):
    """A launch whose domain's lock is free but where another graph runs (another user's,
    or one with another lock folder): a node that refuses to start (exit 2, its line
    naming the domain and the node there) gives exit 2 with that line and the launch removes
    what it wrote, even once the other graph's /clock has arrived (the launcher took that
    /clock for its own run having started and reported exit 1, "... died with exit code
    2").  The other graph is a /clock publisher at step 500, and the wind node is swapped for
    one that is never ready and refuses after 3 s, so a refusal is certain whichever node
    sees the other publisher first."""
    children.start([sys.executable, '-c', OTHER_CLOCK, '60'], domain=domain_id,
                   log=tmp_path / 'other.log')
    (tmp_path / 'late_busy_wind.py').write_text(LATE_BUSY_WIND.format(domain=domain_id))
    locks = tmp_path / 'other-locks'
    locks.mkdir()
    out = tmp_path / 'second'
    res = subprocess.run(
        [sys.executable, '-c', LATE_BUSY_LAUNCH, '--duration', '1', '--timeout', '60',
         '--no-record', '--no-viz', '--out', str(out), *mode], capture_output=True, text=True,
        timeout=90, env=env(domain_id, XDG_RUNTIME_DIR=str(locks), PYTHONPATH=f'{tmp_path}'
                            f'{os.pathsep}{os.environ.get("PYTHONPATH", "")}'))
    assert res.returncode == 2, res.stderr
    # in one process the nodes' log records ('[LEVEL] [time] [node]: ...') share stderr
    own = '\n'.join(ln for ln in res.stderr.splitlines() if not ln.startswith('['))
    line = error_line(own)
    assert re.match(rf'launch\.py: error: \w+: domain {domain_id} already has ', line), line
    assert not out.exists(), sorted(p.name for p in out.iterdir())


@pytest.mark.ros
def test_rcl_log_files_go_with_the_run(tmp_path, domain_id):
    """Issue 23, item 8: every process of a launch (each node, the launcher) left an rcl log
    file in ~/.ros/log; they are in OUT/logs/ros now (ROS_LOG_DIR), one per process."""
    home = tmp_path / 'home'
    home.mkdir()
    out = tmp_path / 'run'
    res = run_launch(['--quiet', '--duration', '0.2', '--no-viz', '--out', str(out),
                      '--domain-id', str(domain_id)], timeout=90, HOME=str(home))
    assert res.returncode == 0, res.stderr
    assert not (home / '.ros').exists(), sorted(str(p) for p in home.rglob('*'))
    files = sorted((out / 'logs' / 'ros').glob('*.log'))
    pids = {f.name.split('_')[1] for f in files}
    assert {str(p) for p in read_pids(out).values()} < pids and len(files) == len(pids), files
    assert len(files) == len(read_pids(out)) + 1, files    # the nodes and the launcher


def test_an_empty_out_is_refused(tmp_path):
    """Issue 23, item 2: ``--out ''`` wrote the run into the current folder (Path('') is
    '.'); it is refused with one line, exit 2, nothing written."""
    res = run_launch([*FAST, '--out', ''], timeout=60, cwd=tmp_path)
    assert res.returncode == 2, res.stderr
    assert "argument --out: '' is not a folder" in error_line(res.stderr)
    assert list(tmp_path.iterdir()) == [], 'written into the current folder'


# ============================================================================================
# Signals and orphans (item 3)
# ============================================================================================
def _running_graph(children, tmp_path, domain_id, name='run'):
    """A multi-process run at real-time factor 1 that has started stepping."""
    out = tmp_path / name
    proc = children.launch('--quiet', '--duration', '60', '--real-time-factor', '1',
                           '--domain-id', str(domain_id), out=out)
    n_nodes = len(graph.NODES)
    wait_for(lambda: len(read_pids(out)) == n_nodes or proc.poll() is not None, 60,
             'every node started')
    wait_for_log(out, 'plant', 'every node is matched')
    time.sleep(1.0)   # the run steps
    assert proc.poll() is None, proc.communicate()
    return proc, out, read_pids(out)


@pytest.mark.ros
@pytest.mark.slow
def test_sigkill_of_the_launcher_takes_every_node_down_within_2_s(tmp_path, domain_id,
                                                                  children):
    proc, out, pids = _running_graph(children, tmp_path, domain_id)
    assert all(alive(p) for p in pids.values()), pids
    proc.kill()
    proc.wait(timeout=10)
    left, took = wait_gone(list(pids.values()), timeout=10.0)
    names = {pid: name for name, pid in pids.items()}
    assert not left, f'orphans after SIGKILL of the launcher: {[names[p] for p in left]}'
    # PR_SET_PDEATHSIG delivers SIGTERM at once; each node then shuts down (bag closed)
    assert took < 2.0, f'{took:.2f} s for every node to exit'
    print(f'every node gone {took:.2f} s after SIGKILL of the launcher')


@pytest.mark.ros
@pytest.mark.slow
def test_sighup_is_handled_like_sigterm(tmp_path, domain_id, children):
    from quad_recording.bag_reader import read_bag
    proc, out, pids = _running_graph(children, tmp_path, domain_id)
    proc.send_signal(signal.SIGHUP)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == launch.EXIT_INTERRUPTED, err
    assert 'every node stopped' in err and 'Traceback' not in err, err
    assert not [p for p in pids.values() if alive(p)]
    rec = read_bag(out / 'bag')       # closed by the recorder: readable without --recover
    assert len(rec.stamps['odometry']) > 10


@pytest.mark.ros
@pytest.mark.slow
def test_repeated_ctrl_c_cannot_cut_the_escalation_short(tmp_path, domain_id, children):
    """A SIGSTOPped node ignores SIGINT and SIGTERM until SIGKILL; three Ctrl-C during the
    shutdown must not stop the launcher from getting there, nor make it lie."""
    proc, out, pids = _running_graph(children, tmp_path, domain_id)
    os.kill(pids['wind'], signal.SIGSTOP)
    start = time.monotonic()
    for delay in (0.0, 1.0, 3.0):
        time.sleep(delay)
        proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=40)
    took = time.monotonic() - start
    assert proc.returncode == launch.EXIT_INTERRUPTED, err
    assert 'every node stopped' in err and 'Traceback' not in err, err
    assert not [n for n, p in pids.items() if alive(p)], pids
    # SIGINT, 5 s, SIGTERM, 5 s, SIGKILL: the stopped node can only have died of SIGKILL
    assert took > 2 * launch.STOP_WAIT - 1.0, f'{took:.1f} s: the escalation was cut short'


def test_stop_names_the_children_still_alive():
    """A child out of reach of the stop signals (here: not leading its own process group, so
    killpg misses it) is reported by ``stop``, which the launcher turns into exit 1 naming it;
    'every node stopped' is printed only when the list is empty."""
    sleeper = subprocess.Popen(['sleep', '30'])
    try:
        group = launch.ProcessGroup(Path('/nonexistent'), {})
        group.procs['stubborn'] = sleeper
        left = group.stop(wait=0.2)
        assert left == [('stubborn', sleeper.pid)] and sleeper.poll() is None
    finally:
        sleeper.kill()
        sleeper.wait(timeout=10)
    group = launch.ProcessGroup(Path('/nonexistent'), {})
    ok = subprocess.Popen(['sleep', '30'], start_new_session=True)
    group.procs['ok'] = ok
    assert group.stop(wait=5.0) == [] and ok.poll() is not None


# ============================================================================================
# Completeness (item 1) and future stamps (item 6)
# ============================================================================================
RELAY = '''
import sys
from quad_ros.dds_profile import apply_localhost_profile
apply_localhost_profile()
import rclpy
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray
from quad_ros.qos import publisher_qos
first, last = int(sys.argv[1]), int(sys.argv[2])
rclpy.init()
node = Node('observer_relay', namespace='quad')
pub = node.create_publisher(Float64MultiArray, '/quad/position_observer', publisher_qos())
def relay(msg):
    if not first <= round(msg.data[0] / 0.01) <= last:
        pub.publish(msg)
# the sinks' subscriptions are volatile: relay nothing before one of them has matched
while pub.get_subscription_count() == 0:
    rclpy.spin_once(node, timeout_sec=0.05)
print('relay ready', flush=True)
# transient local, like the graph's sinks: the relay may match the controller late
node.create_subscription(Float64MultiArray, '/quad/position_observer_hidden', relay,
                         publisher_qos())
rclpy.spin(node)
'''


def _start_position_controller_with_a_gap(children, tmp_path, out, domain_id, gap):
    """The real position controller (the launcher runs --without it), its observer output
    remapped to a hidden topic that a relay republishes without the steps ``gap``."""
    wait_for(lambda: (out / 'parameters.yaml').exists(), 60, 'parameters.yaml')
    relay_log = tmp_path / 'relay.log'
    children.start([sys.executable, '-c', RELAY, str(gap[0]), str(gap[1])], domain=domain_id,
                   log=relay_log)
    # Under load the relay (not a node the run waits for) could otherwise match the sink
    # after the 2 s run ended, leaving the topic empty instead of gapped (seen once in CI).
    wait_for(lambda: 'relay ready' in relay_log.read_text(errors='replace'), 60,
             'the relay to match a sink')
    children.start([sys.executable, '-m', graph.POSITION_CONTROLLER.module, '--ros-args', '-r',
                    '__ns:=/quad', '-r', '/quad/position_observer:=/quad/position_observer_hidden',
                    '--params-file', str(out / 'parameters.yaml')], domain=domain_id,
                   log=tmp_path / 'position_controller.log')


@pytest.mark.ros
@pytest.mark.parametrize('record', [True, False], ids=['bag', 'no-record'])
@pytest.mark.parametrize('allow', [False, True], ids=['strict', 'allow-partial'])
def test_an_incomplete_run_is_refused_or_kept_as_partial(tmp_path, domain_id, children,
                                                         record, allow):
    out = tmp_path / 'run'
    args = ['--quiet', '--duration', '2', '--timeout', '90', '--domain-id', str(domain_id),
            '--without', 'position_controller']
    args += [] if record else ['--no-record']
    args += ['--allow-partial'] if allow else []
    proc = children.launch(*args, out=out)
    _start_position_controller_with_a_gap(children, tmp_path, out, domain_id, (50, 59))
    _, err = proc.communicate(timeout=120)
    topic = '/quad/position_observer' if record else 'position_observer'
    if not allow:
        assert proc.returncode == launch.EXIT_INCOMPLETE, err
        line = error_line(err)
        assert f'{topic}: missing steps 50-59' in line and '--allow-partial' in line, line
        assert line.count('missing steps') == 1, line   # the other topics are complete
        assert not (out / 'metrics.json').exists() and not (out / 'record.npz').exists()
        return
    assert proc.returncode == 0, err
    warnings = [ln for ln in err.splitlines() if ln.startswith('launch.py: warning:')]
    assert len(warnings) == 1 and f'{topic}: missing steps 50-59' in warnings[0], err
    metrics = json.loads((out / 'metrics.json').read_text())
    assert metrics['partial'] is True
    assert metrics['incomplete'] == {'missing': {topic: '50-59'}, 'conflicts': {}}
    rec = launch.load_record(out / 'record.npz')
    assert len(rec.stamps['position_observer']) == 201 - 10
    assert len(rec.stamps['odometry']) == 201


#: Publishes, on every recorded topic, one message stamped t = 1e6 s every 0.1 s for
#: argv[2] seconds, once the run's /clock has reached argv[1] seconds (so mid-run).
ROGUE_FUTURE = '''
import sys, time
from quad_ros.dds_profile import apply_localhost_profile
apply_localhost_profile()
import rclpy
from rosgraph_msgs.msg import Clock
from quad_common import topics
from quad_recording.testing import make_messages
from quad_ros.qos import publisher_qos, subscription_qos
after, seconds = float(sys.argv[1]), float(sys.argv[2])
rclpy.init()
node = rclpy.create_node('future', namespace='quad')
now = [0.0]
node.create_subscription(Clock, '/clock', lambda m: now.__setitem__(
    0, max(now[0], m.clock.sec + 1e-9 * m.clock.nanosec)), subscription_qos())
deadline = time.monotonic() + 60
while now[0] < after and time.monotonic() < deadline:
    rclpy.spin_once(node, timeout_sec=0.05)
started = now[0]
pubs = []
for key, msg in make_messages(0).items():
    if key == 'clock':
        msg.clock.sec = 1_000_000
    elif hasattr(msg, 'header'):
        msg.header.stamp.sec = 1_000_000
    else:
        msg.data[0] = 1e6
    name = '/clock' if key == 'clock' else topics.BY_KEY[key].name
    pubs.append((node.create_publisher(type(msg), name, publisher_qos()), msg))
end = time.monotonic() + seconds
sent = 0
while time.monotonic() < end:
    for pub, msg in pubs:
        pub.publish(msg)
        sent += 1
    rclpy.spin_once(node, timeout_sec=0.1)
print(f'sent {sent} from t = {started:.2f} s', flush=True)
'''


@pytest.mark.ros
@pytest.mark.slow
@pytest.mark.parametrize('record', [True, False], ids=['bag', 'no-record'])
def test_future_stamps_neither_end_the_run_nor_fake_the_summary(tmp_path, domain_id, children,
                                                                record):
    """Messages stamped t = 1e6 s on every topic for 2 s, from t = 1.5 s of a 6 s run at
    real time.
    With the collector (no bag) and with the recorder the run must end normally with 601
    steps: the sinks count stamps after the run's last step as out of range and never take
    them into a step sequence, so they neither end the recording nor show in the summary."""
    out = tmp_path / 'run'
    args = ['--duration', '6', '--real-time-factor', '1', '--timeout', '90', '--domain-id',
            str(domain_id)] + ([] if record else ['--no-record'])
    proc = children.launch(*args, out=out)
    rogue = children.start([sys.executable, '-c', ROGUE_FUTURE, '1.5', '2.0'],
                           domain=domain_id)
    stdout, err = proc.communicate(timeout=120)
    rogue_out, _ = rogue.communicate(timeout=30)
    assert re.search(r'sent \d+ from t = (1\.[5-9]|[2-5]\.)', rogue_out), rogue_out
    shown = [float(m) for m in re.findall(r"sim +([\d.]+) /", err)]
    assert shown and max(shown) <= 6.0, f"progress beyond the run: {shown}"
    assert '1000000' not in err
    assert proc.returncode == 0, err
    metrics = json.loads((out / 'metrics.json').read_text())
    assert metrics['sim_time'] == pytest.approx(6.0, abs=1e-9) and metrics['steps'] == 600
    assert 'partial' not in metrics
    assert ': 600 steps, 6.00 s simulated' in stdout, stdout


# ============================================================================================
# --without and the node table (issue 12)
# ============================================================================================
@pytest.mark.ros
@pytest.mark.parametrize('mode', [['--in-process'], []], ids=['in-process', 'processes'])
def test_without_a_node_the_run_waits_for_its_replacement(tmp_path, domain_id, children, mode):
    """--without wind: the launcher says what it waits for; the run starts when the user's
    wind node (here the project's own, started by hand) appears, and is the plain loop's."""
    out = tmp_path / 'run'
    proc = children.launch(*mode, '--duration', '2', '--timeout', '90', '--domain-id',
                           str(domain_id), '--without', 'wind', out=out)
    wait_for(lambda: (out / 'parameters.yaml').exists(), 60, 'parameters.yaml')
    time.sleep(1.0)   # the graph stands, waiting
    assert proc.poll() is None
    children.start([sys.executable, '-m', graph.WIND.module, '--ros-args', '-r', '__ns:=/quad',
                    '--params-file', str(out / 'parameters.yaml')], domain=domain_id,
                   log=tmp_path / 'wind.log')
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    assert 'without wind: the run waits for your replacement' in err
    if not mode:
        assert 'wind' not in read_pids(out)
    assert_same_run(launch.load_record(out / 'record.npz'), no_ros_record(duration=2.0))


@pytest.mark.parametrize('name, piece', [
    ('atitude_controller', "unknown node 'atitude_controller' (did you mean "
                           "'attitude_controller'?)"),
    ('recorder', 'use --no-record'), ('visualizer', 'use --no-viz')])
def test_without_names_a_lockstep_node(tmp_path, name, piece):
    res = run_launch(['--in-process', '--without', name, '--out', str(tmp_path / 'r')],
                     timeout=60)
    assert res.returncode == 2 and piece in error_line(res.stderr)


def test_the_nodes_started_follow_the_node_table():
    ns = launch.parse_args(['--without', 'wind', '--without', 'reference'])
    names = [s.name for s in launch.graph_nodes(ns, record=True)]
    assert names == ['recorder', 'visualizer', 'plant', 'position_controller',
                     'attitude_controller']
    assert 'recorder' not in [s.name for s in launch.graph_nodes(ns, record=False)]
    assert 'visualizer' not in [s.name for s in launch.graph_nodes(
        launch.parse_args(['--no-viz']), True)]


# ============================================================================================
# quad-sweep's exit status (issue 12)
# ============================================================================================
def test_a_sweep_with_a_failed_case_exits_non_zero(tmp_path, monkeypatch, capsys):
    from quad_bringup import sweep

    def fake(cases, out, **kw):
        return {'cases': len(cases), 'skipped': 0, 'ran': len(cases), 'not_ok': 1,
                'run_id': 'x', 'table': str(out), 'wall_time': 0.0}
    monkeypatch.setattr(sweep, 'run_sweep', fake)
    args = ['run', '--seeds', '1', '--w20', '0', '--controllers', 'eso_mpc', '--out',
            str(tmp_path / 't.parquet')]
    assert sweep.main(args) == 1
    assert 'not ok' in capsys.readouterr().err
    assert sweep.main(['run', '--set', 'mass', '--out', str(tmp_path / 't.parquet')]) == 2
    assert sweep.main(['report', '--table', str(tmp_path / 'none.parquet'), '--out',
                       str(tmp_path / 'docs')]) == 2
