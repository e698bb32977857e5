"""The launcher's entry point (``quad-run``, ros2_ws/launch.py): interrupts before and after
the run.

``launch.main`` turns SIGINT, SIGTERM and SIGHUP into a clean stop (exit 130, every node
stopped, the bag closed) only while the run stands.  Before that the launcher spends a second
or more importing numpy, rclpy and the cores and resolving the parameters (several seconds
on a loaded machine), and a signal there would end it with a traceback (SIGINT) or kill it
without a word (SIGTERM, SIGHUP).  This module imports nothing heavy: it makes the three
signals an interrupt first, then imports and runs the launcher, and an interrupt that reaches
it (start-up, or the summary after the run) exits 130 with one line.  Nothing is half-written
then: the run's files are written inside ``launch.main``'s own handling.
"""
from __future__ import annotations

import signal
import sys
from pathlib import Path
from typing import Sequence

from quad_common.exit_codes import INTERRUPTED, STOP_SIGNALS


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``quad_bringup.launch.main`` with interrupts outside the run caught."""
    for sig in STOP_SIGNALS:
        signal.signal(sig, _interrupt)
    prog = 'quad-run' if Path(sys.argv[0]).name == 'quad-run' else 'launch.py'
    try:
        from quad_bringup.launch import main as launch_main
        return launch_main(argv)
    except KeyboardInterrupt:
        print(f'{prog}: interrupted while starting up or ending; no run was left '
              'half-written', file=sys.stderr)
        return INTERRUPTED
