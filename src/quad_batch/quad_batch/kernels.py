"""The one switch for the compiled kernels (numba, package ``quad_kernels``).

``kernels_enabled()`` is True when numba can be imported and the environment variable
``QUAD_BATCH_KERNELS`` is not ``0`` (nor ``off`` / ``false`` / ``no``).  Then each batched part
that has a kernel module (``KERNEL_MODULES``: ``quad_kernels.plant`` for ``BatchPlant.step``,
...) runs it (the same floats as its numpy path, bit for bit), else its numpy path.  A part
asks ``kernel(name)`` when it is made, so the variable is read per batch and a process (or a
test) can switch between batches; each module is imported once per process.
"""
from __future__ import annotations

import functools
import importlib
import os
import warnings
from types import ModuleType

#: the environment variable that switches the kernels off (``QUAD_BATCH_KERNELS=0``)
ENV = 'QUAD_BATCH_KERNELS'
_OFF = frozenset({'0', 'off', 'false', 'no'})

#: The modules of ``quad_kernels``, by the part they serve (each imports numba at its top).
KERNEL_MODULES = ('plant', 'check', 'lead', 'wind', 'control', 'metrics')


@functools.lru_cache(maxsize=None)
def _load(name: str) -> ModuleType | None:
    """``quad_kernels.<name>``, or None if numba is not importable (or breaks)."""
    if name not in KERNEL_MODULES:
        raise ValueError(f'unknown kernel module {name!r} (known: {", ".join(KERNEL_MODULES)})')
    try:
        return importlib.import_module(f'quad_kernels.{name}')
    except ImportError:
        return None
    except Exception as exc:  # noqa: BLE001 - a broken numba install: the numpy path
        warnings.warn(f'quad_batch: numba kernels off ({type(exc).__name__}: {exc})',
                      RuntimeWarning, stacklevel=2)
        return None


def cache_clear() -> None:
    """Forget which modules imported (tests that hide numba)."""
    _load.cache_clear()


def kernels_enabled() -> bool:
    """Whether the compiled kernels are in use (numba importable, not switched off)."""
    if os.environ.get(ENV, '').strip().lower() in _OFF:
        return False
    return _load(KERNEL_MODULES[0]) is not None


def kernel(name: str) -> ModuleType | None:
    """Kernel module ``quad_kernels.<name>`` (``name`` one of ``KERNEL_MODULES``) when the
    kernels are in use, else None."""
    return _load(name) if kernels_enabled() else None


def plant_kernel() -> ModuleType | None:
    """The plant kernel's module when the kernels are in use, else None."""
    return kernel('plant')
