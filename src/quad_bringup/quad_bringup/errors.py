"""The launcher's error (one line and an exit code) and its exit codes."""
from __future__ import annotations

from quad_common import exit_codes

EXIT_NODE_DIED = exit_codes.FAILED
EXIT_INCOMPLETE = exit_codes.FAILED
EXIT_BAD_INPUT = exit_codes.BAD_INPUT
EXIT_DIVERGED = exit_codes.DIVERGED
EXIT_TIMEOUT = exit_codes.TIMEOUT
EXIT_INTERRUPTED = exit_codes.INTERRUPTED


class LaunchError(RuntimeError):
    """The run could not finish; ``code`` is the launcher's exit code.  ``refused``: the
    graph was refused before its run started (a busy domain), so what this launch wrote
    into --out is removed."""

    def __init__(self, message: str, code: int, refused: bool = False) -> None:
        super().__init__(message)
        self.code = code
        self.refused = refused

