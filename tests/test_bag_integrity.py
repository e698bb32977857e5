"""Bag integrity from outside (issue 23 items 2, 6, 7): corrupt bags, a killed recorder.

A real bag is recorded as a user records one (``ros2_ws/launch.py``, one process per node, on
this file's own ROS domains 231 and 232), then damaged on disk as a failing disk or a bad copy
would damage it, and read with ``.venv/bin/quad-analyze`` as a user runs it:

* one float64 changed (the z of one ground-truth message, +1 m: a plausible value, so only
  the chunk CRC can tell), 64 bytes overwritten in the middle of a chunk, and 64 bytes over a
  chunk's record header: exit 2 and one error line naming that chunk and its byte range (the
  range read independently from the ``mcap`` library's chunk index); with ``--recover
  --allow-partial`` exit 0, the dropped chunk named, exactly the steps whose messages were in
  it missing (read from the undamaged bag with the ``mcap`` library), and every other
  recovered row bit-identical to the undamaged bag's;
* a recorder SIGKILLed mid-run: ``--recover`` analyses the run with its real parameters (a
  non-default mass and duration, stored when the bag was opened), every chunk of the
  truncated file spans less than 1 s of simulated time, and the repaired copy opens in the
  plain ``mcap`` reader (CRCs validated) and in ``rosbags``;
* a killed writer's bag without stored parameters (as older recorders wrote them only at
  close) is refused by ``--recover`` (exit 2) instead of analysed with default parameters.
"""
from __future__ import annotations

import json
import os
import shutil
import signal
import struct
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
LAUNCH = ROOT / 'ros2_ws' / 'launch.py'
ANALYZE = Path(sys.executable).parent / 'quad-analyze'
DOMAIN_BAG, DOMAIN_KILL = 231, 232
DURATION = 3.0          # 301 steps: chunks of steps 0-99, 100-199, 200-299 and 300
GT = '/quad/ground_truth/odometry'


def _env(domain: int) -> dict[str, str]:
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONUNBUFFERED='1')
    env.pop('QUAD_TEST_DOMAIN_BASE', None)
    return env


def _analyze(bag: Path, out: Path, *extra: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(ANALYZE), str(bag), '--out', str(out), '--no-figures', *extra],
                          capture_output=True, text=True, timeout=300)


def _errors(stderr: str) -> list[str]:
    assert 'Traceback' not in stderr, stderr
    return [ln for ln in stderr.splitlines() if ln.startswith('quad-analyze: error: ')]


def _chunks(mcap_file: Path) -> list[tuple[int, int, list[tuple[str, int, int, int]]]]:
    """Per chunk: its byte range (the ``mcap`` library's chunk index) and its messages as
    (topic, log time, first and end byte of the message data in the file), read from the
    chunk's records by the MCAP specification's layout (Message: opcode u8, length u64,
    channel u16, sequence u32, log and publish time u64, data)."""
    from mcap.reader import make_reader
    data = mcap_file.read_bytes()
    with mcap_file.open('rb') as f:
        summary = make_reader(f).get_summary()
    names = {cid: c.topic for cid, c in summary.channels.items()}
    out = []
    for index in sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset):
        start, end = index.chunk_start_offset, index.chunk_start_offset + index.chunk_length
        assert index.compression == '' and index.compressed_size == index.uncompressed_size
        p = end - index.uncompressed_size       # an uncompressed chunk ends with its records
        messages = []
        while p < end:
            op, length = struct.unpack_from('<BQ', data, p)
            if op == 0x05:
                cid, _seq, log_time = struct.unpack_from('<HIQ', data, p + 9)
                messages.append((names[cid], log_time, p + 9 + 22, p + 9 + length))
            p += 9 + length
        assert p == end
        out.append((start, end, messages))
    return out


def _z_offset(raw: bytes) -> int:
    """Offset of pose.position.z in a CDR nav_msgs/Odometry: the bytes that change when rclpy
    serializes the message again with only z changed (the same layout as ``raw``: same
    strings; only the padding bytes may differ from the graph's encoder)."""
    from nav_msgs.msg import Odometry
    from rclpy.serialization import deserialize_message, serialize_message
    msg = deserialize_message(raw, Odometry)
    before = serialize_message(msg)
    assert len(before) == len(raw)
    msg.pose.pose.position.z += 1.0
    changed = [i for i, (a, b) in enumerate(zip(serialize_message(msg), before)) if a != b]
    # CDR aligns a float64 to 8 bytes counted after the 4-byte encapsulation header
    start = changed[0] - (changed[0] - 4) % 8
    assert changed and changed[-1] < start + 8, changed
    return start


@pytest.fixture(scope='module')
def recorded(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp('integrity') / 'run'
    proc = subprocess.run([sys.executable, str(LAUNCH), '--quiet', '--scenario', 'paper',
                           '--duration', str(DURATION), '--domain-id', str(DOMAIN_BAG),
                           '--out', str(out), '--timeout', '120'],
                          env=_env(DOMAIN_BAG), capture_output=True, text=True, timeout=180)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return out / 'bag'


def _corrupt(bag: Path, dest: Path, how: str) -> tuple[int, int, set[int]]:
    """Copy ``bag`` to ``dest`` and damage one chunk; returns the chunk's byte range and the
    steps of the ground-truth messages inside it."""
    shutil.copytree(bag, dest)
    mcap_file = dest / 'bag.mcap'
    chunks = _chunks(mcap_file)
    assert len(chunks) >= 3, [c[:2] for c in chunks]
    data = bytearray(mcap_file.read_bytes())
    if how == 'double':        # z of the ground truth of step 150, +1 m
        t150 = 150 * 10_000_000
        which = next(c for c in chunks if any(m[:2] == (GT, t150) for m in c[2]))
        _, _, first, last = next(m for m in which[2] if m[:2] == (GT, t150))
        at = first + _z_offset(bytes(data[first:last]))
        (z,) = struct.unpack_from('<d', data, at)
        assert 0.2 < z < 3.0, z    # a position of the helix: the bytes are the z
        struct.pack_into('<d', data, at, z + 1.0)
    else:                      # 64 bytes over the middle or the record header of chunk 3
        which = chunks[2]
        at = which[0] if how == 'header' else (which[0] + which[1]) // 2
        data[at:at + 64] = bytes((i * 37 + 11) % 256 for i in range(64))
    mcap_file.write_bytes(bytes(data))
    steps = {t // 10_000_000 for name, t, _, _ in which[2] if name == GT}
    return which[0], which[1], steps


@pytest.mark.ros
@pytest.mark.parametrize('how', ['double', 'block', 'header'])
def test_a_damaged_chunk_is_named_and_recover_drops_only_its_steps(recorded, tmp_path, how):
    from quad_recording.bag_reader import read_bag

    bag = tmp_path / 'bag'
    start, end, steps = _corrupt(recorded, bag, how)
    clean = read_bag(recorded)
    assert steps, 'the damaged chunk holds ground truth'

    res = _analyze(bag, tmp_path / 'a')
    assert res.returncode == 2, res.stderr
    (line,) = _errors(res.stderr)
    assert 'chunk ' in line and f'(bytes {start}-{end}' in line, line

    res = _analyze(bag, tmp_path / 'r', '--recover', '--allow-partial')
    assert res.returncode == 0, res.stderr
    dropped = [ln for ln in res.stderr.splitlines() if 'dropped' in ln]
    assert len(dropped) == 1 and f'bytes {start}-{end}' in dropped[0], res.stderr
    metrics = json.loads((tmp_path / 'r' / 'metrics.json').read_text())
    assert metrics['partial'] is True
    missing = metrics['incomplete']['missing'][GT]
    lo, hi = min(steps), max(steps)
    assert missing == (f'{lo}-{hi}' if lo != hi else f'{lo}'), (missing, sorted(steps))
    assert f'{GT}: missing steps {missing}' in res.stderr

    # the sound chunks are kept bit for bit
    rec = read_bag(bag, recover=True)
    kept = np.round(rec.stamps['ground_truth'] / 0.01).astype(int)
    assert not set(kept) & steps and len(kept) == len(clean.stamps['ground_truth']) - len(steps)
    idx = {k: i for i, k in enumerate(np.round(clean.stamps['ground_truth'] / 0.01).astype(int))}
    assert np.array_equal(rec.data['ground_truth'],
                          clean.data['ground_truth'][[idx[k] for k in kept]])

    # the repaired copy: complete, sound, the same partial run
    repaired = tmp_path / 'r' / 'repaired_bag'
    res = _analyze(repaired, tmp_path / 'again', '--allow-partial')
    assert res.returncode == 0, res.stderr
    again = json.loads((tmp_path / 'again' / 'metrics.json').read_text())
    assert again['incomplete'] == metrics['incomplete']
    assert again['rmse_3d'] == metrics['rmse_3d']


def _recorder_pid(out: Path) -> int | None:
    marker = str(out).encode()
    for d in Path('/proc').iterdir():
        if not d.name.isdigit():
            continue
        try:
            cmd = (d / 'cmdline').read_bytes()
        except OSError:
            continue
        if marker in cmd and b'recorder' in cmd and b'launch.py' not in cmd:
            return int(d.name)
    return None


@pytest.mark.ros
def test_killed_recorder_bag_is_recovered_with_the_runs_parameters(tmp_path):
    from mcap.reader import make_reader
    from rosbags.highlevel import AnyReader

    from quad_bringup import scenario
    from quad_common.hashing import parameter_hash
    from quad_recording.bag_reader import read_bag
    from quad_recording.mcap_salvage import scan_mcap

    out = tmp_path / 'run'
    # paper: 0.74 kg, 40 s; the launcher stores --real-time-factor among the parameters too
    overrides = {'mass': 0.8, 'duration': 20.0, 'real_time_factor': 2.0}
    proc = subprocess.Popen([sys.executable, str(LAUNCH), '--quiet', '--scenario', 'paper',
                             '--set', 'mass=0.8', '--duration', '20', '--real-time-factor', '2',
                             '--domain-id', str(DOMAIN_KILL), '--out', str(out)],
                            env=_env(DOMAIN_KILL), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        mcap_file = out / 'bag' / 'bag.mcap'
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline and (
                not mcap_file.exists() or mcap_file.stat().st_size < 1_500_000):
            assert proc.poll() is None, proc.communicate()
            time.sleep(0.05)
        pid = _recorder_pid(out)
        assert pid is not None and mcap_file.exists()
        os.kill(pid, signal.SIGKILL)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(10)
    assert proc.returncode != 0, err
    assert not (out / 'bag' / 'metadata.yaml').exists()

    res = _analyze(out / 'bag', tmp_path / 'plain')
    assert res.returncode == 2 and 'truncated bag' in _errors(res.stderr)[0], res.stderr
    res = _analyze(out / 'bag', tmp_path / 'a', '--recover', '--allow-partial')
    assert res.returncode == 0, res.stderr
    assert 'no parameters in the bag' not in res.stderr
    metrics = json.loads((tmp_path / 'a' / 'metrics.json').read_text())
    params = scenario.load([scenario.scenario_path('paper')], overrides)
    params['plant']['wait_for_recorder'] = True    # what the launcher sets in a graph run
    expected = parameter_hash(scenario.flat(params))
    assert metrics['parameter_hash'] == expected
    assert expected != parameter_hash(scenario.flat(scenario.load(
        [scenario.scenario_path('paper')])))
    assert metrics['truncated'] is True and metrics['partial'] is True
    stored = read_bag(out / 'bag', recover=True).meta['parameters']
    assert (stored['mass'], stored['duration']) == (0.8, 20.0)
    missing = metrics['incomplete']['missing'][GT]      # 'K-2000': steps K.. never recorded
    first_lost = int(missing.split('-')[0])
    assert missing.endswith('-2000') and 100 <= first_lost < 2000

    # chunks of at most 1 s of simulated time (100 steps), each with its CRC
    scan = scan_mcap(mcap_file)
    assert scan.chunk_count >= 2 and not scan.bad_chunks
    data = mcap_file.read_bytes()
    p, spans = 8, []
    while p + 9 <= len(data):
        op, length = struct.unpack_from('<BQ', data, p)
        if p + 9 + length > len(data):
            break
        if op == 0x06:
            first, last, _size, crc = struct.unpack_from('<QQQI', data, p + 9)
            assert crc != 0
            spans.append(last - first)
        p += 9 + length
    assert spans and max(spans) < 1_000_000_000, spans

    # the repaired copy opens in the plain mcap library (CRCs checked) and in rosbags
    repaired = tmp_path / 'a' / 'repaired_bag'
    with (repaired / 'repaired_bag.mcap').open('rb') as f:
        n_mcap = sum(1 for _ in make_reader(f, validate_crcs=True).iter_messages())
    with AnyReader([repaired]) as reader:
        n_rosbags = sum(1 for _ in reader.messages())
        topics = {c.topic for c in reader.connections}
    assert n_mcap == n_rosbags == len(scan.messages)
    assert GT in topics and '/tf' in topics


def test_recover_refuses_a_killed_bag_without_parameters(tmp_path):
    bag = tmp_path / 'old'
    script = textwrap.dedent(f'''
        import os
        from quad_recording.testing import write_synthetic_bag
        w = write_synthetic_bag({str(bag)!r}, steps=350, close=False)  # kept open
        os._exit(0)  # like SIGKILL: custom data was to be written at close
    ''')
    subprocess.run([sys.executable, '-c', script], check=True, timeout=120)
    res = _analyze(bag, tmp_path / 'a', '--recover', '--allow-partial')
    assert res.returncode == 2, res.stderr
    (line,) = _errors(res.stderr)
    assert 'no run parameters' in line and 'refusing' in line, line
