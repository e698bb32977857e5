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
from typing import Any, Callable, Mapping

from quad_common import graph, topics
from quad_common.measurement import input_view
from quad_common.records import RecordBuilder, RunRecord


def run(params: Mapping[str, Mapping[str, Any]], meta: Mapping[str, Any] | None = None
        ) -> RunRecord:
    """Fly one scenario; the record's meta holds wall time and any failure."""
    cores = {spec.name: graph.build_core(spec, params[spec.name]) for spec in graph.LOCKSTEP_NODES}
    source = next(s for s in graph.LOCKSTEP_NODES if s.lead_outputs)
    plant = cores[source.name]
    dt = params[source.name]['time_step']
    n = plant.last_step
    rec = RecordBuilder()
    # The call plan, made once: per node in step order its step and (input key, view) pairs;
    # per step topic the record's two appends.
    plan: list[tuple[Callable, tuple[tuple[str, Callable[[Any], Any] | None], ...]]] = [
        (cores[spec.name].step, tuple((t.key, input_view(t.type)) for t in spec.inputs))
        for spec in graph.STEP_ORDER]
    sinks = [(t.key, *rec.sinks(t.key)) for t in topics.STEP_TOPICS]
    lead = plant.lead
    failure = None
    start = time.perf_counter()
    for k in range(n + 1):
        t = k * dt
        values: dict[str, Any] = dict(lead(k))
        # one view per value and step, shared by its consumers: the same function of the same
        # floats, as each node computes it from the bytes (the identity sensor's odometry is
        # its ground truth, the very row)
        viewed: dict[tuple[int, Any], Any] = {}
        for step, inputs in plan:
            given = {}
            for key, view in inputs:
                value = values[key]
                if view is not None:
                    memo = (id(value), view)
                    seen = viewed.get(memo)
                    if seen is None:
                        seen = viewed[memo] = view(value)
                    value = seen
                given[key] = value
            values.update(step(k, given))
        for key, stamp, row in sinks:
            stamp(t)
            row(values[key])
        if plant.failure is not None:
            failure = plant.failure
            break
    wall = time.perf_counter() - start
    info = dict(meta or {})
    info.update(wall_time=wall, failure=failure, steps=n)
    return rec.build({'run': info})
