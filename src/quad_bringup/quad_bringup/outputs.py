"""What a run writes under --out: atomic files (a temporary name, renamed when complete),
no overwrite of earlier results, the mark of an incomplete run, record.npz."""
from __future__ import annotations

import contextlib
import fcntl
import os
import shutil
from pathlib import Path
from typing import BinaryIO, Callable

import numpy as np

from quad_common.records import RunRecord

from .errors import EXIT_BAD_INPUT, LaunchError

#: What a run writes under --out (never overwritten without --force).
OUTPUTS = ('parameters.yaml', 'recorder.yaml', 'record.npz', 'metrics.json', 'metrics.md',
           'bag', 'logs')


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

