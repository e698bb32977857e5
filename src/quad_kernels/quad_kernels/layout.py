"""The one layout rule for (k, B) arrays that kernels stream through (no numba here).

A case is a column, a quantity a row of B doubles.  With B a multiple of 512 (B = 1024: rows
8 KB apart) element i of every row maps to the same L1 cache set, so a loop over the cases
that reads or writes many rows at once evicts its own lines (measured here at B = 1024: the
position observer bank 140 against 38 us at B = 1000, the whole engine step 2.21 against
1.87 us per case-step).  ``rows`` pads each row by ``PAD`` doubles (one cache line) and hands
out the first B columns: each row stays contiguous, the rows are one line apart in the sets,
and no float changes (a layout, not an operation).
"""
from __future__ import annotations

import numpy as np

#: doubles added to each row (one 64-byte cache line)
PAD = 8


def rows(*shape: int, zeros: bool = False) -> np.ndarray:
    """A float64 array of ``shape`` (its last axis the cases) whose rows are contiguous and
    ``PAD`` doubles longer than the view; zeros (``np.zeros``: pages zeroed when first
    touched) or uninitialised."""
    *lead, n = shape
    base = (np.zeros if zeros else np.empty)((*lead, n + PAD))
    return base[..., :n]
