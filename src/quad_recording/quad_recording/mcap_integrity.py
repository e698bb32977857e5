"""Checking an MCAP file's CRCs: which chunks are corrupt, and where (no rclpy, no ``mcap``).

The MCAP specification (https://mcap.dev/spec) gives three CRC-32 fields, each 0 when the
writer did not compute it: a Chunk's ``uncompressed_crc`` (of its decompressed records),
DataEnd's ``data_section_crc`` (every byte from the leading magic up to the DataEnd record)
and the Footer's ``summary_crc`` (from the summary's first byte through the footer's
``summary_offset_start`` field).  :func:`check_mcap` checks all three, reading one chunk at a
time.  Chunks are found through the summary's ChunkIndex records when the summary is sound
(so a corrupt record header in the data section cannot hide the chunks after it), else by
walking the data section record by record.

Bags of ``quad_recording.mcap_storage`` have every CRC; bags of older writers (rosbags wrote
zeros) are checked as far as they have them.
"""
from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import BinaryIO

from .mcap_salvage import MAGIC, _decompress

_RECORD = struct.Struct('<BQ')
_FOOTER = struct.Struct('<BQQQI')     # opcode, length (20), summary start, offsets start, CRC
_CHUNK_HEAD = struct.Struct('<QQQI')  # message start, end, uncompressed size, CRC
#: Opcodes a data section may hold (spec: Header .. DataEnd); anything else is corruption.
_OPCODES = set(range(0x01, 0x10))
#: Chunks found: (start byte, record length, first and last log time)
_Chunks = list[tuple[int, int, int, int]]


@dataclass
class BadChunk:
    """A chunk whose records cannot be trusted: byte range ``[start, end)`` of its record,
    log times ``first_ns .. last_ns`` of its messages (0, 0 when unknown)."""

    number: int          # 1-based, in file order
    start: int
    end: int
    first_ns: int
    last_ns: int
    reason: str

    def describe(self) -> str:
        """One line: chunk, bytes, the time of its messages, what is wrong."""
        times = (f', messages at t = {self.first_ns * 1e-9:.2f}-{self.last_ns * 1e-9:.2f} s'
                 if self.last_ns else '')
        return f'chunk {self.number} (bytes {self.start}-{self.end}{times}) {self.reason}'


@dataclass
class Integrity:
    """What :func:`check_mcap` found; ``problems`` are one-line descriptions, worst first."""

    chunk_count: int = 0
    bad_chunks: list[BadChunk] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)
    summary_sound: bool = False
    #: start byte -> (end byte, first and last log time) of each chunk a sound summary
    #: indexes ({} when the summary is missing or corrupt): ``mcap_salvage.scan_mcap`` takes it
    chunks: dict[int, tuple[int, int, int]] = field(default_factory=dict)

    @property
    def sound(self) -> bool:
        return not self.problems

    def line(self) -> str:
        """The first problem, and how many more."""
        if not self.problems:
            return 'sound'
        more = len(self.problems) - 1
        return self.problems[0] + (f'; {more} more problem{"s" if more > 1 else ""}'
                                   if more else '')


def _read(f: BinaryIO, offset: int, n: int) -> bytes:
    f.seek(offset)
    return f.read(n)


def _crc_of_range(f: BinaryIO, start: int, end: int, block: int = 1 << 20) -> int:
    crc = 0
    f.seek(start)
    left = end - start
    while left > 0:
        data = f.read(min(block, left))
        if not data:
            break
        crc = zlib.crc32(data, crc)
        left -= len(data)
    return crc


def _summary_chunks(f: BinaryIO, size: int, report: Integrity) -> _Chunks | None:
    """ChunkIndex entries (start, length, first_ns, last_ns) of a sound summary, else None
    (and why in ``report.problems`` when the summary is there but corrupt)."""
    tail = _read(f, size - len(MAGIC) - _FOOTER.size, _FOOTER.size + len(MAGIC))
    if len(tail) < _FOOTER.size + len(MAGIC) or tail[-len(MAGIC):] != MAGIC:
        return None
    op, length, summary_start, _offsets_start, crc = _FOOTER.unpack(tail[:_FOOTER.size])
    footer_at = size - len(MAGIC) - _FOOTER.size
    if op != 0x02 or length != 20 or not 0 < summary_start <= footer_at:
        return None
    if crc:
        computed = _crc_of_range(f, summary_start, size - len(MAGIC) - 4)
        if computed != crc:
            report.problems.append(
                f'summary (bytes {summary_start}-{size}) fails its CRC (stored 0x{crc:08x}, '
                f'computed 0x{computed:08x}): its index is not trusted')
            return None
    data = _read(f, summary_start, footer_at - summary_start)
    out = []
    p = 0
    while p + _RECORD.size <= len(data):
        op, length = _RECORD.unpack_from(data, p)
        body = data[p + _RECORD.size:p + _RECORD.size + length]
        if op == 0x08 and len(body) >= 32:
            first, last, start, chunk_length = struct.unpack_from('<QQQQ', body)
            out.append((start, chunk_length, first, last))
        p += _RECORD.size + length
    report.summary_sound = True
    return out


def _walk_chunks(f: BinaryIO, size: int, report: Integrity) -> _Chunks:
    """Chunks found by walking the data section; a malformed record ends the walk."""
    out = []
    p = len(MAGIC)
    while p + _RECORD.size <= size:
        head = _read(f, p, _RECORD.size)
        op, length = _RECORD.unpack(head)
        if op not in _OPCODES or p + _RECORD.size + length > size:
            if op != 0x02:   # a footer without the closing magic is truncation, not damage
                report.problems.append(
                    f'malformed record at byte {p} (opcode 0x{op:02x}, length {length}): '
                    f'bytes {p}-{size} cannot be read')
            break
        if op == 0x06:
            first, last = struct.unpack('<QQ', _read(f, p + _RECORD.size, 16))
            out.append((p, _RECORD.size + length, first, last))
        if op == 0x0F:       # DataEnd: the data section ends
            break
        p += _RECORD.size + length
    return out


def _check_chunk(f: BinaryIO, number: int, start: int, length: int, first: int, last: int,
                 size: int) -> BadChunk | None:
    end = start + length

    def bad(reason: str) -> BadChunk:
        return BadChunk(number, start, end, first, last, reason)

    if end > size:
        return bad(f'ends past the end of the file ({size} bytes)')
    raw = _read(f, start, length)
    op, body_length = _RECORD.unpack_from(raw)
    if op != 0x06 or body_length != length - _RECORD.size:
        return bad(f'has a corrupt record header (opcode 0x{op:02x}, length {body_length})')
    try:
        first_h, last_h, usize, crc = _CHUNK_HEAD.unpack_from(raw, _RECORD.size)
        p = _RECORD.size + _CHUNK_HEAD.size
        (n,) = struct.unpack_from('<I', raw, p)
        compression = raw[p + 4:p + 4 + n].decode('ascii')
        p += 4 + n
        (records_size,) = struct.unpack_from('<Q', raw, p)
        records = raw[p + 8:p + 8 + records_size]
    except (struct.error, UnicodeDecodeError):
        return bad('has a corrupt header')
    if (first_h, last_h) != (first, last) or len(records) != records_size \
            or p + 8 + records_size != length:
        return bad('has a corrupt header (times or sizes disagree with the index)')
    if not crc:
        return None
    try:
        data = _decompress(records, compression, usize)
    except Exception as err:  # noqa: BLE001 - any decompression failure is corruption
        return bad(f'cannot be decompressed ({err})')
    computed = zlib.crc32(data)
    if computed != crc or len(data) != usize:
        return bad(f'fails its CRC (stored 0x{crc:08x}, computed 0x{computed:08x})')
    return None


def check_mcap(path: str | Path) -> Integrity:
    """Check every chunk CRC, the data-section CRC and the summary CRC of a complete MCAP
    file (one chunk in memory at a time)."""
    path = Path(path)
    report = Integrity()
    size = path.stat().st_size
    with path.open('rb') as f:
        chunks = _summary_chunks(f, size, report)
        if chunks is None:
            chunks = _walk_chunks(f, size, report)
        else:
            report.chunks = {s: (s + n, first, last) for s, n, first, last in chunks}
        report.chunk_count = len(chunks)
        for i, (start, length, first, last) in enumerate(sorted(chunks), start=1):
            bad = _check_chunk(f, i, start, length, first, last, size)
            if bad is not None:
                report.bad_chunks.append(bad)
        # the data section's CRC, in DataEnd just before the summary (or the footer)
        tail = _read(f, size - len(MAGIC) - _FOOTER.size, _FOOTER.size)
        summary_start = _FOOTER.unpack(tail)[2] if len(tail) == _FOOTER.size else 0
        data_end = (summary_start or size - len(MAGIC) - _FOOTER.size) - 13
        head = _read(f, data_end, 13) if data_end > len(MAGIC) else b''
        if len(head) == 13 and head[0] == 0x0F and _RECORD.unpack_from(head)[1] == 4:
            (stored,) = struct.unpack_from('<I', head, _RECORD.size)
            computed = _crc_of_range(f, 0, data_end) if stored else 0
            if stored and computed != stored and not report.bad_chunks:
                report.problems.append(
                    f'data section (bytes 0-{data_end}) fails its CRC (stored 0x{stored:08x}, '
                    f'computed 0x{computed:08x}) while every chunk is sound: a schema, channel, '
                    'metadata or index record is corrupt')
    report.problems[:0] = [b.describe() for b in report.bad_chunks]
    return report
