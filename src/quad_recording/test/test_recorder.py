"""The recorder node: step times read from raw CDR, every message recorded in one process and
as a separate process, clean close on SIGINT / SIGTERM / stop_after, parameter errors."""
from __future__ import annotations

import itertools
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.ros

rclpy = pytest.importorskip('rclpy')

from rclpy.context import Context  # noqa: E402
from rclpy.duration import Duration  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.signals import SignalHandlerOptions  # noqa: E402

from quad_common import topics  # noqa: E402
from quad_recording.bag_reader import read_bag  # noqa: E402
from quad_recording.bag_writer import PARAMETERS_KEY, RECORDER_KEY, RUN_KEY  # noqa: E402
from quad_recording.recorder_node import RecorderNode  # noqa: E402
from quad_recording.testing import (  # noqa: E402
    SYNTH_PARAMS,
    assert_records_equal,
    expected_record,
    make_messages,
)
from quad_ros.lockstep import message_class  # noqa: E402
from quad_ros.node_main import make_executor, spin_until  # noqa: E402
from quad_ros.qos import publisher_qos  # noqa: E402
from quad_ros.ros_params import InvalidParametersExit  # noqa: E402

#: ROS domains QUAD_TEST_DOMAIN_BASE + 25 .. + 34 (see the root conftest.py); each test's
#: graph is gone before the next starts, so cycling through the range is safe.
_BASE = int(os.environ.get('QUAD_TEST_DOMAIN_BASE', '10')) + 25
_DOMAINS = itertools.count()


def _domain() -> int:
    return _BASE + next(_DOMAINS) % 10


def _graph_counts(counts: dict[str, int]) -> dict[str, int]:
    """Message counts without /parameter_events (every node's, recorded too)."""
    return {k: v for k, v in counts.items() if k != '/parameter_events'}


def _bag_counts(path: Path) -> tuple[dict[str, int], dict[str, list[int]], dict]:
    import yaml
    from rosbags.highlevel import AnyReader
    counts: dict[str, int] = {}
    times: dict[str, list[int]] = {}
    with AnyReader([path]) as reader:
        for conn, t_ns, _raw in reader.messages():
            counts[conn.topic] = counts.get(conn.topic, 0) + 1
            times.setdefault(conn.topic, []).append(t_ns)
    info = yaml.safe_load((path / "metadata.yaml").read_text())
    return counts, times, info['rosbag2_bagfile_information'].get('custom_data') or {}


# ---- in one process --------------------------------------------------------------------------

@pytest.fixture
def ros_context():
    ctx = Context()
    rclpy.init(context=ctx, domain_id=_domain(), signal_handler_options=SignalHandlerOptions.NO)
    yield ctx
    rclpy.try_shutdown(context=ctx)


def _publishers(node: Node, names):
    pubs = {}
    for name in names:
        topic = topics.CLOCK if name == 'clock' else topics.BY_KEY[name]
        pubs[name] = node.create_publisher(message_class(topic.type), topic.name, publisher_qos())
    return pubs


def test_in_process_records_every_message_exactly(ros_context, tmp_path):
    """Every topic of the graph, 200 steps published as fast as possible: the bag read back
    with read_bag equals the synthetic record exactly (stamps taken from the raw bytes)."""
    ctx = ros_context
    bag = tmp_path / 'bag'
    rec = RecorderNode(context=ctx, namespace='quad', parameter_overrides=[
        Parameter('bag_path', value=str(bag)),
        Parameter('metadata_json', value=json.dumps(SYNTH_PARAMS)),
        Parameter('stop_after', value=1.99)])
    pub = Node('publisher', namespace='quad', context=ctx)
    names = [t.key for t in topics.STEP_TOPICS] + ['clock']
    pubs = _publishers(pub, names)
    ex = make_executor(context=ctx)
    ex.add_node(rec)
    ex.add_node(pub)
    try:
        assert spin_until(ex, lambda: all(p.get_subscription_count() for p in pubs.values()),
                           15.0), 'discovery'
        steps = 200
        for k in range(steps):
            for name, msg in make_messages(k).items():
                pubs[name].publish(msg)
        assert spin_until(ex, lambda: rec.finished, 30.0), rec.counts
        assert spin_until(ex, lambda: min(_graph_counts(rec.counts).values()) >= steps, 10.0), \
            rec.counts
        ok = rec.set_parameters([Parameter('run_json', value='{"wall_time": 1.5}')])
        assert ok[0].successful
        bad = rec.set_parameters([Parameter('run_json', value=3)])
        assert not bad[0].successful
        assert not rec.set_parameters([Parameter('storage', value='sqlite3')])[0].successful
    finally:
        rec.destroy_node()
        pub.destroy_node()
    assert rec.closed
    counts, _, custom = _bag_counts(bag)
    # every topic, and /tf: one transform per ground-truth message (quad_recording.tf_frames)
    assert _graph_counts(counts) == {**{topics.resolved(t): steps for t in topics.ALL},
                                     '/tf': steps}
    assert json.loads(custom[PARAMETERS_KEY]) == SYNTH_PARAMS
    assert json.loads(custom[RUN_KEY]) == {'wall_time': 1.5}
    info = json.loads(custom[RECORDER_KEY])
    assert _graph_counts(info['message_counts']) == _graph_counts(counts)
    assert info['unstamped_messages'] == {}
    record = read_bag(bag)
    assert_records_equal(record, expected_record(steps), steps=steps)
    assert record.meta['run'] == {'wall_time': 1.5}


def _assert_receive_times(times: dict, name: str, n: int, step_ns: int = 10_000_000) -> None:
    """Bag times are receive times on the simulated clock (``ros2 bag record
    --use-sim-time``): /clock is logged at its own time; every other message at the newest
    /clock step the recorder had then, so its times are steps of the run, in order, between
    0 and the last clock; which step depends on the arrival order across topics."""
    assert times['/clock'] == [k * step_ns for k in range(n)]
    got = times[name]
    assert len(got) == n and got == sorted(got), got[:20]
    assert all(t % step_ns == 0 and 0 <= t <= (n - 1) * step_ns for t in got), got[:20]


def test_selected_topics_only(ros_context, tmp_path):
    ctx = ros_context
    bag = tmp_path / 'bag'
    rec = RecorderNode(context=ctx, namespace='uav', parameter_overrides=[
        Parameter('bag_path', value=str(bag)), Parameter('storage', value='sqlite3'),
        Parameter('topics', value='odometry, /uav/control,/clock')])
    pub = Node('publisher', namespace='uav', context=ctx)
    pubs = _publishers(pub, ['odometry', 'control', 'clock', 'reference'])
    ex = make_executor(context=ctx)
    ex.add_node(rec)
    ex.add_node(pub)
    try:
        assert spin_until(ex, lambda: all(pubs[n].get_subscription_count()
                                           for n in ('odometry', 'control', 'clock')), 15.0)
        assert pubs['reference'].get_subscription_count() == 0
        for k in range(200):
            for name, msg in make_messages(k).items():
                if name in pubs:
                    pubs[name].publish(msg)
        assert spin_until(ex, lambda: min(_graph_counts(rec.counts).values()) >= 200, 20.0), \
            rec.counts
        assert not rec.finished  # stop_after = 0: never
    finally:
        rec.destroy_node()
        pub.destroy_node()
    counts, times, _ = _bag_counts(bag)
    assert _graph_counts(counts) == {'/uav/odometry': 200, '/uav/control': 200, '/clock': 200}
    _assert_receive_times(times, '/uav/odometry', 200)


def test_late_recorder_gets_the_history(ros_context, tmp_path):
    """Messages published before the recorder exists (the plant's step 0 when the recorder
    process is slower to start) come from the transient-local publishers' history."""
    ctx = ros_context
    pub = Node('publisher', namespace='quad', context=ctx)
    pubs = _publishers(pub, ['odometry', 'clock'])
    for k in range(50):
        for name, msg in make_messages(k).items():
            if name in pubs:
                pubs[name].publish(msg)
    rec = RecorderNode(context=ctx, namespace='quad', parameter_overrides=[
        Parameter('bag_path', value=str(tmp_path / 'bag')),
        Parameter('topics', value='odometry,/clock'), Parameter('stop_after', value=0.49)])
    ex = make_executor(context=ctx)
    ex.add_node(rec)
    ex.add_node(pub)
    try:
        assert spin_until(ex, lambda: rec.finished, 20.0), rec.counts
    finally:
        rec.destroy_node()
        pub.destroy_node()
    counts, times, _ = _bag_counts(tmp_path / 'bag')
    assert _graph_counts(counts) == {'/quad/odometry': 50, '/clock': 50}
    assert times['/clock'][0] == 0


@pytest.mark.parametrize('override, needle', [
    (('storage', 'zip'), "invalid parameter 'storage' = 'zip'"),
    (('stop_after', -1.0), "invalid parameter 'stop_after' = -1.0"),
    (('metadata_json', '{broken'), "invalid parameter 'metadata_json'"),
    (('topics', 'odometry,nonsense'), "'nonsense' is not a topic of the graph"),
])
def test_invalid_parameters_exit_2(ros_context, tmp_path, override, needle):
    with pytest.raises(InvalidParametersExit) as exc:
        RecorderNode(context=ros_context, parameter_overrides=[
            Parameter('bag_path', value=str(tmp_path / 'b')),
            Parameter(override[0], value=override[1])])
    assert exc.value.code == 2 and needle in str(exc.value)


def test_int_for_float_parameter_is_converted(ros_context, tmp_path):
    rec = RecorderNode(context=ros_context, parameter_overrides=[
        Parameter('bag_path', value=str(tmp_path / 'b')), Parameter('stop_after', value=3)])
    try:
        assert rec.params['stop_after'] == 3.0 and isinstance(rec.params['stop_after'], float)
        p = rec.get_parameter('stop_after')
        assert p.type_ == Parameter.Type.DOUBLE and p.value == 3.0
        d = rec.describe_parameter('stop_after')
        # stop_after is settable at run time (the launcher moves it to a diverged run's end)
        assert not d.read_only and d.floating_point_range[0].from_value == 0.0
        assert 'simulated time' in d.description
        assert rec.describe_parameter('bag_path').read_only
    finally:
        rec.destroy_node()


def test_existing_bag_path_exits_2(ros_context, tmp_path):
    (tmp_path / 'b').mkdir()
    with pytest.raises(InvalidParametersExit, match='exists'):
        RecorderNode(context=ros_context, parameter_overrides=[
            Parameter('bag_path', value=str(tmp_path / 'b'))])


# ---- as a process ----------------------------------------------------------------------------

def _start_recorder(bag: Path, domain: int, *params: str) -> subprocess.Popen:
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONUNBUFFERED='1')
    cmd = [sys.executable, '-m', 'quad_recording.recorder_node', '--ros-args',
           '-r', '__ns:=/quad', '-p', f'bag_path:={bag}', *params]
    return subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            stdin=subprocess.DEVNULL, start_new_session=True)


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(5)


def _publish_to_process(domain: int, n: int, names=('odometry', 'rotor_speeds', 'clock'),
                        timeout: float = 30.0) -> None:
    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain, signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = Node('publisher', namespace='quad', context=ctx)
        pubs = _publishers(node, names)
        ex = make_executor(context=ctx)
        ex.add_node(node)
        assert spin_until(ex, lambda: all(p.get_subscription_count() for p in pubs.values()),
                           timeout), 'recorder never subscribed'
        for k in range(n):
            for name, msg in make_messages(k).items():
                if name in pubs:
                    pubs[name].publish(msg)
        for p in pubs.values():
            assert p.wait_for_all_acked(Duration(seconds=10))
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=ctx)


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_process_closes_the_bag_on_signal(tmp_path, sig):
    domain, bag, n = _domain(), tmp_path / 'bag', 300
    proc = _start_recorder(bag, domain, '-p', 'topics:=odometry,rotor_speeds,/clock',
                           '-p', f"run_json:='{json.dumps({'scenario': 'signal'})}'")
    try:
        _publish_to_process(domain, n)
        time.sleep(0.2)
        proc.send_signal(sig)
        out, _ = proc.communicate(timeout=20)
    finally:
        _stop(proc)
    assert proc.returncode == 0, out.decode(errors='replace')
    counts, times, custom = _bag_counts(bag)
    assert _graph_counts(counts) == {'/quad/odometry': n, '/quad/rotor_speeds': n, '/clock': n}
    _assert_receive_times(times, '/quad/rotor_speeds', n)
    assert json.loads(custom[RUN_KEY]) == {'scenario': 'signal'}
    assert b'closed' in out


def test_process_finishes_at_stop_after(tmp_path):
    domain, bag, n = _domain(), tmp_path / 'bag', 120
    proc = _start_recorder(bag, domain, '-p', 'topics:=odometry,rotor_speeds,/clock',
                           '-p', f'stop_after:={(n - 1) * 0.01}')
    try:
        _publish_to_process(domain, n)
        out, _ = proc.communicate(timeout=20)  # exits on its own
    finally:
        _stop(proc)
    assert proc.returncode == 0, out.decode(errors='replace')
    counts, _, _ = _bag_counts(bag)
    assert _graph_counts(counts) == {'/quad/odometry': n, '/quad/rotor_speeds': n, '/clock': n}


def test_process_rejects_bad_parameters(tmp_path):
    proc = _start_recorder(tmp_path / 'bag', _domain(), '-p', 'storage:=zip')
    try:
        out, _ = proc.communicate(timeout=30)
    finally:
        _stop(proc)
    text = out.decode(errors='replace')
    assert proc.returncode == 2, text
    assert "invalid parameter 'storage' = 'zip'" in text and 'Traceback' not in text
    assert not (tmp_path / 'bag').exists()


def test_a_recorder_alone_gives_up_after_its_startup_timeout(tmp_path):
    """``ros2 run quad_recording recorder`` on a domain without a graph, startup_timeout 2 s:
    it does not wait for ever; it exits 1 within seconds with one line naming the topics
    that have no publisher, and the (empty) bag is closed and readable as a folder."""
    bag = tmp_path / 'bag'
    start = time.monotonic()
    proc = _start_recorder(bag, _domain(), '-p', 'startup_timeout:=2.0')
    try:
        out, _ = proc.communicate(timeout=60)
    finally:
        _stop(proc)
    took = time.monotonic() - start
    text = out.decode(errors='replace')
    assert proc.returncode == 1, text
    lines = [ln for ln in text.splitlines() if ln.startswith('recorder: ')]
    assert len(lines) == 1 and 'not started within startup_timeout = 2 s' in lines[0], text
    assert '/quad/control' in lines[0], lines[0]
    assert took < 30, took
    assert (bag / 'metadata.yaml').exists()
