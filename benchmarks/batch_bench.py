"""Batched engine against the scalar loop, side by side in one run (issue 24).

Modes (each a pair: scalar, batch):

* ``scaling``: wall time (and the process's CPU time, steadier on a shared machine) per
  case-step of ``quad_batch.engine.run`` at B = 1, 16, 256, 1024, 4096 (the paper scenario
  shortened to ``--duration`` s, turbulence over the whole run, VIO sensor, drag) for
  ``--controller``, and of ``quad_bringup.loop.run`` on the same case; peak memory per case
  (tracemalloc peak of a second, untimed run, over B).
  ``--engine-only``: the laws replaced by a fixed hover command (a batched law registered
  here), so the row shows the engine's own cost (plant, wind, sensor, references, observers,
  metrics).
* ``grid``: the 960-case grid of issue 24 (eso_mpc, pid, se3, indi x W20 {5, 10} x sensors
  {none, vio} x aero {paper, drag} x ``--seeds`` seeds) through quad-sweep with ``--engine
  scalar`` and ``--engine batch`` on ``--workers`` workers: wall times (and CPU times of
  the process and its workers) and speed-up.
* ``profile``: one batch of the first ``--sizes`` entry, timed, then again under cProfile;
  prints the quad_batch functions by cumulative time (docs/performance.md, "Where the time
  goes at B = 1024").

``--kernels on,off`` (every mode; default ``on``): fly the batch engine with quad_batch's
compiled kernels (numba) and without them (``QUAD_BATCH_KERNELS=0``), in that order, in one
run; each row says which (``kernels``: what ``quad_batch.kernels.kernels_enabled()`` gave).
A list like ``on,off,on,off`` interleaves repeats.  The sweep's worker processes inherit
the setting (a new LocalCluster per sweep).  ``--no-memory``: scaling without the untimed
tracemalloc run.  ``--repeats N``: scaling times each batch N times in one process; the
first pays the first touch of its fresh memory (page faults and zeroing by the kernel), the
later ones reuse the freed memory.

Usage::

    .venv/bin/python benchmarks/batch_bench.py scaling --controller pid --sizes 1,16,256,1024
    .venv/bin/python benchmarks/batch_bench.py scaling --engine-only --sizes 1,16,256,1024,4096
    .venv/bin/python benchmarks/batch_bench.py grid --seeds 30 --workers 2
    .venv/bin/python benchmarks/batch_bench.py grid --engines batch --batches-per-worker 1
    .venv/bin/python benchmarks/batch_bench.py profile --controller eso_mpc --sizes 1024 \
        --duration 40
    .venv/bin/python benchmarks/batch_bench.py scaling --controller eso_mpc --sizes 1024 \
        --duration 20 --kernels on,off,on,off --no-memory
    .venv/bin/python benchmarks/batch_bench.py grid --engines batch --kernels on,off

Writes a JSON line per measurement to stdout (and ``--out FILE``).
"""
from __future__ import annotations

import argparse
import contextlib
import functools
import json
import os
import resource
import tempfile
import time
import tracemalloc
from pathlib import Path
from typing import Any

import numpy as np


@contextlib.contextmanager
def _kernels(on: bool):
    """quad_batch's compiled kernels on or off (``QUAD_BATCH_KERNELS``) inside the block;
    yields whether they are in use."""
    from quad_batch import kernels
    old = os.environ.get(kernels.ENV)
    if on:
        os.environ.pop(kernels.ENV, None)
    else:
        os.environ[kernels.ENV] = '0'
    try:
        yield kernels.kernels_enabled()
    finally:
        if old is None:
            os.environ.pop(kernels.ENV, None)
        else:
            os.environ[kernels.ENV] = old


def _params(controller: str, seed: int, duration: float) -> Any:
    from quad_bringup import scenario
    from quad_bringup.study_grid import AERO, CONTROLLER_PRESETS, CONTROLLERS, SENSORS
    from quad_bringup.sweep import preset_values
    presets = preset_values((*SENSORS['vio'], *AERO['drag'], *CONTROLLER_PRESETS.get(
        controller, ())))
    return scenario.load([scenario.scenario_path('paper')],
                         {**presets, **CONTROLLERS[controller], 'seed': seed,
                          'duration': duration, 'wind_start': 0.0, 'wind_end': duration + 1})


class _HoverPosition:
    """A batched position law that asks for level hover thrust (engine-only timing)."""

    def __init__(self, params):
        self.thrust = np.array([p['mass'] * p['gravity'] for p in params])
        self.zero = np.zeros(len(params))

    def step(self, meas, ref, disturbance):
        from quad_common.samples import AttitudeSetpoint
        return AttitudeSetpoint(self.zero, self.zero, self.zero, self.thrust)


class _HoverAttitude:
    """A batched attitude law that passes the thrust with zero moments (engine-only)."""

    def __init__(self, params):
        self.zero = np.zeros(len(params))

    def step(self, meas, setpoint, disturbance):
        from quad_common.samples import AttitudeCommand, ControlInput
        z = self.zero
        return AttitudeCommand(ControlInput(setpoint.thrust, z, z, z), (z, z, z))


def scaling(args) -> list[dict[str, Any]]:
    from quad_batch import engine, laws
    from quad_bringup import loop
    if args.engine_only:
        laws.BATCHED_POSITION_LAWS[args.controller_law] = _HoverPosition
        laws.BATCHED_ATTITUDE_LAWS[args.controller_law] = _HoverAttitude
    out = []
    base = _params(args.controller, 1, args.duration)
    n = round(args.duration / base['plant']['time_step']) + 1
    if not args.engine_only:
        t = time.perf_counter()
        loop.run(base)
        wall = time.perf_counter() - t
        out.append({'mode': 'scaling', 'engine': 'scalar', 'controller': args.controller,
                    'B': 1, 'us_per_case_step': wall / n * 1e6})
    for b in args.sizes:
        cases = [_params(args.controller, s, args.duration) for s in range(1, min(b, 64) + 1)]
        cases = [cases[i % len(cases)] for i in range(b)]   # the same cases repeated
        for on in args.kernels:
            with _kernels(on) as used:
                engine.run(cases[:16], record=False)  # numba's load outside the timing
                timed = []
                for _ in range(args.repeats):
                    t, cpu = time.perf_counter(), time.process_time()
                    engine.run(cases)
                    timed.append((time.perf_counter() - t, time.process_time() - cpu))
                peak = None
                if args.memory:
                    # memory in a second run (tracemalloc slows every allocation: not timed)
                    tracemalloc.start()
                    engine.run(cases)
                    peak = tracemalloc.get_traced_memory()[1] / b
                    tracemalloc.stop()
            for rep, (wall, cpu) in enumerate(timed, 1):
                # repeat 1 is the first batch of this size in the process: it pays the first
                # touch of its fresh memory (the metric series: 311 MB at B = 1024, 20 s)
                row = {'mode': 'scaling', 'engine': 'batch', 'controller': args.controller,
                       'engine_only': args.engine_only, 'kernels': used, 'B': b, 'steps': n,
                       'repeat': rep, 'us_per_case_step': wall / (b * n) * 1e6,
                       'cpu_us_per_case_step': cpu / (b * n) * 1e6,
                       'peak_bytes_per_case': peak, 'load': os.getloadavg()[0]}
                out.append(row)
                print(json.dumps(row), flush=True)
    return out


def _cpu() -> float:
    """CPU seconds of this process and of its finished children (the sweep's workers, once
    its cluster has closed)."""
    own, children = (resource.getrusage(w) for w in (resource.RUSAGE_SELF,
                                                     resource.RUSAGE_CHILDREN))
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def grid(args) -> list[dict[str, Any]]:
    from quad_bringup import sweep
    out = []
    cases = sweep.make_cases(seeds=range(1, args.seeds + 1), w20s=(5.0, 10.0),
                             controllers=('eso_mpc', 'pid', 'se3', 'indi'),
                             sensors=('none', 'vio'), aeros=('paper', 'drag'))
    walls = {}
    if args.batches_per_worker:    # the automatic batch size with another spread (a probe)
        sweep.batch_size_for = functools.partial(sweep.batch_size_for,
                                                 batches_per_worker=args.batches_per_worker)
    runs = [(name, on) for name in args.engines
            for on in (args.kernels if name == 'batch' else (True,))]
    for name, on in runs:
        with _kernels(on) as used, tempfile.TemporaryDirectory() as tmp:
            t, cpu = time.perf_counter(), _cpu()
            s = sweep.run_sweep(cases, Path(tmp) / 'grid.parquet', workers=args.workers,
                                engine=name)
            wall, cpu = time.perf_counter() - t, _cpu() - cpu
        walls[name if on else f'{name}-numpy'] = wall
        row = {'mode': 'grid', 'engine': name, 'kernels': used, 'cases': len(cases),
               'workers': args.workers, 'batches_per_worker': args.batches_per_worker,
               'wall_time': wall, 'cpu_time': cpu, 'not_ok': s['not_ok'],
               'batches': s.get('batches'), 'batch_size': s.get('batch_size'),
               'load': os.getloadavg()[0]}
        out.append(row)
        print(json.dumps(row), flush=True)
    if 'scalar' in walls and 'batch' in walls:
        out.append({'mode': 'grid', 'speedup': walls['scalar'] / walls['batch']})
    if 'batch' in walls and 'batch-numpy' in walls:
        out.append({'mode': 'grid', 'kernel_speedup': walls['batch-numpy'] / walls['batch']})
    return out


def profile(args) -> list[dict[str, Any]]:
    import cProfile
    import pstats

    from quad_batch import engine
    b = args.sizes[0]
    base = _params(args.controller, 1, args.duration)
    n = round(args.duration / base['plant']['time_step']) + 1
    cases = [_params(args.controller, s, args.duration) for s in range(1, min(b, 64) + 1)]
    cases = [cases[i % len(cases)] for i in range(b)]
    out = []
    for on in args.kernels:
        with _kernels(on) as used:
            engine.run(cases[:16])                  # imports and caches outside the timing
            t = time.perf_counter()
            engine.run(cases)
            wall = time.perf_counter() - t
            prof = cProfile.Profile()
            prof.runcall(engine.run, cases)
        stats = pstats.Stats(prof)
        print(f'--- kernels {used}')
        stats.sort_stats('cumulative').print_stats('quad_batch', 40)
        out.append({'mode': 'profile', 'controller': args.controller, 'kernels': used, 'B': b,
                    'steps': n, 'us_per_case_step': wall / (b * n) * 1e6,
                    'profiled_s': stats.total_tt, 'load': os.getloadavg()[0]})
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('mode', choices=('scaling', 'grid', 'profile'))
    ap.add_argument('--controller', default='pid')
    ap.add_argument('--sizes', default='1,16,256,1024,4096')
    ap.add_argument('--duration', type=float, default=2.0)
    ap.add_argument('--engine-only', action='store_true')
    ap.add_argument('--seeds', type=int, default=30)
    ap.add_argument('--workers', type=int, default=2)
    ap.add_argument('--engines', default='scalar,batch',
                    help="grid: the engines to fly, in order ('scalar,batch')")
    ap.add_argument('--batches-per-worker', type=int, default=None,
                    help='grid: batches per worker of the automatic batch size (default: '
                         "quad-sweep's)")
    ap.add_argument('--kernels', default='on',
                    help="the batch engine with quad_batch's compiled kernels and/or without "
                         "(QUAD_BATCH_KERNELS=0), in this order: 'on', 'off', 'on,off', ...")
    ap.add_argument('--repeats', type=int, default=1,
                    help='scaling: time each batch this many times in the process (the first '
                         'pays the first touch of its fresh memory, the later ones reuse it)')
    ap.add_argument('--no-memory', dest='memory', action='store_false',
                    help='scaling: skip the untimed tracemalloc run')
    ap.add_argument('--out', type=Path, default=None)
    args = ap.parse_args(argv)
    args.kernels = [{'on': True, 'off': False}[k] for k in args.kernels.split(',')]
    args.sizes = [int(s) for s in args.sizes.split(',')]
    args.engines = args.engines.split(',')
    from quad_bringup.study_grid import CONTROLLERS
    args.controller_law = CONTROLLERS[args.controller].get('position_controller', 'eso_mpc')
    rows = {'scaling': scaling, 'grid': grid, 'profile': profile}[args.mode](args)
    for r in rows:
        print(json.dumps(r))
    if args.out:
        with args.out.open('a') as f:
            for r in rows:
                f.write(json.dumps(r) + '\n')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
