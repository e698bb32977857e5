"""sin, cos, arcsin and arctan2 for the batched laws: numpy's where they are the math
module's floats, else the math module's, element by element.

numpy computes float64 ``sin``, ``cos``, ``arcsin`` and ``arctan2`` with the C library's
functions (as ``math`` does) unless it dispatches to a SIMD library: the x86-64 wheels carry
Intel's SVML kernels, used on AVX-512 (Skylake-X and later) CPUs, which may differ from the C
library by an ulp or a few (numpy's own tests allow up to 4).  ``NUMPY_IS_MATH`` is decided
once, at import, on 25 000 arguments per function over the laws' ranges: a SIMD kernel
differs from the C library on a good fraction of such arguments, so an agreement on all of
them means numpy calls the C library.  Where it does not, the functions below evaluate the
math module's function per element (``np.fromiter``; about 60 ns per element instead of 10),
so the laws stay bit for bit the scalar ones on every CPU.  A domain error (``math.sin(inf)``,
where the scalar law would raise) gives NaN, as numpy does.
"""
from __future__ import annotations

import math
from typing import Callable

import numpy as np

Fn = Callable[..., np.ndarray]


def _safe(fn: Callable[..., float]) -> Callable[..., float]:
    def call(*args: float) -> float:
        try:
            return fn(*args)
        except ValueError:
            return math.nan
    return call


def _elementwise(fn: Callable[..., float]) -> Fn:
    """The math function ``fn`` over arrays (broadcast), with an optional ``out``."""
    safe = _safe(fn)

    def apply(*args: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        arrays = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in args))
        shape = arrays[0].shape
        values = np.fromiter(map(safe, *(a.ravel().tolist() for a in arrays)), dtype=float,
                             count=arrays[0].size).reshape(shape)
        if out is None:
            return values
        out[...] = values
        return out
    return apply


MATH_FUNCTIONS: dict[str, Callable[..., float]] = {
    'sin': math.sin, 'cos': math.cos, 'arcsin': math.asin, 'arctan2': math.atan2}
NUMPY_FUNCTIONS: dict[str, Fn] = {
    'sin': np.sin, 'cos': np.cos, 'arcsin': np.arcsin, 'arctan2': np.arctan2}
#: the math module's functions over arrays (what the laws use where numpy's differ)
ELEMENTWISE: dict[str, Fn] = {k: _elementwise(f) for k, f in MATH_FUNCTIONS.items()}


def numpy_is_math() -> bool:
    """Whether numpy's four functions return the math module's floats here (see above)."""
    rng = np.random.default_rng(7)
    x = np.concatenate([rng.uniform(-4.0, 4.0, 20000), rng.normal(0.0, 1e-2, 5000)])
    y = rng.uniform(-1.0, 1.0, x.size)
    u = np.clip(x / 4.0, -1.0, 1.0)
    for name, args in (('sin', (x,)), ('cos', (x,)), ('arcsin', (u,)), ('arctan2', (x, y))):
        if not np.array_equal(NUMPY_FUNCTIONS[name](*args), ELEMENTWISE[name](*args)):
            return False
    return True


NUMPY_IS_MATH = numpy_is_math()
_CHOSEN = NUMPY_FUNCTIONS if NUMPY_IS_MATH else ELEMENTWISE
sin: Fn = _CHOSEN['sin']
cos: Fn = _CHOSEN['cos']
arcsin: Fn = _CHOSEN['arcsin']
arctan2: Fn = _CHOSEN['arctan2']
