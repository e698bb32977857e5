"""Exit codes of every executable of the project, defined once.

The launcher returns them for the whole run, a node for itself, quad-analyze and quad-sweep
for their inputs and results.
"""
from __future__ import annotations

import signal

#: The run (or the node, or the command) finished normally.
OK = 0
#: A node died (launcher), or a result is incomplete or inconsistent (analysis, sweep).
FAILED = 1
#: Bad input: invalid or unknown parameters or arguments, bad paths, a full disk.
BAD_INPUT = 2
#: The vehicle diverged (crash, tilt limit, non-finite state).
DIVERGED = 3
#: The run did not reach its end in the wall-clock limit.
TIMEOUT = 4
#: Interrupted (SIGINT, SIGTERM, SIGHUP); 128 + SIGINT as shells report it.
INTERRUPTED = 130
#: The signals that interrupt a run or stop a node quietly (exit ``INTERRUPTED``).
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
