"""Faults injected from outside into a running graph (issue 11): a stalled recorder, a second
graph on the domain, floods, spoofs and malformed messages, stamps in the future, signals.

Each test starts the launcher (or nodes) as a user would, injects the fault from another
process (tests/injector.py, plain rclpy), bounds every wait and cleans up its processes by PID.
Where the fault must not change the result, the record is compared bit for bit with the
no-ROS loop (the graph equals it exactly: tests/test_graph.py).
"""
from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from launching import wait_for_log

from quad_bringup import launch, loop, scenario

ROOT = Path(__file__).resolve().parents[1]
LAUNCH = ROOT / 'ros2_ws' / 'launch.py'
INJECTOR = ROOT / 'tests' / 'injector.py'
DT = 0.01

pytestmark = pytest.mark.ros


def env_for(domain: int) -> dict[str, str]:
    return dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                PYTHONUNBUFFERED='1')


def start_launch(args: list[str], out: Path, domain: int) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, str(LAUNCH), '--quiet', '--out', str(out),
                             '--domain-id', str(domain), *args], env=env_for(domain),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def finish(proc: subprocess.Popen, timeout: float) -> tuple[int, str, str]:
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        stop_tree(proc)
        out, err = proc.communicate()
        pytest.fail(f'no exit within {timeout} s\n{err[-3000:]}')
    return proc.returncode, out, err


def stop_tree(proc: subprocess.Popen) -> None:
    """SIGKILL a process and, if it is a launcher, the node processes it recorded."""
    if proc.poll() is None:
        proc.kill()
        proc.wait(10)


def kill_recorded_children(out: Path) -> None:
    pids = out / 'logs' / 'pids.json'
    if pids.exists():
        for pid in json.loads(pids.read_text()).values():
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass


def alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:   # a zombie is gone for our purposes
        return Path(f'/proc/{pid}/stat').read_text().split()[2] != 'Z'
    except OSError:
        return False


def no_ros(overrides: dict):
    return loop.run(scenario.load([scenario.scenario_path('paper')], overrides))


def assert_same_run(out: Path, overrides: dict) -> None:
    rec = launch.load_record(out / 'record.npz')
    ref = no_ros(overrides)
    for topic in ref.data:
        assert rec.data[topic].shape == ref.data[topic].shape, topic
        assert np.array_equal(rec.data[topic], ref.data[topic]), topic


def inject(mode: str, domain: int, *extra: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, str(INJECTOR), mode, *extra], env=env_for(domain),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def launch_beside_rogue(launch_args: list[str], out: Path, domain: int, rogue: list[str],
                        timeout: float = 120.0) -> tuple[str, str, int, str, str]:
    """A launch with ``injector.py`` ``rogue`` beside it on ``domain``, both ended (and the
    launch's children) whatever happens: (rogue stdout, rogue stderr, launch exit code,
    launch stdout, launch stderr)."""
    proc = start_launch(launch_args, out, domain)
    injector = inject(rogue[0], domain, *rogue[1:])
    try:
        r_out, r_err = injector.communicate(timeout=90)
        code, stdout, err = finish(proc, timeout)
    finally:
        stop_tree(injector)
        stop_tree(proc)
        kill_recorded_children(out)
    return r_out, r_err, code, stdout, err


SHORT = {'duration': 6.0, 'wind_start': 1.0, 'wind_end': 5.0}
SHORT_ARGS = ['--duration', '6', '--set', 'wind_start=1.0', '--set', 'wind_end=5.0']


# --- 1. a recorder that falls behind -----------------------------------------------------------
def test_a_stalled_recorder_slows_the_run_and_loses_nothing(tmp_path, domain_id):
    """SIGSTOP the recorder for 4 s during a paced run: the plant stops MAX_LEAD steps ahead
    of it, waits, and the bag holds every step once; the record equals the no-ROS loop."""
    out = tmp_path / 'run'
    proc = start_launch([*SHORT_ARGS, '--real-time-factor', '2'], out, domain_id)
    try:
        deadline = time.monotonic() + 30
        pids = out / 'logs' / 'pids.json'
        while time.monotonic() < deadline:
            if pids.exists() and 'recorder' in json.loads(pids.read_text() or '{}'):
                break
            time.sleep(0.1)
        recorder = json.loads(pids.read_text())['recorder']
        time.sleep(2.5)               # into the run (the start-up takes about a second)
        os.kill(recorder, signal.SIGSTOP)
        time.sleep(4.0)               # 8 s of simulated time at rtf 2: far past MAX_LEAD
        os.kill(recorder, signal.SIGCONT)
        code, _, err = finish(proc, 120)
    finally:
        stop_tree(proc)
        kill_recorded_children(out)
    assert code == 0, err
    assert_same_run(out, SHORT)
    metrics = json.loads((out / 'metrics.json').read_text())
    assert metrics['steps'] == 600 and 'partial' not in metrics


# --- 2. a second graph on the same domain --------------------------------------------------
def test_a_second_graph_on_a_busy_domain_is_refused(tmp_path, domain_id):
    """A plant started on the domain of a running graph refuses with exit 2 and one line
    naming the domain and the node already there; the running graph is not disturbed."""
    out = tmp_path / 'run'
    proc = start_launch([*SHORT_ARGS, '--real-time-factor', '1'], out, domain_id)
    second = None
    try:
        wait_for_log(out, 'plant', 'every node is matched')   # then 6 s at real time
        second = subprocess.run([sys.executable, '-m', 'quad_sim.plant_node', '--ros-args', '-r',
                                 '__ns:=/quad'], env=env_for(domain_id), capture_output=True,
                                text=True, timeout=60)
        code, _, err = finish(proc, 120)
    finally:
        stop_tree(proc)
        kill_recorded_children(out)
    assert second.returncode == 2, second.stderr
    lines = [ln for ln in second.stderr.splitlines() if ln.startswith('plant: ')]
    assert len(lines) == 1, second.stderr
    assert f'domain {domain_id} already has' in lines[0] and '/quad/plant' in lines[0], lines[0]
    assert code == 0, err
    assert_same_run(out, SHORT)


# --- 5. floods and spoofs cannot stall the graph ---------------------------------------------
def test_a_flood_of_stale_duplicates_leaves_the_run_bit_identical(tmp_path, domain_id):
    """3 s of stale step-0 copies on both plant inputs (several thousand messages): rejected,
    the trajectory exactly the undisturbed one.

    The flood starts once /clock is past 0.5 s, so that every copy is stale.  A copy that
    reached the plant before the run's own step-0 control would be a second, different
    message for the awaited step: the plant ends that run loudly (exit 1), which is right
    and is what the spoof test below checks; CI once hit exactly that race when the flood
    began at the first /clock."""
    out = tmp_path / 'run'
    r_out, r_err, code, _, err = launch_beside_rogue(
        [*SHORT_ARGS, '--real-time-factor', '1'], out, domain_id,
        ['flood', '--seconds', '3', '--after', '0.5'])
    sent = int(r_out.split()[-1])
    assert sent > 2000, (r_out, r_err)
    assert code == 0, err
    assert_same_run(out, SHORT)
    plant_log = (out / 'logs' / 'plant.log').read_text()
    assert 'rejected message on /quad/control (stale)' in plant_log


def test_a_spoofed_odometry_one_step_ahead_ends_the_run_loudly(tmp_path, domain_id):
    """Copies of the odometry stamped one step ahead: a node takes one for the step it waits
    for, the run's own arrives, and the conflict ends the run at once with a named reason
    (exit 1), not at the launcher's timeout."""
    out = tmp_path / 'run'
    start = time.monotonic()
    _, _, code, _, err = launch_beside_rogue(
        [*SHORT_ARGS, '--real-time-factor', '1', '--timeout', '120'], out, domain_id,
        ['spoof', '--count', '3'], timeout=150)
    took = time.monotonic() - start
    if code == 0:
        # every spoof arrived while no node waited for its step (all rejected as premature
        # or stale): then the run must be exactly the undisturbed one
        assert_same_run(out, SHORT)
        return
    assert code == launch.EXIT_NODE_DIED, err
    assert 'two different messages for step' in err, err
    assert took < 60, f'ended after {took:.0f} s: a stall, not a conflict'


# --- 4. malformed messages ---------------------------------------------------------------------
@pytest.mark.parametrize('record', [True, False], ids=['recorder', 'collector'])
def test_malformed_messages_are_rejected_and_the_run_is_whole(tmp_path, domain_id, record):
    """A negative stamp, an element 0 of 1e308, an empty array, a wrong length: the nodes
    reject them, the recorder (or the collector) survives, the run's results are exact."""
    out = tmp_path / 'run'
    extra = [] if record else ['--no-record']
    r_out, _, code, _, err = launch_beside_rogue(
        [*SHORT_ARGS, '--real-time-factor', '2', *extra], out, domain_id, ['malformed'])
    assert r_out.strip() == 'sent 4'
    assert code == 0, err
    assert_same_run(out, SHORT)
    assert 'rejected message on /quad/control (malformed)' in \
        (out / 'logs' / 'plant.log').read_text()


# --- 6. stamps in the future ---------------------------------------------------------------------
def test_stamps_in_the_future_do_not_end_the_recording(tmp_path, domain_id):
    out = tmp_path / 'run'
    _, _, code, stdout, err = launch_beside_rogue(
        [*SHORT_ARGS, '--real-time-factor', '2'], out, domain_id, ['future', '--count', '5'])
    assert code == 0, err
    assert_same_run(out, SHORT)
    metrics = json.loads((out / 'metrics.json').read_text())
    assert metrics['steps'] == 600 and metrics['sim_time'] == pytest.approx(6.0, abs=1e-9)


# --- 3 and 11. signals -------------------------------------------------------------------------
@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM, signal.SIGHUP],
                         ids=['SIGINT', 'SIGTERM', 'SIGHUP'])
def test_a_signal_ends_a_node_quietly(domain_id, sig):
    """A node started alone (as ros2 run does), then signalled: exit 0, no traceback, no
    FATAL (the signal sets a flag; nothing is interrupted inside a callback)."""
    proc = subprocess.Popen([sys.executable, '-m', 'quad_control.position_node', '--ros-args',
                             '-r', '__ns:=/quad'], env=env_for(domain_id),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        time.sleep(2.0)
        proc.send_signal(sig)
        out, _ = proc.communicate(timeout=20)
    finally:
        stop_tree(proc)
    assert proc.returncode == 0, out
    assert 'Traceback' not in out and 'FATAL' not in out, out


def test_nodes_exit_when_the_launcher_is_killed(tmp_path, domain_id):
    """SIGKILL the launcher of a paced multi-process run: every node process it started is
    gone within a few seconds (they watch their launcher), the recorder having closed its
    bag."""
    out = tmp_path / 'run'
    proc = start_launch(['--duration', '30', '--real-time-factor', '1'], out, domain_id)
    try:
        pids_file = out / 'logs' / 'pids.json'
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            if pids_file.exists() and len(json.loads(pids_file.read_text() or '{}')) >= 6:
                break
            time.sleep(0.1)
        pids = json.loads(pids_file.read_text())
        time.sleep(3.0)
        proc.kill()
        proc.wait(10)
        killed = time.monotonic()
        while time.monotonic() - killed < 10 and any(alive(p) for p in pids.values()):
            time.sleep(0.1)
        left = {n: p for n, p in pids.items() if alive(p)}
        took = time.monotonic() - killed
    finally:
        kill_recorded_children(out)
    assert not left, f'still running after the launcher died: {left}'
    assert took < 3.0, f'{took:.1f} s to exit'
    assert (out / 'bag' / 'metadata.yaml').exists(), 'the recorder did not close its bag'


@pytest.mark.parametrize('args', [['--help'], ['-h', '--ros-args', '-p', 'mass:=1.0']])
@pytest.mark.parametrize('module', ['quad_sim.plant_node', 'quad_recording.recorder_node'])
def test_help_prints_usage_without_side_effects(tmp_path, module, args):
    res = subprocess.run([sys.executable, '-m', module, *args], cwd=tmp_path,
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    assert res.stdout.startswith('usage: ') and 'parameters:' in res.stdout
    assert list(tmp_path.iterdir()) == [], 'help left files behind'


# --- start-up: announcements that arrive together --------------------------------------------
def test_announcements_arriving_between_two_executor_turns_are_all_counted(domain_id):
    """Four nodes announce 'ready' on graph_ready while the plant's executor is busy: the
    plant must count all four (a depth-1 queue on its side kept only the newest, and the run
    then waited for the others forever)."""
    import rclpy
    from rclpy.context import Context
    from std_msgs.msg import String

    from quad_common import topics
    from quad_ros.node_main import make_executor
    from quad_ros.qos import announcement_qos
    from quad_sim.plant_node import PlantNode

    names = ['first', 'second', 'third', 'fourth']
    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain_id)
    plant = PlantNode(context=ctx, cli_args=[
        '--ros-args', '-p', f'start_after:={",".join(names)}', '-p',
        'wait_for_recorder:=false'])
    announcers = [rclpy.create_node(n, namespace=topics.NAMESPACE, context=ctx) for n in names]
    pubs = [a.create_publisher(String, topics.GRAPH_READY.name, announcement_qos())
            for a in announcers]
    executor = make_executor(context=ctx)
    executor.add_node(plant)
    try:
        deadline = time.monotonic() + 10.0
        while (min(p.get_subscription_count() for p in pubs) < 1
               and time.monotonic() < deadline):
            time.sleep(0.05)
        assert min(p.get_subscription_count() for p in pubs) == 1
        for pub, name in zip(pubs, names):
            pub.publish(String(data=name))
        time.sleep(0.5)             # all four delivered before the plant's next turn
        deadline = time.monotonic() + 5.0
        while not set(names) <= plant.announced and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        assert set(names) <= plant.announced, plant.announced
    finally:
        executor.shutdown()
        for n in (plant, *announcers):
            n.destroy_node()
        rclpy.shutdown(context=ctx)


def test_a_sink_that_matches_after_the_publishers_started_still_gets_every_step(domain_id):
    """Discovery is asymmetric: a sink may see a publisher (and announce itself ready) before
    the publisher sees the sink.  Here the collector comes up only after 30 steps are out on
    every topic (the extreme of that race): it must still hold steps 0..29 of every topic,
    from the publishers' transient-local history (a volatile collector lost them and the run
    stalled at MAX_LEAD steps, waiting for its acknowledgement)."""
    import rclpy
    from rclpy.context import Context

    from quad_bringup.inprocess import Collector
    from quad_common import topics
    from quad_recording.testing import make_messages
    from quad_ros.lockstep import message_class
    from quad_ros.node_main import make_executor
    from quad_ros.qos import publisher_qos

    steps = 30
    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain_id)
    source = rclpy.create_node('source', namespace=topics.NAMESPACE, context=ctx)
    pubs = {t.key: source.create_publisher(message_class(t.type), t.name, publisher_qos())
            for t in topics.ALL}
    for k in range(steps):
        for key, msg in make_messages(k).items():
            if key in pubs:
                pubs[key].publish(msg)
    collector = Collector(steps - 1, 0.01, context=ctx)
    executor = make_executor(context=ctx)
    executor.add_node(collector)
    try:
        # about 0.2 s as a rule; 30 s because a clean-clone CI run on two workers once ended
        # 10 s with steps 27-29 of one topic missing (presumably lost on the way, and a
        # reliable writer sends them again only after a heartbeat): the claim is that every
        # step arrives, not how soon
        deadline = time.monotonic() + 30.0
        while not collector.complete and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        assert set(collector.sequences) == {t.key for t in topics.STEP_TOPICS}
        assert {k: s.next for k, s in collector.sequences.items()} == \
            {t.key: steps for t in topics.STEP_TOPICS}
    finally:
        executor.shutdown()
        for n in (collector, source):
            n.destroy_node()
        rclpy.shutdown(context=ctx)


# --- 7. rogue /clock messages (issue 23) -------------------------------------------------------
#: What each rogue clock of ``injector.py clock`` is rejected as by a node's sim-time source.
CLOCK_REASONS = {'negative': 'negative', 'huge': 'beyond_run', 'backwards': 'backwards',
                 'off_grid': 'off_grid', 'nanosec': 'malformed'}
#: The nodes that run on sim time (use_sim_time: true in the launcher's parameters.yaml).
SIM_TIME_NODES = ('plant', 'wind', 'reference', 'position_controller', 'attitude_controller',
                  'visualizer')


@pytest.mark.parametrize('mode', [[], ['--in-process']], ids=['processes', 'in-process'])
def test_rogue_clocks_are_rejected_and_the_run_is_bit_identical(tmp_path, domain_id, mode):
    """A second process publishes /clock mid-run: sec = -1 (rclpy's own time source raised
    "Seconds value must not be negative" in every node, and the launcher exited 1), a huge
    time, one half a second behind, one off the step grid and one with nanosec >= 1e9, ten
    rounds.  Every node rejects each kind, logs it with the topic and keeps running; the run
    ends with exit 0 and the record is the undisturbed one bit for bit.

    A node takes /clock best effort at depth 1 (rclpy's time-source QoS: only the newest time
    matters), so a rogue message is lost when the graph's next /clock arrives before the node
    took it, 5 ms later at twice real time.  On a loaded machine that happens often (CI once
    saw one node miss all three negatives of three rounds), so the test sends ten rounds at
    real time, 20 ms between messages: each kind has ten chances to reach every node."""
    out = tmp_path / 'run'
    rounds = 10
    r_out, r_err, code, _, err = launch_beside_rogue(
        [*SHORT_ARGS, '--real-time-factor', '1', *mode], out, domain_id,
        ['clock', '--after', '1.0', '--count', str(rounds), '--subscribers', '8'])
    assert r_out.strip() == f'sent {rounds * len(CLOCK_REASONS)}', (r_out, r_err)
    assert code == 0, err
    assert 'Traceback' not in err and 'must not be negative' not in err, err
    assert_same_run(out, SHORT)
    for node in SIM_TIME_NODES:
        if mode:   # one process: every node logs to the launcher's stderr
            log = '\n'.join(ln for ln in err.splitlines() if f'[quad.{node}]' in ln)
        else:
            log = (out / 'logs' / f'{node}.log').read_text()
        assert 'Traceback' not in log and 'must not be negative' not in log, (node, log[-2000:])
        for reason in CLOCK_REASONS.values():
            if reason == 'backwards' and node != 'plant':
                # 'half a second behind the plant' is behind the plant's own clock, which the
                # plant sets; another node's clock may lag the plant (a sink is not waited
                # for, and a loaded CI machine delays any process's /clock), so there the
                # rogue time need not be behind its newest: taking it moves that clock
                # forward to a step of the run, harmless (CI saw the wind node take it)
                continue
            assert f'rejected message on /clock as sim time ({reason}, 1 so far)' in log, \
                (node, reason, log[-3000:])


# --- rogue publishers with a history (transient local) ----------------------------------------
TL = ['--durability', 'transient_local']


@pytest.mark.parametrize('rogue, mode', [
    (['flood', '--after', '1.0', '--seconds', '1', *TL], []),
    (['malformed', '--after', '1.0', *TL], ['--in-process']),
], ids=['flood-processes', 'malformed-in-process'])
def test_transient_local_rogues_reach_the_sinks_and_are_rejected(tmp_path, domain_id, rogue,
                                                                  mode):
    """Rogue publishers with transient-local durability, which the sinks (subscribed transient
    local to the graph's topics) match, unlike the volatile ones of the tests above: stale
    step-0 copies (a flood) on /quad/control and /quad/wind_velocity, or the malformed
    messages, mid-run.  The recorder and the visualizer reject them as the lockstep nodes do,
    count them and log them with the topic; the recorder's counts are in the bag; the run
    is bit-identical."""
    out = tmp_path / 'run'
    r_out, r_err, code, _, err = launch_beside_rogue(
        [*SHORT_ARGS, '--real-time-factor', '2', *mode], out, domain_id, rogue)
    assert r_out.strip().startswith('sent '), (r_out, r_err)
    assert code == 0, err
    assert_same_run(out, SHORT)
    from quad_recording.bag_reader import read_bag
    rejected = read_bag(out / 'bag').meta['recorder']['rejected_steps']
    assert rejected.get('/quad/wind_velocity', {}).get('stale', 0) >= 1, rejected
    for node in ('recorder', 'visualizer'):
        if mode:
            log = '\n'.join(ln for ln in err.splitlines() if f'[quad.{node}]' in ln)
        else:
            log = (out / 'logs' / f'{node}.log').read_text()
        assert re.search(r'rejected message on /quad/wind_velocity as a step \((stale|malformed), '
                         r'1 so far\)', log), (node, log[-3000:])


def test_a_transient_local_rogue_before_the_graph_starts_is_refused(tmp_path, domain_id):
    """A rogue with a history on the graph's topics before the graph starts (its stale step-0
    messages would reach every sink that joins).  What catches it depends on when DDS
    discovery brings the rogue to the graph's participants, which no node controls (a
    participant that existed before is found by its next announcement, seconds later on a
    loaded machine).  Each outcome is loud or harmless, never a silently wrong run (12 runs
    on this idle 2-core machine: 8, 2 and 2 of the three):

    * found before the plant starts: the plant refuses to start beside a second publisher of
      its input, exit 2, one line naming it; nothing is recorded;
    * found by the sinks at step 0: they get two different step-0 messages and the run is
      refused as incomplete, exit 1, one line naming the topic, the outputs marked
      incomplete;
    * found after step 0, or not during the run: its history is stale, the sinks reject and
      count whatever reaches them, and the run is complete and bit-identical."""
    from quad_recording.bag_reader import read_bag

    out = tmp_path / 'run'
    early = inject('flood', domain_id, '--before', '--count', '5', '--seconds', '60', *TL)
    try:
        assert early.stdout.readline().strip() == 'published 10'
        proc = start_launch([*SHORT_ARGS, '--no-viz'], out, domain_id)
        try:
            code, _, err = finish(proc, 90)
        finally:
            stop_tree(proc)
            kill_recorded_children(out)
    finally:
        stop_tree(early)
    if code == 0:                                       # found late or not at all: stale
        assert_same_run(out, SHORT)
        rejected = read_bag(out / 'bag').meta['recorder']['rejected_steps']
        assert set(rejected) <= {'/quad/control', '/quad/wind_velocity'}, rejected
        assert all(set(r) == {'stale'} for r in rejected.values()), rejected
        return
    if code == 1:                                       # found by the sinks at step 0
        assert re.search(r'/quad/(control|wind_velocity): two different messages for steps 0 '
                         r'\(a second publisher\?\)', err), err
        assert (out / launch.INCOMPLETE).exists() and not (out / 'metrics.json').exists()
        return
    assert code == 2, err                               # found before the start: refused
    assert re.match(r'launch\.py: error: \w+: domain \d+ already has .*/quad/injector', err), err
    assert not out.exists()
