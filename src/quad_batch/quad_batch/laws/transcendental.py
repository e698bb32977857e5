"""sin, cos, tan, arcsin, arctan2 and exp for the batched code: numpy's where they are the
math module's floats, else the math module's, element by element (chosen per function).

numpy computes these float64 functions with the C library's
functions (as ``math`` does) unless it dispatches to a SIMD library: the x86-64 wheels carry
Intel's SVML kernels, used on AVX-512 (Skylake-X and later) CPUs, which may differ from the C
library by a few ulp.  ``AGREES`` is decided once per function, at import (about 10 ms), on
5000 arguments over the laws' ranges: a different implementation is expected to differ from
the C library on many of them (not verified on an AVX-512 machine: the one these were written
on has none, and there numpy's functions are glibc's, bit for bit), so an agreement on all of
them is taken to mean that numpy calls the C library.  Where it does not, the functions below
evaluate the math module's function per element (``np.fromiter``; about 150 ns per element
instead of 11 at B = 1024), so the laws stay bit for bit the scalar ones on every CPU.  A
domain error (``math.sin(inf)``, where the scalar law would raise) gives NaN, as numpy does.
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
    'sin': math.sin, 'cos': math.cos, 'tan': math.tan, 'arcsin': math.asin,
    'arctan2': math.atan2, 'exp': math.exp}
NUMPY_FUNCTIONS: dict[str, Fn] = {
    'sin': np.sin, 'cos': np.cos, 'tan': np.tan, 'arcsin': np.arcsin, 'arctan2': np.arctan2,
    'exp': np.exp}
#: the math module's functions over arrays (what the laws use where numpy's differ)
ELEMENTWISE: dict[str, Fn] = {k: _elementwise(f) for k, f in MATH_FUNCTIONS.items()}


def _probe_arguments() -> dict[str, tuple[np.ndarray, ...]]:
    rng = np.random.default_rng(7)
    x = np.concatenate([rng.uniform(-4.0, 4.0, 4000), rng.normal(0.0, 1e-2, 1000)])
    y = rng.uniform(-1.0, 1.0, x.size)
    return {'sin': (x,), 'cos': (x,), 'tan': (x,), 'arcsin': (np.clip(x / 4.0, -1.0, 1.0),),
            'arctan2': (x, y), 'exp': (4.0 * x,)}


def numpy_agrees() -> dict[str, bool]:
    """Per function, whether numpy's returns the math module's floats here (see above)."""
    args = _probe_arguments()
    return {name: bool(np.array_equal(NUMPY_FUNCTIONS[name](*args[name]),
                                      ELEMENTWISE[name](*args[name])))
            for name in MATH_FUNCTIONS}


#: per function: numpy's is the math module's on this machine
AGREES = numpy_agrees()
NUMPY_IS_MATH = all(AGREES.values())
sin: Fn = NUMPY_FUNCTIONS['sin'] if AGREES['sin'] else ELEMENTWISE['sin']
cos: Fn = NUMPY_FUNCTIONS['cos'] if AGREES['cos'] else ELEMENTWISE['cos']
tan: Fn = NUMPY_FUNCTIONS['tan'] if AGREES['tan'] else ELEMENTWISE['tan']
arcsin: Fn = NUMPY_FUNCTIONS['arcsin'] if AGREES['arcsin'] else ELEMENTWISE['arcsin']
arctan2: Fn = NUMPY_FUNCTIONS['arctan2'] if AGREES['arctan2'] else ELEMENTWISE['arctan2']
exp: Fn = NUMPY_FUNCTIONS['exp'] if AGREES['exp'] else ELEMENTWISE['exp']
