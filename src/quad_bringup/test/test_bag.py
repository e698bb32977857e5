"""Bags: BagWriter + read_bag round trip (exact), an independent MCAP decoder, and every way a
bag can be bad giving a one-line BagError (and exit code 2 from quad-analyze)."""
from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from conftest import (SYNTH_PARAMS, SYNTH_RUN, STEPS, assert_records_equal, expected_record,
                      step_values, write_synthetic_bag)

from quad_bringup import analyze
from quad_bringup.bag import BagError, BagWriter, read_bag, scan_mcap
from quad_common import topics


def _one_line(err: BagError) -> str:
    text = str(err)
    assert '\n' not in text and text.strip() == text and text
    return text


def _analyze_exit(path: Path, tmp_path: Path, capsys, *extra: str) -> str:
    code = analyze.main([str(path), '--out', str(tmp_path / 'out'), *extra])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and err[0].startswith('quad-analyze: error: '), err
    assert 'Traceback' not in err[0]
    return err[0]


# ---- round trip ------------------------------------------------------------------------------

@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_round_trip_is_exact(tmp_path, storage):
    path = tmp_path / 'bag'
    write_synthetic_bag(path, storage=storage)
    rec = read_bag(path)
    assert_records_equal(rec, expected_record(), steps=STEPS)
    for name in rec.data:
        assert len(rec.data[name]) == STEPS, name
    assert rec.meta['parameters'] == SYNTH_PARAMS
    assert rec.meta['run'] == SYNTH_RUN
    assert rec.meta['namespace'] == 'quad'
    assert rec.meta['storage'] == storage
    assert rec.meta['truncated'] is False and rec.meta['warnings'] == []
    assert rec.meta['message_counts']['/clock'] == STEPS
    assert (path / 'metadata.yaml').exists()


def test_namespace_is_detected_and_can_be_forced(tmp_path):
    path = tmp_path / 'bag'
    write_synthetic_bag(path, namespace='uav7', params=None, run=None)
    rec = read_bag(path)
    assert rec.meta['namespace'] == 'uav7'
    assert 'parameters' not in rec.meta and 'run' not in rec.meta
    assert_records_equal(rec, expected_record())
    with pytest.raises(BagError, match=r'required topic /quad/\w+ missing'):
        read_bag(path, namespace='quad')


def test_bare_mcap_file_is_readable_with_custom_data(tmp_path):
    path = tmp_path / 'bag'
    write_synthetic_bag(path)
    rec = read_bag(path / 'bag.mcap')
    assert_records_equal(rec, expected_record())
    assert rec.meta['parameters'] == SYNTH_PARAMS


def test_independent_mcap_decoder_reads_every_message(tmp_path):
    """The ``mcap`` + ``mcap_ros2`` libraries share no code with rosbags: the bag is standard
    MCAP with ROS 2 message definitions."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    path = tmp_path / 'bag'
    write_synthetic_bag(path)
    counts: dict[str, int] = {}
    with open(path / 'bag.mcap', 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == 'ros2'
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            assert schema.encoding == 'ros2msg' and schema.data
            k = message.log_time // 10_000_000
            if channel.topic == '/quad/odometry':
                assert decoded.pose.pose.position.x == step_values(k)['odometry'][0]
                assert decoded.header.stamp.nanosec == (k * 10_000_000) % 1_000_000_000
            elif channel.topic == '/quad/reference':
                assert list(decoded.data) == [k * 0.01, *step_values(k)['reference']]
                assert decoded.layout.dim[1].label == 'x'
            elif channel.topic == '/quad/control':
                assert decoded.wrench.force.z == step_values(k)['control'][2]
    assert counts == {topics.resolved(t): STEPS for t in topics.ALL}


def test_bag_writer_contract(tmp_path):
    path = tmp_path / 'w'
    w = BagWriter(path)
    conn = w.add_topic('/quad/odometry', 'nav_msgs/msg/Odometry')
    assert w.add_topic('/quad/odometry', 'nav_msgs/msg/Odometry') is conn
    with pytest.raises(BagError, match='already added'):
        w.add_topic('/quad/odometry', 'std_msgs/msg/Float64MultiArray')
    with pytest.raises(BagError, match='not added'):
        w.write('/quad/nope', 0, b'')
    w.set_custom_data('k', {'a': (1, 2)})
    w.close()
    w.close()  # idempotent
    assert w.closed
    with pytest.raises(BagError, match='closed'):
        w.write('/quad/odometry', 0, b'\x00\x01\x00\x00')
    with pytest.raises(BagError, match='exists'):
        BagWriter(path)
    with pytest.raises(BagError, match='unknown bag storage'):
        BagWriter(tmp_path / 'x', 'zip')
    with BagWriter(tmp_path / 'ctx', 'sqlite3') as w2:
        w2.add_topic('/clock', 'rosgraph_msgs/msg/Clock')
    assert w2.closed and (tmp_path / 'ctx' / 'metadata.yaml').exists()
    meta = (path / 'metadata.yaml').read_text()
    assert json.dumps({'a': [1, 2]}) in meta or '"a": [1, 2]' in meta


# ---- bad bags --------------------------------------------------------------------------------

def test_truncated_bag_is_refused_then_recovered(tmp_path, capsys):
    path = tmp_path / 'cut'
    write_synthetic_bag(path)
    mcap = path / 'cut.mcap'
    data = mcap.read_bytes()
    mcap.write_bytes(data[:len(data) // 2])
    with pytest.raises(BagError) as exc:
        read_bag(path)
    text = _one_line(exc.value)
    assert text.startswith('truncated bag (writer did not close it): cut.mcap')
    assert 'recoverable' in text
    line = _analyze_exit(path, tmp_path, capsys)
    assert 'truncated bag' in line

    rec = read_bag(path, recover=True)
    assert rec.meta['truncated'] is True
    assert any('truncated bag' in w for w in rec.meta['warnings'])
    n = min(len(rec.data[t]) for t in rec.data)
    assert 5 < n < STEPS
    assert_records_equal(rec, expected_record())  # every recovered row is exact
    assert rec.meta['parameters'] == SYNTH_PARAMS  # metadata.yaml survived here

    code = analyze.main([str(path), '--out', str(tmp_path / 'rec'), '--recover',
                         '--no-figures'])
    assert code == 0
    assert json.loads((tmp_path / 'rec' / 'metrics.json').read_text())['truncated'] is True


def test_killed_writer_leaves_a_recoverable_bag(tmp_path):
    """A writer process that dies without closing: no footer, no metadata.yaml."""
    path = tmp_path / 'killed'
    script = textwrap.dedent(f'''
        import os, sys
        sys.path.insert(0, {str(Path(__file__).parent)!r})
        from conftest import write_synthetic_bag
        w = write_synthetic_bag({str(path)!r}, steps=600, close=False)
        os._exit(0)  # like SIGKILL: no close, no atexit, no __del__
    ''')
    subprocess.run([sys.executable, '-c', script], check=True, timeout=120)
    assert not (path / 'metadata.yaml').exists()
    with pytest.raises(BagError) as exc:
        read_bag(path)
    assert _one_line(exc.value).startswith('truncated bag (writer did not close it)')
    rec = read_bag(path, recover=True)
    n = len(rec.data['odometry'])
    assert 0 < n < 600  # the chunks flushed before the kill
    assert_records_equal(rec, expected_record(600), steps=None)
    assert 'parameters' not in rec.meta


def test_scan_of_a_complete_file_finds_everything(tmp_path):
    write_synthetic_bag(tmp_path / 'b')
    scan = scan_mcap(tmp_path / 'b' / 'b.mcap')
    assert scan.complete and not scan.stop_reason
    assert len(scan.messages) == STEPS * len(topics.ALL)
    assert 'rosbag2' in scan.metadata


def test_empty_bag(tmp_path, capsys):
    path = tmp_path / 'empty'
    w = BagWriter(path)
    for t in topics.ALL:
        w.add_topic(topics.resolved(t), t.type)
    w.close()
    with pytest.raises(BagError) as exc:
        read_bag(path)
    assert _one_line(exc.value).startswith('empty bag')
    assert 'empty bag' in _analyze_exit(path, tmp_path, capsys)


def test_zero_byte_mcap_is_an_empty_bag(tmp_path, capsys):
    path = tmp_path / 'zero'
    path.mkdir()
    (path / 'zero.mcap').write_bytes(b'')
    with pytest.raises(BagError, match='^empty bag'):
        read_bag(path)
    _analyze_exit(path, tmp_path, capsys)


def test_missing_topic(tmp_path, capsys):
    path = tmp_path / 'nocontrol'
    write_synthetic_bag(path, skip=('control',))
    with pytest.raises(BagError) as exc:
        read_bag(path)
    text = _one_line(exc.value)
    assert text == 'required topic /quad/control missing (bag from another robot?)'
    assert 'bag from another robot?' in _analyze_exit(path, tmp_path, capsys)


def test_bag_of_another_robot(tmp_path, capsys):
    path = tmp_path / 'other'
    w = BagWriter(path)
    w.add_topic('/turtle1/cmd_vel', 'geometry_msgs/msg/Twist')
    from geometry_msgs.msg import Twist
    from rclpy.serialization import serialize_message
    w.write('/turtle1/cmd_vel', 1, serialize_message(Twist()))
    w.close()
    with pytest.raises(BagError, match=r'bag from another robot\?.*/turtle1/cmd_vel'):
        read_bag(path)
    _analyze_exit(path, tmp_path, capsys)


def test_nonexistent_path(tmp_path, capsys):
    with pytest.raises(BagError) as exc:
        read_bag(tmp_path / 'nope')
    assert _one_line(exc.value).startswith('no such bag: ')
    _analyze_exit(tmp_path / 'nope', tmp_path, capsys)


@pytest.mark.parametrize('kind', ['text_file', 'empty_dir', 'garbage_mcap', 'garbage_db3'])
def test_not_a_bag(tmp_path, capsys, kind):
    if kind == 'text_file':
        path = tmp_path / 'notes.txt'
        path.write_text('hello')
    else:
        path = tmp_path / kind
        path.mkdir()
        if kind == 'garbage_mcap':
            (path / 'x.mcap').write_bytes(b'not an mcap file at all' * 10)
        elif kind == 'garbage_db3':
            (path / 'metadata.yaml').write_text('rosbag2_bagfile_information: {version: 9}\n')
            (path / 'x.db3').write_bytes(b'garbage' * 100)
    with pytest.raises(BagError) as exc:
        read_bag(path)
    _one_line(exc.value)
    _analyze_exit(path, tmp_path, capsys)


def test_wrong_array_layout_is_rejected(tmp_path):
    path = tmp_path / 'labels'
    bad = ['t', 'x', 'y', 'z', 'vx', 'vy', 'vz', 'ax', 'ay', 'az', 'psi', 'yaw_rate']
    write_synthetic_bag(path, labels={'reference': bad})
    with pytest.raises(BagError) as exc:
        read_bag(path)
    assert 'reference' in _one_line(exc.value) and 'layout' in str(exc.value)


def test_invalid_custom_json_is_a_warning(tmp_path):
    path = tmp_path / 'badjson'
    w = write_synthetic_bag(path, params=None, run=None, close=False)
    w.set_custom_data('quad_eso_mpc.parameters', '{not json')
    w.close()
    rec = read_bag(path)
    assert 'parameters' not in rec.meta
    assert any('not valid JSON' in x for x in rec.meta['warnings'])


def test_unsorted_stamps_are_sorted(tmp_path):
    from rclpy.serialization import serialize_message
    from conftest import make_messages, stamp_ns
    path = tmp_path / 'unsorted'
    w = BagWriter(path)
    for t in topics.ALL:
        w.add_topic(topics.resolved(t), t.type)
    for k in (3, 1, 2, 0):  # the bag time is one fixed value: order comes from the stamps
        for name, msg in make_messages(k).items():
            top = topics.CLOCK if name == 'clock' else next(
                x for x in topics.STEP_TOPICS if x.name == name)
            w.write(topics.resolved(top), stamp_ns(0), serialize_message(msg))
    w.close()
    rec = read_bag(path)
    np.testing.assert_array_equal(rec.stamps['reference'], [0.0, 0.01, 0.02, 0.03])
    assert_records_equal(rec, expected_record(4))
