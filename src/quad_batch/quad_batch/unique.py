"""One scalar object per distinct parameter set, its outputs broadcast to the cases."""
from __future__ import annotations

from typing import Any, Callable, Iterable, Mapping, Sequence

import numpy as np

from quad_kernels import layout


def _key(params: Mapping[str, Any], ignore: Iterable[str]) -> str:
    skip = set(ignore)
    return repr(sorted((k, v) for k, v in params.items() if k not in skip))


class Broadcast:
    """Cases grouped by their parameters (``ignore``: names the object does not read).

    ``rows(fn)`` calls ``fn(obj)`` once per group (a tuple of floats) and returns one (B,)
    array per field: the scalar values themselves, so they are the scalar model's bit for bit
    (the rows of one fresh (fields, B) array each call).
    """

    def __init__(self, params: Sequence[Mapping[str, Any]],
                 make: Callable[[Mapping[str, Any]], Any],
                 ignore: Iterable[str] = ('seed',)) -> None:
        ignore = tuple(ignore)
        keys: dict[str, int] = {}
        index = []
        self.objects: list[Any] = []
        for p in params:
            k = _key(p, ignore)
            if k not in keys:
                keys[k] = len(self.objects)
                self.objects.append(make(p))
            index.append(keys[k])
        self.index = np.array(index, dtype=np.intp)
        self.single = len(self.objects) == 1
        self.n = len(index)

    def rows(self, fn: Callable[[Any], Sequence[float]]) -> tuple[np.ndarray, ...]:
        """Per field, the (B,) array of every case's value."""
        values = np.array([tuple(fn(o)) for o in self.objects], dtype=float)
        if self.single:             # one (fields, B) array filled at once, not a np.full each
            out = layout.rows(values.shape[1], self.n)
            out[...] = values[0][:, None]
            return tuple(out)
        return tuple(np.take(values.T.copy(), self.index, axis=1))
