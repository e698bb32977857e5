"""Several batched laws in one batch: each law steps its own contiguous block of columns.

A batch's plant, wind, sensor, references, observers and metrics are the same code for
every law, so cases of different laws can share them; only the law differs.  ``MixedLaw``
holds one batched law per block of consecutive columns of one law (the engine orders a
batch's cases by law pair, ``engine.groups``, so the blocks are few) and steps each on
views of its block: the law sees the arrays of its cases alone, exactly as if it flew them
in a batch of their own, and its outputs are copied into the batch's columns.  A law's
floats do not depend on the other columns (every batched operation is element by
element), so this is exact.
"""
from __future__ import annotations

from typing import Any, Callable, Sequence

import numpy as np

Array = np.ndarray


def _view(value: Any, block: slice, n: int) -> Any:
    """``value`` (a (B,) array, a float, or a (named) tuple of them) on the columns
    ``block``."""
    if isinstance(value, np.ndarray):
        return value[block] if value.ndim == 1 and value.shape[0] == n else value
    if isinstance(value, tuple):
        if all(type(v) is np.ndarray and v.shape == (n,) for v in value):
            parts = [v[block] for v in value]      # the common case: a tuple of rows
        else:
            parts = [_view(v, block, n) for v in value]
        return type(value)(*parts) if hasattr(value, '_fields') else tuple(parts)
    return value


def _empty_like(value: Any, n: int) -> Any:
    """An (uninitialised) (B,) array per leaf of ``value``, in its structure."""
    if isinstance(value, tuple):
        parts = [_empty_like(v, n) for v in value]
        return type(value)(*parts) if hasattr(value, '_fields') else tuple(parts)
    return np.empty(n, dtype=np.asarray(value).dtype)


def _fill(out: Any, value: Any, block: slice) -> None:
    """Copy ``value`` into the columns ``block`` of ``out`` (same structure)."""
    if isinstance(out, tuple):
        for o, v in zip(out, value):
            _fill(o, v, block)
    else:
        out[block] = value


class MixedLaw:
    """The batched-law contract over blocks of columns, one law per block."""

    def __init__(self, names: Sequence[str], params: Sequence[Any],
                 make: Callable[[str, Sequence[Any]], Any]) -> None:
        self.n = len(names)
        self.blocks: list[tuple[slice, Any]] = []
        start = 0
        for i in range(1, self.n + 1):
            if i == self.n or names[i] != names[start]:
                self.blocks.append((slice(start, i), make(names[start], params[start:i])))
                start = i

    def step(self, *inputs: Any) -> Any:
        """Each law's ``step`` on its columns of ``inputs``; the outputs over the batch."""
        n = self.n
        out = None
        for block, law in self.blocks:
            value = law.step(*(_view(x, block, n) for x in inputs))
            if out is None:
                out = _empty_like(value, n)
            _fill(out, value, block)
        return out

    def update(self, params: Sequence[Any]) -> None:
        """``update`` of each law with its cases' parameters."""
        for block, law in self.blocks:
            law.update(params[block])
