"""Launch the quadrotor graph without ros2 launch: processes, one process, or no ROS at all.

``quad-run --scenario paper --seed 1 --out out/paper`` (or ``python ros2_ws/launch.py ...``)
starts each node of the node table as its own OS process (like ``ros2 launch``), or all nodes
on one executor (``--in-process``), or runs the plain loop over the same cores (``--no-ros``).
It waits for the simulated end time, stops every node (SIGINT, then SIGTERM, then SIGKILL, as
launch does), checks that the run holds exactly steps 0..N once on every step topic, and
writes under ``--out`` the resolved ``parameters.yaml``, the bag (graph modes), the time
series ``record.npz`` and ``metrics.json``/``metrics.md``.

Faults: a node that dies stops the run (exit 1, naming it with its last log lines); an
incomplete run is refused (exit 1) unless ``--allow-partial``; earlier results are never
overwritten (exit 2) unless ``--force`` (an incomplete run this launcher left is replaced:
``Outputs``), and no symlink inside ``--out`` is followed; a bag that cannot be written (a
full disk) stops the run with exit 2 and the recorder's line, the bag closed; every
output is written under a temporary name and renamed when complete; each child dies with the
launcher (PR_SET_PDEATHSIG); the default ROS domain is one no other launch of this user holds
(a lock file per domain, held by the launcher and its children).

Files outside --out: in the multi-process mode rcl's log file of each process goes to
``logs/ros`` (``ROS_LOG_DIR``, unless set); a one-process run leaves one in ``~/.ros/log``.
Fast DDS removes a participant's shared-memory segments (``/dev/shm/fastrtps_*``) when its
process ends cleanly; a process that is killed (SIGKILL) leaves them, and they are not cleaned
here: nothing ties a segment to its process safely while other graphs share the machine
(``fastdds shm clean``, from a ROS install, removes the ones of dead processes).
"""
from __future__ import annotations

import argparse
import contextlib
import ctypes
import errno
import fcntl
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, BinaryIO, Callable, Iterator, Sequence

import numpy as np
import yaml

from quad_common import exit_codes, graph, topics
from quad_common.hashing import parameter_hash
from quad_common.records import RunRecord
from quad_common.topics import NAMESPACE
from quad_ros import dds_profile

from . import scenario

PROG = 'launch.py'
EXIT_NODE_DIED = exit_codes.FAILED
EXIT_INCOMPLETE = exit_codes.FAILED
EXIT_BAD_INPUT = exit_codes.BAD_INPUT
EXIT_DIVERGED = exit_codes.DIVERGED
EXIT_TIMEOUT = exit_codes.TIMEOUT
EXIT_INTERRUPTED = exit_codes.INTERRUPTED

#: What a run writes under --out (never overwritten without --force).
OUTPUTS = ('parameters.yaml', 'recorder.yaml', 'record.npz', 'metrics.json', 'metrics.md',
           'bag', 'logs')
#: The recorder's parameters that ``--prepare`` writes (the launcher passes them itself).
RECORDER_PARAMS = 'recorder.yaml'
#: The node a --no-viz run leaves out, when the node table has it.
VISUALIZER = 'visualizer'
#: Seconds between the stop signals (SIGINT, SIGTERM, SIGKILL), as ros2 launch waits.
STOP_WAIT = 5.0
#: Default domain IDs are taken from this range (ROS 2 on Linux: 0..101 are safe).
DOMAIN_RANGE = (1, 100)
#: ``first-last``: another range for the default domain IDs (test sessions set their own).
DOMAIN_RANGE_ENV = 'QUAD_DOMAIN_RANGE'


class LaunchError(RuntimeError):
    """The run could not finish; ``code`` is the launcher's exit code.  ``refused``: the
    graph was refused before its run started (a busy domain), so what this launch wrote
    into --out is removed."""

    def __init__(self, message: str, code: int, refused: bool = False) -> None:
        super().__init__(message)
        self.code = code
        self.refused = refused


# --- arguments --------------------------------------------------------------------------------
class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error (``launch.py: error: ...``) and exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_BAD_INPUT, f'{self.prog}: error: {message} (see --help)\n')


def _positive_seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r} is not a number') from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f'{text!r}: allowed a finite number of seconds > 0')
    return value


def _domain_id(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r} is not an integer') from None
    if not 0 <= value <= 232:
        raise argparse.ArgumentTypeError(f'{value}: allowed 0..232 (ROS 2 domain IDs; 0..101 '
                                         'are safe on Linux)')
    return value


def _out_folder(text: str) -> Path:
    """--out: a folder path; '' (which Path reads as '.') is refused."""
    if not text:
        raise argparse.ArgumentTypeError("'' is not a folder (an empty path would write "
                                         'into the current folder: give one, e.g. --out .)')
    return Path(text)


def build_parser() -> argparse.ArgumentParser:
    ap = _Parser(
        prog=PROG, description=__doc__.split('\n\n')[0],  # prog: 'quad-run' or 'launch.py'
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog='Exit codes: 0 done, 1 a node died or the run is incomplete, 2 bad input '
               '(parameters, arguments, paths, a full disk, a busy domain), 3 vehicle '
               'diverged, 4 timeout, 130 interrupted (SIGINT, SIGTERM, SIGHUP).')
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument('--in-process', action='store_true',
                      help='all nodes in this process on one executor')
    mode.add_argument('--no-ros', action='store_true',
                      help='plain Python loop over the same cores (no rclpy)')
    ap.add_argument('--scenario', default='paper',
                    help="scenario name (a file in quad_bringup's config folder, "
                         'share/quad_bringup/config when installed) or a YAML path')
    ap.add_argument('--params', action='append', default=[], metavar='FILE',
                    help='extra ROS 2 params YAML laid over the scenario (repeatable)')
    ap.add_argument('--set', action='append', default=[], metavar='NAME=VALUE',
                    help='override one parameter for every node (typed as -p NAME:=VALUE)')
    ap.add_argument('--duration', type=float, help='simulated seconds (default: scenario)')
    ap.add_argument('--seed', type=int, help='wind seed (default: scenario)')
    ap.add_argument('--real-time-factor', type=float,
                    help='pace the plant (0 = as fast as possible)')
    ap.add_argument('--out', type=_out_folder,
                    help='output folder (default out/<scenario>-<time>)')
    ap.add_argument('--force', action='store_true',
                    help='replace the outputs of an earlier run in --out')
    ap.add_argument('--domain-id', type=_domain_id,
                    help='ROS_DOMAIN_ID (default: from the environment, else a free one)')
    ap.add_argument('--no-record', action='store_true', help='do not record a bag')
    ap.add_argument('--no-viz', action='store_true',
                    help=f"do not start the '{VISUALIZER}' node (if the graph has one)")
    ap.add_argument('--without', action='append', default=[], metavar='NODE',
                    help='start the graph without this lockstep node (repeatable): you start '
                         'its replacement; the run waits for it')
    ap.add_argument('--storage', choices=('mcap', 'sqlite3'), default='mcap',
                    help='bag storage plugin (default mcap)')
    ap.add_argument('--timeout', type=_positive_seconds, default=600.0,
                    help='wall-clock limit of the run in seconds (default 600)')
    ap.add_argument('--allow-partial', action='store_true',
                    help='keep a run whose step topics do not hold exactly steps 0..N once '
                         '(a warning; metrics.json then says "partial": true)')
    ap.add_argument('--prepare', action='store_true',
                    help=f'only write parameters.yaml (every node) and {RECORDER_PARAMS} (the '
                         'recorder: bag path, run metadata, stop_after) into --out, for '
                         'starting the nodes yourself (ros2 run, docker compose); start nothing')
    ap.add_argument('--quiet', action='store_true', help='no progress or domain line')
    ap.add_argument('--dds', choices=('localhost', 'network'),
                    help='DDS transports of every node: localhost (the default, from '
                         'QUAD_DDS_PROFILE if set) = loopback UDP and shared memory only; '
                         'network = Fast DDS defaults, for a graph over several machines '
                         '(with ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET)')
    return ap


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    return build_parser().parse_args(argv)


def resolve_parameters(args: argparse.Namespace) -> tuple[dict, list[Path]]:
    """The validated parameters of every node and the files they came from."""
    files = [scenario.scenario_path(args.scenario)] + [Path(p) for p in args.params]
    for f in files:
        if not f.exists():
            raise scenario.ScenarioError(f'parameter file {f} does not exist')
        if not f.is_file():
            raise scenario.ScenarioError(f'parameter file {f} is not a file')
    overrides: dict[str, Any] = {}
    for item in args.set:
        name, value = scenario.parse_assignment(item)
        overrides[name] = value
    scenario.check_names(overrides, '--set')
    for option, name in (('duration', 'duration'), ('seed', 'seed'),
                         ('real_time_factor', 'real_time_factor')):
        value = getattr(args, option)
        if value is not None:
            overrides[name] = value
    return scenario.load(files, overrides), files


def graph_nodes(args: argparse.Namespace, record: bool) -> list[graph.NodeSpec]:
    """The nodes this launch starts, from the node table: sinks first (the recorder when
    ``record``, others unless skipped), then the lockstep nodes minus ``--without``."""
    skip = set(args.without)
    if args.no_viz:
        skip.add(VISUALIZER)
    if not record:
        skip.add(graph.RECORDER.name)
    sinks = [s for s in graph.NODES if not s.lockstep and s.name not in skip]
    return sinks + [s for s in graph.LOCKSTEP_NODES if s.name not in skip]


def check_without(names: Sequence[str], mode: str) -> None:
    """Every ``--without`` name is a lockstep node (one line otherwise)."""
    if names and mode == 'no-ros':
        raise scenario.ScenarioError('--without needs a graph: the multi-process or the '
                                     '--in-process mode')
    for name in names:
        if name in graph.GRAPH_NODES:
            continue
        if name == graph.RECORDER.name:
            raise scenario.ScenarioError('--without recorder: use --no-record')
        if name == VISUALIZER:
            raise scenario.ScenarioError(f'--without {VISUALIZER}: use --no-viz')
        raise scenario.ScenarioError(f"--without: unknown node '{name}'"
                                     f'{scenario.closest(name, graph.GRAPH_NODES)} '
                                     f'(lockstep nodes: {", ".join(graph.GRAPH_NODES)})')


# --- the ROS domain ---------------------------------------------------------------------------
def runtime_dir() -> Path:
    """This user's folder for the domain locks (XDG_RUNTIME_DIR, else /tmp/quad-eso-mpc-UID),
    created 0700; refused if it is a symlink or another user's."""
    base = os.environ.get('XDG_RUNTIME_DIR')
    uid = os.getuid()
    path = Path(base) / 'quad-eso-mpc' if base else \
        Path(tempfile.gettempdir()) / f'quad-eso-mpc-{uid}'
    try:
        path.mkdir(mode=0o700, parents=bool(base), exist_ok=True)
        st = os.lstat(path)
    except OSError as exc:
        raise LaunchError(f'cannot create the lock folder {path}: {exc.strerror}',
                          EXIT_BAD_INPUT) from None
    if not os.path.isdir(path) or os.path.islink(path) or st.st_uid != uid:
        raise LaunchError(f'the lock folder {path} is not a folder of this user; remove it',
                          EXIT_BAD_INPUT)
    return path


class DomainLease:
    """An exclusive ``flock`` on ``<runtime_dir>/domain-<id>.lock``, held as long as this
    process or a child that inherited ``fd`` lives (the kernel drops it when the last one
    exits, however it dies)."""

    def __init__(self, domain_id: int, source: str, fd: int | None) -> None:
        self.domain_id, self.source, self.fd = domain_id, source, fd

    def release(self) -> None:
        if self.fd is not None:
            os.close(self.fd)
            self.fd = None

    def describe(self) -> str:
        return f'domain {self.domain_id} ({self.source})'


def _try_lock(folder: Path, domain: int, note: str = '') -> int | None:
    """The fd of the locked lock file of ``domain``, or None if another process holds it;
    the file then says this process's pid and ``note`` (what the launch writes to)."""
    flags = os.O_RDWR | os.O_CREAT | getattr(os, 'O_NOFOLLOW', 0) | getattr(os, 'O_CLOEXEC', 0)
    fd = os.open(folder / f'domain-{domain}.lock', flags, 0o600)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError as exc:
        os.close(fd)
        if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
            return None
        raise
    os.ftruncate(fd, 0)
    os.write(fd, f'{os.getpid()}\n{note}\n'.encode())
    return fd


def _holder(folder: Path, domain: int) -> str:
    """Who holds ``domain``'s lock: 'launch pid P (--out OUT)', from its lock file."""
    try:
        lines = (folder / f'domain-{domain}.lock').read_text().splitlines()
    except OSError:
        return 'another launch'
    if not lines or not lines[0].strip().isdigit():
        return 'another launch'
    note = f' ({lines[1].strip()})' if len(lines) > 1 and lines[1].strip() else ''
    return f'launch pid {lines[0].strip()}{note}'


def domain_range() -> tuple[int, int]:
    text = os.environ.get(DOMAIN_RANGE_ENV, '')
    if not text:
        return DOMAIN_RANGE
    m = re.fullmatch(r'\s*(\d+)\s*-\s*(\d+)\s*', text)
    if not m or not 0 <= int(m.group(1)) <= int(m.group(2)) <= 232:
        raise LaunchError(f'{DOMAIN_RANGE_ENV}={text!r}: expected FIRST-LAST within 0..232',
                          EXIT_BAD_INPUT)
    return int(m.group(1)), int(m.group(2))


def default_domain_id() -> int:
    """The first domain a launch tries: ROS_DOMAIN_ID if set, else 1 + pid % 100 (the next
    free one is taken when another launch holds it: ``choose_domain``)."""
    env = os.environ.get('ROS_DOMAIN_ID')
    if env:
        return int(env)
    first, last = domain_range()
    return first + os.getpid() % (last - first + 1)


def choose_domain(explicit: int | None, note: str = '') -> DomainLease:
    """The run's domain: ``explicit`` (--domain-id), else ROS_DOMAIN_ID, else the first domain
    from ``default_domain_id()`` on (cyclically) that no other launch of this user holds.
    A given domain that another launch holds is refused (its nodes would refuse to start
    beside that graph); ``note`` goes into the lock file for such a refusal to name."""
    folder = runtime_dir()
    env = os.environ.get('ROS_DOMAIN_ID', '').strip()
    if explicit is not None or env:
        if explicit is not None:
            domain, source = explicit, 'from --domain-id'
        else:
            try:
                domain = _domain_id(env)
            except argparse.ArgumentTypeError as exc:
                raise LaunchError(f'ROS_DOMAIN_ID: {exc}', EXIT_BAD_INPUT) from None
            source = 'from ROS_DOMAIN_ID'
        fd = _try_lock(folder, domain, note)  # held, so that default launches avoid it
        if fd is None:
            raise LaunchError(f'domain {domain} ({source}) is busy: {_holder(folder, domain)} '
                              'runs a graph there; give another --domain-id, or none for a '
                              'free one', EXIT_BAD_INPUT)
        return DomainLease(domain, source, fd)
    first, last = domain_range()
    start = default_domain_id()
    size = last - first + 1
    for i in range(size):
        domain = first + (start - first + i) % size
        fd = _try_lock(folder, domain, note)
        if fd is not None:
            return DomainLease(domain, 'free: no other launch of yours holds it', fd)
    raise LaunchError(f'every domain {first}-{last} is held by another launch of yours '
                      f'(locks in {folder}); give --domain-id', EXIT_BAD_INPUT)


# --- signals ----------------------------------------------------------------------------------
class Interrupts:
    """SIGINT, SIGTERM and SIGHUP as KeyboardInterrupt, except while deferred (shutdown):
    a second Ctrl-C then is noted but cannot cut the stop escalation short."""

    SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)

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


# --- outputs ----------------------------------------------------------------------------------
def _sink(fd: int, path: Path) -> BinaryIO:  # noqa: ARG001 - path: for a test's replacement
    """The file object a temporary output is written through."""
    return os.fdopen(fd, 'wb')


def write_atomic(path: Path, write: Callable[[BinaryIO], None]) -> None:
    """Write ``path`` through a new temporary file beside it, renamed over ``path`` only when
    complete: a full disk leaves no truncated output, and a symlink at ``path`` is replaced,
    never followed."""
    tmp = path.with_name(f'.{path.name}.{os.getpid()}.tmp')
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, 'O_NOFOLLOW', 0)
    fd = os.open(tmp, flags, 0o644)
    try:
        with _sink(fd, tmp) as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


#: The hidden file that marks the outputs in --out as an incomplete run of this launcher:
#: written first, removed once metrics.json is written (see ``Outputs``).
INCOMPLETE = '.run-incomplete'
#: Its first line (a file of that name without it is not the launcher's).
INCOMPLETE_TAG = 'quad-run: incomplete run (removed when metrics.json is written)'


class Outputs:
    """The output folder: refuses to overwrite earlier results, writes atomically.

    A run marks its --out with ``INCOMPLETE`` (a hidden file, held with ``flock`` while the
    launch runs) before it writes anything and removes the mark once metrics.json is written.
    Outputs under a mark that no launch holds any more are an incomplete run (a full disk, a
    node that died, an interrupt): the next launch into that --out replaces them (``replaced``
    names them) instead of refusing; the outputs of a complete run (metrics.json), or without
    the mark, still need --force, and a folder a running launch writes into is refused.
    """

    def __init__(self, out: Path, force: bool) -> None:
        self.out = out
        self.force = force
        self._created: list[Path] = []   # folders ``prepare`` made, innermost first
        self._mark: int | None = None    # the fd of this run's INCOMPLETE, locked
        #: the outputs of an earlier incomplete run that ``prepare`` removed
        self.replaced: list[str] = []

    def existing(self) -> list[str]:
        return [n for n in OUTPUTS if os.path.lexists(self.out / n)]

    def _marked_incomplete(self) -> bool:
        """--out holds this launcher's mark of an incomplete run and no metrics.json;
        refused (exit 2) while the launch that wrote it still runs."""
        mark = self.out / INCOMPLETE
        if mark.is_symlink() or not mark.is_file() or os.path.lexists(self.out / 'metrics.json'):
            return False
        try:
            fd = os.open(mark, os.O_RDONLY | getattr(os, 'O_NOFOLLOW', 0) | os.O_CLOEXEC)
        except OSError:
            return False
        try:
            text = os.read(fd, 4096).decode(errors='replace').splitlines()
            if not text or text[0] != INCOMPLETE_TAG:
                return False
            try:
                fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
            except OSError:
                pid = text[1] if len(text) > 1 else '?'
                raise LaunchError(f'{self.out} is being written by a running launch ({pid}); '
                                  'choose another --out', EXIT_BAD_INPUT) from None
            return True
        finally:
            os.close(fd)

    def check(self) -> None:
        """Refuse (exit 2) an --out that is not a folder, or earlier results without --force
        (an incomplete run of this launcher is not refused: ``prepare`` replaces it)."""
        if os.path.lexists(self.out) and not self.out.is_dir():
            raise LaunchError(f'--out {self.out} exists and is not a folder', EXIT_BAD_INPUT)
        for parent in self.out.parents:
            if os.path.lexists(parent) and not parent.is_dir():
                raise LaunchError(f'--out {self.out}: {parent} is not a folder', EXIT_BAD_INPUT)
        found = self.existing()
        if found and not self.force:
            if self._marked_incomplete():
                self.replaced = found
                return
            raise LaunchError(f'{self.out} holds the results of an earlier run '
                              f'({", ".join(found)}); choose another --out or give --force',
                              EXIT_BAD_INPUT)

    def prepare(self) -> None:
        """Create the folder; with --force (or over an incomplete run) remove earlier outputs
        (a symlink itself only); mark the folder as holding an incomplete run."""
        try:
            self._created = [p for p in (self.out, *self.out.parents)
                             if not os.path.lexists(p)]
            self.out.mkdir(parents=True, exist_ok=True)
            for name in [*self.existing(), INCOMPLETE]:
                p = self.out / name
                if not os.path.lexists(p):
                    continue
                if p.is_symlink() or not p.is_dir():
                    p.unlink()
                else:
                    shutil.rmtree(p)
        except OSError as exc:
            raise LaunchError(f'cannot use --out {self.out}: {_os_reason(exc, self.out)}',
                              EXIT_BAD_INPUT) from None
        mark = self.out / INCOMPLETE
        flags = (os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, 'O_NOFOLLOW', 0)
                 | os.O_CLOEXEC)
        try:
            self._mark = os.open(mark, flags, 0o644)
            fcntl.flock(self._mark, fcntl.LOCK_EX | fcntl.LOCK_NB)
            os.write(self._mark, f'{INCOMPLETE_TAG}\npid {os.getpid()}\n'.encode())
        except OSError as exc:
            raise LaunchError(f'cannot write {mark}: {_os_reason(exc, mark)}',
                              EXIT_BAD_INPUT) from None

    def complete(self) -> None:
        """The run's outputs are complete: remove the mark."""
        with contextlib.suppress(OSError):
            (self.out / INCOMPLETE).unlink()
        self.release()

    def release(self) -> None:
        """Drop the lock on the mark (the mark itself stays: the run is incomplete)."""
        if self._mark is not None:
            os.close(self._mark)
            self._mark = None

    def discard(self) -> None:
        """Remove what this run wrote (every output: ``prepare`` removed earlier ones), and
        the folders it created if they are left empty."""
        self.complete()
        for name in OUTPUTS:
            p = self.out / name
            with contextlib.suppress(OSError):
                if p.is_symlink() or not p.is_dir():
                    p.unlink()
                else:
                    shutil.rmtree(p)
        for folder in self._created:
            with contextlib.suppress(OSError):
                folder.rmdir()

    def write(self, name: str, write: Callable[[BinaryIO], None]) -> Path:
        path = self.out / name
        try:
            write_atomic(path, write)
        except OSError as exc:
            raise LaunchError(f'cannot write {path}: {_os_reason(exc, path)}',
                              EXIT_BAD_INPUT) from None
        return path

    def write_text(self, name: str, text: str) -> Path:
        return self.write(name, lambda f: f.write(text.encode()))

    def mkdir(self, name: str) -> Path:
        path = self.out / name
        try:
            path.mkdir()
        except OSError as exc:
            raise LaunchError(f'cannot create {path}: {_os_reason(exc, path)}',
                              EXIT_BAD_INPUT) from None
        return path

    def write_metrics(self, metrics: dict) -> None:
        """metrics.md, then metrics.json (the result), each complete or absent."""
        from quad_analysis.metrics import write_metrics
        staging = self.out / f'.metrics.{os.getpid()}.tmp'
        try:
            staging.mkdir()
            write_metrics(metrics, staging)
            for name in ('metrics.md', 'metrics.json'):
                data = (staging / name).read_bytes()
                self.write(name, lambda f, d=data: f.write(d))
        except OSError as exc:
            raise LaunchError(f'cannot write the metrics in {self.out}: {_os_reason(exc)}',
                              EXIT_BAD_INPUT) from None
        finally:
            shutil.rmtree(staging, ignore_errors=True)



def _os_reason(exc: OSError, path: Path | None = None) -> str:
    """'<strerror>' and the file it concerns when that is not ``path`` itself."""
    name = getattr(exc, 'filename', None)
    where = f' ({name})' if name and (path is None or Path(name) != path) else ''
    return f'{exc.strerror or exc}{where}'



#: Bytes handed to the compressor at a time when record.npz is written.
NPZ_PIECE = 1 << 20


def save_record(rec: RunRecord, path: Path | BinaryIO) -> None:
    """record.npz: what ``np.savez_compressed`` writes (one ``.npy`` member per topic's stamps
    and data, deflated, zip64), each array streamed in ``NPZ_PIECE`` pieces of its own buffer.
    (``savez`` copies a whole array with ``tobytes`` and holds its compressed form too: 14 MB
    at the peak for a 400 s run, 0.35 KB per step.)"""
    import zipfile

    from numpy.lib import format as npy_format
    with zipfile.ZipFile(path, mode='w', compression=zipfile.ZIP_DEFLATED,
                         allowZip64=True) as zf:
        for topic, data in rec.data.items():
            for name, array in ((f'{topic}.stamps', rec.stamps[topic]), (f'{topic}.data', data)):
                array = np.ascontiguousarray(array)
                with zf.open(name + '.npy', 'w', force_zip64=True) as member:
                    npy_format.write_array_header_1_0(
                        member, npy_format.header_data_from_array_1_0(array))
                    if not array.size:    # an absent optional topic: (0, n) arrays
                        continue
                    raw = memoryview(array).cast('B')
                    for i in range(0, len(raw), NPZ_PIECE):
                        member.write(raw[i:i + NPZ_PIECE])


def load_record(path: Path) -> RunRecord:
    rec = RunRecord()
    with np.load(path) as z:
        for key in z.files:
            topic, kind = key.rsplit('.', 1)
            (rec.stamps if kind == 'stamps' else rec.data)[topic] = z[key]
    return rec


# --- progress ---------------------------------------------------------------------------------
class Progress:
    """One progress line: simulated time / end time and the real-time factor."""

    def __init__(self, end: float, quiet: bool) -> None:
        self.end, self.quiet = end, quiet
        self.start = time.monotonic()
        self._last = 0.0
        self._tty = sys.stderr.isatty()

    def show(self, sim_time: float, force: bool = False) -> None:
        now = time.monotonic()
        if self.quiet or (not force and now - self._last < (0.5 if self._tty else 5.0)):
            return
        self._last = now
        wall = max(now - self.start, 1e-9)
        line = f'sim {sim_time:7.2f} / {self.end:.2f} s   real-time factor {sim_time / wall:6.1f}x'
        print(('\r' + line) if self._tty else line, end='' if self._tty else '\n',
              file=sys.stderr, flush=True)

    def close(self) -> None:
        if self._tty and not self.quiet:
            print(file=sys.stderr)

    def note(self, line: str) -> None:
        if not self.quiet:
            print(f'{PROG}: {line}', file=sys.stderr, flush=True)


# --- modes ------------------------------------------------------------------------------------
def run_no_ros(params: dict) -> RunRecord:
    from . import loop
    rec = loop.run(params)
    failure = rec.meta['run'].get('failure')
    if failure:
        rec.meta['failure'] = f'plant: {failure}'
    return rec


def _recorder_overrides(bag: Path | None, storage: str, params: dict, run_info: dict,
                        last_step_time: float) -> dict[str, Any]:
    return {'bag_path': str(bag), 'storage': storage,
            'metadata_json': json.dumps(scenario.flat(params)),
            'run_json': json.dumps(run_info), 'stop_after': last_step_time,
            'time_step': params['plant']['time_step'],
            'startup_timeout': params['plant']['startup_timeout']}


def _prepare_only(outputs: 'Outputs', params: dict, params_file: Path, run_info: dict,
                  storage: str) -> int:
    """--prepare: parameters.yaml and recorder.yaml for nodes started by hand; no run."""
    dt = params['plant']['time_step']
    last = int(round(params['plant']['duration'] / dt))
    over = _recorder_overrides(outputs.out / 'bag', storage, params, run_info, last * dt)
    doc = {f'/{NAMESPACE}/{graph.RECORDER.name}': {'ros__parameters': over}}
    recorder_file = outputs.write_text(RECORDER_PARAMS, yaml.safe_dump(
        doc, sort_keys=True, width=float('inf')))   # one line per value: no folded JSON
    print(f'{PROG}: wrote {params_file} (every node) and {recorder_file} (the recorder, '
          f'bag {outputs.out / "bag"}); start each node with --ros-args -r __ns:=/{NAMESPACE} '
          '--params-file <file>')
    outputs.complete()
    return 0


def _node_cli(params_file: Path) -> list[str]:
    return ['--ros-args', '-r', f'__ns:=/{NAMESPACE}', '--params-file', str(params_file)]


def _failure_step(failure: str | None) -> int | None:
    """F of 'vehicle diverged at step F': steps 0..F-1 ran."""
    m = re.search(r'at step (\d+)', failure or '')
    return int(m.group(1)) if m else None


def _bag_record(bag: Path, failure: str | None = None) -> RunRecord:
    """The run as recorded: the bag read back (so the metrics are those of the bag); a run
    that failed at step F is checked against steps 0..F-1."""
    from quad_recording.bag_reader import BagError, read_bag
    step = _failure_step(failure)
    try:
        return read_bag(bag, last_step=step - 1 if step else None)
    except BagError as err:  # one line, with the failure that ended the run if any
        if failure:
            raise LaunchError(f'{failure}; the bag cannot be read back: {err}',
                              EXIT_DIVERGED) from None
        raise LaunchError(f'the bag cannot be read back: {err}', EXIT_NODE_DIED) from None


def collector_done(collector: Any) -> bool:
    """Every step topic has seen the run's last step, in sequence or held after a gap: all
    that will come has come (each topic is one in-order reliable stream), so the run is over
    and the verdict can name what is missing instead of waiting for it until the timeout."""
    last = collector.last_step
    return all(s.next > last or last in s.ahead for s in collector.waited())


def _collector_record(collector: Any, failure: str | None) -> RunRecord:
    """The collector's record with its verdict on the run's steps (0..N, or 0..F-1)."""
    step = _failure_step(failure)
    rec = collector.record()
    report = collector.report(step - 1 if step else None)
    rec.meta['completeness'] = report.as_dict()
    # the metric of that name reads it: resolved names, as the bag reader gives them
    rec.meta['absent_topics'] = sorted(topics.resolved(topics.BY_KEY[key])
                                       for key in report.absent)
    return rec


def _waiting_note(progress: Progress, without: Sequence[str], params_file: Path,
                  domain_id: int) -> None:
    for name in without:
        spec = graph.node(name)
        progress.note(f"without {name}: the run waits for your replacement on domain "
                      f"{domain_id}, e.g. ROS_DOMAIN_ID={domain_id} python -m {spec.module} "
                      f"{' '.join(_node_cli(params_file))}")


def _refusals(nodes: Sequence[Any]) -> list[str]:
    """'name: reason' of every node that refused to start (failure code 2, as run_node's
    line): a lockstep node sets it before its first step only."""
    return [f'{n.get_name()}: {n.failure}' for n in nodes
            if getattr(n, 'failure', None) and getattr(n, 'failure_code', None) == EXIT_BAD_INPUT]


def run_in_process(params: dict, params_file: Path, bag: Path | None, storage: str,
                   domain_id: int, run_info: dict, progress: Progress, timeout: float,
                   nodes_to_start: Sequence[graph.NodeSpec] | None = None) -> RunRecord:
    """All nodes on one executor; with a bag, the record is read back from it."""
    import rclpy
    from rclpy.context import Context
    from rclpy.parameter import Parameter
    from rclpy.signals import SignalHandlerOptions

    from quad_ros.node_main import make_executor, spin_until

    from . import inprocess

    specs = list(nodes_to_start) if nodes_to_start is not None else list(graph.NODES)
    names = [s.name for s in specs]
    dt = params['plant']['time_step']
    last = int(round(params['plant']['duration'] / dt))
    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain_id, signal_handler_options=SignalHandlerOptions.NO)
    nodes: list = []
    executor = None
    recorder = collector = plant = None
    write_failure = False
    try:
        nodes = inprocess.build_nodes(str(params_file), ctx,
                                      [n for n in graph.GRAPH_NODES if n in names])
        plant = next((n for n in nodes if n.get_name() == graph.PLANT.name), None)
        for spec in specs:
            if spec.lockstep:
                continue
            if spec.name == graph.RECORDER.name:
                if bag is None:
                    continue
                from quad_recording.recorder_node import RecorderNode
                over = _recorder_overrides(bag, storage, params, run_info, last * dt)
                recorder = RecorderNode(context=ctx, namespace=NAMESPACE,
                                        parameter_overrides=[Parameter(k, value=v)
                                                             for k, v in over.items()])
                nodes.append(recorder)
            else:
                nodes.append(graph.import_object(spec.node_class)(
                    context=ctx, cli_args=_node_cli(params_file)))
        if recorder is not None:
            monitor = inprocess.ClockMonitor(dt, last, context=ctx)
            nodes.append(monitor)
            finished = lambda: recorder.finished  # noqa: E731
        else:
            monitor = collector = inprocess.Collector(last, dt, context=ctx)
            nodes.append(collector)
            finished = lambda: collector_done(collector)  # noqa: E731
        executor = make_executor(context=ctx)
        for n in nodes:
            executor.add_node(n)
        failed = lambda: plant is not None and plant.failure is not None  # noqa: E731
        unwritable = lambda: recorder is not None and recorder.write_failed  # noqa: E731
        ok = spin_until(executor, lambda: (failed() or finished() or unwritable()
                                           or bool(_refusals(nodes))),
                        timeout, lambda: progress.show(monitor.sim_time))
        write_failure = unwritable()   # raised once the recorder has closed the bag
        refusals = [] if write_failure else _refusals(nodes)
        if refusals:   # refused to start (a busy domain): the first node's one line
            raise LaunchError(refusals[0], EXIT_BAD_INPUT, refused=True)
        if not ok and not write_failure:
            raise LaunchError(f'timeout: the run did not reach its end within {timeout:g} s '
                              f'(simulated time {monitor.sim_time:.2f} s)', EXIT_TIMEOUT)
        if failed() and not write_failure:
            # steps 0 .. ran - 1 were published, the last ones maybe not delivered yet
            ran = plant.expected_step
            if recorder is not None:
                arrived = lambda: all(  # noqa: E731
                    q.next >= ran for q in recorder.sequences.values())
            else:
                arrived = lambda: collector.steps_done() >= ran  # noqa: E731
            spin_until(executor, arrived, 5.0)
    finally:
        with INTERRUPTS.deferred():
            for n in nodes:
                close = getattr(n, 'close', None)
                if close is not None:
                    close()
            if executor is not None:
                executor.shutdown()
            for n in nodes:
                n.destroy_node()
            rclpy.shutdown(context=ctx)
    if write_failure and recorder is not None:
        # the bag could not be written (a full disk): one line naming the file and what the
        # closed bag holds; the graph is stopped, nothing removed
        raise LaunchError(f'recorder: {recorder.failure_line()}', EXIT_BAD_INPUT)
    failure = f'plant: {plant.failure}' if plant is not None and plant.failure else None
    rec = _collector_record(collector, failure) if collector is not None else \
        _bag_record(bag, failure)
    if failure:
        rec.meta['failure'] = failure
    return rec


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


#: How often the launcher checks its children (s): often enough to notice a dead node within
#: a fraction of a second, rarely enough to cost nothing next to the DDS traffic.
POLL_PERIOD = 0.2


def run_processes(params: dict, params_file: Path, bag: Path | None, storage: str,
                  domain_id: int, run_info: dict, progress: Progress, timeout: float,
                  log_dir: Path, nodes_to_start: Sequence[graph.NodeSpec] | None = None,
                  keep_fds: Sequence[int] = ()) -> RunRecord:
    """One OS process per node; with a bag, the record is read back from it."""
    import rclpy
    from rclpy.context import Context
    from rclpy.signals import SignalHandlerOptions

    from quad_ros.node_main import make_executor

    from . import inprocess

    specs = list(nodes_to_start) if nodes_to_start is not None else list(graph.NODES)
    if bag is None:
        specs = [s for s in specs if s.name != graph.RECORDER.name]
    dt = params['plant']['time_step']
    last = int(round(params['plant']['duration'] / dt))
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id), PYTHONUNBUFFERED='1',
               QUAD_PARENT_PID=str(os.getpid()), PYTHONPATH=child_pythonpath())
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    # rcl's log file of every process of the run (each node, this launcher) goes with the
    # run, not into ~/.ros/log, unless the user chose a folder (ROS_LOG_DIR)
    env.setdefault('ROS_LOG_DIR', str(log_dir / 'ros'))
    group = ProcessGroup(log_dir, env, keep_fds)
    ctx = Context()
    with _environment(ROS_LOG_DIR=env['ROS_LOG_DIR']):   # rcl reads it at its first init
        rclpy.init(context=ctx, domain_id=domain_id,
                   signal_handler_options=SignalHandlerOptions.NO)
    collector = None if bag is not None else inprocess.Collector(last, dt, context=ctx)
    clock = inprocess.ClockMonitor(dt, last, context=ctx)
    monitor = collector or clock
    executor = make_executor(context=ctx)
    for n in (clock, collector):
        if n is not None:
            executor.add_node(n)
    failure = None
    alive: list[tuple[str, int]] = []
    try:
        for spec in specs:
            if spec.name == graph.RECORDER.name:
                over = _recorder_overrides(bag, storage, params, run_info, last * dt)
                group.start(spec.name, spec.module, _quote_params(over))
            else:
                group.start(spec.name, spec.module, ['--params-file', str(params_file)])
        deadline = time.monotonic() + timeout
        next_poll = 0.0
        while True:
            executor.spin_once(timeout_sec=0.05)
            now = time.monotonic()
            if now < next_poll:
                continue
            next_poll = now + POLL_PERIOD
            progress.show(monitor.sim_time)
            codes = {n: p.poll() for n, p in group.procs.items()}
            if (collector_done(collector) if collector is not None
                    else codes.get('recorder') == 0):
                break
            failed = [(n, c) for n, c in codes.items() if c not in (None, 0)]
            quit_early = [n for n, c in codes.items() if c == 0 and n != 'recorder']
            if quit_early and not failed and clock.next <= last:
                # a node that ends at the run's end may exit 0 a moment before its last
                # /clock reaches us: look again before calling it an early exit
                end = time.monotonic() + 1.0
                while clock.next <= last and time.monotonic() < end:
                    executor.spin_once(timeout_sec=0.05)
                if clock.next <= last:
                    name = quit_early[0]
                    raise LaunchError(f"node '{name}' exited (code 0) before the run's end, "
                                      f'at simulated time {clock.sim_time:.2f} s; its last log '
                                      f'lines:\n{group.tail(name)}', EXIT_NODE_DIED)
            if failed:
                name, code = failed[0]
                if name == 'plant' and code == EXIT_DIVERGED:
                    line = group.last_line('plant')  # run_node's 'plant: <failure>'
                    failure = line if line.startswith('plant: ') else 'plant: ' + line
                    if 'recorder' in group.procs:
                        _finish_recording_at(clock, executor, group, clock.sim_time)
                    break
                if name == graph.RECORDER.name and code == EXIT_BAD_INPUT and (
                        clock.next > 0 or 'cannot write' in group.last_line(name)):
                    # the bag could not be written (a full disk): the recorder's line says
                    # which file and what the bag holds; the graph is stopped, nothing removed
                    raise LaunchError(group.last_line(name) or (
                        f'recorder: exit code 2 while recording into {bag} (its log in '
                        f'{log_dir} says nothing: is the disk full?)'), EXIT_BAD_INPUT)
                if code == EXIT_BAD_INPUT:
                    # a node exits 2 only before its first step (bad parameters, a busy
                    # domain); /clock may be another graph's, so it does not tell
                    raise LaunchError(group.last_line(name) or f"node '{name}' refused to "
                                      'start (exit code 2)', EXIT_BAD_INPUT, refused=True)
                raise LaunchError(f"node '{name}' died with exit code {code}; its last log "
                                  f"lines:\n{group.tail(name)}", EXIT_NODE_DIED)
            if codes and all(c is not None for c in codes.values()):
                break  # everything ended: the completeness check says whether that is a run
            if now > deadline:
                raise LaunchError(f'timeout: the run did not reach its end within '
                                  f'{timeout:g} s (simulated time {monitor.sim_time:.2f} s)',
                                  EXIT_TIMEOUT)
    finally:
        with INTERRUPTS.deferred():
            alive = group.stop()
            executor.shutdown()
            for n in (clock, collector):
                if n is not None:
                    n.destroy_node()
            rclpy.shutdown(context=ctx)
        if alive:
            raise LaunchError('nodes still running after SIGINT, SIGTERM and SIGKILL: '
                              + ', '.join(f'{n} (pid {p})' for n, p in alive), EXIT_NODE_DIED)
    rec = _collector_record(collector, failure) if collector is not None else \
        _bag_record(bag, failure)
    if failure:
        rec.meta['failure'] = failure
    return rec


def _finish_recording_at(node: Any, executor: Any, group: 'ProcessGroup', t: float,
                         wait: float = 10.0) -> None:
    """Tell the recorder process the run ended at ``t`` and wait for it to close its bag."""
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient

    client = AsyncParameterClient(node, '/quad/recorder')
    deadline = time.monotonic() + wait
    if client.wait_for_services(timeout_sec=wait):
        future = client.set_parameters([Parameter('stop_after', value=float(t))])
        while not future.done() and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
    recorder = group.procs['recorder']
    while recorder.poll() is None and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)


def _quote_params(values: dict[str, Any]) -> list[str]:
    """``-p name:=value`` arguments; strings are passed as YAML strings."""
    out = []
    for k, v in values.items():
        text = json.dumps(v)  # JSON is YAML: strings quoted, numbers plain
        out += ['-p', f'{k}:={text}']
    return out


# --- the verdict ------------------------------------------------------------------------------
def free_running_verdict(rec: RunRecord) -> None:
    """``sync: free``: the plant steps on its own pace and every other node publishes at its
    timer's ticks, so only the plant's topics hold every step; the steps another node's
    timer did not publish are counted in ``completeness['free_running_skipped']``, not
    gaps.  A gap in the plant's own topics stays one."""
    report = rec.meta.get('completeness')
    if not report:
        return
    plant = {topics.resolved(t) for t in graph.PLANT.all_outputs} | \
        {t.key for t in graph.PLANT.all_outputs}
    skipped = {t: r for t, r in report['missing'].items() if t not in plant}
    report['missing'] = {t: r for t, r in report['missing'].items() if t in plant}
    report['free_running_skipped'] = skipped
    report['complete'] = not report['missing'] and not report['conflicts']


def check_complete(rec: RunRecord, allow_partial: bool) -> str | None:
    """None for a complete run; the one-line reason (``Completeness.reason()``) otherwise,
    raised as LaunchError (exit 1) unless ``allow_partial``."""
    from quad_recording.bag_reader import IncompleteRun
    from quad_recording.bag_reader import check_complete as verdict
    try:
        verdict(rec)
    except IncompleteRun as err:
        if not allow_partial:
            raise LaunchError(f'{err} (keep the partial run with --allow-partial)',
                              EXIT_INCOMPLETE) from None
        return str(err)
    return None


def summary(metrics: dict, out: Path, mode: str) -> str:
    """One paragraph for the terminal; quantities a short run lacks print as 'n/a'."""
    def f(key: str, fmt: str = '.4f') -> str:
        v = metrics.get(key)
        return 'n/a' if v is None else format(v, fmt)
    partial = ' PARTIAL run (see metrics.json "incomplete").' if metrics.get('partial') else ''
    return (f"{metrics.get('scenario')} (seed {metrics.get('seed')}, {mode}): "
            f"{metrics.get('steps')} steps, {f('sim_time', '.2f')} s simulated in "
            f"{f('wall_time', '.2f')} s ({f('real_time_factor', '.1f')}x real time); 3-D RMSE "
            f"{f('rmse_3d')} m (after 5 s {f('rmse_3d_after_5s')} m, in the wind window "
            f"{f('rmse_3d_wind')} m, max there {f('max_error_wind')} m), max tilt "
            f"{f('max_tilt', '.3f')} rad, {metrics.get('saturation_steps')} saturated steps."
            f"{partial} Outputs in {out}/.")


def _error(message: str) -> None:
    print(f'{PROG}: error: {message}', file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    global PROG
    PROG = 'quad-run' if Path(sys.argv[0]).name == 'quad-run' else 'launch.py'
    args = parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    # the DDS profile, for this process (before rclpy.init) and the node processes it starts
    if args.dds is not None:
        os.environ[dds_profile.CHOICE_ENV] = args.dds
    dds_profile.apply_localhost_profile()
    mode = 'no-ros' if args.no_ros else ('in-process' if args.in_process else 'processes')
    try:
        check_without(args.without, mode)
        if args.prepare and mode != 'processes':
            raise scenario.ScenarioError('--prepare writes the files of a graph of node '
                                         'processes: not with --no-ros or --in-process')
        params, files = resolve_parameters(args)
    except scenario.ScenarioError as exc:
        _error(str(exc))
        return EXIT_BAD_INPUT
    name = Path(args.scenario).stem
    out = args.out or Path('out') / f"{name}-{time.strftime('%Y%m%d-%H%M%S')}"
    record_bag = not (args.no_record or args.no_ros)
    outputs = Outputs(out, args.force)
    lease: DomainLease | None = None
    progress = Progress(params['plant']['duration'], args.quiet)
    start = time.perf_counter()
    with INTERRUPTS.installed():
        try:
            outputs.check()
            if mode != 'no-ros' and not args.prepare:
                lease = choose_domain(args.domain_id, f'--out {out}')
            outputs.prepare()
            if outputs.replaced:
                progress.note(f'replacing the incomplete run left in {out} '
                              f'({", ".join(outputs.replaced)}; no metrics.json)')
            bag = out / 'bag' if record_bag else None
            # the recorder (or, without one, the collector) is matched before step 0 and
            # the plant waits for its acknowledgements: no step is lost to a slow sink
            params['plant']['wait_for_recorder'] = mode != 'no-ros'
            if args.without:
                # a replacement need not announce itself: step 0 waits for the others only
                # (the start-up gate still waits for one publisher on each plant input)
                others = [n for n in graph.GRAPH_NODES
                          if n != graph.PLANT.name and n not in args.without]
                params['plant']['start_after'] = ','.join(others) or 'none'
            params_file = outputs.write_text('parameters.yaml',
                                             scenario.params_file_text(params, NAMESPACE))
            run_info = {'scenario': name, 'seed': params['wind']['seed'], 'mode': mode,
                        'parameter_hash': parameter_hash(scenario.flat(params)),
                        'files': [str(f) for f in files]}
            if args.prepare:
                return _prepare_only(outputs, params, params_file, run_info, args.storage)
            if lease is not None:
                progress.note(lease.describe())
                _waiting_note(progress, args.without, params_file, lease.domain_id)
            specs = graph_nodes(args, bag is not None)
            if mode == 'no-ros':
                rec = run_no_ros(params)
            elif mode == 'in-process':
                rec = run_in_process(params, params_file, bag, args.storage, lease.domain_id,
                                     run_info, progress, args.timeout, specs)
            else:
                log_dir = outputs.mkdir('logs')
                rec = run_processes(params, params_file, bag, args.storage, lease.domain_id,
                                    run_info, progress, args.timeout, log_dir, specs,
                                    keep_fds=[lease.fd] if lease.fd is not None else [])
            wall = time.perf_counter() - start
            failure = rec.meta.get('failure')
            # a failed run (exit 3) is kept whatever its steps; the reason joins its line
            if params['plant']['sync'] == 'free':
                free_running_verdict(rec)
            partial = check_complete(rec, args.allow_partial or bool(failure))
            if failure and partial:
                rec.meta['failure'] = f'{failure}; {partial}'
            progress.show(rec.stamps['odometry'][-1] if len(rec.stamps.get('odometry', []))
                          else 0.0, force=True)
            progress.close()
            if partial and not failure:
                print(f'{PROG}: warning: {partial}; keeping the partial run (--allow-partial)',
                      file=sys.stderr)
            from quad_analysis.analyze import partial_fields
            from quad_analysis.metrics import compute_metrics
            run_info.update(wall_time=wall)
            rec.meta['run'] = {**rec.meta.get('run', {}), **run_info}
            outputs.write('record.npz', lambda f: save_record(rec, f))
            metrics = compute_metrics(rec, scenario.flat(params))
            metrics.update(partial_fields(rec))
            # optional topics (observer states) a replacement node did not publish
            report = rec.meta.get('completeness') or {}
            metrics['sync'] = params['plant']['sync']
            if 'free_running_skipped' in report:
                metrics['free_running_skipped'] = report['free_running_skipped']
            outputs.write_metrics(metrics)
            outputs.complete()
        except KeyboardInterrupt:
            progress.close()
            print(f'{PROG}: interrupted; every node stopped, bag (if any) closed in {out}',
                  file=sys.stderr)
            return EXIT_INTERRUPTED
        except LaunchError as exc:
            progress.close()
            if exc.refused:
                outputs.discard()
            _error(str(exc))
            return exc.code
        finally:
            outputs.release()
            if lease is not None:
                lease.release()
    if rec.meta.get('failure'):
        _error(rec.meta['failure'])
        return EXIT_DIVERGED
    print(summary(metrics, out, mode))
    return 0


if __name__ == '__main__':
    sys.exit(main())
