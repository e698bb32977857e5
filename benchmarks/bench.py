#!/usr/bin/env python3
"""Speed and memory benchmark of the paper scenario (40 s, Dryden wind), against the messaging
floor measured in the same run; not a test.

Modes (``--modes``; every run is a fresh process, ``worker.py``, started by this one):

``no-ros``            ``quad_bringup.loop.run``, closed-form MPC: wall time of the loop, the
                      fastest of ``NO_ROS_LOOPS`` loops in the worker (a 0.25 s loop on this
                      shared machine varies by 30 % between processes; the fastest of three
                      is what the code costs, the rest is other load).
``no-ros-osqp``       the same with ``mpc_solver: osqp``.
``in-process``        the real launcher (``quad_bringup.launch.main --in-process``, recorder on)
                      in the worker process, as ``ros2_ws/launch.py --in-process`` runs it.
``processes``         the real launcher, one OS process per node (recorder on).
``floor-in-process``  the messaging floor (``floor.py``): the real graph's nodes, topics,
                      message types and sizes, QoS, ``use_sim_time``, events executor and
                      start-up gate, no computation; all nodes on one executor.
``floor-processes``   the floor, one process per node, started as the launcher starts nodes.
``old-*``             with ``--old DIR``: ``no-ros``, ``in-process`` and ``processes`` of the
                      code checked out in DIR (e.g. the pre-restructure commit), run through
                      the same worker side by side.

How the graph modes are measured, without touching a node: the launcher's own /clock
monitor is replaced, in the worker, by a subclass whose callback notes ``perf_counter`` per
step (sequence-checked by the stamp; no extra delivery), so a lockstep round is the wall time
from step k to step k + 1 on /clock.  Start-up is the launch of the worker (this process's
``perf_counter`` before ``Popen``; the same monotonic clock) to step 0; end to end is launch
to exit.  The floor is described from the nodes the real in-process launcher built in this
run (their endpoints and QoS as rclpy holds them, the step-0 messages from that run's bag), so
it follows the real graph when the graph changes.  The floor for ``old-*`` is the current
graph's.  Memory: RSS of the worker's process tree sampled every ``--sample-period`` s (sum,
and the largest single process, with the exact ``ru_maxrss`` from ``wait4``).

Repeats are interleaved (``--repeats`` rounds over all modes, each in a rotated order), so the
machine's drift hits every mode alike; ratios to the floor pair the runs of one round.  Then
the memory case: ``--memory-durations`` (default 40 and 400 s) of the paper
scenario in the no-ROS loop, the in-process graph and ``quad-analyze`` on the in-process
run's bag, peak RSS and its growth per step.  Writes ``benchmark.json`` and ``benchmark.md``
into ``--out``.

    .venv/bin/python benchmarks/bench.py --out docs                   # about 15 min
    .venv/bin/python benchmarks/bench.py --duration 2 --repeats 1 --warmup 0 \\
        --memory-durations 2,4 --out /tmp/bench                          # smoke run, 1 min
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import platform
import shlex
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from importlib import metadata
from pathlib import Path
from typing import Any, Callable, Sequence

from quad_analysis.anchor import PAPER_SEED_1

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
WORKER = HERE / 'worker.py'
sys.path.insert(0, str(HERE))
import benchlib  # noqa: E402
from benchlib import fmt_spread, spread  # noqa: E402

NEW_MODES = ('no-ros', 'no-ros-osqp', 'in-process', 'processes', 'floor-in-process',
             'floor-processes')
OLD_MODES = ('old-no-ros', 'old-in-process', 'old-processes')
#: loops per no-ROS speed run, the fastest reported (the memory case runs one)
NO_ROS_LOOPS = 3
GRAPH_MODES = ('in-process', 'processes', 'old-in-process', 'old-processes')
FLOOR_OF = {'in-process': 'floor-in-process', 'processes': 'floor-processes',
            'old-in-process': 'floor-in-process', 'old-processes': 'floor-processes'}
#: Issue 16's targets: end to end within these multiples of the floor.
TARGET_FLOOR_RATIO = {'in-process': 1.5, 'processes': 1.2}
TARGET_NO_ROS_RTF = 140.0
TARGET_TREE_MB = 400.0
#: Issue 17's targets: peak growth per step, and the 400 s peaks (MB).
TARGET_GROWTH_BYTES = 1024.0
TARGET_PEAK_400_MB = {'no-ros': 110.0, 'in-process': 200.0}
ANCHOR = PAPER_SEED_1   # the regression anchor (quad_analysis.anchor)
LABELS = {
    'no-ros': 'no-ROS loop, closed-form MPC', 'no-ros-osqp': 'no-ROS loop, OSQP MPC',
    'in-process': 'graph, one process', 'processes': 'graph, one process per node',
    'floor-in-process': 'floor, one process', 'floor-processes': 'floor, one process per node',
    'old-no-ros': 'pre-restructure no-ROS loop', 'old-in-process':
    'pre-restructure graph, one process', 'old-processes':
    'pre-restructure graph, one process per node'}


# --- running one worker ---------------------------------------------------------------------
#: PSS is read at every PSS_EVERY-th RSS sample (about once a second by default).
PSS_EVERY = 10


class Sampler(threading.Thread):
    """Samples the RSS of a process tree every ``period`` s (sum and per process)."""

    def __init__(self, pid: int, period: float) -> None:
        super().__init__(daemon=True)
        self.pid, self.period = pid, period
        self.peak = benchlib.TreePeak()
        #: last CPU seconds seen per PID, and the PID's name
        self.cpu: dict[int, tuple[str, float]] = {}
        self._halt = threading.Event()

    def run(self) -> None:
        n = 0
        while True:
            sample = benchlib.tree_rss_kb(self.pid)
            if sample:
                self.peak.add(sample)
                if n % PSS_EVERY == 0:
                    self.peak.add_pss(sample)
                for pid in sample:
                    cpu = benchlib.cpu_seconds(pid)
                    if cpu is not None:
                        # named at every sample (right after fork a child still has its
                        # parent's command line), but a zombie's empty one keeps the name
                        name = benchlib.process_name(pid) or self.cpu.get(pid, (str(pid),))[0]
                        self.cpu[pid] = (name, cpu)
            n += 1
            if self._halt.wait(self.period):
                return

    def stop(self) -> None:
        self._halt.set()
        self.join()


class Runner:
    """Starts workers in fresh processes, each in a folder of its own under ``work``."""

    def __init__(self, args: argparse.Namespace, work: Path, log: Callable[[str], None]
                 ) -> None:
        self.args, self.work, self.log = args, work, log
        self.env_new = self._env(None)
        self.env_old = self._env(args.old) if args.old else None
        self._count = 0

    def _env(self, tree: Path | None) -> dict[str, str]:
        from quad_ros import dds_profile
        env = dict(os.environ)
        env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        for var in ('QUAD_STEP_TIMES', 'QUAD_EXECUTOR', 'ROS_DOMAIN_ID'):
            env.pop(var, None)
        if tree is not None:     # that checkout's packages shadow the installed ones
            env['PYTHONPATH'] = os.pathsep.join(
                str(p) for p in sorted((tree / 'src').iterdir()) if (p / 'setup.py').exists())
        # the same DDS profile for every code version (the old launcher did not set one)
        dds_profile.apply_localhost_profile(env)
        return env

    def run(self, task: str, cfg: dict, code: str = 'new', name: str = 'run',
            timeout: float | None = None) -> dict:
        self._count += 1
        folder = self.work / f'{self._count:03d}-{name}'
        folder.mkdir(parents=True)
        cfg = dict(cfg)
        for key in ('out', 'workdir'):
            if key in cfg and cfg[key] is None:
                cfg[key] = str(folder / key)
        (folder / 'config.json').write_text(json.dumps(cfg))
        result_file = folder / 'result.json'
        env = self.env_new if code == 'new' else self.env_old
        limit = timeout or (self.args.timeout + 120.0)
        with open(folder / 'worker.log', 'wb') as log:
            t_launch = time.perf_counter()
            proc = subprocess.Popen([sys.executable, str(WORKER), task,
                                     str(folder / 'config.json'), str(result_file)],
                                    stdout=log, stderr=subprocess.STDOUT,
                                    stdin=subprocess.DEVNULL, env=env, cwd=str(ROOT),
                                    start_new_session=True)
            sampler = Sampler(proc.pid, self.args.sample_period)
            sampler.start()
            killer = threading.Timer(limit, lambda: _kill_group(proc.pid))
            killer.start()
            _, status, usage = os.wait4(proc.pid, 0)
            t_exit = time.perf_counter()
            killer.cancel()
            sampler.stop()
        proc.returncode = os.waitstatus_to_exitcode(status)
        out: dict[str, Any] = {}
        if result_file.exists():
            out = json.loads(result_file.read_text())
        if proc.returncode != 0 or not out:
            tail = (folder / 'worker.log').read_text(errors='replace').strip().splitlines()
            out['error'] = (f'worker exit code {proc.returncode}: ' + ' | '.join(tail[-4:]))
        out.update(folder=str(folder), wall=t_exit - t_launch, t_launch=t_launch,
                   wait4_maxrss_kb=usage.ru_maxrss, cpu=usage.ru_utime + usage.ru_stime,
                   tree_sum_kb=sampler.peak.sum_kb, tree_pss_kb=sampler.peak.pss_sum_kb,
                   max_process_kb=max(sampler.peak.max_process_kb, usage.ru_maxrss),
                   samples=sampler.peak.samples,
                   cpu_by_process=_cpu_by_name(sampler.cpu))
        if out.get('first') is not None:
            out['startup'] = out['first'] - t_launch
            out['after_run'] = t_exit - out['last']
        return out


def _cpu_by_name(cpu: dict[int, tuple[str, float]]) -> dict[str, float]:
    """CPU seconds per process name (the last sample before each process ended)."""
    out: dict[str, float] = {}
    for name, seconds in cpu.values():
        out[name] = out.get(name, 0.0) + seconds
    return out


def _kill_group(pid: int) -> None:
    try:
        os.killpg(pid, signal.SIGKILL)    # the worker's own session (start_new_session)
    except ProcessLookupError:
        pass


# --- the modes ------------------------------------------------------------------------------
def mode_task(mode: str, args: argparse.Namespace, domains: dict[str, int],
              description: Path | None, reference: dict[str, Path]) -> tuple[str, dict, str]:
    """(task, config, code) of one run of ``mode``."""
    code = 'old' if mode.startswith('old-') else 'new'
    base = mode[4:] if code == 'old' else mode
    if base in ('no-ros', 'no-ros-osqp'):
        return 'noros', {'solver': 'osqp' if base == 'no-ros-osqp' else 'closed_form',
                         'duration': args.duration, 'loops': NO_ROS_LOOPS}, code
    if base in ('in-process', 'processes'):
        cfg = {'code': code, 'mode': base, 'out': None, 'domain': domains[mode],
               'timeout': args.timeout, 'duration': args.duration}
        if code in reference:
            cfg['reference'] = str(reference[code])
        return 'graph', cfg, code
    if base in ('floor-in-process', 'floor-processes'):
        return 'floor', {'mode': base[len('floor-'):], 'description': str(description),
                         'domain': domains[mode], 'timeout': args.timeout,
                         'workdir': None}, 'new'
    raise ValueError(mode)


def run_line(mode: str, r: dict) -> str:
    if r.get('error'):
        return f'FAILED: {r["error"]}'
    if 'loop_wall' in r:
        return (f"loop {r['loop_wall']:.3f} s ({r['sim_time'] / r['loop_wall']:.1f}x), "
                f"peak {r['maxrss_kb'] / 1024:.0f} MB")
    rm = r.get('round_ms') or {}
    parts = [f"end to end {r['wall']:.2f} s", f"start-up {r.get('startup', float('nan')):.2f} s",
             f"run {r.get('run_time') or float('nan'):.2f} s",
             f"round p50 {rm.get('p50', float('nan')):.3f} ms",
             f"tree {r['tree_sum_kb'] / 1024:.0f} MB"]
    if r.get('read_back') is not None:
        parts.append(f"read-back {r['read_back']:.2f} s")
    if not r.get('complete', False):
        parts.append('INCOMPLETE /clock sequence')
    if r.get('late_join'):
        parts.append(f"monitor matched late: {r['late_join']} steps replayed")
    same = r.get('same_as_no_ros')
    if same is not None and not same['identical']:
        parts.append(f"record DIFFERS from no-ROS ({', '.join(same['differing'][:3])})")
    return ', '.join(parts)


def summarize_mode(mode: str, runs: list[dict]) -> dict:
    ok = [r for r in runs if not r.get('error')]
    out: dict[str, Any] = {'label': LABELS.get(mode, mode), 'runs': len(runs),
                           'failed': len(runs) - len(ok)}
    if not ok:
        out['error'] = runs[0].get('error') if runs else 'not run'
        return out
    sim = ok[0]['sim_time']
    out['sim_time'] = sim
    if 'loop_wall' in ok[0]:
        walls = [r['loop_wall'] for r in ok]
        out.update(loop_wall=spread(walls), real_time_factor=spread(sim / w for w in walls),
                   step_us=spread(w / r['steps'] * 1e6 for w, r in zip(walls, ok)),
                   peak_mb=max(r['maxrss_kb'] for r in ok) / 1024,
                   process_wall=spread(r['wall'] for r in ok),
                   stdout_lines=ok[0].get('stdout_lines'))
        return out
    out.update(
        end_to_end=spread(r['wall'] for r in ok),
        real_time_factor_end_to_end=spread(sim / r['wall'] for r in ok),
        startup=spread(r.get('startup') for r in ok),
        run_time=spread(r.get('run_time') for r in ok),
        real_time_factor_run=spread(sim / r['run_time'] for r in ok if r.get('run_time')),
        after_run=spread(r.get('after_run') for r in ok),
        round_p50_ms=spread((r.get('round_ms') or {}).get('p50') for r in ok),
        round_p99_ms=spread((r.get('round_ms') or {}).get('p99') for r in ok),
        round_mean_ms=spread((r.get('round_ms') or {}).get('mean') for r in ok),
        first_round_ms=spread((r.get('round_ms') or {}).get('first_ms') for r in ok),
        cpu=spread(r['cpu'] for r in ok),
        tree_sum_mb=max(r['tree_sum_kb'] for r in ok) / 1024,
        tree_pss_mb=max(r['tree_pss_kb'] for r in ok) / 1024,
        max_process_mb=max(r['max_process_kb'] for r in ok) / 1024,
        complete=all(r.get('complete') for r in ok),
        late_join_steps_max=max(r.get('late_join') or 0 for r in ok),
        cpu_by_process={name: spread(r['cpu_by_process'].get(name) for r in ok)
                        for name in ok[0].get('cpu_by_process', {})})
    if any(r.get('read_back') is not None for r in ok):
        out['read_back'] = spread(r.get('read_back') for r in ok)
    if any(r.get('bag_messages') for r in ok):
        out['bag_write'] = spread(r.get('bag_write') for r in ok if r.get('bag_messages'))
        out['bag_close'] = spread(r.get('bag_close') for r in ok if r.get('bag_messages'))
        out['bag_write_us_per_message'] = spread(
            r['bag_write'] / r['bag_messages'] * 1e6 for r in ok if r.get('bag_messages'))
    rec = [r['recorder']['wall_time'] for r in ok if (r.get('recorder') or {}).get('wall_time')]
    if rec:
        out['recorder_wall'] = spread(rec)
    same = [r['same_as_no_ros'] for r in ok if r.get('same_as_no_ros') is not None]
    if same:
        if all(s['identical'] for s in same):
            out['record_identical_to_no_ros'] = 'yes'
        elif all(s['data_identical'] for s in same):
            diff = max(s['stamps_max_abs_diff'] for s in same)
            out['record_identical_to_no_ros'] = f'data yes, stamps differ by up to {diff:.1e} s'
        else:
            out['record_identical_to_no_ros'] = 'NO'
    metrics = [r['metrics'] for r in ok if r.get('metrics')]
    if metrics:
        out['metrics'] = metrics[0]
        out['metrics_same_in_every_run'] = all(m == metrics[0] for m in metrics)
    return out


def floor_ratios(results: dict[str, list[dict]], mode: str) -> dict | None:
    """Paired ratios of ``mode``'s runs to the floor's runs of the same round."""
    floor = FLOOR_OF.get(mode)
    if floor not in results or mode not in results:
        return None
    pairs = [(a, b) for a, b in zip(results[mode], results[floor])
             if not a.get('error') and not b.get('error')]
    if not pairs:
        return None

    def get(r: dict, key: str) -> float | None:
        if key in ('p50', 'p99', 'mean'):
            return (r.get('round_ms') or {}).get(key)
        return r.get(key)

    out = {'floor': floor}
    for key, name in (('wall', 'end_to_end'), ('run_time', 'run'), ('startup', 'startup'),
                      ('p50', 'round_p50'), ('mean', 'round_mean'), ('p99', 'round_p99')):
        out[name] = benchlib.paired_ratios([get(a, key) for a, _ in pairs],
                                           [get(b, key) for _, b in pairs])
    # the work per round that is not messaging: (run - floor run) / rounds
    out['excess_ms_per_round'] = spread(
        (a['run_time'] - b['run_time']) / (a['steps'] - 1) * 1e3 for a, b in pairs
        if a.get('run_time') and b.get('run_time') and a.get('steps', 0) > 1)
    out['excess_end_to_end_s'] = spread(a['wall'] - b['wall'] for a, b in pairs)
    return out


# --- the no-ROS loop against the pre-restructure loop, in pairs -----------------------------
def no_ros_pairs(runner: Runner, args: argparse.Namespace) -> dict:
    """``--no-ros-pairs`` back-to-back pairs of a pre-restructure and a current no-ROS worker
    (which one goes first alternates): the rounds put minutes of graph runs between the two
    no-ROS modes, and a shared machine drifts over minutes, so the "no slower" target is read
    from the per-pair ratios (each worker reports its fastest of NO_ROS_LOOPS loops)."""
    cfg = {'solver': 'closed_form', 'duration': args.duration, 'loops': NO_ROS_LOOPS}
    pairs = []
    for i in range(args.no_ros_pairs):
        order = ('old', 'new') if i % 2 == 0 else ('new', 'old')
        walls = {code: runner.run('noros', cfg, code, f'pair{i}-{code}').get('loop_wall')
                 for code in order}
        pairs.append({'first': order[0], 'old': walls['old'], 'new': walls['new']})
        runner.log(f"  pair {i + 1}: new {walls['new'] or float('nan'):.3f} s, old "
                   f"{walls['old'] or float('nan'):.3f} s")
    ratios = benchlib.paired_ratios([p['new'] for p in pairs], [p['old'] for p in pairs])
    return {'pairs': pairs, 'ratio': ratios,
            'new_faster': sum(1 for p in pairs if p['new'] and p['old'] and p['new'] < p['old'])}


# --- memory case ----------------------------------------------------------------------------
def memory_case(runner: Runner, args: argparse.Namespace, domains: dict[str, int]) -> dict:
    """Peak RSS per mode at two durations, and its growth per step.

    ``--memory-repeats`` rounds; a peak varies by a few MB from run to run (thread stacks,
    DDS, the heap's layout), which over 36,000 steps is about 100 bytes per step, so each
    round gives one growth per mode and the median of the rounds is reported."""
    short, long_ = args.memory_durations
    codes = ['new'] + (['old'] if args.old else [])
    out: dict[str, Any] = {'durations': [short, long_], 'repeats': args.memory_repeats,
                           'modes': {}}
    peaks: dict[str, list[dict[float, dict]]] = {}
    for round_ in range(args.memory_repeats):
        for code in codes:
            prefix = '' if code == 'new' else 'old-'
            this: dict[str, dict[float, dict]] = {}
            for duration in (short, long_):
                steps = int(round(duration / 0.01))
                r = runner.run('noros', {'solver': 'closed_form', 'duration': duration}, code,
                               f'{prefix}memory-no-ros-{duration:g}')
                this.setdefault(prefix + 'no-ros', {})[duration] = _peak(r, steps)
                # no per-step timing here: it is the benchmark's, not the launcher's memory
                g = runner.run('graph', {'code': code, 'mode': 'in-process', 'out': None,
                                         'domain': domains['memory'], 'timeout': args.timeout,
                                         'duration': duration, 'time_rounds': False}, code,
                               f'{prefix}memory-in-process-{duration:g}',
                               timeout=args.timeout * 4 + 120)
                this.setdefault(prefix + 'in-process', {})[duration] = _peak(g, steps)
                bag = Path(g['folder']) / 'out' / 'bag'
                a = _analyze(runner, code, bag, Path(g['folder']) / 'analysis')
                this.setdefault(prefix + 'quad-analyze', {})[duration] = _peak(a, steps)
                runner.log(f"  round {round_ + 1} {code} {duration:g} s: no-ROS {_mb(r)} MB, "
                           f"in-process {_mb(g)} MB, quad-analyze {_mb(a)} MB")
                if not args.keep_runs:
                    shutil.rmtree(g['folder'], ignore_errors=True)
            for mode, by_d in this.items():
                peaks.setdefault(mode, []).append(by_d)
    for mode, rounds in peaks.items():
        errors = [x['error'] for by_d in rounds for x in by_d.values() if x.get('error')]
        entry: dict[str, Any] = {'errors': errors}
        if not errors:
            growths = [benchlib.growth_per_step(b[short]['mb'] * 1024, b[long_]['mb'] * 1024,
                                                b[short]['steps'], b[long_]['steps'])
                       for b in rounds]
            entry.update(
                peak_mb={f'{d:g}': float(statistics.median([b[d]['mb'] for b in rounds]))
                         for d in (short, long_)},
                peak_mb_runs={f'{d:g}': [b[d]['mb'] for b in rounds] for d in (short, long_)},
                wall_s={f'{d:g}': float(statistics.median([b[d]['wall'] for b in rounds]))
                        for d in (short, long_)},
                growth_bytes_per_step=float(statistics.median(growths)),
                growth_bytes_per_step_runs=growths)
        out['modes'][mode] = entry
    return out


def _mb(r: dict) -> str:
    return 'failed' if r.get('error') else f"{r['wait4_maxrss_kb'] / 1024:.0f}"


def _peak(r: dict, steps: int) -> dict:
    """A memory run's peak; a run that did not finish cleanly is an error, not a peak."""
    error = r.get('error')
    if error is None and r.get('returncode') not in (None, 0):
        error = f"the launcher exited with {r['returncode']}"
    return {'mb': r['wait4_maxrss_kb'] / 1024, 'steps': steps + 1, 'wall': r['wall'],
            'error': error}


def _analyze(runner: Runner, code: str, bag: Path, out: Path) -> dict:
    """quad-analyze (figures and metrics) of one bag in a fresh process: peak RSS, wall."""
    layered = code == 'new' or (runner.args.old / 'src' / 'quad_analysis').is_dir()
    module = 'quad_analysis.analyze' if layered else 'quad_bringup.analyze'
    env = runner.env_new if code == 'new' else runner.env_old
    log = out.with_suffix('.log')
    with open(log, 'wb') as f:
        t0 = time.perf_counter()
        proc = subprocess.Popen([sys.executable, '-m', module, str(bag), '--out', str(out)],
                                stdout=f, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                env=env, cwd=str(ROOT))
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - t0
    r = {'wait4_maxrss_kb': usage.ru_maxrss, 'wall': wall}
    if os.waitstatus_to_exitcode(status) != 0:
        r['error'] = log.read_text(errors='replace').strip().splitlines()[-1:]
    return r


# --- report ---------------------------------------------------------------------------------
def machine_info() -> dict[str, Any]:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path('/proc/cpuinfo').read_text().splitlines():
            if line.lower().startswith('model name'):
                cpu = line.split(':', 1)[1].strip()
                break
    except OSError:
        pass
    versions = {}
    for dist in ('ros-jazzy-rclpy', 'numpy', 'scipy', 'osqp', 'rosbags', 'mcap'):
        try:
            versions[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            versions[dist] = None
    return {'cpu_model': cpu, 'cores': os.cpu_count(), 'python': platform.python_version(),
            'platform': platform.platform(), 'packages': versions,
            'rmw_implementation': os.environ.get('RMW_IMPLEMENTATION', 'default (fastrtps)'),
            'executor': 'events (quad_ros.node_main.make_executor, spin_once)'}


def targets(doc: dict) -> dict:
    modes, ratios, out = doc['modes'], doc['floor_ratios'], {}
    for mode, limit in TARGET_FLOOR_RATIO.items():
        e2e = (ratios.get(mode) or {}).get('end_to_end')
        out[f'{mode} end to end <= {limit:g}x floor'] = {
            'measured': e2e['median'] if e2e else None,
            'met': bool(e2e and e2e['median'] <= limit)}
    rtf = (modes.get('no-ros') or {}).get('real_time_factor')
    out[f'no-ros >= {TARGET_NO_ROS_RTF:g}x real time'] = {
        'measured': rtf['median'] if rtf else None,
        'met': bool(rtf and rtf['median'] >= TARGET_NO_ROS_RTF)}
    old = (modes.get('old-no-ros') or {}).get('loop_wall')
    new = (modes.get('no-ros') or {}).get('loop_wall')
    if old and new:
        out['no-ros loop not slower than before the restructure (round medians)'] = {
            'measured': new['median'] / old['median'], 'met': new['median'] <= old['median']}
    paired = (doc.get('no_ros_pairs') or {}).get('ratio')
    if paired:
        out['no-ros loop not slower than before the restructure (median of paired ratios)'] = {
            'measured': paired['median'], 'met': paired['median'] <= 1.0}
    tree = (modes.get('processes') or {}).get('tree_sum_mb')
    out[f'processes tree <= {TARGET_TREE_MB:g} MB (RSS sum)'] = {
        'measured': tree, 'met': bool(tree and tree <= TARGET_TREE_MB)}
    floor_tree = (modes.get('floor-processes') or {}).get('tree_sum_mb')
    if floor_tree:
        out[f'for reference: the floor tree <= {TARGET_TREE_MB:g} MB (RSS sum)'] = {
            'measured': floor_tree, 'met': floor_tree <= TARGET_TREE_MB}
    mem = (doc.get('memory') or {}).get('modes', {})
    for mode in ('no-ros', 'in-process', 'quad-analyze'):
        g = (mem.get(mode) or {}).get('growth_bytes_per_step')
        out[f'{mode} growth <= {TARGET_GROWTH_BYTES / 1024:g} KB/step'] = {
            'measured': g, 'met': g is not None and g <= TARGET_GROWTH_BYTES}
    long_ = (doc.get('memory') or {}).get('durations', [None, None])[1]
    for mode, limit in (TARGET_PEAK_400_MB.items() if long_ == 400 else ()):
        peak = ((mem.get(mode) or {}).get('peak_mb') or {}).get(f'{long_:g}') if long_ else None
        out[f'{mode} {long_:g} s peak <= {limit:g} MB'] = {
            'measured': peak, 'met': peak is not None and peak <= limit}
    return out


def _f(x: float | None, fmt: str) -> str:
    return '-' if x is None else format(x, fmt)


def _ratio_text(r: dict | None, key: str) -> str:
    s = (r or {}).get(key)
    return fmt_spread(s, '.2f') + 'x' if s else '-'


def markdown(doc: dict) -> str:
    m, modes, ratios = doc['machine'], doc['modes'], doc['floor_ratios']
    la = lambda v: ' / '.join(f'{x:.2f}' for x in v)  # noqa: E731
    lines = [
        '# Benchmark: paper scenario (Dryden wind), graph modes against the messaging floor', '',
        f"Generated by `{doc['command']}` on {doc['date']}.", '',
        f"Machine: {m['cpu_model']}, {m['cores']} cores, Python {m['python']}, rclpy "
        f"{m['packages'].get('ros-jazzy-rclpy')} (Fast DDS, loopback/shared-memory profile), "
        f"executor {m['executor']}. Load average (1 / 5 / 15 min) at the start "
        f"{la(doc['load_average_start'])}, at the end {la(doc['load_average_end'])}; other "
        'jobs shared the machine.', '',
        f"{doc['settings']['simulated_s']:g} s simulated ({doc['settings']['steps']} steps); "
        f"{doc['settings']['warmup']} warm-up round, then {doc['settings']['repeats']} "
        'measured rounds over all modes, interleaved; median (min-max) over the rounds. '
        'Ratios to the floor pair the runs of one round. The floor is the real graph '
        '(the nodes by name and namespace, the topics, message types and sizes, QoS, '
        '`use_sim_time`, the events executor, the start-up gate) with no computation, '
        'described from the nodes the launcher built in this run.', '',
        '## Graph modes and the floor', '',
        '| mode | end to end (s) | x floor | lockstep round p50 / p99 (ms) | round p50 x floor '
        '| run (s) | not messaging, per round (ms) | real-time factor of the run | start-up (s) '
        '| after the run (s) | peak memory: RSS sum / PSS sum / largest process RSS (MB) |',
        '|---|---|---|---|---|---|---|---|---|---|---|']
    for mode in ('floor-in-process', 'in-process', 'old-in-process', 'floor-processes',
                 'processes', 'old-processes'):
        s = modes.get(mode)
        if not s:
            continue
        if s.get('error'):
            lines.append(f"| {s['label']} | failed: {s['error'][:80]} ||||||||||")
            continue
        r = ratios.get(mode)
        lines.append(
            f"| {s['label']} | {fmt_spread(s['end_to_end'], '.2f')} | "
            f"{_ratio_text(r, 'end_to_end') if r else '1 (floor)'} | "
            f"{_f((s['round_p50_ms'] or {}).get('median'), '.3f')} / "
            f"{_f((s['round_p99_ms'] or {}).get('median'), '.2f')} | "
            f"{_ratio_text(r, 'round_p50') if r else '1'} | "
            f"{fmt_spread(s['run_time'], '.2f')} | "
            f"{fmt_spread((r or {}).get('excess_ms_per_round'), '.3f') if r else '-'} | "
            f"{fmt_spread(s['real_time_factor_run'], '.1f')} | "
            f"{fmt_spread(s['startup'], '.2f')} | {fmt_spread(s['after_run'], '.2f')} | "
            f"{s['tree_sum_mb']:.0f} / {s['tree_pss_mb']:.0f} / {s['max_process_mb']:.0f} |")
    lines += ['', 'Bag and recorder (graph modes):', '',
              '| mode | bag read back (s) | bag writes in the recorder (s, us per message) | '
              'bag close (s) | recorder first to last message (s) | CPU time of the tree (s) |',
              '|---|---|---|---|---|---|']
    for mode in GRAPH_MODES + ('floor-in-process', 'floor-processes'):
        s = modes.get(mode)
        if not s or s.get('error'):
            continue
        if s.get('bag_write'):
            bw = (f"{fmt_spread(s['bag_write'], '.2f')} "
                  f"({fmt_spread(s['bag_write_us_per_message'], '.1f')})")
        else:
            bw = '- (in the recorder process)' if 'processes' in mode else '-'
        lines.append(f"| {s['label']} | {fmt_spread(s.get('read_back'), '.2f')} | {bw} | "
                     f"{fmt_spread(s.get('bag_close'), '.3f')} | "
                     f"{fmt_spread(s.get('recorder_wall'), '.2f')} | "
                     f"{fmt_spread(s['cpu'], '.1f')} |")
    lines += ['', 'CPU seconds per process (sampled from /proc every '
              f"{doc['settings']['sample_period']:g} s; median over the rounds):", '']
    for mode in ('in-process', 'floor-in-process', 'processes', 'floor-processes',
                 'old-processes'):
        s = modes.get(mode)
        if not s or s.get('error') or not s.get('cpu_by_process'):
            continue
        parts = sorted(((v['median'], k) for k, v in s['cpu_by_process'].items() if v),
                       reverse=True)
        lines.append(f"- {s['label']}: " + ', '.join(f'{k} {v:.1f}' for v, k in parts))
    lines += ['', '## No-ROS loop', '',
              '| mode | loop wall (s) | real-time factor | per step (us) | peak RSS (MB) |',
              '|---|---|---|---|---|']
    for mode in ('no-ros', 'no-ros-osqp', 'old-no-ros'):
        s = modes.get(mode)
        if not s or s.get('error'):
            continue
        lines.append(f"| {s['label']} | {fmt_spread(s['loop_wall'], '.3f')} | "
                     f"{fmt_spread(s['real_time_factor'], '.1f')} | "
                     f"{fmt_spread(s['step_us'], '.1f')} | {s['peak_mb']:.0f} |")
    mem = doc.get('memory')
    if mem:
        a, b = mem['durations']
        lines += ['', f'## Memory: peak RSS at {a:g} s and {b:g} s simulated', '',
                  f'| mode | peak at {a:g} s (MB) | peak at {b:g} s (MB) | growth per step '
                  '(bytes): median (each round) | wall at the longer run (s) |',
                  '|---|---|---|---|---|']
        for mode, e in mem['modes'].items():
            if e['errors']:
                lines.append(f"| {mode} | failed: {'; '.join(map(str, e['errors']))[:80]} ||||")
                continue
            runs = ', '.join(f'{g:.0f}' for g in e.get('growth_bytes_per_step_runs', []))
            lines.append(f"| {mode} | {e['peak_mb'][f'{a:g}']:.0f} | "
                         f"{e['peak_mb'][f'{b:g}']:.0f} | {e['growth_bytes_per_step']:.0f} "
                         f"({runs}) | {e['wall_s'][f'{b:g}']:.1f} |")
        lines += ['', 'Peak RSS is `ru_maxrss` of the process (`wait4`): the no-ROS loop '
                  'process (imports included), the in-process launcher (run, bag read back, '
                  'metrics, record.npz), `quad-analyze` with its figures. Growth = (peak at '
                  'the longer run - peak at the shorter) / the difference in steps, per round '
                  f"of both runs; peaks and growth are medians of {mem.get('repeats', 1)} "
                  'rounds. The in-process runs have no per-step timing (the speed runs\' '
                  '/clock monitor).']
    rs = doc.get('restamp')
    if rs:
        lines += ['', '## The floor\'s messages', '',
                  f"Restamping every message a step publishes costs "
                  f"{rs['restamp_us_per_step']:.1f} us per step in the floor (two slices and a "
                  f"`struct.pack` per message); encoding them with the real encoders "
                  f"(`quad_ros.codecs.topic_encoder`) would cost {rs['encode_us_per_step']:.1f} "
                  'us. Sizes (bytes): ' + ', '.join(
                      f"`{t}` {e['bytes']}" for t, e in rs['topics'].items()) + '.']
    mp = doc.get('mpc')
    if mp:
        lines += ['', '## MPC solve time (every first move of a no-ROS run)', '',
                  '| solver | calls | p50 (us) | p90 (us) | p99 (us) | max (us) |',
                  '|---|---|---|---|---|---|']
        for key, label in (('closed_form', 'closed form `LinearMPC.first_move`'),
                           ('osqp', 'OSQP `ConstrainedMPC.first_move`')):
            s = (mp.get(key) or {}).get('solve_us')
            if s:
                lines.append(f"| {label} | {s['count']} | {s['p50']:.2f} | {s['p90']:.2f} | "
                             f"{s['p99']:.2f} | {s['max']:.1f} |")
    lines += ['', '## Results and targets', '']
    ident = doc.get('identical', {})
    if ident:
        lines.append('Records bit for bit equal to the no-ROS loop of the same code: ' + ', '.join(
            f'{mode} {v}' for mode, v in ident.items()) + '.')
    pairs = doc.get('no_ros_pairs')
    if pairs and pairs.get('ratio'):
        r = pairs['ratio']
        lines.append(f"No-ROS loop against the pre-restructure loop in {len(pairs['pairs'])} "
                     f"back-to-back worker pairs (`--no-ros-pairs`): time ratio median "
                     f"{r['median']:.3f} ({r['min']:.3f}-{r['max']:.3f}), the current loop "
                     f"faster in {pairs['new_faster']} of them.")
    if doc.get('anchor'):
        lines.append('Anchor metrics (rmse_3d_after_5s, max_error_wind, control_effort) equal '
                     'to quad_analysis/anchor.py (the pre-restructure modes build their gains '
                     'with BLAS and are not held to it): ' + ', '.join(
                         f"{mode} {'yes' if v else 'NO'}" for mode, v in doc['anchor'].items())
                     + '.')
    lines += ['', '| target | measured | met |', '|---|---|---|']
    for name, t in doc['targets'].items():
        lines.append(f"| {name} | {_f(t['measured'], '.3g')} | {'yes' if t['met'] else 'no'} |")
    lines += ['', '## How it is measured', '',
              '- Every run is a fresh process (`benchmarks/worker.py`). Graph modes call the '
              'real launcher (`quad_bringup.launch.main`) in that process; its /clock monitor '
              'is replaced by a subclass that notes `time.perf_counter()` per step before '
              'its own callback (no extra subscription). A lockstep round is step k to k + 1 '
              'on /clock; round 0 to 1 is left out of the percentiles. A monitor that matched '
              'the plant after the run began gets the steps it missed as one burst of '
              'transient-local history: that burst is not counted as rounds, and step 0\'s '
              'time is extrapolated from the live rounds (`late_join` in the JSON).',
              '- End to end: the benchmark\'s `perf_counter` before starting the worker to its '
              'exit (interpreter start-up, imports, discovery, the run, shutdown, reading the '
              'bag back, metrics, record.npz). Start-up: to step 0 on /clock. After the run: '
              'last step to exit.',
              '- The floor (`benchmarks/floor.py`): each node counts its step inputs and, '
              'once it holds one of each, publishes the real step-0 bytes of its outputs '
              'restamped to the step; the source publishes step 0 once each of its publishers '
              'has matched every subscription of its topic and the recorder\'s announcement '
              'arrived; the recorder stand-in counts and writes nothing. The same timed '
              'monitor runs in the floor\'s launching process.',
              '- Memory: RSS of the worker\'s process tree sampled every '
              f"{doc['settings']['sample_period']:g} s (sum over the processes; largest "
              'single process, with the exact `ru_maxrss` of `wait4`).',
              '- Where the time goes: docs/performance.md.', '']
    return '\n'.join(lines)


def print_summary(doc: dict, log: Callable[[str], None]) -> None:
    modes, ratios = doc['modes'], doc['floor_ratios']
    log('')
    log(f"{'mode':40} {'end to end s':>20} {'x floor':>18} {'round p50 ms':>13} "
        f"{'x floor':>8} {'tree MB':>8}")
    for mode in NEW_MODES + OLD_MODES:
        s = modes.get(mode)
        if not s:
            continue
        if s.get('error'):
            log(f"{s['label']:40} failed: {s['error'][:100]}")
            continue
        if 'loop_wall' in s:
            log(f"{s['label']:40} loop {fmt_spread(s['loop_wall'], '.3f'):>15}   "
                f"{fmt_spread(s['real_time_factor'], '.1f')}x real time, {s['peak_mb']:.0f} MB")
            continue
        r = ratios.get(mode) or {}
        log(f"{s['label']:40} {fmt_spread(s['end_to_end'], '.2f'):>20} "
            f"{(_ratio_text(r, 'end_to_end') if r else '-'):>18} "
            f"{_f((s['round_p50_ms'] or {}).get('median'), '.3f'):>13} "
            f"{(_ratio_text(r, 'round_p50') if r else '-'):>8} {s['tree_sum_mb']:>8.0f}")
    mem = doc.get('memory')
    if mem:
        for mode, e in mem['modes'].items():
            if not e['errors']:
                log(f"memory {mode:28} peaks {e['peak_mb']} MB, growth "
                    f"{e['growth_bytes_per_step']:.0f} bytes/step")
    for name, t in doc['targets'].items():
        log(f"target {name}: {_f(t['measured'], '.3g')} {'met' if t['met'] else 'MISSED'}")


# --- main -----------------------------------------------------------------------------------
def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog='Writes benchmark.json and benchmark.md into --out.')
    ap.add_argument('--repeats', type=int, default=5, help='measured rounds (default 5)')
    ap.add_argument('--warmup', type=int, default=1, help='unmeasured rounds first (default 1)')
    ap.add_argument('--out', type=Path, default=ROOT / 'docs',
                    help='folder for benchmark.json and benchmark.md (default docs)')
    ap.add_argument('--modes', nargs='+', metavar='MODE',
                    help='modes, space or comma separated (default: all; old-* need --old)')
    ap.add_argument('--old', type=Path, metavar='DIR',
                    help='a checkout of the code to compare with (its src/* packages), e.g. '
                         'a worktree of the pre-restructure commit')
    ap.add_argument('--duration', type=float,
                    help='simulated seconds of the speed runs (default: the scenario, 40 s)')
    ap.add_argument('--memory-durations', default='40,400', metavar='SHORT,LONG',
                    help="simulated seconds of the memory case (default 40,400; 'off' skips it)")
    ap.add_argument('--memory-repeats', type=int, default=3,
                    help='rounds of the memory case; the median is reported (default 3)')
    ap.add_argument('--no-mpc', action='store_true', help='skip the MPC solve times')
    ap.add_argument('--no-ros-pairs', type=int, default=8, metavar='N',
                    help='with --old: N back-to-back pairs of pre-restructure and current '
                         'no-ROS workers for the "no slower" target (0: none)')
    ap.add_argument('--domain-id', type=int,
                    default=int(os.environ.get('QUAD_BENCH_DOMAIN',
                                               os.environ.get('QUAD_TEST_DOMAIN_BASE', '85'))),
                    help='first ROS domain ID; the benchmark uses this and the next 8 '
                         '(default QUAD_BENCH_DOMAIN, else QUAD_TEST_DOMAIN_BASE, else 85)')
    ap.add_argument('--timeout', type=float, default=300.0,
                    help='wall-clock limit of each graph run (default 300 s)')
    ap.add_argument('--sample-period', type=float, default=0.1,
                    help='RSS sampling period of the process trees (default 0.1 s)')
    ap.add_argument('--keep-runs', type=Path, metavar='DIR',
                    help="keep every run's folder (logs, bags, results) under DIR")
    args = ap.parse_args(argv)
    chosen = ([m for item in args.modes for m in item.split(',') if m] if args.modes else
              list(NEW_MODES) + (list(OLD_MODES) if args.old else []))
    known = NEW_MODES + OLD_MODES
    bad = [m for m in chosen if m not in known]
    if bad:
        ap.error(f"unknown mode(s) {', '.join(bad)} (choose from {', '.join(known)})")
    if any(m in OLD_MODES for m in chosen) and not args.old:
        ap.error('old-* modes need --old DIR')
    if args.old and not (args.old / 'src').is_dir():
        ap.error(f'--old {args.old}: no src/ folder there')
    args.modes = [m for m in known if m in chosen]
    if args.repeats < 1 or args.warmup < 0 or args.memory_repeats < 1:
        ap.error('--repeats and --memory-repeats must be >= 1, --warmup >= 0')
    if args.duration is not None and not args.duration > 0:
        ap.error('--duration must be > 0')
    if args.memory_durations.strip().lower() == 'off':
        args.memory_durations = None
    else:
        try:
            a, b = (float(x) for x in args.memory_durations.split(','))
        except ValueError:
            ap.error(f'--memory-durations {args.memory_durations!r}: expected SHORT,LONG')
        if not 0 < a < b:
            ap.error('--memory-durations: expected 0 < SHORT < LONG')
        args.memory_durations = (a, b)
    if not 0 <= args.domain_id <= 232 - 9:
        ap.error('--domain-id must leave room for 9 domains below 233')
    return args


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)

    def log(msg: str) -> None:
        print(msg, flush=True)

    command = shlex.join(['benchmarks/bench.py', *(sys.argv[1:] if argv is None else argv)])
    doc: dict[str, Any] = {
        'command': command,
        'date': _dt.datetime.now().astimezone().isoformat(timespec='seconds'),
        'machine': machine_info(), 'load_average_start': list(os.getloadavg()),
        'settings': {'repeats': args.repeats, 'warmup': args.warmup,
                     'duration_override': args.duration, 'modes': args.modes,
                     'old': str(args.old) if args.old else None,
                     'sample_period': args.sample_period,
                     'memory_durations': args.memory_durations},
        'modes': {}}
    log(f"machine: {doc['machine']['cpu_model']}, {doc['machine']['cores']} cores, load "
        f"{' '.join(f'{x:.2f}' for x in doc['load_average_start'])}")
    domains = {m: args.domain_id + i for i, m in enumerate(
        ('in-process', 'processes', 'floor-in-process', 'floor-processes', 'old-in-process',
         'old-processes', 'memory', 'describe'))}
    work = args.keep_runs or Path(tempfile.mkdtemp(prefix='quad-bench-'))
    work.mkdir(parents=True, exist_ok=True)
    runner = Runner(args, work, log)
    results: dict[str, list[dict]] = {m: [] for m in args.modes}
    try:
        # references for the bit-for-bit check, and the graph description for the floor
        reference: dict[str, Path] = {}
        for code in ['new'] + (['old'] if args.old else []):
            ref = work / f'reference-{code}.npz'
            r = runner.run('noros', {'solver': 'closed_form', 'duration': args.duration,
                                     'save': str(ref)}, code, f'reference-{code}')
            if r.get('error'):
                log(f'  no-ROS reference ({code}) FAILED: {r["error"]}')
            else:
                reference[code] = ref
        description = work / 'graph.json'
        log('describing the real in-process graph for the floor (unmeasured run):')
        d = runner.run('graph', {'code': 'new', 'mode': 'in-process', 'out': None,
                                 'domain': domains['describe'], 'timeout': args.timeout,
                                 'duration': args.duration, 'describe': str(description)},
                       'new', 'describe')
        if d.get('error'):
            log(f'  FAILED: {d["error"]}; the floor modes are skipped')
            description = None
        else:
            log(f"  nodes {', '.join(d['described_nodes'])}; {run_line('in-process', d)}")
        doc['settings']['simulated_s'] = d.get('sim_time')
        doc['settings']['steps'] = (d.get('last_step', -1) + 1) if d.get('last_step') else None
        modes = [m for m in args.modes if description is not None or not m.startswith('floor')]
        rounds = [(f'warm-up {i + 1}', False) for i in range(args.warmup)] + [
            (f'round {i + 1}', True) for i in range(args.repeats)]
        for index, (label, measured) in enumerate(rounds):
            shift = index % len(modes)
            order = modes[shift:] + modes[:shift]
            log(f'{label} ({", ".join(order)}):')
            for mode in order:
                task, cfg, code = mode_task(mode, args, domains, description, reference)
                r = runner.run(task, cfg, code, mode)
                log(f'  {mode}: {run_line(mode, r)}')
                if measured:
                    results[mode].append(r)
                if not args.keep_runs:
                    shutil.rmtree(r['folder'], ignore_errors=True)
        if description is not None:
            doc['restamp'] = runner.run('restamp', {'description': str(description)},
                                        'new', 'restamp')
            doc['graph_description'] = json.loads(description.read_text())
            for msg in doc['graph_description']['messages'].values():
                msg.pop('hex', None)
        if not args.no_mpc:
            log('MPC solve times:')
            doc['mpc'] = {s: runner.run('mpc', {'solver': s, 'duration': args.duration},
                                        'new', f'mpc-{s}') for s in ('closed_form', 'osqp')}
            for s, r in doc['mpc'].items():
                if r.get('solve_us'):
                    log(f"  {s}: p50 {r['solve_us']['p50']:.2f} us, p99 "
                        f"{r['solve_us']['p99']:.2f} us ({r['solve_us']['count']} calls)")
        if args.old is not None and args.no_ros_pairs:
            log(f'no-ROS loop against the pre-restructure loop, {args.no_ros_pairs} pairs:')
            doc['no_ros_pairs'] = no_ros_pairs(runner, args)
        if args.memory_durations:
            log(f'memory case ({args.memory_durations[0]:g} s and '
                f'{args.memory_durations[1]:g} s):')
            doc['memory'] = memory_case(runner, args, domains)
    finally:
        if not args.keep_runs:
            shutil.rmtree(work, ignore_errors=True)
    doc['load_average_end'] = list(os.getloadavg())
    doc['modes'] = {m: summarize_mode(m, results[m]) for m in results}
    for m in doc['modes']:
        doc['modes'][m]['run_results'] = [
            {k: v for k, v in r.items() if k != 'folder'} for r in results[m]]
    doc['floor_ratios'] = {m: floor_ratios(results, m) for m in GRAPH_MODES if m in results}
    doc['floor_ratios'] = {m: r for m, r in doc['floor_ratios'].items() if r}
    doc['identical'] = {m: s['record_identical_to_no_ros'] for m, s in doc['modes'].items()
                        if 'record_identical_to_no_ros' in s}
    if args.duration is None:
        # the pre-restructure code builds its gains with BLAS: its last digits are the
        # kernel's (quad_analysis.anchor), so only this code's modes are held to the anchor
        doc['anchor'] = {m: all(s['metrics'].get(k) == v for k, v in ANCHOR.items())
                         for m, s in doc['modes'].items()
                         if s.get('metrics') and not m.startswith('old-')}
    doc['targets'] = targets(doc)
    print_summary(doc, log)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / 'benchmark.json').write_text(json.dumps(doc, indent=1) + '\n')
    (args.out / 'benchmark.md').write_text(markdown(doc))
    log(f"wrote {args.out / 'benchmark.json'} and {args.out / 'benchmark.md'}")
    failed = [m for m, s in doc['modes'].items() if s.get('failed')]
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
