#!/usr/bin/env python3
"""One measured run of the benchmark, in a process of its own (started by ``bench.py``).

    python benchmarks/worker.py TASK CONFIG.json RESULT.json

Tasks:

``noros``   ``quad_bringup.loop.run`` of the paper scenario (``solver`` closed_form or osqp):
            wall time of the loop, peak RSS, the record (for the bit-for-bit check).
``graph``   the real launcher, ``quad_bringup.launch.main`` (``--in-process`` or one process
            per node), called in this process exactly as ``ros2_ws/launch.py`` calls it.
            Instrumented from outside, nothing in the nodes: the launcher's own /clock
            monitor (``ClockMonitor``) is replaced by a subclass whose /clock callback first
            notes ``(stamp, time.perf_counter())``, so the lockstep rounds are measured at no
            extra delivery; ``_bag_record`` (the bag read back) and the recorder's
            ``BagWriter.write_connection`` / ``close`` are timed.  With ``describe`` set, the
            nodes the launcher built are described when step 0 arrives (``describe_nodes``)
            and the step-0 messages are taken from the bag: the floor's graph description.
``floor``   the floor graph (``floor.py``) from a description, in this process on one events
            executor or one process per node, with the same timed ``ClockMonitor`` in this
            process, as the launcher has it.
``mpc``     solve time of every MPC first move in a no-ROS run (closed form or OSQP).
``restamp`` cost per step of restamping the floor's messages against the real encoders.

Times are ``time.perf_counter()`` (CLOCK_MONOTONIC, one clock for every process of the
machine), so ``bench.py`` subtracts its launch time from the worker's step-0 time.  Works with
the pre-restructure code (``code: old``) too: it has the same launcher entry points.
"""
from __future__ import annotations

import contextlib
import json
import os
import resource
import signal
import struct
import subprocess
import sys
import time
from array import array
from pathlib import Path
from typing import Any, Callable

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import benchlib  # noqa: E402

INFRA_TOPICS = ('/rosout', '/parameter_events')
HEADER_TYPES = ('nav_msgs/msg/Odometry', 'geometry_msgs/msg/WrenchStamped',
                'rosgraph_msgs/msg/Clock')
ARRAY_TYPE = 'std_msgs/msg/Float64MultiArray'
#: Arrivals closer than this are a replay of /clock history to a late-matched monitor (a
#: lockstep round through the graph takes a few hundred microseconds at the very least).
BURST_GAP = 50e-6


class LineSink:
    """Stand-in for stdout that only counts lines (OSQP 1.x prints on solves without an
    active constraint even with verbose=False: osqp/osqp#785)."""

    def __init__(self) -> None:
        self.lines = 0

    def write(self, text: str) -> int:
        self.lines += text.count('\n')
        return len(text)

    def flush(self) -> None:
        pass


def maxrss_kb(who: int = resource.RUSAGE_SELF) -> int:
    return resource.getrusage(who).ru_maxrss       # Linux: kB


def paper_params(duration: float | None, overrides: dict | None = None) -> dict:
    from quad_bringup import scenario
    over = dict(overrides or {})
    if duration is not None:
        over['duration'] = duration
    return scenario.load([scenario.scenario_path('paper')], over)


def save_arrays(rec: Any, path: Path) -> None:
    import numpy as np
    arrays = {}
    for key, data in rec.data.items():
        arrays[f'{key}.stamps'] = rec.stamps[key]
        arrays[f'{key}.data'] = data
    np.savez(path, **arrays)


def compare_records(path_a: str | Path, path_b: str | Path) -> dict[str, Any]:
    """Bitwise comparison of two saved records over their common arrays (data and stamps
    apart: the pre-restructure bag reader computed stamps as sec + nanosec * 1e-9, which is
    not always the bit pattern of k dt)."""
    import numpy as np
    with np.load(path_a) as a, np.load(path_b) as b:
        common = sorted(set(a.files) & set(b.files))
        differing = [k for k in common
                     if a[k].shape != b[k].shape or a[k].tobytes() != b[k].tobytes()]
        stamp_diff = max((float(np.max(np.abs(a[k] - b[k]))) for k in differing
                          if k.endswith('.stamps') and a[k].shape == b[k].shape), default=0.0)
        only = sorted(set(a.files) ^ set(b.files))
    return {'identical': not differing and bool(common), 'arrays': len(common),
            'data_identical': bool(common) and not any(k.endswith('.data') for k in differing),
            'differing': differing, 'stamps_max_abs_diff': stamp_diff, 'not_in_both': only}


# --- the /clock monitor, timed --------------------------------------------------------------
def timed_monitor(base: type, arrivals: tuple[array, array],
                  on_first: Callable[[], None] | None = None) -> type:
    """A subclass of the launcher's ``ClockMonitor`` whose /clock callback notes the clock ns
    and ``perf_counter`` (into the two typed arrays of ``arrivals``: 16 bytes per step in the
    measured process, where a list of tuples held about 120) before running the original
    callback.

    (The DDS source timestamp would be the plant's publication time, free of this process's
    scheduling, but the events executor of the Jazzy wheels fails on callbacks that take a
    MessageInfo: ``SystemError: null argument to internal routine``.)"""
    now = time.perf_counter
    append_ns, append_t = arrivals[0].append, arrivals[1].append
    unpack = struct.Struct('<iI').unpack_from

    class TimedClockMonitor(base):  # type: ignore[misc, valid-type]
        def create_subscription(self, msg_type, topic, callback, qos_profile, *args, **kwargs):
            if topic != '/clock':
                return super().create_subscription(msg_type, topic, callback, qos_profile,
                                                   *args, **kwargs)
            first = [on_first]

            def note(ns: int, t: float) -> None:
                append_ns(ns)
                append_t(t)
                if first[0] is not None:
                    hook, first[0] = first[0], None
                    hook()

            if kwargs.get('raw'):
                def timed(buf: bytes) -> None:
                    t = now()
                    sec, nsec = unpack(buf, 4)
                    note(sec * 1_000_000_000 + nsec, t)
                    callback(buf)
            else:
                def timed(msg: Any) -> None:
                    t = now()
                    note(msg.clock.sec * 1_000_000_000 + msg.clock.nanosec, t)
                    callback(msg)
            return super().create_subscription(msg_type, topic, timed, qos_profile,
                                               *args, **kwargs)

    TimedClockMonitor.__name__ = base.__name__
    return TimedClockMonitor


def rounds_from(arrivals: tuple[array, array], dt: float, last: int,
                keep: Path | None = None) -> dict[str, Any]:
    """Lockstep rounds from the monitor's stamps and arrival times."""
    steps = [(benchlib.step_of_ns(ns, dt), t) for ns, t in zip(*arrivals)]
    if keep is not None:
        keep.write_text(json.dumps(steps))
    seq = benchlib.round_times(steps, last, burst_gap=BURST_GAP)
    rounds = seq.pop('rounds')
    seq['round_ms'] = benchlib.round_summary(rounds)
    return seq


# --- describing the real graph for the floor ------------------------------------------------
def type_name(cls: type) -> str:
    """nav_msgs.msg.Odometry -> 'nav_msgs/msg/Odometry'."""
    return f"{cls.__module__.split('.')[0]}/msg/{cls.__name__}"


def qos_dict(q: Any) -> dict[str, Any]:
    return {'history': q.history.name, 'depth': q.depth, 'reliability': q.reliability.name,
            'durability': q.durability.name, 'liveliness': q.liveliness.name,
            'lifespan_ns': q.lifespan.nanoseconds, 'deadline_ns': q.deadline.nanoseconds,
            'liveliness_lease_duration_ns': q.liveliness_lease_duration.nanoseconds,
            'avoid_ros_namespace_conventions': q.avoid_ros_namespace_conventions}


def describe_nodes(nodes: list) -> list[dict[str, Any]]:
    """Every node's endpoints as the floor rebuilds them; roles from the node table."""
    from quad_common import graph
    out = []
    for node in nodes:
        spec = graph.BY_NAME.get(node.get_name())
        if spec is None:
            role = 'monitor'
        else:
            role = 'lockstep' if spec.lockstep else 'sink'
        res = node.resolve_topic_name
        step_in = {res(t.name) for t in spec.inputs} if spec else set()
        lead = {res(t.name) for t in spec.lead_outputs} if spec else set()
        step_out = {res(t.name) for t in spec.outputs} if spec and spec.lockstep else set()
        clock_sub = getattr(getattr(node, '_time_source', None), '_clock_sub', None)
        pubs, subs = [], []
        for p in node.publishers:
            if p.topic_name in INFRA_TOPICS:
                continue
            kind = 'lead' if p.topic_name in lead else ('step' if p.topic_name in step_out
                                                       else 'side')
            pubs.append({'topic': p.topic_name, 'type': type_name(p.msg_type),
                         'qos': qos_dict(p.qos_profile), 'kind': kind})
        for s in node.subscriptions:
            if s is clock_sub or s.topic_name in INFRA_TOPICS:
                continue
            subs.append({'topic': s.topic_name, 'type': type_name(s.msg_type),
                         'qos': qos_dict(s.qos_profile), 'raw': bool(s.raw),
                         'kind': 'step' if s.topic_name in step_in else 'side'})
        out.append({'name': node.get_name(), 'namespace': node.get_namespace(), 'role': role,
                    'use_sim_time': bool(node.get_parameter('use_sim_time').value),
                    'publishers': pubs, 'subscriptions': subs,
                    'timers': sum(1 for _ in node.timers),
                    'class': f'{type(node).__module__}.{type(node).__qualname__}'})
    return out


def bag_first_messages(bag: Path, per_topic: int = 3) -> dict[str, list[tuple[int, bytes]]]:
    """The first ``per_topic`` (bag time ns, CDR bytes) of every topic of an MCAP bag."""
    from mcap.reader import make_reader
    files = sorted(bag.glob('*.mcap'))
    if len(files) != 1:
        raise RuntimeError(f'{bag}: expected one .mcap file, found {len(files)}')
    out: dict[str, list[tuple[int, bytes]]] = {}
    with files[0].open('rb') as f:
        for _schema, channel, msg in make_reader(f).iter_messages(log_time_order=False):
            got = out.setdefault(channel.topic, [])
            if len(got) < per_topic:
                got.append((msg.log_time, bytes(msg.data)))
    return out


def floor_messages(nodes: list[dict[str, Any]], bag: Path, dt: float) -> dict[str, Any]:
    """Step-0 bytes and restamp rule of every published topic; each restamped message of
    steps 0..2 checked against the bag's stamps (the recorder's stamp reader)."""
    from floor import message_class
    from rclpy.serialization import serialize_message

    from quad_ros.cdr import _array_data_offset, stamp_reader
    first = bag_first_messages(bag)
    out: dict[str, Any] = {}
    for node in nodes:
        for p in node['publishers']:
            topic, typ = p['topic'], p['type']
            if topic in out:
                continue
            if topic in first:
                raw = first[topic][0][1]
                if typ in HEADER_TYPES:
                    entry = {'restamp': 'time'}
                    restamp = benchlib.time_restamper(raw, dt)
                elif typ == ARRAY_TYPE:
                    entry = {'restamp': 'value', 'offset': _array_data_offset(raw)}
                    restamp = benchlib.value_restamper(raw, entry['offset'], dt)
                else:
                    entry, restamp = {'restamp': 'constant'}, benchlib.constant(raw)
                if entry['restamp'] != 'constant':
                    stamp = stamp_reader(typ)
                    for k, (t_ns, _) in enumerate(first[topic]):
                        if stamp(restamp(k)) != t_ns:
                            raise RuntimeError(f'restamping {topic} to step {k} does not give '
                                               f'the bag stamp {t_ns}')
                    if restamp(0) != raw:
                        raise RuntimeError(f'restamping {topic} to step 0 changes its bytes')
            else:   # not recorded (an announcement): its default message
                raw = serialize_message(message_class(typ)())
                entry = {'restamp': 'constant', 'from': 'default message'}
            entry.update(hex=raw.hex(), bytes=len(raw), type=typ)
            out[topic] = entry
    return out


# --- tasks ----------------------------------------------------------------------------------
def task_noros(cfg: dict) -> dict:
    from quad_bringup import loop
    over = {'mpc_solver': 'osqp'} if cfg.get('solver') == 'osqp' else {}
    params = paper_params(cfg.get('duration'), over)
    rss_before = maxrss_kb()
    sink = LineSink()
    walls = []
    with contextlib.redirect_stdout(sink):
        for _ in range(int(cfg.get('loops', 1))):
            rec = None                    # the previous record freed before the next run
            rec = loop.run(params)
            walls.append(rec.meta['run']['wall_time'])
    rss = maxrss_kb()
    run = rec.meta['run']
    out = {'loop_wall': min(walls), 'loop_walls': walls, 'failure': run.get('failure'),
           'steps': len(rec.stamps['odometry']), 'sim_time': params['plant']['duration'],
           'maxrss_kb': rss, 'maxrss_before_loop_kb': rss_before, 'stdout_lines': sink.lines}
    if cfg.get('save'):
        save_arrays(rec, Path(cfg['save']))
    return out


def _layered(code: str) -> bool:
    """The code under test has the layered packages (quad_recording, quad_bringup.inprocess):
    the current code, or an older checkout after the restructure (6ac65ac had neither)."""
    import importlib.util
    return code == 'new' or importlib.util.find_spec('quad_recording') is not None


def _patch_bag_writer(code: str, timers: dict) -> None:
    module = 'quad_recording.bag_writer' if _layered(code) else 'quad_bringup.bag'
    cls = __import__(module, fromlist=['BagWriter']).BagWriter
    write, close = cls.write_connection, cls.close
    now = time.perf_counter

    def write_connection(self, conn, t_ns, data):
        t = now()
        write(self, conn, t_ns, data)
        timers['bag_write'] += now() - t
        timers['bag_messages'] += 1

    def timed_close(self):
        t = now()
        close(self)
        timers['bag_close'] += now() - t

    cls.write_connection, cls.close = write_connection, timed_close


def task_graph(cfg: dict) -> dict:
    code, out_dir = cfg['code'], Path(cfg['out'])
    arrivals = (array('q'), array('d'))     # /clock stamp (ns), perf_counter
    captured: list = []
    described: list = []
    if cfg.get('describe'):
        from rclpy.node import Node
        node_init = Node.__init__

        def init(self, *args, **kwargs):
            node_init(self, *args, **kwargs)
            captured.append(self)
        Node.__init__ = init
    hook = (lambda: described.extend(describe_nodes(captured))) if cfg.get('describe') else None
    if _layered(code):
        from quad_bringup import inprocess as monitor_home
    else:
        from quad_bringup import graph as monitor_home  # type: ignore[no-redef]
    timing = cfg.get('time_rounds', True)   # off in the memory case: not the launcher's memory
    if timing or hook is not None:
        monitor_home.ClockMonitor = timed_monitor(monitor_home.ClockMonitor, arrivals, hook)
    timers = {'read_back': None, 'bag_write': 0.0, 'bag_messages': 0, 'bag_close': 0.0}
    _patch_bag_writer(code, timers)
    from quad_bringup import launch
    try:   # the modes' own module since the launcher was split by job
        from quad_bringup import modes as record_home
    except ImportError:   # an older checkout: everything in launch.py
        record_home = launch
    bag_record = record_home._bag_record

    def timed_bag_record(*args, **kwargs):
        t = time.perf_counter()
        try:
            return bag_record(*args, **kwargs)
        finally:
            timers['read_back'] = time.perf_counter() - t
    record_home._bag_record = timed_bag_record
    argv = ([] if cfg['mode'] == 'processes' else ['--in-process']) + [
        '--quiet', '--out', str(out_dir), '--domain-id', str(cfg['domain']),
        '--timeout', str(cfg['timeout'])]
    if cfg.get('duration') is not None:
        argv += ['--duration', str(cfg['duration'])]
    params = paper_params(cfg.get('duration'))
    dt = params['plant']['time_step']
    last = int(round(params['plant']['duration'] / dt))
    t0 = time.perf_counter()
    code_rc = launch.main(argv)
    t_main = time.perf_counter() - t0
    result: dict[str, Any] = {'returncode': code_rc, 'main_wall': t_main,
                              'maxrss_kb': maxrss_kb(),
                              'children_maxrss_kb': maxrss_kb(resource.RUSAGE_CHILDREN),
                              'sim_time': params['plant']['duration'], 'dt': dt,
                              'last_step': last, **timers}
    if timing:
        result.update(rounds_from(arrivals, dt, last, _keep(cfg)))
    metrics_file = out_dir / 'metrics.json'
    if metrics_file.exists():
        m = json.loads(metrics_file.read_text())
        result['metrics'] = {k: m.get(k) for k in ('rmse_3d_after_5s', 'max_error_wind',
                                                   'control_effort', 'steps', 'wall_time')}
    bag = out_dir / 'bag'
    if bag.exists():
        result['bag_bytes'] = sum(f.stat().st_size for f in bag.iterdir())
        rec_meta = _recorder_info(bag)
        if rec_meta:
            result['recorder'] = rec_meta
    if cfg.get('reference') and (out_dir / 'record.npz').exists():
        result['same_as_no_ros'] = compare_records(cfg['reference'], out_dir / 'record.npz')
    if cfg.get('describe'):
        if not described:
            raise RuntimeError('step 0 never reached the monitor: nothing to describe')
        desc = {'dt': dt, 'last_step': last, 'nodes': described,
                'messages': floor_messages(described, bag, dt),
                'source': 'nodes built by quad_bringup.launch --in-process in this run'}
        Path(cfg['describe']).write_text(json.dumps(desc, indent=1))
        result['described_nodes'] = [d['name'] for d in described]
    return result


def _recorder_info(bag: Path) -> dict | None:
    meta = bag / 'metadata.yaml'
    if not meta.exists():
        return None
    import yaml
    info = yaml.safe_load(meta.read_text()).get('rosbag2_bagfile_information', {})
    raw = (info.get('custom_data') or {}).get('quad_eso_mpc.recorder')
    if not raw:
        return None
    rec = json.loads(raw)
    return {k: rec.get(k) for k in ('wall_time', 'wall_first_message', 'wall_last_message',
                                    'wall_start', 'wall_end')}


class _Group:
    """Floor node processes, started and stopped as the launcher does its nodes."""

    def __init__(self, log_dir: Path, env: dict[str, str]) -> None:
        self.log_dir, self.env = log_dir, env
        self.procs: dict[str, subprocess.Popen] = {}
        self._logs: list = []

    def start(self, name: str, description: Path) -> None:
        log = open(self.log_dir / f'{name}.log', 'wb')
        self._logs.append(log)
        cmd = [sys.executable, str(HERE / 'floor.py'), str(description), name,
               '--ros-args', '-r', '__ns:=/quad']
        self.procs[name] = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT,
                                            stdin=subprocess.DEVNULL, env=self.env,
                                            start_new_session=True)

    def stop(self) -> None:
        """SIGINT, SIGTERM, SIGKILL, 5 s apart, to each child's own process group."""
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
            alive = [p for p in self.procs.values() if p.poll() is None]
            if not alive:
                break
            for p in alive:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(p.pid, sig)
            deadline = time.monotonic() + 5.0
            for p in alive:
                with contextlib.suppress(subprocess.TimeoutExpired):
                    p.wait(timeout=max(0.0, deadline - time.monotonic()))
        for log in self._logs:
            log.close()

    def tail(self, name: str) -> str:
        text = (self.log_dir / f'{name}.log').read_text(errors='replace')
        return '\n'.join(text.strip().splitlines()[-8:])


def task_floor(cfg: dict) -> dict:
    import floor

    from quad_ros.dds_profile import apply_localhost_profile
    apply_localhost_profile()
    import rclpy
    from rclpy.context import Context
    from rclpy.signals import SignalHandlerOptions

    from quad_bringup import inprocess
    from quad_ros.node_main import make_executor
    desc_path = Path(cfg['description'])
    desc = floor.load(desc_path)
    dt, last = desc['dt'], desc['last_step']
    arrivals = (array('q'), array('d'))     # /clock stamp (ns), perf_counter
    monitor_cls = timed_monitor(inprocess.ClockMonitor, arrivals)
    ctx = Context()
    rclpy.init(context=ctx, domain_id=cfg['domain'],
               signal_handler_options=SignalHandlerOptions.NO)
    executor = make_executor(context=ctx)
    monitor = monitor_cls(dt, last, context=ctx)
    executor.add_node(monitor)
    nodes: list = [monitor]
    group = None
    deadline = time.monotonic() + cfg['timeout']
    error = None
    try:
        members = [d for d in desc['nodes'] if d['role'] in ('lockstep', 'sink')]
        if cfg['mode'] == 'in-process':
            built = [floor.build(d, desc, context=ctx) for d in members]
            nodes += built
            for n in built:
                executor.add_node(n)
            sink = next(n for n in built if isinstance(n, floor.FloorSink))
            while not sink.done:
                if time.monotonic() > deadline:
                    raise TimeoutError(f"floor in-process: not done within {cfg['timeout']} s")
                executor.spin_once(timeout_sec=0.05)
        else:
            env = dict(os.environ, ROS_DOMAIN_ID=str(cfg['domain']), PYTHONUNBUFFERED='1')
            log_dir = Path(cfg['workdir'])
            log_dir.mkdir(parents=True, exist_ok=True)
            group = _Group(log_dir, env)
            # as the launcher: the recorder (sink) first, then the lockstep nodes
            for d in sorted(members, key=lambda d: d['role'] != 'sink'):
                group.start(d['name'], desc_path)
            sink_name = next(d['name'] for d in members if d['role'] == 'sink')
            next_poll = 0.0
            while True:
                executor.spin_once(timeout_sec=0.05)
                now = time.monotonic()
                if now < next_poll:
                    continue
                next_poll = now + 0.2
                codes = {n: p.poll() for n, p in group.procs.items()}
                if codes[sink_name] == 0:
                    break
                # a node that ends cleanly before the sink (the visualizer's floor node sees
                # the last step as early as the recorder's) is done, not failed; one that
                # ends early and cleanly would stall the round, which the timeout catches
                failed = [(n, c) for n, c in codes.items() if c not in (None, 0)]
                if failed:
                    name, c = failed[0]
                    raise RuntimeError(f'floor node {name} exited with {c}:\n{group.tail(name)}')
                if now > deadline:
                    raise TimeoutError(f"floor processes: not done within {cfg['timeout']} s")
    except (TimeoutError, RuntimeError) as exc:
        error = str(exc)
    finally:
        if group is not None:
            group.stop()
        executor.shutdown()
        for n in nodes:
            n.destroy_node()
        rclpy.shutdown(context=ctx)
    result = {'maxrss_kb': maxrss_kb(), 'children_maxrss_kb': maxrss_kb(resource.RUSAGE_CHILDREN),
              'sim_time': last * dt, 'dt': dt, 'last_step': last, 'error': error}
    result.update(rounds_from(arrivals, dt, last, _keep(cfg)))
    return result


def _keep(cfg: dict) -> Path | None:
    return Path(cfg['keep_steps']) if cfg.get('keep_steps') else None


def task_mpc(cfg: dict) -> dict:
    """Every MPC first move of a no-ROS run, timed (``perf_counter`` around each call)."""
    from quad_bringup import loop
    from quad_control import mpc
    cls = mpc.ConstrainedMPC if cfg['solver'] == 'osqp' else mpc.LinearMPC
    original = cls.first_move
    samples: list[float] = []
    iters: list[float] = []
    now = time.perf_counter

    def timed(self, *args):
        t = now()
        u = original(self, *args)
        samples.append(now() - t)
        if hasattr(self, 'last_iterations'):
            iters.append(self.last_iterations)
        return u
    cls.first_move = timed
    over = {'mpc_solver': 'osqp'} if cfg['solver'] == 'osqp' else {}
    sink = LineSink()
    with contextlib.redirect_stdout(sink):
        loop.run(paper_params(cfg.get('duration'), over))
    t = now()
    for _ in range(1000):
        now()
    return {'solve_us': benchlib.distribution(samples, 1e6),
            'iterations': benchlib.distribution(iters) if iters else None,
            'stdout_lines_per_call': sink.lines / max(1, len(samples)),
            'timer_overhead_us': (now() - t) / 1000 * 1e6}


def task_restamp(cfg: dict) -> dict:
    """Per step: restamping every published floor message vs encoding it with the real
    encoders (``quad_ros.codecs.topic_encoder``) from the decoded step-0 value."""
    import timeit

    import floor

    from quad_common import topics
    from quad_ros import codecs
    desc = floor.load(cfg['description'])
    dt = desc['dt']
    stamps = floor.restampers(desc)
    by_name = {topics.resolved(t): t for t in topics.ALL}
    per_topic = {}
    restamp_total = encode_total = 0.0
    for name, m in desc['messages'].items():
        f = stamps[name]
        n = 20000
        r = min(timeit.repeat(lambda: f(1234), number=n, repeat=5)) / n
        entry = {'restamp_us': r * 1e6, 'bytes': m['bytes']}
        topic = by_name.get(name)
        if topic is not None:
            raw = bytes.fromhex(m['hex'])
            _, value = codecs.topic_decoder(topic, dt)(raw)
            enc = codecs.topic_encoder(topic, dt)
            e = min(timeit.repeat(lambda: enc(1234, value), number=n, repeat=5)) / n
            entry['encode_us'] = e * 1e6
            encode_total += e
        restamp_total += r
        per_topic[name] = entry
    return {'topics': per_topic, 'restamp_us_per_step': restamp_total * 1e6,
            'encode_us_per_step': encode_total * 1e6}


TASKS = {'noros': task_noros, 'graph': task_graph, 'floor': task_floor, 'mpc': task_mpc,
         'restamp': task_restamp}


def main(argv: list[str]) -> int:
    if len(argv) != 3 or argv[0] not in TASKS:
        print(f"usage: worker.py {{{','.join(TASKS)}}} CONFIG.json RESULT.json", file=sys.stderr)
        return 2
    cfg = json.loads(Path(argv[1]).read_text())
    result = TASKS[argv[0]](cfg)
    result['worker_exit'] = time.perf_counter()
    Path(argv[2]).write_text(json.dumps(result))
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
