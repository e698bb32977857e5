"""The MCAP file the writer makes (``mcap_storage``), checked against the MCAP specification
with code that is not the writer's: the ``mcap`` library validates every chunk CRC and the
data-section CRC, the footer's summary CRC is recomputed here from the spec's definition,
chunks span less than 1 s of log time, and a writer killed after N steps leaves exactly the
chunks before its open one plus the metadata written at open.  Damage outside the chunks
(a schema record, the summary) is named too.  Synthetic bags (``quad_recording.testing``),
no ROS graph.
"""
from __future__ import annotations

import struct
import subprocess
import sys
import textwrap
import zlib
from pathlib import Path

import pytest

from quad_recording.bag_reader import BagError, read_bag
from quad_recording.mcap_integrity import check_mcap
from quad_recording.mcap_storage import CHUNK_SPAN_NS
from quad_recording.testing import SYNTH_PARAMS, SYNTH_RUN, write_synthetic_bag

STEPS = 350     # chunks of steps 0-99, 100-199, 200-299, 300-349 (11 messages a step)


@pytest.fixture
def bag(tmp_path) -> Path:
    write_synthetic_bag(tmp_path / 'b', steps=STEPS)
    return tmp_path / 'b'


def test_every_crc_is_written_and_chunks_span_less_than_one_second(bag):
    from mcap.reader import make_reader
    from mcap.records import Chunk, DataEnd, Footer
    from mcap.stream_reader import StreamReader

    path = bag / 'b.mcap'
    chunks, data_end, footer = [], None, None
    with path.open('rb') as f:   # raises on a chunk or data-section CRC mismatch
        for rec in StreamReader(f, validate_crcs=True, emit_chunks=True).records:
            if isinstance(rec, Chunk):
                chunks.append(rec)
            elif isinstance(rec, DataEnd):
                data_end = rec
            elif isinstance(rec, Footer):
                footer = rec
    assert len(chunks) == 4
    assert all(c.uncompressed_crc == zlib.crc32(c.data) != 0 for c in chunks)
    assert [(c.message_start_time, c.message_end_time) for c in chunks] == [
        (0, 990_000_000), (1_000_000_000, 1_990_000_000), (2_000_000_000, 2_990_000_000),
        (3_000_000_000, 3_490_000_000)]
    assert all(c.message_end_time - c.message_start_time < CHUNK_SPAN_NS for c in chunks)
    raw = path.read_bytes()
    assert data_end is not None and data_end.data_section_crc != 0
    # spec: summary_crc covers the summary start .. the footer's summary_offset_start field
    assert footer is not None and footer.summary_crc == zlib.crc32(raw[footer.summary_start:-12])
    with path.open('rb') as f:
        reader = make_reader(f, validate_crcs=True)
        assert sum(1 for _ in reader.iter_messages()) == STEPS * 11
        assert reader.get_summary().statistics.message_count == STEPS * 11
    assert check_mcap(path).sound


@pytest.mark.parametrize('where', ['schema', 'summary'])
def test_damage_outside_the_chunks_is_named(bag, where):
    path = bag / 'b.mcap'
    data = bytearray(path.read_bytes())
    if where == 'schema':   # the first schema record follows the header: its name's bytes
        at = data.index(b'nav_msgs/msg/Odometry')
    else:
        (summary_start,) = struct.unpack_from('<Q', data, len(data) - 8 - 20)
        at = summary_start + 20
    data[at] ^= 0x20
    path.write_bytes(bytes(data))
    with pytest.raises(BagError) as exc:
        read_bag(bag)
    line = str(exc.value)
    assert '\n' not in line
    if where == 'schema':
        assert 'data section (bytes 0-' in line and 'fails its CRC' in line, line
    else:
        assert f'summary (bytes {summary_start}-{len(data)}) fails its CRC' in line, line
        # every chunk is sound: recover reads the whole run (found without the index)
        rec = read_bag(bag, recover=True)
        assert rec.meta['completeness']['complete'] and not rec.meta['bad_chunks']


def test_killed_writer_loses_at_most_its_open_chunk_and_keeps_the_parameters(tmp_path):
    path = tmp_path / 'killed'
    params = dict(SYNTH_PARAMS, mass=0.9)
    script = textwrap.dedent(f'''
        import os
        from quad_recording.testing import write_synthetic_bag
        w = write_synthetic_bag({str(path)!r}, steps=600, params={params!r}, close=False,
                                params_at_open=True)
        os._exit(0)  # like SIGKILL: no close, no atexit, no __del__
    ''')
    subprocess.run([sys.executable, '-c', script], check=True, timeout=120)
    with pytest.raises(BagError, match='truncated bag'):
        read_bag(path)
    rec = read_bag(path, recover=True)
    # steps 0-499 are in closed chunks; 500-599, the open chunk (100 steps), were in memory
    assert len(rec.data['odometry']) == 500
    assert rec.meta['parameters'] == dict(params, duration=5.99)
    assert rec.meta['run'] == SYNTH_RUN
    assert not any('no run parameters' in w for w in rec.meta['warnings'])


def test_bags_of_the_old_writer_without_crcs_still_read(tmp_path):
    """rosbags' own MCAP storage wrote every CRC as 0 ('not available' in the spec)."""
    from rclpy.serialization import serialize_message
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    from quad_common import topics
    from quad_recording.testing import expected_record, make_messages, stamp_ns

    path = tmp_path / 'old'
    store = get_typestore(Stores.ROS2_JAZZY)
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conns = {t.key: w.add_connection(topics.resolved(t), t.type, typestore=store)
                 for t in topics.ALL}
        for k in range(50):
            for key, msg in make_messages(k).items():
                w.write(conns[key], stamp_ns(k), serialize_message(msg))
    assert check_mcap(path / 'old.mcap').sound
    rec = read_bag(path)
    assert len(rec.data['odometry']) == 50
    assert rec.data['odometry'].tolist() == expected_record().data['odometry'].tolist()


def _chunk_ends(path: Path) -> list[int]:
    """The file offsets where each chunk, with its MessageIndex records, ends (the next one's
    start; the last: its own record's end)."""
    chunks = check_mcap(path).chunks
    starts = sorted(chunks)
    return starts[1:] + [chunks[starts[-1]][0]]


@pytest.mark.parametrize('room', ['summary fits', 'no room left'])
def test_a_file_size_limit_mid_chunk_keeps_the_whole_chunks(tmp_path, room):
    """A write the file system refuses (here RLIMIT_FSIZE, set from outside the writer: EFBIG,
    as a full disk gives ENOSPC) cuts the file back to its last whole chunk; ``close`` then
    writes the summary if it fits (a sound bag: ``sound``) or leaves the chunks without it
    (read with ``recover``); either way the chunks before are kept and the error is named."""
    ref = tmp_path / 'ref'
    write_synthetic_bag(ref, steps=600)
    ends = _chunk_ends(ref / 'ref.mcap')
    size = (ref / 'ref.mcap').stat().st_size
    summary = size - ends[-1]          # what the summary of the whole bag takes, at most
    assert ends[3] - ends[2] > 2 * summary + 4096, (ends, summary)
    limit = ends[2] + (2 * summary + 4096 if room == 'summary fits' else 16)
    path = tmp_path / 'limited'
    script = textwrap.dedent(f'''
        import json, resource, signal, sys
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, ({limit}, {limit}))
        from quad_recording.bag_writer import BagWriteError
        from quad_recording import testing
        try:
            testing.write_synthetic_bag({str(path)!r}, steps=600)
        except BagWriteError as err:
            print(json.dumps({{'error': str(err)}}))
            sys.exit(0)
        sys.exit(1)
    ''')
    res = subprocess.run([sys.executable, '-c', script], capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 0, res.stdout + res.stderr
    assert f'cannot write {path}/limited.mcap: File too large' in res.stdout, res.stdout
    mcap = path / 'limited.mcap'
    if room == 'summary fits':
        assert check_mcap(mcap).sound
        rec = read_bag(path)
    else:
        with pytest.raises(BagError, match='truncated bag'):
            read_bag(path)
        rec = read_bag(path, recover=True)
    assert len(rec.data['odometry']) == 300   # chunks 0-2 (steps 0-299) whole, none cut
