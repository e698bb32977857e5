#!/usr/bin/env python3
"""Speed benchmark of the paper scenario (40 s, Dryden wind) in four modes; not a test.

Modes (``--modes``, default all, in this order):

``no-ros-unconstrained``  ``quad_bringup.loop.run(params)`` in this process, closed-form MPC;
                          wall time of the loop only (``rec.meta['run']['wall_time']``).
``no-ros-osqp``           the same with ``mpc_solver: osqp`` (box-constrained MPC by OSQP).
``in-process``            ``ros2_ws/launch.py --in-process`` as a subprocess (recorder on);
                          wall time = the ``wall_time`` the run writes into its
                          ``metrics.json`` (start of the run to its end, no Python start-up),
                          and the whole subprocess wall time.
``processes``             the multi-process launch (one OS process per node), the same.

Each mode runs ``--warmup`` unmeasured runs, then ``--repeats`` measured ones; the report gives
median, min and max of wall time and real-time factor (simulated / wall seconds).  Also:
per-step lockstep latency (graph modes: the plant's ``QUAD_STEP_TIMES`` instrumentation, the
wall time between publishing step k and step k + 1), MPC solve times of the paper's altitude
model (closed form ``LinearMPC.first_move`` vs OSQP ``ConstrainedMPC.first_move`` on the
states and bounds of a no-ROS run), peak memory (``ru_maxrss``: this process for the no-ROS
modes, the largest process of the launched tree for the graph modes, plus the sampled total
RSS of the tree).  Writes ``benchmark.json`` and ``benchmark.md`` into ``--out``.

    .venv/bin/python benchmarks/bench.py                       # everything, about 5-10 min
    .venv/bin/python benchmarks/bench.py --modes no-ros-unconstrained no-ros-osqp --repeats 3

Timings depend on the machine's load: the load average is recorded at start and end.
"""
from __future__ import annotations

import argparse
import contextlib
import datetime as _dt
import json
import math
import os
import platform
import resource
import shlex
import shutil
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from importlib import metadata
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
LAUNCH = ROOT / 'ros2_ws' / 'launch.py'

MODES = ('no-ros-unconstrained', 'no-ros-osqp', 'in-process', 'processes')
#: Minimum real-time factor of each mode (issue 6).
TARGET_RTF = {'no-ros-unconstrained': 50.0, 'no-ros-osqp': 25.0, 'in-process': 20.0,
              'processes': 6.0}
#: OSQP solve time p99 target of the no-ros-osqp mode, seconds.
TARGET_OSQP_P99 = 0.5e-3
OVERRIDES = {'no-ros-unconstrained': {}, 'no-ros-osqp': {'mpc_solver': 'osqp'}}
LAUNCH_FLAGS = {'in-process': ['--in-process'], 'processes': []}


# --- small helpers ------------------------------------------------------------------------------
def spread(values: Sequence[float]) -> dict[str, float] | None:
    vals = [float(v) for v in values if v is not None and math.isfinite(v)]
    if not vals:
        return None
    return {'median': statistics.median(vals), 'min': min(vals), 'max': max(vals)}


def percentiles(samples: np.ndarray, scale: float = 1.0) -> dict[str, float] | None:
    """p50/p90/p99/max/mean of ``samples`` times ``scale``, with the sample count."""
    if samples is None or len(samples) == 0:
        return None
    s = np.asarray(samples, float) * scale
    p50, p90, p99 = np.percentile(s, [50, 90, 99])
    return {'p50': float(p50), 'p90': float(p90), 'p99': float(p99), 'max': float(s.max()),
            'mean': float(s.mean()), 'count': int(s.size)}


def maxrss_mb(who: int) -> float:
    return resource.getrusage(who).ru_maxrss / 1024.0   # Linux: kilobytes


class LineSink:
    """Stand-in for sys.stdout that only counts lines (OSQP 1.x prints a line on every solve
    with no active constraint, even with verbose=False: osqp/osqp issue 785)."""

    def __init__(self) -> None:
        self.lines = 0

    def write(self, text: str) -> int:
        self.lines += text.count('\n')
        return len(text)

    def flush(self) -> None:
        pass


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
    for dist in ('ros-jazzy-rclpy', 'numpy', 'scipy', 'osqp'):
        try:
            versions[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            versions[dist] = None
    return {'cpu_model': cpu, 'cores': os.cpu_count(), 'python': platform.python_version(),
            'implementation': platform.python_implementation(), 'platform': platform.platform(),
            'packages': versions,
            'rmw_implementation': os.environ.get('RMW_IMPLEMENTATION', 'default (fastrtps)'),
            'executor': os.environ.get('QUAD_EXECUTOR', 'events')}


def params_for(mode: str, duration: float | None) -> dict:
    from quad_bringup import scenario
    over = dict(OVERRIDES.get(mode, {}))
    if duration is not None:
        over['duration'] = duration
    return scenario.load([scenario.scenario_path('paper')], over)


# --- no-ROS modes ------------------------------------------------------------------------------
def run_no_ros(mode: str, args: argparse.Namespace, log: Callable[[str], None]) -> dict:
    import gc

    from quad_bringup import loop
    params = params_for(mode, args.duration)
    sim = params['plant']['duration']
    walls, osqp_lines = [], 0
    for i in range(args.warmup + args.repeats):
        gc.collect()
        sink = LineSink()
        with contextlib.redirect_stdout(sink):
            rec = loop.run(params)
        osqp_lines += sink.lines
        failure = rec.meta['run'].get('failure')
        if failure:
            raise RuntimeError(f'{mode}: vehicle diverged at {failure}')
        wall = rec.meta['run']['wall_time']
        measured = i >= args.warmup
        if measured:
            walls.append(wall)
        label = f'run {i + 1 - args.warmup}' if measured else f'warm-up {i + 1}'
        log(f'  {mode} {label}: {wall:.3f} s, {sim / wall:.1f}x real time')
    steps = len(rec.stamps['odometry'])
    return {'sim_time': sim, 'steps': steps,
            'wall_time': spread(walls), 'real_time_factor': spread([sim / w for w in walls]),
            'wall_times': walls, 'step_time_mean': spread([w / steps for w in walls]),
            'peak_rss_mb': maxrss_mb(resource.RUSAGE_SELF),
            'peak_rss_note': 'ru_maxrss of the benchmark process (RUSAGE_SELF) after this mode',
            'stdout_lines_per_run': osqp_lines / (args.warmup + args.repeats)}


# --- graph modes (subprocess) ------------------------------------------------------------------
def _tree_rss_kb(root: int) -> int:
    """Sum of VmRSS of ``root`` and its descendants (via /proc/<pid>/task/*/children)."""
    total, stack, seen = 0, [root], set()
    while stack:
        pid = stack.pop()
        if pid in seen:
            continue
        seen.add(pid)
        try:
            for line in Path(f'/proc/{pid}/status').read_text().splitlines():
                if line.startswith('VmRSS:'):
                    total += int(line.split()[1])
                    break
            for task in Path(f'/proc/{pid}/task').iterdir():
                stack += [int(c) for c in (task / 'children').read_text().split()]
        except (OSError, ValueError):
            continue
    return total


class TreeSampler(threading.Thread):
    """Samples the total RSS of a process tree every ``period`` seconds; keeps the peak."""

    def __init__(self, pid: int, period: float = 0.5) -> None:
        super().__init__(daemon=True)
        self.pid, self.period, self.peak_kb = pid, period, 0
        self._halt = threading.Event()

    def run(self) -> None:
        while not self._halt.wait(self.period):
            self.peak_kb = max(self.peak_kb, _tree_rss_kb(self.pid))

    def stop(self) -> None:
        self._halt.set()
        self.join()


def launch_once(mode: str, args: argparse.Namespace, run_dir: Path) -> dict:
    """One launcher subprocess; wall times, metrics, step times, rusage of the tree."""
    cmd = [sys.executable, str(LAUNCH), *LAUNCH_FLAGS[mode], '--quiet', '--out', str(run_dir),
           '--domain-id', str(args.domain_id)]
    if args.no_record:
        cmd.append('--no-record')
    cmd += ['--timeout', str(args.timeout)]
    if args.duration is not None:
        cmd += ['--duration', str(args.duration)]
    run_dir.mkdir(parents=True)
    step_file = run_dir / 'step_times.npy'
    env = dict(os.environ, QUAD_STEP_TIMES=str(step_file),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    with open(run_dir / 'launcher.log', 'wb') as out:
        start = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, env=env, cwd=str(ROOT))
        sampler = TreeSampler(proc.pid)
        sampler.start()
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - start
        sampler.stop()
    proc.returncode = os.waitstatus_to_exitcode(status)
    result: dict[str, Any] = {'returncode': proc.returncode, 'subprocess_wall_time': wall,
                              'maxrss_mb': usage.ru_maxrss / 1024.0,
                              'tree_rss_peak_mb': sampler.peak_kb / 1024.0,
                              'cpu_time': usage.ru_utime + usage.ru_stime}
    if proc.returncode != 0:
        tail = (run_dir / 'launcher.log').read_text(errors='replace').strip().splitlines()[-6:]
        result['error'] = '\n'.join(tail)
        return result
    metrics_file = run_dir / 'metrics.json'
    if metrics_file.exists():
        m = json.loads(metrics_file.read_text())
        result['wall_time'] = m.get('wall_time')
        result['metrics_real_time_factor'] = m.get('real_time_factor')
        result['rmse_3d'] = m.get('rmse_3d')
    if step_file.exists():
        result['step_times'] = np.load(step_file)
    return result


def run_graph(mode: str, args: argparse.Namespace, work: Path, log: Callable[[str], None]
              ) -> dict:
    sim = params_for(mode, args.duration)['plant']['duration']
    runs = []
    for i in range(args.warmup + args.repeats):
        measured = i >= args.warmup
        run_dir = work / f'{mode}-{i}'
        r = launch_once(mode, args, run_dir)
        label = f'run {i + 1 - args.warmup}' if measured else f'warm-up {i + 1}'
        if 'error' in r:
            raise RuntimeError(f'{mode} {label}: launcher exit code {r["returncode"]}:\n'
                               f'{r["error"]}')
        wall = r.get('wall_time') or r['subprocess_wall_time']
        log(f'  {mode} {label}: run {wall:.2f} s ({sim / wall:.1f}x real time), '
            f'subprocess {r["subprocess_wall_time"]:.2f} s, peak RSS {r["maxrss_mb"]:.0f} MB '
            f'(tree {r["tree_rss_peak_mb"]:.0f} MB)')
        if measured:
            runs.append(r)
        if not args.keep_runs:
            shutil.rmtree(run_dir, ignore_errors=True)
    walls = [r.get('wall_time') for r in runs]
    source = 'metrics.json wall_time'
    if any(w is None for w in walls):
        walls, source = [r['subprocess_wall_time'] for r in runs], 'subprocess wall time'
    sub = [r['subprocess_wall_time'] for r in runs]
    # lockstep latency: time between publishing step k and step k + 1 (the first round also
    # waits for discovery of the other nodes, so it is reported on its own)
    rounds = [np.diff(r['step_times']) for r in runs if r.get('step_times') is not None
              and len(r['step_times']) > 2]
    latency = percentiles(np.concatenate([d[1:] for d in rounds]), 1e3) if rounds else None
    out = {'sim_time': sim, 'recorder': not args.no_record,
           'wall_time': spread(walls), 'real_time_factor': spread([sim / w for w in walls]),
           'wall_time_source': source, 'wall_times': walls,
           'subprocess_wall_time': spread(sub),
           'subprocess_real_time_factor': spread([sim / w for w in sub]),
           'startup_and_shutdown': spread([s - w for s, w in zip(sub, walls)]),
           'step_latency_ms': latency,
           'first_round_ms': spread([d[0] * 1e3 for d in rounds]),
           'cpu_time': spread([r['cpu_time'] for r in runs]),
           'peak_rss_mb': max(r['maxrss_mb'] for r in runs),
           'tree_rss_peak_mb': max(r['tree_rss_peak_mb'] for r in runs),
           'peak_rss_note': 'ru_maxrss of the largest process of the launched tree (wait4 '
                            'rusage, as RUSAGE_CHILDREN); tree_rss_peak_mb: sampled sum of '
                            'VmRSS over the tree every 0.5 s',
           'rusage_children_maxrss_mb': maxrss_mb(resource.RUSAGE_CHILDREN)}
    if latency is not None:
        out['step_latency_p50_ms'] = latency['p50']
        out['step_latency_p99_ms'] = latency['p99']
    return out


# --- MPC solve times --------------------------------------------------------------------------
def capture_altitude_calls(solver: str, duration: float | None) -> list[tuple]:
    """Arguments of every altitude-MPC first_move call of a no-ROS run with ``solver``."""
    from quad_bringup import loop
    from quad_control import mpc
    cls = mpc.LinearMPC if solver == 'closed_form' else mpc.ConstrainedMPC
    original = cls.first_move
    calls: list[tuple] = []

    def spy(self, x, *rest):
        calls.append((id(self), tuple(x), *rest))
        return original(self, x, *rest)

    cls.first_move = spy
    try:
        with contextlib.redirect_stdout(LineSink()):
            loop.run(params_for('no-ros-osqp' if solver == 'osqp' else
                                'no-ros-unconstrained', duration))
    finally:
        cls.first_move = original
    z_id = calls[0][0]     # the position controller asks the altitude MPC first in every step
    return [c[1:] for c in calls if c[0] == z_id]


def time_mpc(args: argparse.Namespace, log: Callable[[str], None]) -> dict:
    from quad_control.mpc import ConstrainedMPC, LinearMPC
    from quad_control.position import integral_error_model
    p = params_for('no-ros-unconstrained', args.duration)['position_controller']
    a, b0 = integral_error_model(p['time_step'])

    def altitude_mpc() -> LinearMPC:
        return LinearMPC(a, b0, p['q_z'], [p['r_z']], p['horizon_z'], p['control_horizon_z'])

    out: dict[str, Any] = {'model': f"altitude integral error model, N2 = {p['horizon_z']}, "
                                    f"Nu = {p['control_horizon_z']}, dt = {p['time_step']}"}
    clock = time.perf_counter
    # closed form
    states = capture_altitude_calls('closed_form', args.duration)
    mpc = altitude_mpc()
    samples = []
    for _ in range(args.mpc_rounds):
        for x, b in states:
            t0 = clock()
            mpc.first_move(x, b)
            samples.append(clock() - t0)
    out['closed_form'] = percentiles(np.array(samples), 1e6)
    # OSQP: a fresh solver per round, calls in run order (warm start as in the run)
    calls = capture_altitude_calls('osqp', args.duration)
    samples, iters = [], []
    sink = LineSink()
    with contextlib.redirect_stdout(sink):
        for _ in range(args.mpc_rounds):
            qp = ConstrainedMPC(altitude_mpc())
            for x, b, lo, hi in calls:
                t0 = clock()
                qp.first_move(x, b, lo, hi)
                samples.append(clock() - t0)
                iters.append(qp.last_iterations)
    out['osqp'] = percentiles(np.array(samples), 1e6)
    out['osqp']['iterations'] = percentiles(np.array(iters, float))
    out['osqp']['stdout_lines_per_call'] = sink.lines / max(1, len(samples))
    t0 = clock()
    for _ in range(1000):
        clock()
    out['timer_overhead_us'] = (clock() - t0) / 1000 * 1e6
    out['unit'] = 'microseconds'
    log(f"  closed form p50 {out['closed_form']['p50']:.2f} us, p99 "
        f"{out['closed_form']['p99']:.2f} us; OSQP p50 {out['osqp']['p50']:.1f} us, p99 "
        f"{out['osqp']['p99']:.1f} us ({len(samples)} calls)")
    return out


# --- report -----------------------------------------------------------------------------------
def targets(modes: dict, mpc_times: dict | None) -> dict:
    out = {}
    for name, res in modes.items():
        if 'error' in res or res.get('real_time_factor') is None:
            out[name] = {'target': f'>= {TARGET_RTF[name]:g}x', 'met': False, 'measured': None}
            continue
        rtf = res['real_time_factor']['median']
        met = rtf >= TARGET_RTF[name]
        entry = {'target': f'>= {TARGET_RTF[name]:g}x real time', 'measured': rtf, 'met': met}
        if name == 'no-ros-osqp':
            p99 = mpc_times['osqp']['p99'] * 1e-6 if mpc_times else None
            entry['target'] += f', OSQP p99 < {TARGET_OSQP_P99 * 1e3:g} ms'
            entry['osqp_p99_ms'] = p99 * 1e3 if p99 is not None else None
            entry['met'] = met and p99 is not None and p99 < TARGET_OSQP_P99
        out[name] = entry
    return out


def _fmt(s: dict | None, fmt: str) -> str:
    if not s:
        return 'n/a'
    return f"{format(s['median'], fmt)} ({format(s['min'], fmt)}-{format(s['max'], fmt)})"


def markdown(doc: dict) -> str:
    m = doc['machine']
    lines = ['# Benchmark: paper scenario (40 s, Dryden wind)', '',
             f"Generated by `{doc['command']}` on {doc['date']}.", '',
             f"Machine: {m['cpu_model']}, {m['cores']} cores, Python {m['python']}, "
             f"rclpy {m['packages'].get('ros-jazzy-rclpy')}, osqp {m['packages'].get('osqp')}, "
             f"executor `{m['executor']}`. Load average at start "
             f"{' / '.join(f'{x:.2f}' for x in doc['load_average_start'])}, at end "
             f"{' / '.join(f'{x:.2f}' for x in doc['load_average_end'])} (1/5/15 min; other "
             "jobs shared the machine, so timings are noisy).", '',
             f"{doc['warmup']} warm-up run(s), then {doc['repeats']} measured runs per mode; "
             'median (min-max). Real-time factor = simulated time / wall time.', '',
             '| mode | real-time factor | wall time (s) | subprocess wall (s) | '
             'step latency p50 / p99 (ms) | peak RSS (MB) | target | met |',
             '|---|---|---|---|---|---|---|---|']
    for name, res in doc['modes'].items():
        t = doc['targets'].get(name, {})
        if 'error' in res:
            lines.append(f"| {name} | failed | | | | | {t.get('target', '')} | no |")
            continue
        lat = res.get('step_latency_ms')
        lat_s = f"{lat['p50']:.2f} / {lat['p99']:.2f}" if lat else '-'
        rss = f"{res['peak_rss_mb']:.0f}"
        if 'tree_rss_peak_mb' in res:
            rss += f" (tree {res['tree_rss_peak_mb']:.0f})"
        sub = (_fmt(res['subprocess_wall_time'], '.2f') if 'subprocess_wall_time' in res
               else '-')
        lines.append(f"| {name} | {_fmt(res['real_time_factor'], '.1f')} | "
                     f"{_fmt(res['wall_time'], '.2f')} | {sub} | "
                     f"{lat_s} | {rss} | {t.get('target', '')} | "
                     f"{'yes' if t.get('met') else 'no'} |")
    lines.append('')
    if doc.get('ratio_in_process_to_no_ros') is not None:
        lines.append(f"Wall time in-process / no-ros-unconstrained: "
                     f"{doc['ratio_in_process_to_no_ros']:.1f}x.")
    if doc.get('ratio_processes_to_no_ros') is not None:
        lines.append(f"Wall time processes / no-ros-unconstrained: "
                     f"{doc['ratio_processes_to_no_ros']:.1f}x.")
    lines.append('')
    mp = doc.get('mpc_solve_time')
    if mp:
        lines += ['## MPC solve time (altitude model, states of a no-ROS run)', '',
                  f"{mp['model']}; each call timed with `time.perf_counter` (overhead "
                  f"{mp['timer_overhead_us']:.2f} us per call, included).", '',
                  '| solver | calls | p50 (us) | p90 (us) | p99 (us) | max (us) | mean (us) |',
                  '|---|---|---|---|---|---|---|']
        for key, label in (('closed_form', 'closed form `LinearMPC.first_move`'),
                           ('osqp', 'OSQP `ConstrainedMPC.first_move`')):
            s = mp[key]
            lines.append(f"| {label} | {s['count']} | {s['p50']:.2f} | {s['p90']:.2f} | "
                         f"{s['p99']:.2f} | {s['max']:.2f} | {s['mean']:.2f} |")
        it = mp['osqp']['iterations']
        lines += ['', f"OSQP iterations per solve: median {it['p50']:.0f}, p99 {it['p99']:.0f}, "
                  f"max {it['max']:.0f}. OSQP {m['packages'].get('osqp')} prints a line on "
                  f"{mp['osqp']['stdout_lines_per_call'] * 100:.0f} % of the solves even with "
                  'verbose off (osqp/osqp#785); here stdout went to a line counter.', '']
    lines += ['## Notes', '',
              '- no-ROS modes: wall time of `loop.run` only (no imports, no parameter loading); '
              'peak RSS is `ru_maxrss` of the benchmark process.',
              '- Graph modes: wall time is the `wall_time` of the run\'s `metrics.json` '
              '(launcher: from the start of the run to its end, including node construction, '
              'discovery and shutdown, excluding Python start-up); the subprocess wall time '
              'adds interpreter start-up, imports and writing the outputs. Step latency: the '
              "plant's `QUAD_STEP_TIMES` stamps, wall time from publishing step k to step k + 1 "
              '(one lockstep round through the graph), the first round (discovery) excluded. '
              'Peak RSS: largest single process of the tree (`wait4` rusage); tree: sampled sum.',
              f"- Recorder: {'off (--no-record)' if doc['no_record'] else 'on (bag written)'}.",
              '- Profiles and where the time goes: docs/performance.md.', '']
    return '\n'.join(lines)


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0],
                                 epilog='Writes benchmark.json and benchmark.md into --out.')
    ap.add_argument('--repeats', type=int, default=5, help='measured runs per mode (default 5)')
    ap.add_argument('--warmup', type=int, default=1, help='unmeasured runs first (default 1)')
    ap.add_argument('--out', type=Path, default=ROOT / 'docs',
                    help='folder for benchmark.json and benchmark.md (default docs)')
    ap.add_argument('--modes', nargs='+', default=list(MODES), metavar='MODE',
                    help=f"modes to run, space or comma separated (default all: "
                         f"{', '.join(MODES)})")
    ap.add_argument('--domain-id', type=int, default=85,
                    help='ROS_DOMAIN_ID of the graph runs (default 85)')
    ap.add_argument('--no-record', action='store_true',
                    help='graph modes without the recorder (default: recorder on)')
    ap.add_argument('--timeout', type=float, default=300.0,
                    help='wall-clock limit of each graph run, passed to the launcher '
                         '(default 300 s)')
    ap.add_argument('--duration', type=float,
                    help='simulated seconds (default: the scenario, 40 s; for quick checks)')
    ap.add_argument('--mpc-rounds', type=int, default=3,
                    help='passes over the run\'s altitude-MPC calls when timing the solvers '
                         '(default 3, about 12000 calls per solver)')
    ap.add_argument('--no-mpc', action='store_true', help='skip the MPC solve-time measurement')
    ap.add_argument('--keep-runs', type=Path, metavar='DIR',
                    help='keep the graph runs\' output folders under DIR')
    args = ap.parse_args(argv)
    modes = [m for item in args.modes for m in item.split(',') if m]
    bad = [m for m in modes if m not in MODES]
    if bad:
        ap.error(f"unknown mode(s) {', '.join(bad)} (choose from {', '.join(MODES)})")
    args.modes = [m for m in MODES if m in modes]
    if args.repeats < 1 or args.warmup < 0 or args.mpc_rounds < 1:
        ap.error('--repeats and --mpc-rounds must be >= 1, --warmup >= 0')
    return args


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')

    def log(msg: str) -> None:
        print(msg, flush=True)

    doc: dict[str, Any] = {
        'scenario': 'paper', 'command': shlex.join([Path(sys.executable).name,
                                                    *sys.argv]) if argv is None else
        shlex.join(['bench.py', *argv]),
        'date': _dt.datetime.now().astimezone().isoformat(timespec='seconds'),
        'machine': machine_info(), 'load_average_start': list(os.getloadavg()),
        'repeats': args.repeats, 'warmup': args.warmup, 'no_record': args.no_record,
        'duration_override': args.duration, 'modes': {}}
    log(f"machine: {doc['machine']['cpu_model']}, {doc['machine']['cores']} cores, load "
        f"{' '.join(f'{x:.2f}' for x in doc['load_average_start'])}")
    work = args.keep_runs or Path(tempfile.mkdtemp(prefix='quad-bench-'))
    work.mkdir(parents=True, exist_ok=True)
    try:
        for mode in args.modes:
            log(f'{mode}:')
            try:
                if mode.startswith('no-ros'):
                    doc['modes'][mode] = run_no_ros(mode, args, log)
                else:
                    doc['modes'][mode] = run_graph(mode, args, work, log)
            except Exception as exc:  # noqa: BLE001 - report the failed mode, go on
                log(f'  FAILED: {exc}')
                doc['modes'][mode] = {'error': str(exc)}
        if not args.no_mpc:
            log('MPC solve time:')
            doc['mpc_solve_time'] = time_mpc(args, log)
    finally:
        if not args.keep_runs:
            shutil.rmtree(work, ignore_errors=True)
    doc['load_average_end'] = list(os.getloadavg())
    modes = doc['modes']

    def median_wall(name: str) -> float | None:
        res = modes.get(name, {})
        return res['wall_time']['median'] if res.get('wall_time') else None

    base = median_wall('no-ros-unconstrained')
    for name, key in (('in-process', 'ratio_in_process_to_no_ros'),
                      ('processes', 'ratio_processes_to_no_ros')):
        w = median_wall(name)
        doc[key] = w / base if (w and base) else None
    doc['targets'] = targets(modes, doc.get('mpc_solve_time'))

    log('')
    log(f"{'mode':22} {'RTF median (min-max)':>24} {'wall s median':>14} {'target':>40}  met")
    for name, res in modes.items():
        t = doc['targets'][name]
        rtf = _fmt(res.get('real_time_factor'), '.1f') if 'error' not in res else 'failed'
        wall = f"{res['wall_time']['median']:.2f}" if res.get('wall_time') else '-'
        log(f"{name:22} {rtf:>24} {wall:>14} {t['target']:>40}  "
            f"{'met' if t['met'] else 'MISSED'}")
        if res.get('step_latency_ms'):
            lat = res['step_latency_ms']
            log(f"{'':22} lockstep round p50 {lat['p50']:.3f} ms, p99 {lat['p99']:.3f} ms; "
                f"subprocess wall {res['subprocess_wall_time']['median']:.2f} s")
        if 'peak_rss_mb' in res:
            log(f"{'':22} peak RSS {res['peak_rss_mb']:.0f} MB"
                + (f", tree {res['tree_rss_peak_mb']:.0f} MB" if 'tree_rss_peak_mb' in res
                   else ''))
    if doc['ratio_in_process_to_no_ros'] is not None:
        log(f"wall time ratio in-process / no-ros-unconstrained: "
            f"{doc['ratio_in_process_to_no_ros']:.1f}")
    mp = doc.get('mpc_solve_time')
    if mp:
        log(f"MPC solve time (us): closed form p50 {mp['closed_form']['p50']:.2f} p99 "
            f"{mp['closed_form']['p99']:.2f}; OSQP p50 {mp['osqp']['p50']:.1f} p99 "
            f"{mp['osqp']['p99']:.1f}")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / 'benchmark.json').write_text(json.dumps(doc, indent=2) + '\n')
    (args.out / 'benchmark.md').write_text(markdown(doc))
    log(f"wrote {args.out / 'benchmark.json'} and {args.out / 'benchmark.md'}")
    return 0 if all('error' not in r for r in modes.values()) else 1


if __name__ == '__main__':
    sys.exit(main())
