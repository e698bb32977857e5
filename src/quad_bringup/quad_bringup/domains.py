"""The run's ROS domain: a lock file per domain, held by the launcher and its nodes, so that
concurrent launches of one user never share a domain."""
from __future__ import annotations

import argparse
import errno
import fcntl
import os
import re
import tempfile
from pathlib import Path

from .cli import _domain_id
from .errors import EXIT_BAD_INPUT, LaunchError

#: Default domain IDs are taken from this range (ROS 2 on Linux: 0..101 are safe).
DOMAIN_RANGE = (1, 100)
#: ``first-last``: another range for the default domain IDs (test sessions set their own).
DOMAIN_RANGE_ENV = 'QUAD_DOMAIN_RANGE'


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

