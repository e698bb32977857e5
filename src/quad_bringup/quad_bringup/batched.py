"""Cases through the batched engine with every registered metric (quad-sweep, the study
scripts).

``quad_batch.metrics`` computes the registry's metrics of today without keeping records
(``METRIC_NAMES``).  A metric registered beyond them (one decorated function in
``quad_analysis/metrics.py``, docs/architecture.md) must still reach the sweep table: then
the engine keeps each case's record and the missing metrics are made from it by the
registry's own functions, the scalar path's values exactly (the record is the scalar
loop's, bit for bit).  This costs the records' memory (``RECORD_CASE_BYTES`` a case), so it
happens only when such a metric exists.
"""
from __future__ import annotations

from typing import Any, Mapping, Sequence

Params = Mapping[str, Mapping[str, Any]]

#: Memory a batched case holds with records over 40 s: its step rows twice (the batch's
#: history and the case's record, 82 doubles x 4001 steps, 2.6 MB each), the metric series
#: (0.6 MB) and its states, bytes (``sweep.batch_size_for`` keeps to a quarter of the free
#: memory, which is the margin).
RECORD_CASE_BYTES = 6 << 20


def unbatched_metrics() -> tuple[str, ...]:
    """Registered metrics the batched engine does not compute, in registry order."""
    from quad_analysis.metrics import METRICS
    from quad_batch.metrics import METRIC_NAMES, RUN_FACTS
    return tuple(n for n in METRICS.names() if n not in METRIC_NAMES | RUN_FACTS)


def fly(cases: Sequence[Params], *, record: bool = False) -> list[Any]:
    """``quad_batch.engine.run`` of ``cases`` in mixed batches, each result's metrics those
    of ``fly_scalar`` (``compute_metrics`` of a no-ROS record): the same keys in the same
    order, ``unbatched_metrics`` made from the record (dropped again unless ``record``) and
    the run facts None, as a record without run meta gives them."""
    from quad_analysis.metrics import METRICS, RunContext, flatten
    from quad_batch import engine
    from quad_batch.metrics import RUN_FACTS

    from . import scenario
    extra = unbatched_metrics()
    results = engine.run(list(cases), record=record or bool(extra), mix=True)
    names = METRICS.names()
    for params, res in zip(cases, results):
        if res.error is None:
            got = dict(res.metrics)
            if extra and res.record is not None:
                ctx = RunContext(res.record, scenario.flat(params))
                got.update(flatten({n: METRICS.entry(n).factory(ctx) for n in extra}))
            res.metrics = {k: v for n in names
                           for k, v in (((n, None),) if n in RUN_FACTS else
                                        ((k, got[k]) for k in got
                                         if k == n or k.startswith(n + '.')))}
        if not record:
            res.record = None
    return results
