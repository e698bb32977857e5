"""One text for an exception that becomes a run's or a case's failure (the sweep table, the
batched engine, the study scripts): its type, message, and the file and line that raised."""
from __future__ import annotations

import traceback
from pathlib import Path


def describe(exc: BaseException) -> str:
    """``'ValueError: message (file.py:123)'``: the exception and the innermost frame."""
    last = traceback.extract_tb(exc.__traceback__)[-1] if exc.__traceback__ else None
    where = f' ({Path(last.filename).name}:{last.lineno})' if last else ''
    return f'{type(exc).__name__}: {exc}{where}'
