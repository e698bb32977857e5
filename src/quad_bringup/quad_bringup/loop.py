"""The closed loop without ROS: the cores the nodes wrap, stepped in the node table's order.

Step ``k`` (``t = k dt``, ``k = 0..N``) runs exactly what the graph runs for that step, on the
same floats: the lead outputs of the plant (its state), then every lockstep core in
``graph.STEP_ORDER`` (derived from the node table's inputs and outputs: wind, reference,
position and attitude controllers, then the plant, which integrates to ``k + 1``, or at
``k = N`` only reports what it would apply).  Each core sees its inputs as the nodes do (an
odometry as a ``Measurement``).  Every step topic therefore has ``N + 1`` rows, like the bag
of a graph run.
"""
from __future__ import annotations

import time
from typing import Any, Callable, Iterable, Mapping

from quad_common import graph, topics
from quad_common.measurement import input_view
from quad_common.records import RecordBuilder, RunRecord
from quad_common.steps import step_count


def run(params: Mapping[str, Mapping[str, Any]], meta: Mapping[str, Any] | None = None
        ) -> RunRecord:
    """Fly one scenario; the record's meta holds wall time and any failure."""
    cores = {spec.name: graph.build_core(spec, params[spec.name]) for spec in graph.LOCKSTEP_NODES}
    source = next(s for s in graph.LOCKSTEP_NODES if s.lead_outputs)
    plant = cores[source.name]
    dt = params[source.name]['time_step']
    n = step_count(params[source.name]['duration'], dt)
    rec = RecordBuilder(step=dt)
    # The call plan, made once.  A value read through a view (an odometry as a Measurement)
    # is viewed once, when it is produced, and kept beside it under (key, 'viewed'); its
    # consumers read that: the same function of the same floats, as each node computes it
    # from the bytes.
    views = {t.key: view for spec in graph.STEP_ORDER for t in spec.inputs
             if (view := input_view(t.type)) is not None}

    def viewed(keys: Iterable[str]) -> tuple[tuple[str, Any, Callable[[Any], Any]], ...]:
        return tuple((key, (key, 'viewed'), views[key]) for key in keys if key in views)

    lead_views = viewed(t.key for t in source.lead_outputs)
    plan = [(cores[spec.name].step,
             tuple((t.key, (t.key, 'viewed') if t.key in views else t.key) for t in spec.inputs),
             viewed(t.key for t in spec.outputs)) for spec in graph.STEP_ORDER]
    # one row per step and topic; the stamps k dt are made by build (the same products)
    sinks = [(t.key, *rec.grid_rows(t.key)) for t in topics.STEP_TOPICS]
    lead = plant.lead
    failure = None
    start = time.perf_counter()
    for k in range(n + 1):
        values: dict[Any, Any] = dict(lead(k))
        # one view per value: the identity sensor's odometry is its ground truth, the very
        # row, and is viewed once
        last = last_view = last_viewed = None
        for key, to, view in lead_views:
            value = values[key]
            if value is not last or view is not last_view:
                last, last_view, last_viewed = value, view, view(value)
            values[to] = last_viewed
        for step, keys, output_views in plan:
            out = step(k, {key: values[source_key] for key, source_key in keys})
            values.update(out)
            for key, to, view in output_views:
                values[to] = view(out[key])
        for key, write, pack in sinks:
            write(pack(*values[key]))
        if plant.failure is not None:
            failure = plant.failure
            break
    wall = time.perf_counter() - start
    info = dict(meta or {})
    info.update(wall_time=wall, failure=failure, steps=n)
    return rec.build({'run': info})
