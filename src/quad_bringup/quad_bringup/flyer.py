"""Fly lists of scenario cases on a few processes, batched or one by one; no ROS.

The study scripts (scripts/pareto.py, tune_baselines.py, bandwidth_sweep.py,
bandwidth_noise_sweep.py, scenario_table.py) hand a ``Flyer`` lists of resolved scenario
parameter mappings (what ``loop.run`` takes) and get back one summary per case, in order.
``engine='batch'`` splits each list into one chunk per process and flies a chunk with
``quad_batch.engine.run`` (B cases at once, the same floats as ``loop.run``);
``engine='scalar'`` flies each case through ``loop.run``.  Either way the script's
``summary(params, flight)`` runs in the worker process on a ``Flight``, so only the summary
crosses back (not the record).

A list too short to fill a batch on every process (fewer than ``MIN_BATCH`` cases a
process) is flown one by one even with ``engine='batch'``: a batch step costs about 1.9 ms
whatever its size up to tens of cases (numpy's per-call cost), the scalar loop about 0.15 ms
per case (paper scenario; measured 2026-12-22, a 3-case batch 7.6 s against 1.7 s one by
one), so below about 13 cases a batch is slower.  The two paths give the same floats, so
the choice is one of speed only.
"""
from __future__ import annotations

import argparse
import math
import os
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

from quad_common.failures import describe
from quad_common.records import RunRecord

from .batched import RECORD_CASE_BYTES, unbatched_metrics

Params = Mapping[str, Mapping[str, Any]]

#: Fewest cases per process for which a batch beats the scalar loop (see the docstring).
MIN_BATCH = 16
#: The engines a script can fly its runs on (``--engine``).
ENGINES = ('batch', 'scalar')
ENGINE_HELP = ("'batch': the runs B at once (quad_batch); 'scalar': one by one through the "
               'no-ROS loop; the same numbers')


def add_engine_argument(parser: argparse.ArgumentParser, help_text: str = ENGINE_HELP) -> None:
    """The study scripts' ``--engine`` option (default 'batch')."""
    parser.add_argument('--engine', choices=ENGINES, default='batch', help=help_text)


@dataclass
class Flight:
    """One flown case, as a study script summarises it."""

    #: the plant's failure (``meta['run']['failure']``) or, if the case raised, the error
    failure: str | None
    #: the case raised (its cores refused the parameters, or the loop raised)
    raised: bool
    #: quad_analysis's metrics, flattened (``'rmse_axis.x'``); ``{}`` if the case raised
    metrics: dict[str, Any] = field(default_factory=dict)
    #: the run's record (``record=True`` only; None if the case raised)
    record: RunRecord | None = None
    #: wall time of the run (batched: the batch's over its size), s
    wall_time: float = 0.0


Summary = Callable[[Params, Flight], Any]


def fly_scalar(params: Params, record: bool = False) -> Flight:
    """One case through ``loop.run``; never raises."""
    from quad_analysis.metrics import compute_metrics, flatten

    from . import loop, scenario
    start = time.perf_counter()
    try:
        rec = loop.run(params)
        metrics = flatten(compute_metrics(rec, scenario.flat(params)))
    except Exception as exc:  # noqa: BLE001 - a case that raises is a failure of its own
        return Flight(describe(exc), True, wall_time=time.perf_counter() - start)
    return Flight(rec.meta['run']['failure'], False, metrics, rec if record else None,
                  time.perf_counter() - start)


def fly_batch(cases: Sequence[Params], record: bool = False) -> list[Flight]:
    """Cases through ``quad_batch.engine.run``, in mixed batches (laws, sensors and drag
    terms side by side: fewer, larger batches, the same floats), with every registered
    metric (``batched.fly``)."""
    from .batched import fly
    out = []
    for r in fly(cases, record=record):
        if r.error is not None:
            out.append(Flight(r.error, True, wall_time=r.wall_time))
        else:
            out.append(Flight(r.failure, False, r.metrics, r.record, r.wall_time))
    return out


def _scalar_task(task: tuple[Summary, bool, Params]) -> Any:
    summary, record, params = task
    return summary(params, fly_scalar(params, record))


def _batch_task(task: tuple[Summary, bool, Sequence[Params]]) -> list[Any]:
    summary, record, chunk = task
    return [summary(p, f) for p, f in zip(chunk, fly_batch(chunk, record))]


def chunks(cases: Sequence[Params], jobs: int, record: bool = False) -> list[list[Params]]:
    """The cases in equal chunks, one batch per process (or a multiple of ``jobs`` of
    them), each within ``sweep.batch_size_for``'s memory bound (``RECORD_CASE_BYTES`` a
    case with records, which a metric the engine does not compute needs too) and its
    largest batch."""
    from .sweep import CASE_BYTES, batch_size_for
    keeps_records = record or bool(unbatched_metrics())
    largest = batch_size_for(len(cases), jobs, batches_per_worker=1,
                             case_bytes=RECORD_CASE_BYTES if keeps_records else CASE_BYTES)
    n = jobs * math.ceil(math.ceil(len(cases) / largest) / jobs)
    size = math.ceil(len(cases) / n)
    return [list(cases[i:i + size]) for i in range(0, len(cases), size)]


class Flyer:
    """Flies lists of cases on ``jobs`` processes with ``engine`` ('batch' or 'scalar');
    ``summary(params, flight)`` (a module-level function: it is pickled to the workers)
    makes each case's result.  ``record``: the flights carry their records.  ``min_batch``:
    the fewest cases per process that go to the batched engine."""

    def __init__(self, jobs: int, engine: str, summary: Summary, *, record: bool = False,
                 initializer: Callable[[], None] | None = None, chunksize: int = 4,
                 min_batch: int = MIN_BATCH) -> None:
        if engine not in ENGINES:
            raise ValueError(f"engine must be one of {ENGINES}, got {engine!r}")
        self.jobs, self.engine, self.summary, self.record = jobs, engine, summary, record
        self.chunksize, self.min_batch = chunksize, min_batch
        self.pool = ProcessPoolExecutor(max_workers=jobs, initializer=initializer)
        self.runs = 0

    def batched(self, n_cases: int) -> bool:
        """Whether a list of ``n_cases`` goes to the batched engine (see the module doc)."""
        return self.engine == 'batch' and n_cases >= self.min_batch * self.jobs

    def __call__(self, cases: Sequence[Params]) -> list[Any]:
        """The summaries of ``cases``, in their order (batched or one by one: ``batched``)."""
        cases = list(cases)
        self.runs += len(cases)
        if not cases:
            return []
        if not self.batched(len(cases)):
            return list(self.pool.map(_scalar_task,
                                      [(self.summary, self.record, c) for c in cases],
                                      chunksize=self.chunksize))
        parts = self.pool.map(_batch_task, [(self.summary, self.record, c)
                                            for c in chunks(cases, self.jobs, self.record)])
        return [r for part in parts for r in part]

    def close(self) -> None:
        self.pool.shutdown()

    def __enter__(self) -> Flyer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def nice() -> None:
    """A pool initializer: the workers at nice 10 (the scripts run beside other jobs)."""
    try:
        os.nice(10)
    except OSError:
        pass

