"""Compiled (numba) loops over the cases of quad_batch's parts.

Each module (``plant``, ``check``, ``lead``, ``wind``, ``control``, ``metrics``) imports numba
at its top, so it is loaded only through ``quad_batch.kernels`` (the switch, with the numpy
fallback); every jitted function calls only what its own file defines, because numba keys a
function's cache on its own file's contents.  The decorator is ``jit.jit``.
"""
