"""Reading a bag back holds the record it returns, not the bag (issue 17).

tracemalloc's peak while ``read_bag`` reads a bag of 2N steps, less its peak for N steps,
divided by N, is the memory the reader needs per step.  It must stay within 1.25 times what
the returned record itself holds per step (its distinct arrays' bytes):

* the record's rows and stamps grow in ``array('d')`` buffers, which CPython over-allocates
  by at most 1/16 plus 7 elements as they grow (6.3 %), and ``build`` hands them to numpy
  without a copy;
* the MCAP stream holds one chunk at a time (about 1 MB whatever the bag's length, so it
  cancels in the difference), the step sequences a few counters and the last message of
  each topic.

The regressions this guards against are far outside 1.25: a copy in ``RecordBuilder.build``
holds the rows twice (2x); a reader that queues every message of the file before yielding
the first (the mcap seeking reader with ``log_time_order=False``) holds the whole bag,
about 4 KB per step here against a record of 0.6 KB (7x).  Not a timed test.
"""
from __future__ import annotations

import gc
import json
import tracemalloc

import numpy as np

from quad_common import topics
from quad_recording.bag_reader import read_bag
from quad_recording.bag_writer import PARAMETERS_KEY, BagWriter
from quad_recording.testing import DT, SYNTH_PARAMS, stamp_ns, step_values
from quad_ros import codecs

#: Steps of the shorter bag (the longer has twice as many): several 1 MB chunks each.
N = 2000
#: Largest ratio of the reader's memory per step to the record's own bytes per step.
RATIO = 1.25


def write_bag(path, steps: int) -> None:
    """A bag of ``steps`` synthetic steps, serialized with the graph's own codecs (fast)."""
    w = BagWriter(path)
    names = {t.key: topics.resolved(t, 'quad') for t in (topics.CLOCK, *topics.STEP_TOPICS)}
    for t in (topics.CLOCK, *topics.STEP_TOPICS):
        w.add_topic(names[t.key], t.type)
    encoders = [(names[t.key], t.key, t.sample, codecs.topic_encoder(t, DT))
                for t in topics.STEP_TOPICS]
    for k in range(steps):
        values = step_values(k)
        w.write(names[topics.CLOCK.key], stamp_ns(k), codecs.clock_bytes(k, DT))
        for name, key, sample, encode in encoders:
            w.write(name, stamp_ns(k), encode(k, sample(*values[key])))
    w.set_custom_data(PARAMETERS_KEY, json.dumps({'duration': round((steps - 1) * DT, 9),
                                                  **SYNTH_PARAMS}))
    w.close()


def record_bytes(rec) -> int:
    """Bytes the record's builder holds: its stamps (shared arrays counted once) and every
    topic's rows (a topic whose rows equal another's shares them only after ``build``)."""
    seen: dict[int, int] = {}
    for a in rec.stamps.values():
        base = a
        while isinstance(base.base, np.ndarray):
            base = base.base
        seen[id(base)] = a.nbytes
    return sum(seen.values()) + sum(a.nbytes for a in rec.data.values())


def peak_of_reading(path):
    gc.collect()
    tracemalloc.start()
    try:
        rec = read_bag(path)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    return rec, peak


def test_reading_a_bag_holds_the_record_not_the_bag(tmp_path):
    write_bag(tmp_path / 'short', N)
    write_bag(tmp_path / 'long', 2 * N)
    read_bag(tmp_path / 'short')   # imports and caches of a first read are not per step
    short, peak_short = peak_of_reading(tmp_path / 'short')
    long_, peak_long = peak_of_reading(tmp_path / 'long')
    assert len(short.stamps['odometry']) == N and len(long_.stamps['odometry']) == 2 * N
    assert long_.meta['completeness']['complete']
    per_step_record = (record_bytes(long_) - record_bytes(short)) / N
    per_step_peak = (peak_long - peak_short) / N
    bag = sum(f.stat().st_size for f in (tmp_path / 'long').glob('*.mcap'))
    assert bag / (2 * N) > 2 * RATIO * per_step_record   # holding the bag would fail
    assert per_step_peak <= RATIO * per_step_record, (
        f'reading holds {per_step_peak:.0f} bytes per step, the record '
        f'{per_step_record:.0f} (bag {bag / (2 * N):.0f} bytes per step)')
