"""The node processes of a run and the launcher's signals: start with PR_SET_PDEATHSIG, stop
as ros2 launch does (SIGINT, SIGTERM, SIGKILL), signals deferred during the shutdown."""
from __future__ import annotations

import contextlib
import ctypes
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Callable, Iterator, Sequence

from quad_common.exit_codes import STOP_SIGNALS
from quad_common.topics import NAMESPACE

from .outputs import write_atomic

#: Seconds between the stop signals (SIGINT, SIGTERM, SIGKILL), as ros2 launch waits.
STOP_WAIT = 5.0


# --- signals ----------------------------------------------------------------------------------
class Interrupts:
    """SIGINT, SIGTERM and SIGHUP as KeyboardInterrupt, except while deferred (shutdown):
    a second Ctrl-C then is noted but cannot cut the stop escalation short."""

    SIGNALS = STOP_SIGNALS

    def __init__(self) -> None:
        self.received: list[int] = []
        self._deferred = 0
        self._pending = False

    def handler(self, signum: int, frame: Any) -> None:  # noqa: ARG002
        self.received.append(signum)
        if self._deferred:
            self._pending = True
            return
        raise KeyboardInterrupt

    @contextlib.contextmanager
    def deferred(self, raise_after: bool = False) -> Iterator[None]:
        """No KeyboardInterrupt inside; with ``raise_after``, one at the end if a signal came."""
        self._deferred += 1
        try:
            yield
        finally:
            self._deferred -= 1
        if not self._deferred and self._pending:
            self._pending = False
            if raise_after:
                raise KeyboardInterrupt

    @contextlib.contextmanager
    def installed(self) -> Iterator[None]:
        old = {s: signal.signal(s, self.handler) for s in self.SIGNALS}
        try:
            yield
        finally:
            for s, h in old.items():
                signal.signal(s, h)


INTERRUPTS = Interrupts()


def _libc_prctl() -> Callable[..., int] | None:
    try:
        prctl = ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):  # not Linux
        return None
    prctl.argtypes = [ctypes.c_int, ctypes.c_ulong, ctypes.c_ulong, ctypes.c_ulong,
                      ctypes.c_ulong]
    prctl.restype = ctypes.c_int
    return prctl


#: prctl(2) option: the signal a process gets when its parent thread dies.
PR_SET_PDEATHSIG = 1
_PRCTL = _libc_prctl()


def die_with_parent(parent: int) -> Callable[[], None] | None:
    """A Popen ``preexec_fn``: the child gets SIGTERM when ``parent`` dies, and exits at once
    if ``parent`` died before the request took effect (the race between fork and prctl)."""
    if _PRCTL is None:
        return None
    prctl = _PRCTL
    sig = int(signal.SIGTERM)

    def preexec() -> None:
        prctl(PR_SET_PDEATHSIG, sig, 0, 0, 0)
        if os.getppid() != parent:
            os._exit(128 + sig)
    return preexec


class ProcessGroup:
    """Child node processes with launch-like shutdown (SIGINT, SIGTERM, SIGKILL); each child
    dies with the launcher and holds the domain lock ``keep_fds``."""

    def __init__(self, log_dir: Path, env: dict[str, str], keep_fds: Sequence[int] = ()) -> None:
        self.log_dir = log_dir
        self.env = env
        self.keep_fds = tuple(keep_fds)
        self.procs: dict[str, subprocess.Popen] = {}
        self._logs: dict[str, Any] = {}

    def start(self, name: str, module: str, ros_args: Sequence[str]) -> None:
        flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, 'O_NOFOLLOW', 0)
        log = os.fdopen(os.open(self.log_dir / f'{name}.log', flags, 0o644), 'wb')
        self._logs[name] = log
        cmd = [sys.executable, '-m', module, '--ros-args', '-r', f'__ns:=/{NAMESPACE}',
               *ros_args]
        with INTERRUPTS.deferred(raise_after=True):  # never a child without its Popen
            self.procs[name] = subprocess.Popen(
                cmd, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                env=self.env, start_new_session=True, pass_fds=self.keep_fds,
                preexec_fn=die_with_parent(os.getpid()))
            pids = json.dumps({n: p.pid for n, p in self.procs.items()}).encode()
            write_atomic(self.log_dir / 'pids.json', lambda f: f.write(pids))

    def dead(self) -> list[tuple[str, int]]:
        return [(n, p.returncode) for n, p in self.procs.items() if p.poll() is not None]

    def tail(self, name: str, lines: int = 8) -> str:
        try:
            text = (self.log_dir / f'{name}.log').read_text(errors='replace')
        except OSError:
            return ''
        return '\n'.join('    ' + ln for ln in text.strip().splitlines()[-lines:])

    def last_line(self, name: str) -> str:
        """The node's own last line (what ``run_node`` prints on failure: 'name: reason'):
        the last one that is not an rclpy log record ('[LEVEL] [time] [node]: ...')."""
        lines = [ln.strip() for ln in self.tail(name, 20).splitlines() if ln.strip()]
        own = [ln for ln in lines if not ln.startswith('[')]
        return (own or lines or [''])[-1]

    def stop(self, names: Sequence[str] | None = None, wait: float = STOP_WAIT
             ) -> list[tuple[str, int]]:
        """SIGINT, wait, SIGTERM, wait, SIGKILL, wait; reap every child.  Signals to this
        process meanwhile do not cut it short.  Returns (name, pid) of children still alive."""
        with INTERRUPTS.deferred():
            targets = {n: self.procs[n] for n in (names or list(self.procs))}
            for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
                alive = [p for p in targets.values() if p.poll() is None]
                if not alive:
                    break
                for p in alive:
                    with contextlib.suppress(ProcessLookupError, PermissionError):
                        os.killpg(p.pid, sig)  # the child leads its own session and group
                deadline = time.monotonic() + wait
                for p in alive:
                    with contextlib.suppress(subprocess.TimeoutExpired):
                        p.wait(timeout=max(0.0, deadline - time.monotonic()))
            if names is None:
                for log in self._logs.values():
                    log.close()
            return [(n, p.pid) for n, p in targets.items() if p.poll() is None]


#: The packages whose code the node processes must import from where this launcher does.
PACKAGES = ('quad_common', 'quad_ros', 'quad_sim', 'quad_wind', 'quad_control',
            'quad_recording', 'quad_analysis', 'quad_bringup')


def child_pythonpath() -> str:
    """PYTHONPATH for the node processes: the folders this process imports the project's
    packages from, then the inherited PYTHONPATH, so that the children run the very same
    code (an installed copy, a checkout run through ros2_ws/launch.py, a test's worktree)."""
    import importlib.util
    dirs: list[str] = []
    for pkg in PACKAGES:
        spec = importlib.util.find_spec(pkg)
        if spec is not None and spec.origin:
            d = str(Path(spec.origin).resolve().parents[1])
            if d not in dirs:
                dirs.append(d)
    inherited = [d for d in os.environ.get('PYTHONPATH', '').split(os.pathsep) if d]
    return os.pathsep.join(dirs + [d for d in inherited if d not in dirs])


@contextlib.contextmanager
def _environment(**values: str) -> Iterator[None]:
    """``os.environ`` with ``values`` set inside, as it was outside."""
    old = {k: os.environ.get(k) for k in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v

