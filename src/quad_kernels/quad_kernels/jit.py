"""The one numba decorator of quad_batch's kernel modules (imports numba: only kernel modules,
loaded through ``kernels``, import this)."""
from __future__ import annotations

from typing import Callable, Literal

from numba import njit


def jit(inline: Literal['never', 'always'] = 'never') -> Callable[[Callable], Callable]:
    """``njit(cache=True, error_model='numpy', inline=inline)``: no fastmath (LLVM gets no
    ``contract`` / ``reassoc`` flags, so no FMA and no re-ordering: the numpy path's floats)
    and no parallel.  Without the cache if numba finds no writable place for it (numba raises
    RuntimeError when the function is decorated).

    ``error_model='numpy'``: a float division by zero gives inf / NaN as numpy does, not a
    ``ZeroDivisionError``."""
    def wrap(fn: Callable) -> Callable:
        try:
            return njit(cache=True, error_model='numpy', inline=inline)(fn)
        except RuntimeError:
            return njit(cache=False, error_model='numpy', inline=inline)(fn)
    return wrap
