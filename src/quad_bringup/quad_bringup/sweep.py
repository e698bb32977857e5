"""quad-sweep: robustness sweeps of the no-ROS closed loop on dask.distributed, and their report.

``quad-sweep run`` flies every case of a grid (controller x Dryden form x linear drag x sensor
x aerodynamics x W20 x seed) with ``quad_bringup.loop.run`` on
``scenario.load([scenario_path(SCENARIO)], overrides)`` and appends one row per case to a
parquet table; the default study (``make study``)::

    quad-sweep run --seeds 20 --w20 0,5,10,15 --controllers eso_mpc,pid,mpc_no_eso,se3,indi \\
        --sensors none,mocap,vio --aero paper,drag --out results/study.parquet --every 50

* Engines: ``--engine batch`` (the default) flies the cases with ``quad_batch.engine``, B
  cases at once (the same floats as ``loop.run``, tests/test_batch_engine.py), one Dask task
  per batch of ``--batch-size`` cases (default ``batch_size_for``: from the free memory and
  the workers, at most 1024), controllers, sensors and aerodynamics mixed (an explicit
  ``--batch-size``: of one controller and condition); ``--engine scalar`` flies one
  case per task through ``loop.run``.  Progress is a line per finished batch.
* The cases run on a ``dask.distributed`` ``LocalCluster`` (worker processes, one thread each;
  ``--workers`` defaults to the number of cores) or on an existing scheduler (``--scheduler
  tcp://host:8786``).
* Controllers are named sets of overrides (``quad_bringup.study_grid.CONTROLLERS``), plus the
  params presets some of them fly with (``CONTROLLER_PRESETS``: the tuned gains of
  scripts/tune_baselines.py): ``eso_mpc`` = the defaults (the paper's ESO-MPC),
  ``mpc_no_eso`` = ``eso_enabled: false``, ``pid`` = the cascaded PID (``position_controller:
  pid, attitude_controller: pid, eso_enabled: false``, tuned defaults), ``se3`` and ``indi``
  = both laws ``se3`` (``indi``), ``eso_enabled: false``, gains from
  ``presets/controller_se3.yaml`` (``controller_indi.yaml``).  ``--define NAME=JSON`` adds one.
* ``--sensors`` and ``--aero`` name conditions that stand for params presets in
  ``config/presets`` (``quad_bringup.study_grid.SENSORS``, ``AERO``): sensor ``none`` (exact
  state), ``mocap``, ``vio``, ``gps_ins`` = ``sensor_<name>.yaml``; aero ``paper`` (the paper's
  rotor model), ``drag`` = ``drag.yaml``, ``motor`` = ``motor.yaml``, ``drag_motor`` = both.
  The presets' values are read when the cases are made and kept in the case
  (``preset_values``, part of its key), so an edited preset makes new cases.
* ``--drag off`` = ``drag_coefficients [0, 0, 0]`` (the paper); ``on`` = ``[0.1, 0.1, 0.2]``
  N s/m (linear rotor drag, SPEC section 2).  ``--forms`` picks the wind model: a Dryden form
  ('paper', 'mil') or any registered wind model by name (``quad_wind.models.WIND_MODELS``).
* ``--set KEY=VALUE`` (VALUE read as YAML, repeatable) overrides parameters of every case, e.g.
  ``--set duration=12 --set wind_start=2 --set wind_end=10`` for a short sweep.  Precedence,
  lowest first: scenario file, presets, ``--set``, the controller's overrides, the case columns.
* Each row: the case columns (``KEY_COLUMNS``), ``status`` (``ok``; ``unstable`` = the run
  finished but the 3-D RMSE over its last 5 s is ``STABLE_BOUND`` m or more; ``diverged`` = the
  plant stopped the run: crash, tilt or non-finite state; ``error`` = the case raised, e.g. an
  invalid parameter), ``stable`` (status ok), ``failure`` (the reason), the flattened
  ``quad_analysis.metrics.compute_metrics`` keys (``rmse_axis.x``, ...; among them
  ``rmse_3d_last_5s``, ``force_effort`` and ``moment_effort``),
  ``case_wall_time``, ``finished_at`` (UTC), ``worker`` and ``run_id`` (one per invocation).
* Progress: a line per finished case (``--every N``: every N-th case, and every case that is
  not ok) with the elapsed time and an estimate of the time left; ``--quiet``: none.
* Resumable: every finished case is written at once to ``<out>.parts/<hash>.json`` and the
  parts are merged into ``<out>`` (atomically) when the sweep ends.  A case whose key (the
  case columns) is already in the table or in a part is skipped, so an interrupted sweep
  re-run with the same arguments does only the rest.  ``--retry-errors`` re-runs the cases
  whose status is ``error``.
* A case that raises is recorded with its reason and the sweep goes on.
* ROS mode (running each case through the ROS 2 graph) is not implemented: the no-ROS loop
  gives the same trajectory bit for bit (SPEC section 8) and is what the sweep is for.

``quad-sweep report --table results/study.parquet --out docs`` (``quad_analysis.study``)
writes ``docs/study.md`` and its figures (``docs/figures/study_*.png``): per condition the
median and 90th percentile of the RMSE and of the maximum error in the wind window, the paired
win rate of each controller against the ESO-MPC with a bootstrap interval, and the efforts.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import logging
import math
import os
import signal
import socket
import sys
import threading
import time
import uuid
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import yaml

from quad_analysis.metrics import LAST_WINDOW
from quad_analysis.study import (
    STABLE_BOUND,
    canonical_json,
    key_of,
    load_table,
    merge,
    parts_dir,
    report,
    write_part,
)
from quad_batch.metrics import RUN_FACTS  # facts of the run: the case's own columns
from quad_common import exit_codes
from quad_common.failures import describe

from .batched import RECORD_CASE_BYTES, unbatched_metrics
from .study_grid import AERO, CONTROLLERS, DRAG, GRID, SENSORS, controller_presets


@dataclass(frozen=True)
class Case:
    """One run of a sweep.  ``overrides`` is the canonical JSON of every override besides the
    case columns: the controller's definition merged with the sweep's ``--set`` values."""

    scenario: str
    controller: str
    form: str
    drag: str
    w20: float
    seed: int
    overrides: str = '{}'
    #: the sweep's own overrides (``--set``), already inside ``overrides``; not in the key
    base_overrides: str = '{}'
    sensor: str = 'none'
    aero: str = 'paper'
    #: canonical JSON of the values the case's presets set (sensor, aero, controller)
    preset_values: str = '{}'

    @property
    def key(self) -> tuple:
        return (self.scenario, self.controller, self.form, self.drag, self.sensor, self.aero,
                float(self.w20), int(self.seed), self.overrides, self.preset_values)

    def parameter_overrides(self) -> dict[str, Any]:
        if self.drag not in DRAG:
            raise ValueError(f'unknown drag setting {self.drag!r} (known: {", ".join(DRAG)})')
        return {**json.loads(self.preset_values), **json.loads(self.overrides),
                'wind_model': wind_model_of(self.form),
                'drag_coefficients': list(DRAG[self.drag]), 'w20': float(self.w20),
                'seed': int(self.seed)}


def wind_model_of(form: str) -> str:
    """The wind model a ``--forms`` value selects: any registered wind model by its name, or a
    Dryden form by its short name ('paper' = ``dryden_paper``, 'mil' = ``dryden_mil``)."""
    from quad_wind.models import WIND_MODELS
    for name in (form, f'dryden_{form}'):
        if name in WIND_MODELS:
            return name
    raise ValueError(f'unknown wind model {form!r} (known: '
                     f'{", ".join(WIND_MODELS.names())}, or a Dryden form: paper, mil)')


def preset_path(name: str) -> Path:
    """The params preset ``config/presets/<name>.yaml``."""
    from quad_bringup import scenario
    return Path(scenario.config_dir()) / 'presets' / f'{name}.yaml'


def preset_values(names: Iterable[str]) -> dict[str, Any]:
    """The values the presets ``names`` set, later files winning (as repeated --params-file).
    A preset may only set ``/**`` values (every node), like the ones in config/presets."""
    from quad_bringup import scenario
    out: dict[str, Any] = {}
    for name in names:
        path = preset_path(name)
        if not path.exists():
            raise ValueError(f'preset {name!r} does not exist ({path})')
        sections = scenario.raw_values([path])
        other = sorted(set(sections) - {'/**'})
        if other:
            raise ValueError(f'preset {path}: only /** parameters are allowed in a sweep '
                             f'preset, found section {other[0]!r}')
        out.update(sections.get('/**', {}))
    return out


def _known(kind: str, value: str, table: Mapping[str, Any]) -> None:
    if value not in table:
        raise ValueError(f'unknown {kind} {value!r} (known: {", ".join(table)})')


def make_cases(seeds: Iterable[int], w20s: Iterable[float], controllers: Iterable[str],
               forms: Iterable[str] = ('paper',), drags: Iterable[str] = ('off',),
               scenario_name: str = 'paper', overrides: Mapping[str, Any] | None = None,
               definitions: Mapping[str, Mapping[str, Any]] | None = None,
               sensors: Iterable[str] = ('none',), aeros: Iterable[str] = ('paper',)
               ) -> list[Case]:
    """The grid, in a fixed order (controller, form, drag, sensor, aero, W20, seed)."""
    defs = {**CONTROLLERS, **(definitions or {})}
    sensors, aeros, drags = list(sensors), list(aeros), list(drags)
    for s in sensors:
        _known('sensor condition', s, SENSORS)
    for a in aeros:
        _known('aerodynamics condition', a, AERO)
    for d in drags:
        _known('drag setting', d, DRAG)
    forms = list(forms)
    for f in forms:
        wind_model_of(f)
    cases = []
    base = canonical_json(dict(overrides or {}))
    for c in controllers:
        if c not in defs:
            raise ValueError(f'unknown controller {c!r} (known: {", ".join(defs)}; '
                             'add one with --define NAME=JSON)')
        extra = canonical_json({**(overrides or {}), **defs[c]})
        defined = c in (definitions or {})
        for form in forms:
            for drag in drags:
                for sensor in sensors:
                    for aero in aeros:
                        own = () if defined else controller_presets(c, sensor, aero)
                        presets = canonical_json(preset_values(
                            (*SENSORS[sensor], *AERO[aero], *own)))
                        for w in w20s:
                            for s in seeds:
                                cases.append(Case(scenario_name, c, form, drag, float(w),
                                                  int(s), extra, base, sensor, aero, presets))
    return cases


# --------------------------------------------------------------------------------------------
# One case (runs on a worker)
# --------------------------------------------------------------------------------------------

def _cell(v: Any) -> Any:
    """Parquet-friendly scalar: lists become JSON, non-finite floats None."""
    if isinstance(v, (list, tuple, dict)):
        return canonical_json(v)
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def run_case(case: Case | Mapping[str, Any]) -> dict[str, Any]:
    """Fly one case; never raises: an exception becomes status 'error' with its reason."""
    from quad_analysis.metrics import compute_metrics, flatten
    from quad_bringup import loop, scenario
    from quad_common.hashing import parameter_hash

    if not isinstance(case, Case):
        case = Case(**case)
    start = time.perf_counter()
    row: dict[str, Any] = dict(asdict(case))
    row.update(status='error', stable=False, failure=None, parameter_hash=None)
    try:
        params = scenario.load([scenario.scenario_path(case.scenario)],
                               case.parameter_overrides())
        phash = parameter_hash(scenario.flat(params))
        rec = loop.run(params, {'scenario': case.scenario, 'seed': case.seed,
                                'parameter_hash': phash})
        failure = rec.meta['run']['failure']
        metrics = flatten(compute_metrics(rec, scenario.flat(params)))
        for k in RUN_FACTS:
            metrics.pop(k, None)
        row.update({k: _cell(v) for k, v in metrics.items()})
        row['parameter_hash'] = phash
        _status(row, failure)
    except Exception as exc:  # noqa: BLE001 - recorded, the sweep goes on
        row['failure'] = describe(exc)
    row['case_wall_time'] = time.perf_counter() - start
    row['finished_at'] = _dt.datetime.now(_dt.timezone.utc).isoformat()
    row['worker'] = f'{socket.gethostname()}:{os.getpid()}'
    return row


def _case_params(case: Case) -> tuple[dict[str, Any], str]:
    from quad_bringup import scenario
    from quad_common.hashing import parameter_hash
    params = scenario.load([scenario.scenario_path(case.scenario)], case.parameter_overrides())
    return params, parameter_hash(scenario.flat(params))


def _status(row: dict[str, Any], failure: str | None) -> None:
    """The status columns of a flown case (``run_case``'s rule)."""
    if failure is not None:
        row.update(status='diverged', failure=failure)
    elif row['rmse_3d_last_5s'] is None or not row['rmse_3d_last_5s'] < STABLE_BOUND:
        row.update(status='unstable',
                   failure=f'RMSE over the last {LAST_WINDOW:g} s is '
                           f'{row["rmse_3d_last_5s"]:.3g} m >= {STABLE_BOUND:g} m')
    else:
        row.update(status='ok', stable=True)


def run_batch_cases(cases: Sequence[Case | Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Fly cases with the batched engine (``quad_batch.engine``): one row per case, the
    columns of ``run_case`` (``case_wall_time``: the batch's wall time over its size).
    Never raises: a case that raises is an 'error' row, and if the batch itself fails every
    case falls back to ``run_case``.  Every registered metric is a column
    (``batched.fly``)."""
    from .batched import fly

    start = time.perf_counter()
    cases = [c if isinstance(c, Case) else Case(**c) for c in cases]
    rows: list[dict[str, Any] | None] = [None] * len(cases)
    flown, params = [], []
    for i, case in enumerate(cases):
        row: dict[str, Any] = dict(asdict(case))
        row.update(status='error', stable=False, failure=None, parameter_hash=None)
        try:
            p, phash = _case_params(case)
        except Exception as exc:  # noqa: BLE001 - recorded, the sweep goes on
            row['failure'] = describe(exc)
            rows[i] = row
            continue
        row['parameter_hash'] = phash
        rows[i] = row
        flown.append(i)
        params.append(p)
    try:
        results = fly(params) if params else []
    except Exception as exc:  # noqa: BLE001 - the engine's own failure: fly these one by one
        print(f'quad-sweep: the batched engine failed on {len(flown)} cases '
              f'({describe(exc)}); flying them one by one', file=sys.stderr, flush=True)
        for i in flown:
            rows[i] = run_case(cases[i])
        flown, results = [], []
    for i, res in zip(flown, results):
        row = rows[i]
        assert row is not None
        if res.error is not None:
            row['failure'] = res.error
            continue
        # the run facts are the case's columns (run_case drops the metrics' too)
        row.update({k: _cell(v) for k, v in res.metrics.items()
                    if k not in RUN_FACTS})
        _status(row, res.failure)
    wall = (time.perf_counter() - start) / max(len(cases), 1)
    now = _dt.datetime.now(_dt.timezone.utc).isoformat()
    worker = f'{socket.gethostname()}:{os.getpid()}'
    out = []
    for row in rows:
        assert row is not None
        row.setdefault('case_wall_time', wall)
        row.setdefault('finished_at', now)
        row.setdefault('worker', worker)
        out.append(row)
    return out


#: Memory one batched case holds while it flies a 40 s run (its metric series, the laws'
#: and models' states, temporaries), bytes: measured peak per case (docs/performance.md)
#: with a margin.
CASE_BYTES = 1 << 20
#: Largest batch: beyond this the time per case-step no longer falls (docs/performance.md).
MAX_BATCH = 1024


def batch_size_for(n_cases: int, workers: int, memory: int | None = None, *,
                   case_bytes: int = CASE_BYTES, batches_per_worker: int = 2) -> int:
    """A batch size for ``n_cases`` on ``workers``: at most a quarter of the free memory per
    worker (``case_bytes`` a case), at most ``MAX_BATCH``, and small enough that every worker
    gets at least ``batches_per_worker`` batches (two for the sweep: progress and resuming)."""
    if memory is None:
        try:
            memory = os.sysconf('SC_AVPHYS_PAGES') * os.sysconf('SC_PAGE_SIZE')
        except (ValueError, OSError, AttributeError):
            memory = 1 << 32
    by_memory = max(1, memory // (4 * max(workers, 1) * case_bytes))
    spread = max(1, math.ceil(n_cases / (max(batches_per_worker, 1) * max(workers, 1))))
    return int(max(1, min(MAX_BATCH, by_memory, spread)))


def batches(cases: Sequence[Case], size: int, mix: bool = False) -> list[list[Case]]:
    """The cases in batches of at most ``size`` that the engine flies as one (same scenario,
    controller, conditions and overrides; W20 and seed vary), in first-seen order.

    ``mix``: the controllers, sensors and aerodynamics share batches (the engine flies each
    law on its own columns, each sensor model on its own and the drag terms per case:
    ``quad_batch.engine.group_key``, the same floats), so the batches are as many times
    larger, and a case-step far cheaper."""
    by: dict[tuple, list[Case]] = {}
    for c in cases:
        key = ((c.scenario, c.form, c.base_overrides) if mix else
               (c.scenario, c.controller, c.form, c.drag, c.sensor, c.aero, c.overrides,
                c.preset_values))
        by.setdefault(key, []).append(c)
    out = []
    for group in by.values():
        out.extend(group[a:a + size] for a in range(0, len(group), size))
    return out


# --------------------------------------------------------------------------------------------
# The sweep
# --------------------------------------------------------------------------------------------

def _cluster(scheduler: str | None, workers: int | None):
    from dask.distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler), None
    n = workers or os.cpu_count() or 1
    # the worker processes start with SIGINT ignored (an ignored signal stays ignored across
    # exec, and Python then installs no KeyboardInterrupt): a Ctrl-C, which the terminal sends
    # to the whole process group, stops the sweep through this process alone, instead of
    # each worker printing its own KeyboardInterrupt traceback
    main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
    try:
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                               dashboard_address=':0',  # a free port (None still binds 8787)
                               # a worker logs an ERROR when the scheduler closes
                               # before it (a Ctrl-C with a batch running); a task's own
                               # error reaches the table through its future instead
                               silence_logs=logging.CRITICAL)
    finally:
        if main:
            signal.signal(signal.SIGINT, previous)
    return Client(cluster), cluster


#: Seconds between two looks at the ``stop`` event while no batch finishes.
STOP_POLL = 0.05


def _finished(pending, stop: threading.Event | None) -> Iterable[Any]:
    """The futures of ``pending`` (a dask ``as_completed``) as they finish; KeyboardInterrupt
    here, and only here, once ``stop`` is set."""
    while True:
        if stop is not None and stop.is_set():
            raise KeyboardInterrupt
        ready = pending.next_batch(block=False)
        if ready:
            yield from ready
        elif pending.is_empty():
            return
        else:
            time.sleep(STOP_POLL)


def run_sweep(cases: Sequence[Case], out: str | Path, *, scheduler: str | None = None,
              workers: int | None = None, client=None, retry_errors: bool = False,
              progress=None, engine: str = 'batch', batch_size: int | None = None,
              batch_progress=None, stop: threading.Event | None = None) -> dict[str, Any]:
    """Run the cases not yet in ``out`` and merge; returns counts and the run id.

    ``client``: an existing ``dask.distributed.Client`` (else one is made from ``scheduler``
    or a LocalCluster of ``workers`` processes).  ``engine``: 'batch' (one Dask task per
    batch of ``batch_size`` cases, ``batch_size_for`` if None; ``quad_batch``) or 'scalar'
    (one task per case, ``loop.run``).  ``progress(done, total, row)`` is called after each
    finished case, ``batch_progress(done, total, rows)`` after each finished batch.
    ``stop``: once set, the sweep raises KeyboardInterrupt at its next safe point (between
    two finished batches, every finished row written) and shuts its cluster down; quad-sweep's
    Ctrl-C sets it, so the interrupt never lands inside dask's own code, where an exception
    at an arbitrary point may leave the client's state half changed (the suspected cause of
    a shutdown that once hung in CI).
    """
    if engine not in ('batch', 'scalar'):
        raise ValueError(f"engine must be 'batch' or 'scalar', got {engine!r}")
    from dask.distributed import as_completed

    out = Path(out)
    table = load_table(out)
    done = set()
    if len(table):
        for r in table.to_dict('records'):
            if retry_errors and r.get('status') == 'error':
                continue
            done.add(key_of(r))
    seen: set = set()
    todo = []
    for c in cases:
        if c.key not in done and c.key not in seen:
            seen.add(c.key)
            todo.append(c)
    run_id = uuid.uuid4().hex[:12]
    summary = {'cases': len(cases), 'skipped': len(cases) - len(todo), 'ran': 0,
               'not_ok': 0, 'errors': 0, 'run_id': run_id, 'table': str(out),
               'wall_time': 0.0}
    start = time.perf_counter()
    if todo:
        own = client is None
        cluster = None
        if own:
            client, cluster = _cluster(scheduler, workers)
        futures: list = []
        try:
            if engine == 'batch':
                n_workers = len(client.scheduler_info().get('workers', {})) or workers or 1
                size = batch_size or batch_size_for(
                    len(todo), n_workers,
                    case_bytes=RECORD_CASE_BYTES if unbatched_metrics() else CASE_BYTES)
                # an explicit batch size keeps one controller and condition per task; the
                # automatic one mixes them (larger batches, the same floats)
                groups = batches(todo, size, mix=batch_size is None)
                summary['batches'] = len(groups)
                summary['batch_size'] = size
                futures = client.map(run_batch_cases, [[asdict(c) for c in g] for g in groups],
                                     pure=False)
            else:
                groups = [[c] for c in todo]
                futures = client.map(run_case, [asdict(c) for c in todo], pure=False)
            by_future = dict(zip(futures, groups))
            batches_done = 0
            for fut in _finished(as_completed(futures), stop):
                group = by_future[fut]
                try:
                    result = fut.result()
                    rows = result if engine == 'batch' else [result]
                except Exception as exc:  # noqa: BLE001 - e.g. a worker died
                    now = _dt.datetime.now(_dt.timezone.utc).isoformat()
                    rows = [{**asdict(case), 'status': 'error', 'stable': False,
                             'failure': f'{type(exc).__name__} on the cluster: {exc}',
                             'finished_at': now} for case in group]
                for row in rows:
                    row['run_id'] = run_id
                    write_part(out, row)
                    summary['ran'] += 1
                    summary['not_ok'] += row.get('status') != 'ok'
                    summary['errors'] += row.get('status') == 'error'
                    if progress is not None:
                        progress(summary['ran'], len(todo), row)
                batches_done += 1
                if batch_progress is not None:
                    batch_progress(batches_done, len(groups), rows)
                fut.release()
        finally:
            if not own:           # the caller's cluster: what this sweep left running stops
                client.cancel([f for f in futures if not f.done()])
            if own:
                client.close()
                if cluster is not None:
                    cluster.close()
    merge(out)
    summary['wall_time'] = time.perf_counter() - start
    return summary


# --------------------------------------------------------------------------------------------
# Command line
# --------------------------------------------------------------------------------------------

def _csv(text: str) -> list[str]:
    return [t.strip() for t in text.split(',') if t.strip()]


def _parse_set(items: Sequence[str]) -> dict[str, Any]:
    out = {}
    for item in items or ():
        if '=' not in item:
            raise SystemExit(f'--set expects KEY=VALUE, got {item!r}')
        k, v = item.split('=', 1)
        out[k.strip()] = yaml.safe_load(v)
    return out


def _parse_define(items: Sequence[str]) -> dict[str, dict[str, Any]]:
    out = {}
    for item in items or ():
        if '=' not in item:
            raise SystemExit(f'--define expects NAME=JSON, got {item!r}')
        k, v = item.split('=', 1)
        try:
            d = json.loads(v)
        except ValueError as exc:
            raise SystemExit(f'--define {k}: not JSON: {exc}') from None
        if not isinstance(d, dict):
            raise SystemExit(f'--define {k}: expected a JSON object')
        out[k.strip()] = d
    return out


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog='quad-sweep', description=__doc__.split('\n\n')[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest='command', required=True)
    r = sub.add_parser('run', help='run a sweep (resumable) into a parquet table')
    r.add_argument('--seeds', type=int, default=20, help='number of wind seeds (default 20)')
    r.add_argument('--first-seed', type=int, default=1, help='first seed (default 1)')
    r.add_argument('--w20', default='0,5,10,15', help='comma-separated W20 values, m/s')
    r.add_argument('--controllers', default='eso_mpc,pid,mpc_no_eso,se3,indi',
                   help=f'comma-separated, from {", ".join(CONTROLLERS)} or --define')
    r.add_argument('--forms', default='paper',
                   help="comma-separated wind models: a Dryden form ('paper', 'mil') or any "
                        'registered wind model (dryden_paper, dryden_mil, gust, ...)')
    r.add_argument('--drag', default='off', help="linear rotor drag: 'off' ([0, 0, 0]) "
                                                 "and/or 'on' ([0.1, 0.1, 0.2] N s/m)")
    r.add_argument('--sensors', default='none',
                   help=f'comma-separated sensor conditions, from {", ".join(SENSORS)} '
                        "(presets sensor_<name>.yaml; 'none' = exact state)")
    r.add_argument('--aero', default='paper',
                   help=f'comma-separated aerodynamics conditions, from {", ".join(AERO)} '
                        "(presets; 'paper' = the paper's rotor model)")
    r.add_argument('--scenario', default='paper', help='scenario name or YAML path')
    r.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                   help='parameter override for every case (VALUE as YAML), repeatable')
    r.add_argument('--define', action='append', default=[], metavar='NAME=JSON',
                   help='define a controller as a JSON object of overrides, repeatable')
    r.add_argument('--out', type=Path, default=Path('results/study.parquet'))
    r.add_argument('--scheduler', default=None, help='address of a running dask scheduler')
    r.add_argument('--workers', type=int, default=None,
                   help='LocalCluster worker processes (default: the number of cores)')
    r.add_argument('--allow-unstable', action='store_true',
                   help="exit 0 when the only cases not ok are 'unstable' or 'diverged' (a "
                        "robustness study's results); an 'error' still exits 1")
    r.add_argument('--retry-errors', action='store_true',
                   help="re-run cases recorded with status 'error'")
    r.add_argument('--every', type=int, default=1, metavar='N',
                   help='print progress every N finished cases (and every case not ok)')
    r.add_argument('--quiet', action='store_true', help='no progress lines')
    r.add_argument('--engine', choices=('batch', 'scalar'), default='batch',
                   help="'batch': B cases at once per Dask task (quad_batch, the default); "
                        "'scalar': one case per task through quad_bringup.loop.run")
    r.add_argument('--batch-size', type=int, default=None, metavar='B',
                   help='cases per batch with --engine batch, of one controller and '
                        'condition (default: from the free memory and the number of '
                        'workers, at most 1024, controllers and conditions mixed)')
    p = sub.add_parser('report', help='write study.md and its figures from a sweep table')
    p.add_argument('--table', type=Path, default=Path('results/study.parquet'))
    p.add_argument('--out', type=Path, default=Path('docs'))
    return ap


def _stop_on_interrupt(stop: threading.Event):
    """A SIGINT handler that sets ``stop`` (``run_sweep`` then stops at its next safe point)
    and ignores the later ones, so a second Ctrl-C cannot cut the clean-up short.  The
    cluster's own logging is switched off too: the shutdown with a batch still running makes
    dask and tornado log errors that say nothing to the user."""
    def handler(signum: int, frame: Any) -> None:  # noqa: ARG001
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        logging.disable(logging.CRITICAL)
        stop.set()
    return handler


def main(argv: Sequence[str] | None = None) -> int:
    """Exit codes: 0 every case ok (or, with ``--allow-unstable``, none raised), 1 some case
    not ok (unstable, diverged, error), 2 bad arguments or an unreadable table (one line),
    130 interrupted (Ctrl-C: one line; the finished cases stay in ``<out>.parts``)."""
    args = build_parser().parse_args(argv)
    if args.command == 'report':
        try:
            path = report(args.table, args.out, GRID)
        except SystemExit as exc:  # report's own one-line refusal (e.g. an empty table)
            print(f'quad-sweep: {exc.code}', file=sys.stderr)
            return exit_codes.BAD_INPUT
        except (OSError, ValueError) as exc:
            print(f'quad-sweep: cannot report {args.table}: {exc}', file=sys.stderr)
            return exit_codes.BAD_INPUT
        print(f'wrote {path}')
        return exit_codes.OK
    try:
        cases = make_cases(range(args.first_seed, args.first_seed + args.seeds),
                           [float(w) for w in _csv(args.w20)], _csv(args.controllers),
                           _csv(args.forms), _csv(args.drag), args.scenario,
                           _parse_set(args.set), _parse_define(args.define),
                           _csv(args.sensors), _csv(args.aero))
    except (ValueError, yaml.YAMLError) as exc:
        print(f'quad-sweep: {exc}', file=sys.stderr)
        return exit_codes.BAD_INPUT
    except SystemExit as exc:  # _parse_set / _parse_define: a one-line message
        print(f'quad-sweep: {exc.code}', file=sys.stderr)
        return exit_codes.BAD_INPUT

    if args.every < 1:
        print(f'quad-sweep: --every must be at least 1, got {args.every}', file=sys.stderr)
        return exit_codes.BAD_INPUT
    if args.batch_size is not None and args.batch_size < 1:
        print(f'quad-sweep: --batch-size must be at least 1, got {args.batch_size}',
              file=sys.stderr)
        return exit_codes.BAD_INPUT
    started = time.perf_counter()
    batched = args.engine == 'batch'

    def batch_progress(done, total, rows):
        if args.quiet:
            return
        elapsed = time.perf_counter() - started
        left = elapsed / done * (total - done)
        ok = sum(r.get('status') == 'ok' for r in rows)

        def values(name):     # a mixed batch holds several of each
            return ','.join(dict.fromkeys(str(r.get(name)) for r in rows))
        print(f'[batch {done}/{total}] {elapsed:.0f} s, about {left:.0f} s left: {len(rows)} '
              f'cases of {values("controller")} sensor={values("sensor")} '
              f'aero={values("aero")} form={values("form")} drag={values("drag")}: {ok} ok, '
              f'{len(rows) - ok} not ok', flush=True)

    def progress(done, total, row):
        if batched and row.get('status') == 'ok':
            return       # per batch (batch_progress); a case not ok gets its own line
        if args.quiet or (done % args.every and done != total and row.get('status') == 'ok'):
            return
        elapsed = time.perf_counter() - started
        left = elapsed / done * (total - done)
        print(f'[{done}/{total}] {elapsed:.0f} s, about {left:.0f} s left: '
              f'{row["controller"]} sensor={row.get("sensor")} aero={row.get("aero")} '
              f'form={row["form"]} drag={row["drag"]} W20={row["w20"]:g} seed={row["seed"]}: '
              f'{row["status"]}' + (f' ({row["failure"]})' if row.get('failure') else ''),
              flush=True)

    stop = threading.Event()
    previous = signal.signal(signal.SIGINT, _stop_on_interrupt(stop))
    try:
        summary = run_sweep(cases, args.out, scheduler=args.scheduler, workers=args.workers,
                            retry_errors=args.retry_errors, progress=progress,
                            engine=args.engine, batch_size=args.batch_size,
                            batch_progress=batch_progress, stop=stop)
    except KeyboardInterrupt:
        signal.signal(signal.SIGINT, signal.SIG_IGN)   # the cluster is stopped already
        kept = len(list(parts_dir(args.out).glob('*.json'))) \
            if parts_dir(args.out).is_dir() else 0
        print(f'quad-sweep: interrupted; {kept} finished case{"" if kept == 1 else "s"} kept in '
              f'{parts_dir(args.out)} (the same command again runs only the rest)',
              file=sys.stderr)
        return exit_codes.INTERRUPTED
    finally:
        signal.signal(signal.SIGINT, previous)
    print(f'{summary["cases"]} cases: {summary["skipped"]} already done, {summary["ran"]} run '
          f'({summary["not_ok"]} not ok) in {summary["wall_time"]:.1f} s -> {summary["table"]}')
    if args.allow_unstable and not summary.get('errors', summary['not_ok']):
        if summary['not_ok']:
            print(f'quad-sweep: {summary["not_ok"]} of {summary["ran"]} cases unstable or '
                  'diverged (recorded results; --allow-unstable)', file=sys.stderr)
        return exit_codes.OK
    if summary['not_ok']:
        print(f'quad-sweep: {summary["not_ok"]} of {summary["ran"]} cases not ok (see the '
              f"table's status and failure columns)", file=sys.stderr)
        return exit_codes.FAILED
    return exit_codes.OK


if __name__ == '__main__':
    sys.exit(main())
