"""Bags: BagWriter + read_bag round trip (exact), an independent MCAP decoder, every way a bag
can be bad giving a one-line BagError, and the run's own step sequence: messages that are not
part of the run are skipped and counted, an incomplete run is named."""
from __future__ import annotations

import functools
import json
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from quad_common import topics
from quad_recording.bag_reader import BagError, IncompleteRun, check_complete, read_bag
from quad_recording.bag_writer import BagWriter
from quad_recording.mcap_salvage import scan_mcap
from quad_recording.testing import (
    STEPS,
    SYNTH_PARAMS,
    SYNTH_RUN,
    assert_records_equal,
    expected_record,
    make_messages,
    stamp_ns,
    step_values,
    write_synthetic_bag,
)


def _one_line(err: BagError) -> str:
    text = str(err)
    assert '\n' not in text and text.strip() == text and text
    return text


# ---- round trip ------------------------------------------------------------------------------

@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_round_trip_is_exact(tmp_path, storage):
    path = tmp_path / 'bag'
    write_synthetic_bag(path, storage=storage)
    rec = read_bag(path)
    assert_records_equal(rec, expected_record(), steps=STEPS)
    for name in rec.data:
        assert len(rec.data[name]) == STEPS, name
    assert rec.meta['parameters'] == {'duration': 0.49, **SYNTH_PARAMS}
    assert rec.meta['run'] == SYNTH_RUN
    assert rec.meta['completeness']['complete'] is True
    check_complete(rec)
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
    assert rec.meta['parameters']['time_step'] == SYNTH_PARAMS['time_step']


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
                (dim,) = decoded.layout.dim      # 1-D: one dimension naming the fields
                assert dim.label.split(',')[:2] == ['t', 'x']
                assert dim.size == dim.stride == len(decoded.data)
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

def test_truncated_bag_is_refused_then_recovered(tmp_path):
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

    rec = read_bag(path, recover=True)
    assert rec.meta['truncated'] is True
    assert any('truncated bag' in w for w in rec.meta['warnings'])
    n = min(len(rec.data[t]) for t in rec.data)
    assert 5 < n < STEPS
    assert_records_equal(rec, expected_record())  # every recovered row is exact
    assert rec.meta['parameters']['seed'] == SYNTH_PARAMS['seed']  # metadata.yaml survived
    # the cut run is named as incomplete: the steps after the cut are missing
    with pytest.raises(IncompleteRun, match=r'missing steps \d+-49'):
        check_complete(rec)


def test_killed_writer_leaves_a_recoverable_bag(tmp_path):
    """A writer process that dies without closing: no footer, no metadata.yaml."""
    path = tmp_path / 'killed'
    script = textwrap.dedent(f'''
        import os, sys
        from quad_recording.testing import write_synthetic_bag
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
    assert 'parameters' not in rec.meta  # custom data is written at close only
    assert any('no run parameters' in w for w in rec.meta['warnings'])


def test_scan_of_a_complete_file_finds_everything(tmp_path):
    write_synthetic_bag(tmp_path / 'b')
    scan = scan_mcap(tmp_path / 'b' / 'b.mcap')
    assert scan.complete and not scan.stop_reason
    assert len(scan.messages) == STEPS * len(topics.ALL)
    assert 'rosbag2' in scan.metadata


def test_empty_bag(tmp_path):
    path = tmp_path / 'empty'
    w = BagWriter(path)
    for t in topics.ALL:
        w.add_topic(topics.resolved(t), t.type)
    w.close()
    with pytest.raises(BagError) as exc:
        read_bag(path)
    assert _one_line(exc.value).startswith('empty bag')


def test_zero_byte_mcap_is_an_empty_bag(tmp_path):
    path = tmp_path / 'zero'
    path.mkdir()
    (path / 'zero.mcap').write_bytes(b'')
    with pytest.raises(BagError, match='^empty bag'):
        read_bag(path)


def test_missing_topic(tmp_path):
    path = tmp_path / 'nocontrol'
    write_synthetic_bag(path, skip=('control',))
    with pytest.raises(BagError) as exc:
        read_bag(path)
    text = _one_line(exc.value)
    assert text == 'required topic /quad/control missing (bag from another robot?)'


def test_bag_of_another_robot(tmp_path):
    path = tmp_path / 'other'
    w = BagWriter(path)
    w.add_topic('/turtle1/cmd_vel', 'geometry_msgs/msg/Twist')
    from geometry_msgs.msg import Twist
    from rclpy.serialization import serialize_message
    w.write('/turtle1/cmd_vel', 1, serialize_message(Twist()))
    w.close()
    with pytest.raises(BagError, match=r'bag from another robot\?.*/turtle1/cmd_vel'):
        read_bag(path)


def test_nonexistent_path(tmp_path):
    with pytest.raises(BagError) as exc:
        read_bag(tmp_path / 'nope')
    assert _one_line(exc.value).startswith('no such bag: ')


@pytest.mark.parametrize('kind', ['text_file', 'empty_dir', 'garbage_mcap', 'garbage_db3'])
def test_not_a_bag(tmp_path, kind):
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


def test_wrong_array_layout_is_skipped_and_named(tmp_path):
    """Messages the nodes would reject are not part of the run: skipped, counted, named."""
    path = tmp_path / 'labels'
    bad = ['t', 'x', 'y', 'z', 'vx', 'vy', 'vz', 'ax', 'ay', 'az', 'psi', 'yaw_rate']
    write_synthetic_bag(path, labels={'reference': bad})
    rec = read_bag(path)
    assert len(rec.data['reference']) == 0 and len(rec.data['odometry']) == STEPS
    report = rec.meta['completeness']
    assert report['skipped']['/quad/reference'] == {'malformed': STEPS}
    with pytest.raises(IncompleteRun) as exc:
        check_complete(rec)
    assert _one_line(exc.value).endswith('/quad/reference: missing steps 0-49')


def test_invalid_custom_json_is_a_warning(tmp_path):
    path = tmp_path / 'badjson'
    w = write_synthetic_bag(path, params=None, run=None, close=False)
    w.set_custom_data('quad_eso_mpc.parameters', '{not json')
    w.close()
    rec = read_bag(path)
    assert 'parameters' not in rec.meta
    assert any('not valid JSON' in x for x in rec.meta['warnings'])


@functools.lru_cache(maxsize=None)
def _serialized(k: int, name: str) -> bytes:
    """The synthetic message ``name`` of step ``k``, serialized once: rclpy leaves CDR padding
    bytes unset, so two serializations of one message may differ there, and a copy in a test
    must be the same bytes, as a publisher's own repeat is."""
    from rclpy.serialization import serialize_message
    return serialize_message(make_messages(k)[name])


def _bag_in_order(path, order, extra=()):
    """A bag with the synthetic steps written in ``order`` (then ``extra`` raw messages)."""
    w = BagWriter(path)
    for t in topics.ALL:
        w.add_topic(topics.resolved(t), t.type)
    for k in order:
        for name in make_messages(k):
            top = topics.CLOCK if name == 'clock' else topics.BY_KEY[name]
            w.write(topics.resolved(top), stamp_ns(k), _serialized(k, name))
    for name, t_ns, raw in extra:
        w.write(name, t_ns, raw)
    w.set_custom_data('quad_eso_mpc.parameters', json.dumps(
        {**SYNTH_PARAMS, 'duration': (STEPS - 1) * 0.01}))
    w.close()
    return path


def test_stale_duplicate_and_late_copies_are_not_part_of_the_run(tmp_path):
    """In write order: a copy of the step just written is a duplicate, a copy of an older step
    is stale, a step after the run's last is out of range; none changes the record."""
    from rclpy.serialization import serialize_message
    odo = topics.resolved(topics.ODOMETRY)
    m0 = _serialized(0, 'odometry')
    m49 = _serialized(STEPS - 1, 'odometry')
    far = make_messages(0)['odometry']
    far.header.stamp.sec = 10_000
    extra = [(odo, 0, m0), (odo, 1, m0), (odo, 2, m49), (odo, 3, serialize_message(far)),
             (odo, 4, b'\x00\x01\x00\x00garbage')]
    rec = read_bag(_bag_in_order(tmp_path / 'b', range(STEPS), extra))
    assert_records_equal(rec, expected_record())
    check_complete(rec)
    assert rec.meta['completeness']['skipped'][odo] == {
        'stale': 2, 'duplicate': 1, 'out_of_range': 1, 'malformed': 1}
    assert any(odo in w and 'not part of the run' in w for w in rec.meta['warnings'])


def test_a_different_message_for_the_step_just_written_is_a_conflict(tmp_path):
    from rclpy.serialization import serialize_message
    other = make_messages(STEPS - 1)['odometry']
    other.pose.pose.position.x += 1.0
    odo = topics.resolved(topics.ODOMETRY)
    rec = read_bag(_bag_in_order(tmp_path / 'b', range(STEPS),
                                 [(odo, 0, serialize_message(other))]))
    with pytest.raises(IncompleteRun, match=r'/quad/odometry: two different messages for steps '
                       r'49 \(a second publisher\?\)'):
        check_complete(rec)


def test_a_gap_is_named_with_its_step_range(tmp_path):
    order = [k for k in range(STEPS) if not 11 <= k <= 15]
    rec = read_bag(_bag_in_order(tmp_path / 'b', order))
    assert len(rec.data['odometry']) == STEPS - 5
    with pytest.raises(IncompleteRun) as exc:
        check_complete(rec)
    text = _one_line(exc.value)
    for t in topics.STEP_TOPICS:
        assert f'{topics.resolved(t)}: missing steps 11-15' in text


def test_messages_held_ahead_join_the_sequence_in_step_order(tmp_path):
    """Steps written 3, 1, 2, 0: 3, 1 and 2 are held (ahead of the sequence), 0 is taken, and
    since no other copy of 1-3 came, the held ones follow it in step order."""
    rec = read_bag(_bag_in_order(tmp_path / 'b', (3, 1, 2, 0)), last_step=3)
    np.testing.assert_array_equal(rec.stamps['reference'], [0.0, 0.01, 0.02, 0.03])
    assert_records_equal(rec, expected_record(4))
    check_complete(rec)


def test_a_copy_sent_ahead_is_superseded_by_the_runs_own(tmp_path):
    """A foreign copy of step 10 written before step 9: the run's own step 10, written later,
    is the one kept."""
    from rclpy.serialization import serialize_message
    early = make_messages(10)['odometry']
    early.pose.pose.position.z += 5.0
    odo = topics.resolved(topics.ODOMETRY)
    path = tmp_path / 'b'
    w = BagWriter(path)
    for t in topics.ALL:
        w.add_topic(topics.resolved(t), t.type)
    for k in range(STEPS):
        if k == 9:
            w.write(odo, stamp_ns(10), serialize_message(early))
        for name, msg in make_messages(k).items():
            top = topics.CLOCK if name == 'clock' else topics.BY_KEY[name]
            w.write(topics.resolved(top), stamp_ns(k), serialize_message(msg))
    w.set_custom_data('quad_eso_mpc.parameters', json.dumps(
        {**SYNTH_PARAMS, 'duration': (STEPS - 1) * 0.01}))
    w.close()
    rec = read_bag(path)
    assert_records_equal(rec, expected_record())
    check_complete(rec)
    assert rec.meta['completeness']['skipped'][odo] == {'superseded': 1}


# ---- the recorder's topic names (issue 22 item 7) ---------------------------------------------

#: A recorder started with ``-r odometry:=est_odom -r reference:=/elsewhere/ref``.
REMAPPED = {'odometry': '/quad/est_odom', 'reference': '/elsewhere/ref'}


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_the_names_the_recorder_stored_are_read(tmp_path, storage):
    path = tmp_path / 'bag'
    write_synthetic_bag(path, storage=storage, names=REMAPPED, store_names=True)
    rec = read_bag(path)
    assert_records_equal(rec, expected_record(), steps=STEPS)
    check_complete(rec)
    assert rec.meta['warnings'] == [] and rec.meta['namespace'] == 'quad'
    assert rec.meta['topics']['odometry'] == '/quad/est_odom'
    assert rec.meta['topics']['reference'] == '/elsewhere/ref'
    assert rec.meta['topics']['control'] == '/quad/control'
    # without the stored names nothing says where the odometry went: refused, as before
    write_synthetic_bag(tmp_path / 'unnamed', storage=storage, names=REMAPPED)
    with pytest.raises(BagError, match="required topic 'odometry'"):
        read_bag(tmp_path / 'unnamed')


def test_a_bag_without_names_falls_back_to_type_and_name_suffix(tmp_path):
    path = tmp_path / 'bag'
    write_synthetic_bag(path, names={'reference': '/elsewhere/reference'})
    rec = read_bag(path)
    assert_records_equal(rec, expected_record(), steps=STEPS)
    assert rec.meta['warnings'] == ['/quad/reference missing: /elsewhere/reference (the one '
                                    'std_msgs/msg/Float64MultiArray named .../reference) read '
                                    'in its place']
    # two candidates: no guess
    path = tmp_path / 'two'
    w = write_synthetic_bag(path, names={'reference': '/a/reference'}, close=False)
    w.add_topic('/b/reference', topics.REFERENCE.type)
    w.close()
    with pytest.raises(BagError, match='^required topic /quad/reference missing'):
        read_bag(path)
    # an explicit namespace is not second-guessed
    with pytest.raises(BagError, match='^required topic /quad/reference missing'):
        read_bag(tmp_path / 'bag', namespace='quad')


# ---- optional topics without any message (issue 22 item 1) -----------------------------------

@pytest.mark.parametrize('how', ['no channel', 'no message'])
def test_an_optional_topic_without_messages_is_absent_not_a_gap(tmp_path, how):
    path = tmp_path / 'bag'
    if how == 'no channel':
        write_synthetic_bag(path, skip=('attitude_observer',))
    else:
        write_synthetic_bag(path, omit={'attitude_observer': range(STEPS)})
    rec = read_bag(path)
    check_complete(rec)
    assert rec.meta['absent_topics'] == ['/quad/attitude_observer']
    assert rec.meta['completeness']['complete'] is True
    assert rec.data['attitude_observer'].shape == (0, 9)
    assert len(rec.data['position_observer']) == STEPS
    assert not np.isnan(rec.data['position_observer']).any()


def test_a_published_optional_topic_with_a_gap_and_a_silent_required_one_stay_incomplete(
        tmp_path):
    path = tmp_path / 'gap'
    write_synthetic_bag(path, omit={'attitude_observer': range(10, 20)})
    rec = read_bag(path)
    assert rec.meta['absent_topics'] == []
    with pytest.raises(IncompleteRun) as exc:
        check_complete(rec)
    assert _one_line(exc.value).endswith('/quad/attitude_observer: missing steps 10-19')
    path = tmp_path / 'silent'
    write_synthetic_bag(path, omit={'control': range(STEPS)})
    rec = read_bag(path)
    assert rec.meta['absent_topics'] == []
    with pytest.raises(IncompleteRun) as exc:
        check_complete(rec)
    assert _one_line(exc.value).endswith('/quad/control: missing steps 0-49')
    # a required topic without a channel is refused as before
    write_synthetic_bag(tmp_path / 'nochannel', skip=('wind_wrench',))
    with pytest.raises(BagError, match='^required topic /quad/wind_wrench missing'):
        read_bag(tmp_path / 'nochannel')
