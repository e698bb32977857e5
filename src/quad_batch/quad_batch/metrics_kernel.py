"""Compiled (numba) parts of ``quad_batch.metrics.StreamingMetrics``: the same floats, bit
for bit, as its numpy path.

Imported only through ``quad_batch.kernels`` (it imports numba at the top):
``StreamingMetrics`` asks ``kernels.kernel('metrics_kernel')`` when it is made and uses the
numpy path when that is None (``QUAD_BATCH_KERNELS=0``).

* ``gather``: the copy ``finish`` reduces, a few cases' series turned from the kept (steps,
  series, cases) layout into per-case rows.  numpy's strided copy of the transposed view
  reads one cache line per element (0.37 s at B = 1024, 2001 steps); this loop reads the
  cases of a step contiguously.  Only copies: no arithmetic, so the floats cannot change.

Same rules as ``plant_kernel``: ``quad_batch.jit`` (no fastmath, no parallel, cache=True),
and nothing here calls a function defined in another file (numba keys its cache on this
file's contents).
"""
from __future__ import annotations

import numpy as np

from .jit import jit as _jit


@_jit()
def gather(series: np.ndarray, n: int, idx: np.ndarray, out: np.ndarray,
           lead0: int, lead: np.ndarray) -> None:
    """``out[r, j, k] = series[k, j, idx[r]]`` for steps k < n, every series j; and
    ``lead[r, k, j - lead0] = series[k, j, idx[r]]`` for k < n - 1 and the series
    ``lead0 ..`` (the control inputs and thrust axis, step by step as the efforts sum them).
    """
    c = idx.shape[0]
    n_series = series.shape[1]
    n_lead = lead.shape[2]
    for k in range(n):
        for j in range(n_series):
            row = series[k, j]
            for r in range(c):
                out[r, j, k] = row[idx[r]]
    for k in range(n - 1):
        for j in range(n_lead):
            row = series[k, lead0 + j]
            for r in range(c):
                lead[r, k, j] = row[idx[r]]
