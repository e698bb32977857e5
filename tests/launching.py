"""Running the launcher and the nodes from outside, for the tests: subprocesses tracked by PID.

``Children`` starts processes (the launcher, a node, a rogue publisher), and at the end
stops each one it started by its PID (SIGKILL, then reaps it), plus every PID the launcher
listed in ``logs/pids.json`` that is still alive, so no test leaves a process behind.
``DOMAIN_RANGE`` is the range this test session lets the launcher pick its default domains
from (``QUAD_DOMAIN_RANGE``), inside the session's ``QUAD_TEST_DOMAIN_BASE`` block.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Sequence

ROOT = Path(__file__).resolve().parents[1]
LAUNCH = ROOT / 'ros2_ws' / 'launch.py'
DOMAIN_BASE = int(os.environ.get('QUAD_TEST_DOMAIN_BASE', '10'))
#: default domains of launches in these tests: base + 40 .. base + 44 (the root conftest.py
#: leaves them to tests that run one at a time like these)
DOMAIN_RANGE = (DOMAIN_BASE + 40, DOMAIN_BASE + 44)


def env(domain: int | None = None, **extra: str) -> dict[str, str]:
    """The environment of a launcher or node: localhost discovery, this session's domains."""
    e = {k: v for k, v in os.environ.items() if k != 'ROS_DOMAIN_ID'}
    e.update(ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', PYTHONUNBUFFERED='1',
             QUAD_DOMAIN_RANGE=f'{DOMAIN_RANGE[0]}-{DOMAIN_RANGE[1]}')
    if domain is not None:
        e['ROS_DOMAIN_ID'] = str(domain)
    e.update(extra)
    return e


def launch_cmd(*args: str) -> list[str]:
    return [sys.executable, str(LAUNCH), *args]


def run_launch(args: Sequence[str], timeout: float = 120.0, domain: int | None = None,
               cwd: Path | None = None, **extra: str) -> subprocess.CompletedProcess:
    return subprocess.run(launch_cmd(*args), env=env(domain, **extra), capture_output=True,
                          text=True, timeout=timeout, cwd=cwd)


def launch_into(args: Sequence[str], out: Path, domain: int, timeout: float = 240.0
                ) -> subprocess.CompletedProcess:
    """``run_launch`` quiet, writing its outputs into ``out``, on ``domain``."""
    return run_launch(['--quiet', '--out', str(out), *args], timeout=timeout, domain=domain)


def assert_same_record(rec: Any, ref: Any, label: str) -> None:
    """``rec`` holds the topics of ``ref`` with equal shapes, stamps within 1 ns (a bag stores
    integer nanoseconds) and data equal bit for bit."""
    import numpy as np
    for topic in ref.data:
        assert rec.data[topic].shape == ref.data[topic].shape, (label, topic)
        np.testing.assert_allclose(rec.stamps[topic], ref.stamps[topic], rtol=0, atol=1e-9,
                                   err_msg=f'{label} {topic}')
        assert np.array_equal(rec.data[topic], ref.data[topic]), (label, topic)


def error_line(stderr: str, prefix: str = 'launch.py: error: ') -> str:
    """The one error line of a refusal: exactly one stderr line starting with ``prefix``
    among the non-empty lines that are not progress or domain notes, and no traceback."""
    assert 'Traceback' not in stderr, stderr
    lines = [ln for ln in stderr.splitlines() if ln.strip() and not ln.startswith('sim ')
             and not ln.startswith('launch.py: domain ')]
    assert len(lines) == 1, f'expected one line, got:\n{stderr}'
    assert lines[0].startswith(prefix), lines[0]
    return lines[0]


def alive(pid: int) -> bool:
    """The process exists and is not a zombie (an orphan's zombie may wait for its reaper)."""
    try:
        with open(f'/proc/{pid}/stat') as f:
            state = f.read().rsplit(')', 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state not in ('Z', 'X')


def wait_gone(pids: Sequence[int], timeout: float) -> tuple[list[int], float]:
    """Poll (every 20 ms) until no PID of ``pids`` is alive; (still alive, seconds taken)."""
    start = time.monotonic()
    while True:
        left = [p for p in pids if alive(p)]
        took = time.monotonic() - start
        if not left or took > timeout:
            return left, took
        time.sleep(0.02)


def read_pids(out: Path) -> dict[str, int]:
    path = out / 'logs' / 'pids.json'
    return json.loads(path.read_text()) if path.exists() else {}


def wait_for(cond, timeout: float, what: str, poll: float = 0.05) -> None:
    deadline = time.monotonic() + timeout
    while not cond():
        if time.monotonic() > deadline:
            raise AssertionError(f'timed out after {timeout:g} s waiting for {what}')
        time.sleep(poll)


def wait_for_log(out: Path, node: str, text: str, timeout: float = 60.0) -> None:
    """Wait (bounded) until the launcher's log of ``node`` in ``out`` holds ``text``: how a
    test knows that a run stands (``'every node is matched'`` in the plant's log) instead of
    a fixed sleep, which on a slow machine may come too early or after a short run ended."""
    log = out / 'logs' / f'{node}.log'
    wait_for(lambda: log.exists() and text in log.read_text(errors='replace'), timeout,
             f'{text!r} in {log}')


def _names(pid: int, out: Path) -> bool:
    try:
        return str(out).encode() in Path(f'/proc/{pid}/cmdline').read_bytes()
    except OSError:
        return False


class Children:
    """Processes started by a test; ``close`` kills each by PID (and the launcher's nodes)."""

    def __init__(self) -> None:
        self.procs: list[subprocess.Popen] = []
        self.outs: list[Path] = []

    def start(self, cmd: Sequence[str], *, domain: int | None = None, log: Path | None = None,
              cwd: Path | None = None, out: Path | None = None, **extra: str
              ) -> subprocess.Popen:
        stdout = open(log, 'w') if log is not None else subprocess.PIPE
        p = subprocess.Popen(list(cmd), env=env(domain, **extra), stdout=stdout,
                             stderr=subprocess.STDOUT if log is not None else subprocess.PIPE,
                             text=True, cwd=cwd)
        if log is not None:
            stdout.close()
        self.procs.append(p)
        if out is not None:
            self.outs.append(out)
        return p

    def launch(self, *args: str, out: Path, domain: int | None = None, **extra: str
               ) -> subprocess.Popen:
        return self.start(launch_cmd(*args, '--out', str(out)), domain=domain, out=out,
                          **extra)

    def close(self) -> None:
        pids = [p.pid for p in self.procs if p.poll() is None]
        for out in self.outs:  # the launcher's nodes: only while their command names `out`
            pids += [pid for pid in read_pids(out).values() if alive(pid) and _names(pid, out)]
        for pid in pids:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        for p in self.procs:
            try:
                p.communicate(timeout=10)
            except (subprocess.TimeoutExpired, ValueError):
                pass
        wait_gone(pids, 10.0)
