"""The one switch for quad_batch's compiled kernels (numba).

``kernels_enabled()`` is True when numba can be imported and the environment variable
``QUAD_BATCH_KERNELS`` is not ``0`` (nor ``off`` / ``false`` / ``no``); then ``BatchPlant.step``
runs the fused kernel of ``plant_kernel`` (the same floats, bit for bit), else its numpy
path.  The variable is read each time a ``BatchPlant`` is made, so a process (or a test)
can switch between batches; the import of numba is tried once per process.
"""
from __future__ import annotations

import functools
import os
import warnings
from types import ModuleType

#: the environment variable that switches the kernels off (``QUAD_BATCH_KERNELS=0``)
ENV = 'QUAD_BATCH_KERNELS'
_OFF = frozenset({'0', 'off', 'false', 'no'})


@functools.lru_cache(maxsize=None)
def _plant_kernel() -> ModuleType | None:
    """``quad_batch.plant_kernel``, or None if numba is not importable (or breaks)."""
    try:
        from . import plant_kernel
    except ImportError:
        return None
    except Exception as exc:  # noqa: BLE001 - a broken numba install: the numpy path
        warnings.warn(f'quad_batch: numba kernels off ({type(exc).__name__}: {exc})',
                      RuntimeWarning, stacklevel=2)
        return None
    return plant_kernel


def kernels_enabled() -> bool:
    """Whether the compiled kernels are in use (numba importable, not switched off)."""
    if os.environ.get(ENV, '').strip().lower() in _OFF:
        return False
    return _plant_kernel() is not None


def plant_kernel() -> ModuleType | None:
    """The plant kernel's module when the kernels are in use, else None."""
    return _plant_kernel() if kernels_enabled() else None
